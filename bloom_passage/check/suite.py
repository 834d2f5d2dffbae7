"""The declared suite of `bloom-passage check`: its views, its run settings and each measure's
tolerance, read from a TOML file (check.toml at the repository's top, or the package's copy)
and checked whole before any work: a fault is one ValueError line naming the file and field.

The measures themselves (what each is, which way is worse, how its change is taken) are
MEASURES here; the file gives each one its tolerance, and whether it gates.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..state import DEFAULT_SPEED, MAX_SIZE, SEED_LIMIT, TIME_LIMIT, Z_LIMIT, FrameState

SUITE_FILE = "check.toml"
# Bump when what a measure is changes (its frames, film or formula): stored figures of an
# older version are measured again rather than compared.
MEASURE_VERSION = 1


@dataclass(frozen=True)
class Measure:
    """One measure: `change` is how a change is taken ("relative": (c - b) / b; "difference":
    c - b in the measure's unit), `worse` the direction that is a regression."""

    name: str
    label: str
    unit: str
    worse: str  # "higher" or "lower"
    change: str  # "relative" or "difference"
    per_frame: bool  # has a series over the view's frames (the per-view test)
    timing: bool = False  # from the interleaved timing run, not the views' figures
    absolute: bool = False  # any view's candidate value above the tolerance fails (no comparison)


MEASURES = {
    m.name: m
    for m in (
        Measure("pop_raw", "popPct, raw", "%", "higher", "relative", True),
        Measure("pop_default", "popPct, default", "%", "higher", "relative", True),
        Measure("excess", "excess pops to the film", "%", "higher", "relative", True),
        Measure("psnr", "PSNR to the film", "dB", "lower", "difference", True),
        Measure("flip_mean", "FLIP to the film, mean", "", "higher", "relative", True),
        Measure("flip_p95", "FLIP to the film, p95", "", "higher", "relative", True),
        Measure("violations", "step violations", "", "higher", "difference", False, absolute=True),
        Measure("exhausted", "budget exhausted", "%", "higher", "difference", False, absolute=True),
        Measure("evaluations", "field evaluations / px", "", "higher", "relative", False),
        Measure("ms", "ms / displayed frame", "ms", "higher", "relative", False, timing=True),
        Measure("change", "picture change (FLIP)", "", "higher", "difference", True),
    )
}
# The measure that compares the two trees' frames with each other (no figure of its own).
PICTURE_CHANGE = "change"


@dataclass(frozen=True)
class View:
    seed: int
    z: float
    time: float
    width: int
    height: int
    quick: bool = False

    @property
    def label(self) -> str:
        return f"seed {self.seed}, z {self.z:g}, t {self.time:g}, {self.width}x{self.height}"

    def state(self, speed: float) -> FrameState:
        return FrameState(width=self.width, height=self.height, z=self.z, time=self.time, seed=self.seed, speed=speed)

    def key(self) -> dict:
        """What the view's figures depend on (not `quick`)."""
        return {"seed": self.seed, "z": self.z, "time": self.time, "width": self.width, "height": self.height}


@dataclass(frozen=True)
class Run:
    frames: int = 12
    warmup: int = 16
    fps: float = 60.0
    speed: float = DEFAULT_SPEED
    film_instants: int = 4
    film_supersample: int = 2
    step_samples: int = 20000
    significance: float = 0.05


@dataclass(frozen=True)
class Timing:
    views: int = 3
    quick_views: int = 1
    width: int = 192
    height: int = 108
    frames: int = 10


@dataclass(frozen=True)
class Tolerance:
    tolerance: float
    gate: bool = True


@dataclass(frozen=True)
class Suite:
    path: str
    run: Run
    views: tuple[View, ...]
    timing: Timing
    tolerances: dict[str, Tolerance] = field(default_factory=dict)

    def quick(self) -> Suite:
        """The --quick suite: the views marked quick, the timing's quick_views."""
        views = tuple(v for v in self.views if v.quick)
        timing = Timing(
            self.timing.quick_views, self.timing.quick_views, self.timing.width, self.timing.height, self.timing.frames
        )
        return Suite(self.path, self.run, views, timing, self.tolerances)

    def digest(self) -> str:
        """What stored figures depend on: the run settings, each view and the measures' version."""
        payload = {"run": asdict(self.run), "measure_version": MEASURE_VERSION}
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]

    def timing_states(self) -> list[FrameState]:
        t = self.timing
        return [
            FrameState(width=t.width, height=t.height, z=v.z, time=v.time, seed=v.seed, speed=self.run.speed)
            for v in self.views[: t.views]
        ]


_RANGES = {  # field: (type, low, high)
    "frames": (int, 3, 240),
    "warmup": (int, 0, 240),
    "fps": (float, 1.0, 1000.0),
    "speed": (float, 0.0, 100.0),
    "film_instants": (int, 1, 64),
    "film_supersample": (int, 1, 4),
    "step_samples": (int, 4, 1_000_000),
    "significance": (float, 1e-6, 0.5),
}
_TIMING_RANGES = {
    "views": (int, 0, 64),
    "quick_views": (int, 0, 64),
    "width": (int, 8, 8192),
    "height": (int, 8, 8192),
    "frames": (int, 1, 1000),
}


