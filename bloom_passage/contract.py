"""The names GLSL, Python and JavaScript share, from the manifest's "contract".

An enum (a list of names) becomes `#define PREFIX_NAME i` in the programs that take it, and
an IntEnum here; the probe layout (modes with their input and output fields) becomes
`PROBE_MODE_<MODE>` ids and `PROBE_<MODE>_<FIELD>` slot numbers, and the probe unpacks its
targets by the same names. web/shader-assembly.js builds the same defines.
"""

from __future__ import annotations

import enum
import functools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from .manifest import load_manifest, manifest_path, parse_field
from .resources import ShaderFolderError, shader_dir


@dataclass(frozen=True)
class Field:
    name: str
    slot: int
    size: int = 1
    integer: bool = False


@dataclass(frozen=True)
class Mode:
    name: str
    index: int
    inputs: tuple[str, ...]
    fields: tuple[Field, ...]


def probe_modes(layout: Mapping) -> dict[str, Mode]:
    """A probe layout the manifest's schema has checked (slots and inputs fit), as Modes."""
    modes = {}
    for index, (mode, spec) in enumerate((k, v) for k, v in layout["modes"].items() if k != "comment"):
        fields, slot = [], 0
        for item in spec["out"]:
            name, size, integer = parse_field(item)
            fields.append(Field(name, slot, size, integer))
            slot += size
        modes[mode] = Mode(mode, index, tuple(spec["in"]), tuple(fields))
    return modes


def contract_defines(manifest: Mapping, program: str) -> list[tuple[str, int]]:
    """The #defines a program's header gets from the contract groups it names."""
    contract = manifest.get("contract", {})
    out = []
    for group in manifest["programs"][program].get("contract", []):
        if group not in contract:
            raise ShaderFolderError(
                f"manifest: program {program!r} takes contract group {group!r}, which is not defined"
            )
        spec = contract[group]
        if isinstance(spec, list):
            out += [(f"{group}_{name.upper()}", i) for i, name in enumerate(spec)]
            continue
        out += [(f"{group}_TARGETS", int(spec["targets"])), (f"{group}_SLOTS", 4 * int(spec["targets"]))]
        for mode in probe_modes(spec).values():
            out.append((f"{group}_MODE_{mode.name.upper()}", mode.index))
            out += [(f"{group}_{mode.name.upper()}_{f.name.upper()}", f.slot) for f in mode.fields]
    return out


def _group(group: str, directory: Path | None, kind: type):
    """A contract group by name, an enum (list) or a layout (dict); ShaderFolderError naming
    the manifest if it is missing or of the other kind."""
    directory = directory or shader_dir()
    contract = _cached_contract(directory)
    if group not in contract or group == "comment":
        raise ShaderFolderError(f"{manifest_path(directory)}: the contract has no group '{group}'")
    if not isinstance(contract[group], kind):
        what = "an enum (a list of names)" if kind is list else "a probe layout (targets and modes)"
        raise ShaderFolderError(f"{manifest_path(directory)}: expected {what} (in contract.{group})")
    return contract[group]


@functools.lru_cache(maxsize=8)
def _cached_contract(directory: Path) -> dict:
    return load_manifest(directory).get("contract", {})  # checked by the manifest's schema


def enum_of(group: str, directory: Path | None = None) -> type[enum.IntEnum]:
    """An enum group as an IntEnum: contract.enum_of("END").STEP_CAP == 2."""
    names = _group(group, directory, list)
    return enum.IntEnum(group, [(name.upper(), i) for i, name in enumerate(names)])


def names_of(group: str, directory: Path | None = None) -> tuple[str, ...]:
    return tuple(_group(group, directory, list))


def probe_layout(directory: Path | None = None) -> tuple[int, dict[str, Mode]]:
    spec = _group("PROBE", directory, dict)
    return int(spec["targets"]), probe_modes(spec)


class ManifestEnum:
    """An enum group of the contract, read when first used rather than at import, so that the
    commands start, and say in one line what is wrong, with a broken shader folder."""

    def __init__(self, group: str):
        self._group = group

    def __getattr__(self, name: str):
        return getattr(enum_of(self._group), name)

    def __iter__(self):
        return iter(enum_of(self._group))


END = ManifestEnum("END")  # how a ray ended (the debug target's end_reason): END.T_CUTOFF, END.DISTANCE, END.STEP_CAP
