"""The scene's second pass (scene.glsl, BP_NEIGHBOUR_SECOND_PASS): where a point lies within
the detailed heads of both its sector's flower and the neighbour's, the march's first pass
details the own head alone and the march evaluates the point again, in an iteration of its
own, for the neighbour's. Its frames must be the one-pass build's, bit for bit. (The probe
evaluates both heads in one pass, as that build does.)"""

import numpy as np
import pytest

from bloom_passage.pipeline import Pipeline
from bloom_passage.probe import Probe
from bloom_passage.renderer import Renderer
from bloom_passage.sequence import on_clock
from bloom_passage.state import FrameState

ONE_PASS = {"BP_NEIGHBOUR_SECOND_PASS": 0}
PLANE_OFFSET = 2e-5  # m either side of a sector plane: on it, to float32's eye (as the continuity tests)


@pytest.mark.slow  # 3 s: the frame test below is this module's fast check
def test_points_on_the_sector_planes_need_the_second_pass(gl_context, sector_plane_points):
    """The case is real: some points lie within both heads, some of them in petal material."""
    probe = Probe(seed=4, cam_z=0.0)
    side_a, side_b = sector_plane_points(probe, list(range(0, 6)), PLANE_OFFSET)
    fields = probe.scene(np.concatenate([side_a, side_b]))
    second = fields["second_pass"] > 0
    # Measured on the sector planes of rings 0-5 (python -m pytest
    # tests/test_core_second_pass.py, printing the two sums): 1736 of 554400 points need the
    # second pass, 19 of them in petal material (seed 9: 1765 and 26).
    assert second.sum() > 500
    assert (second & (fields["petal"] > 0.05)).sum() > 5


def test_frames_with_the_second_pass_are_the_one_pass_frames(gl_context):
    """Raw and debug frames, and the temporal pipeline in flight: identical to the one-pass
    build's (bit for bit). Breaking the second pass (render.frag never completing) makes
    them differ on this view."""
    state = FrameState(width=96, height=54, z=6.0, seed=4, time=1.25).validate()
    two, one = Renderer(), Renderer(defines=ONE_PASS)
    assert np.array_equal(two.render(state), one.render(state))
    (image_a, debug_a), (image_b, debug_b) = two.render_debug(state), one.render_debug(state)
    assert np.array_equal(image_a, image_b)
    for name in ("iterations", "transmittance", "end_reason", "material_samples"):
        assert np.array_equal(getattr(debug_a, name), getattr(debug_b, name)), name
    flight_a, flight_b = Pipeline("temporal", {}), Pipeline("temporal", ONE_PASS)
    for k in range(3):
        frame = on_clock(state, k, 60.0)
        assert np.array_equal(flight_a.render(frame), flight_b.render(frame)), k