def _number(where: str, value, kind: type, low: float, high: float):
    if isinstance(value, bool) or not isinstance(value, int | float) or (kind is int and not isinstance(value, int)):
        raise ValueError(f"{where} must be {'an integer' if kind is int else 'a number'}, got {value!r}")
    if not (math.isfinite(value) and low <= value <= high):
        shown = f"{low}..{high}" if kind is int else f"{low:g}..{high:g}"
        raise ValueError(f"{where} must be in {shown}, got {value!r}")
    return kind(value)


def _table(where: str, value, known: set[str]) -> dict:
    if not isinstance(value, dict):
        raise ValueError(f"{where} must be a table")
    unknown = sorted(set(value) - known)
    if unknown:
        raise ValueError(f"{where}: unknown field {unknown[0]!r} (known: {', '.join(sorted(known))})")
    return value


def parse_suite(text: str, path: str) -> Suite:
    """The suite in `text` (TOML), or ValueError naming `path` and the field at fault."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not TOML ({exc})") from None
    _table(path, data, {"run", "view", "timing", "measure"})
    run_table = _table(f"{path} [run]", data.get("run", {}), set(_RANGES))
    run = Run(**{k: _number(f"{path} [run] {k}", v, *_RANGES[k]) for k, v in run_table.items()})
    timing_table = _table(f"{path} [timing]", data.get("timing", {}), set(_TIMING_RANGES))
    timing = Timing(**{k: _number(f"{path} [timing] {k}", v, *_TIMING_RANGES[k]) for k, v in timing_table.items()})
    views = []
    raw_views = data.get("view", [])
    if not isinstance(raw_views, list) or not raw_views:
        raise ValueError(f"{path}: needs at least one [[view]]")
    for index, entry in enumerate(raw_views):
        where = f"{path} [[view]] {index + 1}"
        entry = _table(where, entry, {"seed", "z", "time", "width", "height", "quick"})
        missing = [k for k in ("seed", "z", "time", "width", "height") if k not in entry]
        if missing:
            raise ValueError(f"{where}: needs {', '.join(missing)}")
        quick = entry.get("quick", False)
        if not isinstance(quick, bool):
            raise ValueError(f"{where} quick must be true or false, got {quick!r}")
        view = View(
            _number(f"{where} seed", entry["seed"], int, 0, SEED_LIMIT - 1),
            _number(f"{where} z", entry["z"], float, -Z_LIMIT, Z_LIMIT),
            _number(f"{where} time", entry["time"], float, 0.0, TIME_LIMIT),
            _number(f"{where} width", entry["width"], int, 1, MAX_SIZE),
            _number(f"{where} height", entry["height"], int, 1, MAX_SIZE),
            quick,
        )
        try:
            view.state(run.speed).validate_sequence(run.frames + 1, run.fps, warmup=run.warmup)
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
        views.append(view)
    if len({tuple(v.key().values()) for v in views}) != len(views):
        raise ValueError(f"{path}: two [[view]] entries are the same view")
    if timing.views > len(views) or timing.quick_views > sum(v.quick for v in views):
        raise ValueError(
            f"{path} [timing] views ({timing.views}) and quick_views ({timing.quick_views}) must "
            f"not exceed the views ({len(views)}) and the quick views ({sum(v.quick for v in views)})"
        )
    tolerances = {}
    measures = _table(f"{path} [measure]", data.get("measure", {}), set(MEASURES))
    for name in MEASURES:
        if name not in measures:
            raise ValueError(f"{path}: needs [measure.{name}] with its tolerance")
        entry = _table(f"{path} [measure.{name}]", measures[name], {"tolerance", "gate"})
        if "tolerance" not in entry:
            raise ValueError(f"{path} [measure.{name}]: needs tolerance")
        value = _number(f"{path} [measure.{name}] tolerance", entry["tolerance"], float, 0.0, 1e6)
        gate = entry.get("gate", True)
        if not isinstance(gate, bool):
            raise ValueError(f"{path} [measure.{name}] gate must be true or false, got {gate!r}")
        tolerances[name] = Tolerance(value, gate)
    return Suite(path, run, tuple(views), timing, tolerances)


def load_suite(path: Path) -> Suite:
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"--suite {path}: cannot be read ({getattr(exc, 'strerror', None) or exc})") from None
    return parse_suite(text, str(path))


def default_suite_path(root: Path | None) -> Path:
    """check.toml at the repository's top when there is one, else the package's copy."""
    from ..resources import packaged_file

    if root is not None and (root / SUITE_FILE).is_file():
        return root / SUITE_FILE
    return packaged_file(SUITE_FILE)
