"""The float32 ranges of FrameState (state.Z_LIMIT, TIME_LIMIT) are where the shader still
renders the scene: at each limit the finest clock the tools run still reaches the image in
every frame, and a few times beyond it the image stalls. tools/float32_ranges.py prints the
full tables this reads from (96x54, seed 1)."""

import importlib.util
from pathlib import Path

import pytest

from bloom_passage.renderer import Renderer
from bloom_passage.state import TIME_LIMIT, Z_LIMIT, FrameState

TOOL = Path(__file__).resolve().parent.parent / "tools" / "float32_ranges.py"


@pytest.fixture(scope="module")
def measure(gl_context):
    spec = importlib.util.spec_from_file_location("float32_ranges", TOOL)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    renderer = Renderer()

    def run(z0: float, t0: float, dz: float, dt: float):
        states = [FrameState(width=96, height=54, z=z0 + k * dz, time=t0 + k * dt) for k in range(tool.FRAMES)]
        return tool.sequence(renderer, states)

    run.tool = tool
    return run


def test_z_limit_is_where_slow_flight_still_moves_every_frame(measure):
    step = measure.tool.Z_STEP  # 0.85 mm: 0.82 m/s at 1/960 s
    result, identical = measure(Z_LIMIT - 8 * step, 0.0, step, 0.0)
    # Measured: 0 of 8 pairs identical and d2/d1 1.15-1.20 at z 4096-4107 (1.00-1.07 below 2060).
    assert identical == 0 and result.ratio <= 1.25, (identical, result.ratio)
    _, stalled = measure(4 * Z_LIMIT, 0.0, step, 0.0)
    # Measured at 16384 m: 4-5 of 8 pairs identical (1 of 8 at 8192 m).
    assert stalled >= 3, stalled


def test_time_limit_is_where_a_fine_clock_still_moves_the_wind(measure):
    step = measure.tool.TIME_STEP  # 1/960 s
    _, identical = measure(6.0, TIME_LIMIT - 8 * step, 0.0, step)
    assert identical == 0, identical  # measured 0 of 8 at 8192 s
    _, stalled = measure(6.0, 2 * TIME_LIMIT, 0.0, step)
    assert stalled >= 2, stalled  # measured 4 of 8 at 16384 s
