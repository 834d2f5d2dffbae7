"""The frame states of the golden low-resolution references (tests/golden/*.png)."""

from bloom_passage.renderer import FrameState

GOLDEN_STATES = {
    "near-open-flower": FrameState(width=128, height=72, z=6.0, seed=1),
    "wind-and-seed": FrameState(width=128, height=72, z=31.0, seed=4, time=2.5),
    "short-bloom-gaze": FrameState(width=128, height=72, z=15.0, seed=2, near=0.8, far=5.0, gaze=(0.4, -0.2)),
}
