"""Ctrl-C while a tile draws: renderer.draw_tiled waits for each tile on a fence polled every
gl.FENCE_POLL_NS (gl.finish_interruptibly), so KeyboardInterrupt is raised within a poll
instead of after the tile. Each pipeline draws one 768x768 frame as a single tile (tile_side
larger than the frame), which takes tens of seconds here, and gets SIGINT 1 s into it.

Measured from SIGINT to the interrupt being caught: 0.05 s for raw and temporal (2 cores
shared with other renders, load 8-10); with glFinish per tile it was the rest of the draw
(the test ran into its 31 s timeout for both pipelines).
The process then exits after the bins in flight (a bin is 64x64 pixels): 0.3-1.1 s.
End to end at 2048x2048 through the CLI: python tools/ctrl_c.py (raw 0.49 s, temporal 0.60 s
median of 3, load 8)."""

import subprocess
import sys

import pytest
from interrupt import Child

SIZE = 768
CAUGHT_WITHIN_S = 1.0  # measured 0.04-0.05 s (a 50 ms poll); the whole draw takes > 30 s here
EXIT_WITHIN_S = 10.0  # measured 0.3-1.1 s after the interrupt is caught (teardown waits for its bins)

CHILD = f"""
import sys, time
from bloom_passage.state import FrameState
state = FrameState(width={SIZE}, height={SIZE}, z=6.0)
if sys.argv[1] == "raw":
    from bloom_passage.renderer import Renderer
    draw = Renderer(tile_side=10**6).render
else:
    from bloom_passage.pipeline import Pipeline
    draw = Pipeline("temporal", tile_side=10**6).render
draw(FrameState(width=8, height=8, z=6.0))          # compiled and warm before the timed draw
print("drawing", flush=True)
try:
    draw(state)
    print("finished", flush=True)
except KeyboardInterrupt:
    print(f"caught {{time.monotonic():.6f}}", flush=True)
    sys.exit(130)
"""


@pytest.mark.parametrize("pipeline", ["raw", "temporal"])
def test_ctrl_c_lands_while_a_tile_draws(pipeline):
    with Child([sys.executable, "-c", CHILD, pipeline], ready="stdout") as child:
        assert child.first.strip() == "drawing"
        try:
            stopped = child.interrupt(settle=1.0, timeout=CAUGHT_WITHIN_S + EXIT_WITHIN_S + 20.0)
        except subprocess.TimeoutExpired:
            pytest.fail(f"{pipeline}: SIGINT did not stop the draw within {CAUGHT_WITHIN_S + EXIT_WITHIN_S + 20:g} s")
    assert stopped.stdout.startswith("caught "), f"the draw was not interrupted: {stopped.stdout!r}"
    caught = float(stopped.stdout.split()[1]) - stopped.sent
    print(f"{pipeline}: caught {caught:.2f} s after SIGINT, exited {stopped.seconds:.2f} s after")
    assert stopped.returncode == 130
    assert caught < CAUGHT_WITHIN_S, f"KeyboardInterrupt {caught:.2f} s after SIGINT"
    assert stopped.seconds < CAUGHT_WITHIN_S + EXIT_WITHIN_S
