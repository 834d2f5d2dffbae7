"""The frame state: everything a frame depends on. The page's URL holds the same fields
(web/url-state.js), so a shared link and `bloom-passage render --state` give the same frame.
No GL here: the CLI validates options against it before any work starts."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

DEFAULT_SPEED = 0.50          # SPEC §9 default flight speed
DEFAULT_NEAR = 1.6            # SPEC §2 d_near, "Near bloom"
DEFAULT_FAR = 10.8            # SPEC §2 d_far, "Far bud limit"
MAX_SIZE = 8192               # pixels per side
SEED_LIMIT = 2**31            # seeds are 0..2^31-1


@dataclass(frozen=True)
class FrameState:
    """Everything a frame depends on; the page's URL holds the same fields."""

    width: int = 320
    height: int = 180
    z: float = 6.0
    time: float = 0.0
    seed: int = 1
    speed: float = DEFAULT_SPEED
    near: float = DEFAULT_NEAR
    far: float = DEFAULT_FAR
    gaze: tuple[float, float] = (0.0, 0.0)

    def validate(self) -> "FrameState":
        """This state, or ValueError with a one-line reason."""
        if not (isinstance(self.width, int) and isinstance(self.height, int)):
            raise ValueError("width and height must be integers")
        if not (1 <= self.width <= MAX_SIZE and 1 <= self.height <= MAX_SIZE):
            raise ValueError(f"image size must be 1..{MAX_SIZE} pixels per side, got {self.width}x{self.height}")
        values = [self.z, self.time, self.speed, self.near, self.far, *self.gaze]
        if not all(math.isfinite(v) for v in values):
            raise ValueError("frame state values must be finite numbers")
        if self.near < 0:
            raise ValueError(f"near bloom distance must be >= 0, got {self.near}")
        if self.near >= self.far:
            raise ValueError(f"near bloom distance ({self.near}) must be less than far bud limit ({self.far})")
        if self.speed < 0:
            raise ValueError(f"speed must be >= 0, got {self.speed}")
        if not 0 <= self.seed < SEED_LIMIT:
            raise ValueError(f"seed must be in 0..{SEED_LIMIT - 1}, got {self.seed}")
        return self

    @classmethod
    def from_mapping(cls, values: dict) -> "FrameState":
        """A state from its fields by name (as JSON holds them: gaze as a list)."""
        values = dict(values)
        if "gaze" in values:
            values["gaze"] = tuple(values["gaze"])
        return cls(**values).validate()

    def advanced(self, frame: int, fps: float) -> "FrameState":
        """The state at frame index `frame` of a fixed-clock sequence starting here."""
        return replace(self, time=self.time + frame / fps, z=self.z + self.speed * frame / fps)

    def uniforms(self) -> dict:
        """The shader's frame uniforms (cavern.glsl) for this state."""
        return {
            "u_resolution": (float(self.width), float(self.height)),
            "u_camZ": float(self.z),
            "u_gaze": (float(self.gaze[0]), float(self.gaze[1])),
            "u_time": float(self.time),
            "u_seed": int(self.seed),
            "u_near": float(self.near),
            "u_far": float(self.far),
        }


FIELD_NAMES = tuple(f.name for f in fields(FrameState))
