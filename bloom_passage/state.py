"""The frame state: everything a frame depends on. The page's URL holds the same fields
(web/url-state.js), so a shared link and `bloom-passage render --state` give the same frame.
No GL here: the CLI validates options against it before any work starts."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, replace

from .manifest import constants

# The defaults and limits the page shares: their one home is shaders/manifest.json
# "constants" (each with its comment there; web/constants.js reads the same).
_SHARED = constants()
DEFAULT_SPEED = _SHARED["DEFAULT_SPEED"]  # m/s, the article's flight speed
DEFAULT_NEAR = _SHARED["DEFAULT_NEAR"]  # SPEC §2 d_near, "Near bloom"
DEFAULT_FAR = _SHARED["DEFAULT_FAR"]  # SPEC §2 d_far, "Far bud limit"
MAX_SIZE = _SHARED["MAX_SIZE"]  # pixels per side
SEED_LIMIT = _SHARED["SEED_LIMIT"]  # seeds are 0..SEED_LIMIT-1

# Where float32 (the shader's precision) still renders the scene: measured by
# `python tools/float32_ranges.py` (96x54, seed 1; docs/diagnostics.md, "Where float32 holds"). The finest
# clock the tools run is the flicker sweep's 1/960 s at 0.82 m/s (0.85 mm per frame):
# - z: at |z| <= 4096 m (float32 spacing 0.49 mm) every frame of that sequence differs from
#   the last and d2/d1 is 0.97-1.20 (1.02 at z = 6); at 8192 m frames start to repeat
#   (d2/d1 1.26-1.33), at 16384 m half of them do (1.72-2.29); petals band at 262144 m.
# - time: at t <= 8192 s (spacing 0.98 ms) a 1/960 s clock moves the wind every frame
#   (d2/d1 1.44-1.56, 1.44 at t = 0); at 16384 s half the frames repeat (2.01).
# - gaze: float32 is not what limits it (frames are identical from 1e5 m to 1e19 m, all
#   looking sideways, and fog from 1e20 m); the range is the page's drag limit, the look-
#   ahead target at most 2.5 m off the path (about 37 degrees), so the CLI and the page
#   accept the same views (both read GAZE_LIMIT from the manifest's constants).
Z_LIMIT = _SHARED["Z_LIMIT"]  # |z| <= Z_LIMIT, m
TIME_LIMIT = _SHARED["TIME_LIMIT"]  # 0 <= time <= TIME_LIMIT, s
GAZE_LIMIT = _SHARED["GAZE_LIMIT"]  # |gaze| <= GAZE_LIMIT, m
# - speed: float32 sets no upper limit on the speed itself, only on where z goes (above),
#   which each sequence is checked against; the bound is the camera's look-ahead: at the
#   page's longest frame (0.1 s, web/flight.js MAX_STEP_SECONDS) the camera moves at most
#   3.2 m, short of the 3.35 m it looks ahead, so every frame's camera stands before the
#   point the frame before looked at (the manifest's comment says the same).
SPEED_LIMIT = _SHARED["SPEED_LIMIT"]  # 0 <= speed <= SPEED_LIMIT, m/s


class FieldError(ValueError):
    """A value the core refuses, worded in the name of the field that holds it (`z`, `speed`,
    `frames`, `instants`, ...: a FrameState's, a sequence's or a film's): str() is
    "FIELD REASON" (or "FIELD: ..."). The CLI names the option instead (cliutil.option_error)."""

    def __init__(self, field: str, reason: str):
        super().__init__(f"{field}{'' if reason.startswith(':') else ' '}{reason}")
        self.field, self.reason = field, reason


def range_error(name: str, value: float, shown: str | None = None) -> str | None:
    """Why `value` is outside field `name`'s range ("z", "time", "gaze" for one component,
    "speed", "seed"), as "must be in LO..HI ..., got SHOWN" (shown: the value as the user wrote it);
    None when it is inside. The one home of these ranges: FrameState.validate and the CLI's
    option types (bloom_passage/cliutil/option_types.py) both ask it."""
    shown = f"{value:g}" if shown is None else shown
    if name == "z" and not -Z_LIMIT <= value <= Z_LIMIT:
        return f"must be in {-Z_LIMIT:g}..{Z_LIMIT:g} m (float32 precision), got {shown}"
    if name == "time" and not 0 <= value <= TIME_LIMIT:
        return f"must be in 0..{TIME_LIMIT:g} s (float32 precision), got {shown}"
    if name == "gaze" and abs(value) > GAZE_LIMIT:
        return f"must be in {-GAZE_LIMIT:g}..{GAZE_LIMIT:g} m, got {shown}"
    if name == "speed" and not 0 <= value <= SPEED_LIMIT:
        return f"must be in 0..{SPEED_LIMIT:g} m/s (the camera's look-ahead), got {shown}"
    if name == "seed" and not 0 <= value < SEED_LIMIT:
        return f"must be in 0..{SEED_LIMIT - 1}, got {shown}"
    return None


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

    def validate(self) -> FrameState:
        """This state, or FieldError with a one-line reason naming the field and its range."""
        for name in ("width", "height", "seed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral):
                raise FieldError(name, f"must be an integer, got {value!r}")
        for name in ("width", "height"):
            if not 1 <= getattr(self, name) <= MAX_SIZE:
                raise FieldError(
                    name,
                    f"{getattr(self, name)}: the image size must be 1..{MAX_SIZE} pixels per side, "
                    f"got {self.width}x{self.height}",
                )
        if (error := range_error("seed", self.seed, str(self.seed))) is not None:
            raise FieldError("seed", error)
        if not (isinstance(self.gaze, (tuple, list)) and len(self.gaze) == 2):
            raise FieldError("gaze", f"must be a pair of numbers (gx, gy), got {self.gaze!r}")
        for name, value in (
            ("z", self.z),
            ("time", self.time),
            ("speed", self.speed),
            ("near", self.near),
            ("far", self.far),
            ("gaze", self.gaze[0]),
            ("gaze", self.gaze[1]),
        ):
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise FieldError(name, f"must be a number, got {value!r}")
            if not math.isfinite(value):
                raise FieldError(name, f"must be a finite number, got {value!r}")
        for name in ("z", "time", "speed"):
            if (error := range_error(name, getattr(self, name))) is not None:
                raise FieldError(name, error)
        if math.hypot(*self.gaze) > GAZE_LIMIT:
            raise FieldError(
                "gaze",
                f"must be at most {GAZE_LIMIT:g} m off the path (length of gx, gy; the "
                f"page's drag limit), got {math.hypot(*self.gaze):g}",
            )
        if self.near < 0:
            raise FieldError("near", f"must be >= 0 (the near bloom distance, m), got {self.near:g}")
        if self.near >= self.far:
            raise FieldError(
                "near", f"{self.near:g} must be less than far {self.far:g} (the near bloom distance, the far bud limit)"
            )
        return self

    def validate_sequence(self, frames: int, fps: float, warmup: int = 0) -> FrameState:
        """This state, if a fixed-clock sequence of `frames` frames at `fps` from it, after
        `warmup` frames of flight before it, stays in range from its first frame to its last
        (checked before the first is rendered); else FieldError naming the field that takes
        it out: `z` where a z in range holds the flight at this speed, else `speed`; `time`
        where a time in range holds it, else `fps`. The wind clock holds at 0 during a warm-up
        that starts before it, so only the camera's z limits the warm-up."""
        if isinstance(fps, bool) or not isinstance(fps, numbers.Real) or not (math.isfinite(fps) and fps > 0):
            raise FieldError("fps", f"must be a finite number > 0, got {fps!r}")
        for name, count in (("frames", frames), ("warmup", warmup)):
            if isinstance(count, bool) or not isinstance(count, numbers.Integral) or count < 0:
                raise FieldError(name, f"must be an integer >= 0, got {count!r}")
        self.validate()
        if warmup:
            self._check_flight(f"the warm-up flight before it ({warmup} frames at {fps:g} fps)", -warmup, fps)
        if frames <= 1:
            return self
        last = self.advanced(frames - 1, fps)
        if not (math.isfinite(last.time) and last.time <= TIME_LIMIT):
            span = f"{frames} frames at {fps:g} fps from time {self.time:g} s"
            if (frames - 1) / fps <= TIME_LIMIT:  # a time in range can hold it
                latest = TIME_LIMIT - (frames - 1) / fps
                raise FieldError(
                    "time",
                    f"{self.time:g}: {span} ends at time {last.time:g} s, beyond the clock's range "
                    f"0..{TIME_LIMIT:g} s; must be in 0..{latest:g} s for this sequence",
                )
            raise FieldError(  # no time holds it: the clock is too slow for that many frames
                "fps",
                f"{fps:g}: {span} ends at time {last.time:g} s, beyond the clock's range 0..{TIME_LIMIT:g} s; "
                f"must be at least {(frames - 1) / TIME_LIMIT:g} for {frames} frames",
            )
        self._check_flight(f"a flight of {frames} frames at {fps:g} fps", frames - 1, fps)
        return self

    def _check_flight(self, flight: str, offset: int, fps: float) -> None:
        """FieldError if the camera `offset` frames from here (negative: before) is beyond the
        z range: naming z where some z in range holds the flight at this speed, else speed."""
        end = self.advanced(offset, fps).z
        if math.isfinite(end) and abs(end) <= Z_LIMIT:
            return
        distance = self.speed * abs(offset) / fps  # metres flown, finite: speed <= SPEED_LIMIT
        where = f"{flight} at speed {self.speed:g} m/s ({distance:g} m) {'would start' if offset < 0 else 'ends'}"
        where += f" at z {end:g} m, beyond the range {-Z_LIMIT:g}..{Z_LIMIT:g} m"
        if distance <= 2 * Z_LIMIT:
            low, high = (-Z_LIMIT + distance, Z_LIMIT) if offset < 0 else (-Z_LIMIT, Z_LIMIT - distance)
            raise FieldError("z", f"{self.z:g}: {where}; must be in {low:g}..{high:g} m for this flight")
        room = (self.z + Z_LIMIT) if offset < 0 else (Z_LIMIT - self.z)
        raise FieldError(
            "speed",
            f"{self.speed:g}: {where}; must be in 0..{room * fps / abs(offset):g} m/s for this flight "
            f"from z {self.z:g}",
        )

    @classmethod
    def from_mapping(cls, values: dict) -> FrameState:
        """A state from its fields by name (as JSON holds them: gaze as a list)."""
        values = dict(values)
        if "gaze" in values:
            values["gaze"] = tuple(values["gaze"])
        return cls(**values).validate()

    def advanced(self, frame: int, fps: float) -> FrameState:
        """The state at frame index `frame` of a fixed-clock sequence starting here."""
        return replace(self, time=self.time + frame / fps, z=self.z + self.speed * frame / fps)

    def uniforms(self) -> dict:
        """The shader's frame uniforms (frame.glsl) for this state."""
        return {
            "u_resolution": (float(self.width), float(self.height)),
            "u_camZ": float(self.z),
            "u_gaze": (float(self.gaze[0]), float(self.gaze[1])),
            "u_time": float(self.time),
            "u_seed": int(self.seed),
            "u_near": float(self.near),
            "u_far": float(self.far),
        }
