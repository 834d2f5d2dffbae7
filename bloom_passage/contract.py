"""The names GLSL, Python and JavaScript share, from the manifest's "contract".

An enum (a list of names) becomes `#define PREFIX_NAME i` in the programs that take it, and
an IntEnum here; the probe layout (modes with their input and output fields) becomes
`PROBE_MODE_<MODE>` ids and `PROBE_<MODE>_<FIELD>` slot numbers, and the probe unpacks its
targets by the same names. web/shader-assembly.js builds the same defines.
"""

from __future__ import annotations

import enum
import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

from .resources import ShaderFolderError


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


def parse_field(spec: str) -> tuple[str, int, bool]:
    name, _, kind = spec.partition(":")
    if kind == "int":
        return name, 1, True
    return name, int(kind) if kind else 1, False


def probe_modes(layout: Mapping) -> dict[str, Mode]:
    slots = 4 * int(layout["targets"])
    modes = {}
    for index, (mode, spec) in enumerate(layout["modes"].items()):
        fields, slot = [], 0
        for item in spec["out"]:
            name, size, integer = parse_field(item)
            fields.append(Field(name, slot, size, integer))
            slot += size
        if slot > slots:
            raise ShaderFolderError(f"manifest contract: probe mode {mode!r} needs {slot} slots, the probe has {slots}")
        if len(spec["in"]) > 4:
            raise ShaderFolderError(f"manifest contract: probe mode {mode!r} takes more than 4 inputs")
        modes[mode] = Mode(mode, index, tuple(spec["in"]), tuple(fields))
    return modes


def contract_defines(manifest: Mapping, program: str) -> list[tuple[str, int]]:
    """The #defines a program's header gets from the contract groups it names."""
    contract = manifest.get("contract", {})
    out = []
    for group in manifest["programs"][program].get("contract", []):
        if group not in contract:
            raise ShaderFolderError(f"manifest: program {program!r} takes contract group {group!r}, which is not defined")
        spec = contract[group]
        if isinstance(spec, list):
            out += [(f"{group}_{name.upper()}", i) for i, name in enumerate(spec)]
            continue
        out += [(f"{group}_TARGETS", int(spec["targets"])), (f"{group}_SLOTS", 4 * int(spec["targets"]))]
        for mode in probe_modes(spec).values():
            out.append((f"{group}_MODE_{mode.name.upper()}", mode.index))
            out += [(f"{group}_{mode.name.upper()}_{f.name.upper()}", f.slot) for f in mode.fields]
    return out


def _group(group: str, directory: Path | None):
    """A contract group by name; ShaderFolderError naming the manifest if it is missing."""
    from .resources import shader_dir

    directory = directory or shader_dir()
    contract = _cached_contract(directory)
    if group not in contract:
        raise ShaderFolderError(f"{directory / 'manifest.json'}: the contract has no group '{group}'")
    return contract[group]


@functools.lru_cache(maxsize=8)
def _cached_contract(directory: Path) -> dict:
    from .assembly import load_manifest

    contract = load_manifest(directory).get("contract", {})
    if not isinstance(contract, dict):
        raise ShaderFolderError(f"{directory / 'manifest.json'}: 'contract' is not a table")
    return contract


def enum_of(group: str, directory: Path | None = None) -> type[enum.IntEnum]:
    """An enum group as an IntEnum: contract.enum_of("END").STEP_CAP == 2."""
    names = _group(group, directory)
    return enum.IntEnum(group, [(name.upper(), i) for i, name in enumerate(names)])


def names_of(group: str, directory: Path | None = None) -> tuple[str, ...]:
    return tuple(_group(group, directory))


def probe_layout(directory: Path | None = None) -> tuple[int, dict[str, Mode]]:
    spec = _group("PROBE", directory)
    return int(spec["targets"]), probe_modes(spec)
