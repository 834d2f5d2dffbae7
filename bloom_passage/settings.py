"""The build settings, read from shaders/settings.glsl: the one list of BP_* defines.

Each `#define BP_NAME DEFAULT  // KIND[ LO..HI]: meaning` line there is a setting. Kinds:
`float LO..HI`, `int LO..HI`, and the switches `addition` (one of the march's four
additions to the article's), `variant` (a failure the article met, brought back) and
`switch`; a switch is 0 or 1 and 0 always means off. `resolve()` checks names and values
before any work and writes a float setting as a float, so `BP_STEP_FACTOR=1` compiles.
settings.glsl is read as every shader-folder file is (resources.read_folder_text), and a
line it cannot use (a range with LO > HI, a default outside it, a number that is not one) is
a ShaderFolderError naming the file and line: the folder's fault, never the `--define`'s.
"""

from __future__ import annotations

import functools
import math
import numbers
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from .resources import ShaderFolderError, read_folder_text, shader_dir

SETTINGS_FILE = "settings.glsl"
_LINE = re.compile(r"^#define\s+(BP_[A-Z0-9_]+)\s+(\S+)\s*//\s*(\w+)(?:\s+(\S+)\.\.(\S+))?:\s*(.+)$")
SWITCH_ROLES = ("addition", "variant", "switch")


@dataclass(frozen=True)
class Setting:
    name: str
    kind: str  # "float", "int" or "switch"
    role: str  # "tuning" for valued settings, else one of SWITCH_ROLES
    default: float | int
    low: float | int
    high: float | int
    meaning: str

    def check(self, value) -> float | int:
        """The value as the shader takes it, or ValueError naming the setting and its range."""
        if self.kind == "switch":
            if isinstance(value, bool) or value in (0, 1):
                return int(value)
            raise ValueError(f"{self.name} is a switch: 0 (off) or 1 (on), got {value!r}")
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ValueError(f"{self.name} must be a number in {self.low:g}..{self.high:g}, got {value!r}")
        if self.kind == "int":
            if not math.isfinite(value) or value != math.floor(value):
                raise ValueError(f"{self.name} must be an integer in {self.low}..{self.high}, got {value!r}")
            value = int(value)
        elif not math.isfinite(value):
            raise ValueError(f"{self.name} must be a finite number in {self.low:g}..{self.high:g}, got {value!r}")
        if not self.low <= value <= self.high:
            raise ValueError(f"{self.name} must be in {self.low:g}..{self.high:g}, got {value:g}")
        return float(value) if self.kind == "float" else int(value)


def _number(text: str, kind: str, where: str):
    """A GLSL literal of settings.glsl as a number of its kind, else ShaderFolderError."""
    try:
        number = float(text) if any(c in text for c in ".eE") else int(text)
    except ValueError:
        number = None
    if number is None or not math.isfinite(number) or (kind == "int" and not isinstance(number, int)):
        raise ShaderFolderError(f"{where}: {text!r} is not {'an integer' if kind == 'int' else 'a number'}")
    return number


def parse_settings(text: str, source: str = SETTINGS_FILE) -> dict[str, Setting]:
    """The settings of settings.glsl's text; `source` names the file in errors."""
    table = {}
    for number, line in enumerate(text.splitlines(), 1):
        match = _LINE.match(line.strip())
        if not match:
            continue
        name, default, kind, low, high, meaning = match.groups()
        where = f"{source}:{number}: {name}"
        if name in table:
            raise ShaderFolderError(f"{where} is defined twice")
        if kind in ("float", "int"):
            if low is None:
                raise ShaderFolderError(f"{where} needs a range, e.g. 'float 0..1:'")
            lo, hi, value = (_number(t, kind, where) for t in (low, high, default))
            if not lo <= hi:
                raise ShaderFolderError(f"{where}: the range {low}..{high} is inverted (needs LO <= HI)")
            if not lo <= value <= hi:
                raise ShaderFolderError(f"{where}: the default {default} is outside its range {low}..{high}")
            table[name] = Setting(name, kind, "tuning", value, lo, hi, meaning)
        elif kind in SWITCH_ROLES:
            if default not in ("0", "1"):
                raise ShaderFolderError(f"{where}: a switch's default is 0 or 1, not {default!r}")
            table[name] = Setting(name, "switch", kind, int(default), 0, 1, meaning)
        else:
            raise ShaderFolderError(f"{where} has an unknown kind {kind!r}")
    return table


@functools.lru_cache(maxsize=8)
def _load(path: Path, mtime: int, size: int) -> dict[str, Setting]:
    return parse_settings(read_folder_text(path.parent, path.name), str(path))


def settings(directory: Path | None = None) -> dict[str, Setting]:
    """Name -> Setting, in settings.glsl's order."""
    path = (directory or shader_dir()) / SETTINGS_FILE
    try:
        info = path.stat()
    except OSError as exc:
        raise ShaderFolderError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    return _load(path, info.st_mtime_ns, info.st_size)


def resolve(defines: Mapping[str, object] | None, directory: Path | None = None) -> dict[str, float | int]:
    """Defines checked against the settings: an unknown name or a value out of range is a
    ValueError with one line; floats are written as floats."""
    table = settings(directory)
    out = {}
    for name, value in (defines or {}).items():
        if name not in table:
            raise ValueError(
                f"unknown setting {name} (the settings are listed in {(directory or shader_dir()) / SETTINGS_FILE})"
            )
        out[name] = table[name].check(value)
    return out


def value(name: str, defines: Mapping[str, object] | None = None, directory: Path | None = None):
    """A setting's value in a build with these defines."""
    resolved = resolve(defines, directory)
    return resolved[name] if name in resolved else settings(directory)[name].default


def additions(directory: Path | None = None) -> tuple[str, ...]:
    return tuple(s.name for s in settings(directory).values() if s.role == "addition")


def article_march(directory: Path | None = None) -> dict[str, int]:
    """SPEC §8 as the article wrote it: every one of the march's additions switched off."""
    return {name: 0 for name in additions(directory)}
