"""Tiled frames (renderer.py): a large frame is drawn tile by tile so Ctrl-C can act between
tiles, and the result is bit-identical to one draw, the debug target included."""

import numpy as np
import pytest

from bloom_passage.renderer import BIN_SIDE, Renderer, default_tile_side, tiles
from bloom_passage.state import FrameState


@pytest.mark.parametrize("width,height,side", [(150, 97, 37), (128, 128, 128), (129, 64, 64), (1, 300, 7)])
def test_tiles_cover_the_frame_exactly_once(width, height, side):
    cover = np.zeros((height, width), np.int32)
    boxes = tiles(width, height, side)
    for x, y, w, h in boxes:
        assert 0 < w <= side and 0 < h <= side
        cover[y : y + h, x : x + w] += 1
    assert np.all(cover == 1)
    assert (len(boxes) == 1) == (width <= side and height <= side)


def test_default_tiles_are_whole_llvmpipe_bins(monkeypatch):
    monkeypatch.setenv("LP_NUM_THREADS", "2")
    assert default_tile_side() == 2 * BIN_SIDE  # 4 bins: 2 per thread
    monkeypatch.setenv("LP_NUM_THREADS", "16")
    assert default_tile_side() == 5 * BIN_SIDE  # 25 bins for 16 threads
    monkeypatch.setenv("LP_NUM_THREADS", "nonsense")
    assert default_tile_side() % BIN_SIDE == 0


@pytest.mark.parametrize(
    "state",
    [
        FrameState(width=150, height=97, z=6.0),
        FrameState(width=96, height=54, z=15.0, seed=2, time=2.5, gaze=(0.4, -0.2)),
    ],
    ids=["z6", "z15-gaze"],
)
def test_tiled_frame_is_bit_identical_to_one_draw(gl_context, state, monkeypatch):
    tiled = Renderer(tile_side=37)  # ragged tiles, not a divisor of either side
    whole = Renderer(tile_side=10**6)
    assert len(tiles(state.width, state.height, tiled.tile_side)) > 4
    image, debug = tiled.render_debug(state)
    reference, reference_debug = whole.render_debug(state)
    assert np.array_equal(image, reference)
    for name in ("iterations", "transmittance", "end_reason", "material_samples"):
        assert np.array_equal(getattr(debug, name), getattr(reference_debug, name)), name
    assert np.array_equal(tiled.render(state), reference)  # the plain program too
    # The comparison can fail: a tile loop that skips one tile gives a different frame.
    import bloom_passage.renderer as frames

    monkeypatch.setattr(frames, "tiles", lambda *args: tiles(*args)[:-1])
    assert not np.array_equal(Renderer(tile_side=37).render(state), reference)
