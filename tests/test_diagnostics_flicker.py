"""SPEC §10 flicker on rendered sequences: the article's trends, thresholds from measurement.

Every figure below was measured on Mesa llvmpipe at 96x54, seed 1, z 12 (speed 0.82 unless
said; re-measured 2026-12-18 on main 7608744, with the coarse interior; the figures of
3453e62 in brackets) and is reproduced by the command next to it.
Margin rule: each bound sits between the measure and what a broken trend would give (an
ordering, or a ratio with at least 1.5x headroom). Our absolute popPct at these sizes is
about four times the article's (765x595): it falls as the resolution rises
(docs/diagnostics.md, "Flicker": 20.20% at 80x45, 3.50% at 480x270), while the article's
stayed at 4.6% from 270 to 1800 px. The trends are what these tests hold.
"""

import pytest

from bloom_passage.diagnostics import flicker
from bloom_passage.state import FrameState

pytestmark = pytest.mark.slow

STATE = FrameState(width=96, height=54, z=12.0, seed=1, speed=0.82)


@pytest.fixture(scope="module")
def dt_rows(gl_context):
    # bloom-passage flicker --width 96 --height 54 --z 12 --frames 13 --table dt
    return {row.fps: row.result for row in flicker.sweep_dt(STATE, 13)}


@pytest.fixture(scope="module")
def speed_rows(gl_context):
    # bloom-passage flicker --width 96 --height 54 --z 12 --frames 12 --table speed
    return {row.speed: row.result for row in flicker.sweep_speed(STATE, 12, 60.0)}


def test_popping_falls_as_dt_shrinks(dt_rows):
    # measured popPct 16.59 / 5.36 / 1.26 % at dt 1/60, 1/240, 1/960 [16.95 / 5.79 / 1.36]
    # (article 4.73 / 1.19 / 0.22)
    pops = [dt_rows[fps].pop_pct for fps in (60.0, 240.0, 960.0)]
    assert pops[0] > pops[1] > pops[2]
    # measured 1/960 over 1/60: 0.076 [0.080] (article 0.047); the bound 0.15 is 2.0x it
    assert pops[2] < 0.15 * pops[0]


def test_second_difference_approaches_first_as_dt_shrinks(dt_rows):
    # measured d2/d1 1.511 / 1.194 / 1.008 [1.516 / 1.230 / 1.050] (article 1.55 / 1.09 / 0.96): a
    # hard edge jumping whole pixels at 1/60 s (2 would be a pure jump), a smooth signal once it
    # moves sub-pixel.
    ratios = [dt_rows[fps].ratio for fps in (60.0, 240.0, 960.0)]
    assert ratios[0] > 1.3
    assert abs(ratios[0] - 1) > abs(ratios[1] - 1) > abs(ratios[2] - 1)
    assert abs(ratios[2] - 1) < 0.2
    # d1 falls with dt, roughly linearly (measured 4.53 / 1.87 / 0.64 [4.61 / 1.90 / 0.64] for a 4x
    # and 16x finer clock)
    d1 = [dt_rows[fps].d1 for fps in (60.0, 240.0, 960.0)]
    assert d1[0] > 2 * d1[1] > 4 * d1[2]


def test_popping_falls_with_speed(speed_rows):
    # measured popPct 0.64 / 9.04 / 13.13 / 16.75 % at speed 0, 0.35, 0.55, 0.82
    # [0.71 / 9.52 / 13.61 / 17.11]
    # (article 0.03 / 0.94 / 3.49 / 4.28 %)
    pops = [speed_rows[s].pop_pct for s in (0.0, 0.35, 0.55, 0.82)]
    assert pops[0] < pops[1] < pops[2] < pops[3]


def test_still_camera_barely_pops(speed_rows):
    # Only wind and petal oscillation move. Measured 0.64% [0.71%] at 96x54 (earlier shaders: 0.32% at 160x90, 0.08% at
    # 320x180: the residue is sub-pixel stems and petal edges; article 0.03% at 765x595).
    still = speed_rows[0.0]
    assert still.pop_pct < 1.0
    # measured 0.038 (0.64 / 16.75; [0.041]; 0.034 on earlier shaders): only 1.3x under the bound, less
    # than the module's rule, so a further rise of the still residue is worth a look first
    assert still.pop_pct < 0.05 * speed_rows[0.82].pop_pct
    assert still.d1 < 1.0  # measured 0.368 [0.376]
