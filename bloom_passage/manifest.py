"""The shader manifest (shaders/manifest.json): the one place it is read and checked.

load_manifest() reads it as any shader-folder file is read (resources.read_folder_text: a
regular UTF-8 file under the size cap), parses it and checks it against the schema below
before anything uses it, so a malformed folder is one ShaderFolderError line naming the
manifest's path and the field, `.../manifest.json: <problem> (in <field>)`, never a TypeError
later. program_files() is a program's file list with its "@group" entries expanded.

The schema (every table may also hold a "comment" string; other top-level tables are left to
their readers):
- version: a GLSL version such as "300 es"; precision: a non-empty list of
  "<lowp|mediump|highp> <type>";
- groups (optional): name -> a non-empty list of plain file names; a program's list names a
  group as "@name", which expands in place (groups do not nest);
- programs: name -> {vertex, fragment: non-empty lists of plain file names or "@group";
  contract (optional): names of contract groups};
- pipelines: name -> {targets: name -> {format: one of TARGET_FORMATS, history: bool,
  filter: "linear" | "nearest"}; passes: a non-empty list of {name, program, defines
  (BP_* -> number), inputs (sampler uniform -> "target" or, for a history target,
  "target:previous"), outputs (targets)}};
- default_pipeline (optional): the name of one of the pipelines, the one the page shows and
  the CLI renders unless told otherwise (without it, the first pipeline);
- contract: name -> either an enum (a list of distinct identifiers) or a probe layout
  {targets: 1..8 render targets, modes: name -> {in: at most 4 names, out: fields "name",
  "name:int" or "name:K" (K slots), fitting in 4 * targets slots}};
- stages (optional): a switchable stage's name -> the BP_* setting it sets (its switch);
- constants (optional): NAME (upper-case identifier) -> {value: a number, glsl (optional):
  "float" or "int" (an "int" value whole), comment}: the numbers GLSL, Python and JavaScript
  share, their one home. A constant with a glsl type reaches every program's header as
  `#define CONST_NAME value` (constant_defines; web/shader-assembly.js writes the same), the
  rest are read by Python (constants()) and the page (web/constants.js).

A plain file name has no separator, is not "." or "..", and holds no control character;
resources.read_folder_text also refuses a name whose file (symlinks followed) lies outside.
"""

from __future__ import annotations

import functools
import json
import math
import re
from collections.abc import Mapping
from pathlib import Path

from .resources import ShaderFolderError, plain_name_problem, read_folder_text, shader_dir, shipped_shader_dir

MANIFEST_FILE = "manifest.json"
TARGET_FORMATS = {"rgba8": "f1", "rgba16f": "f2"}  # a target's format -> numpy read-back dtype
# A target is the output's size, the march's (the output's over the march step: temporal
# upsampling, the render scale) or the history's (the output's times HISTORY_SCALE).
TARGET_SIZES = ("output", "march", "history")
TARGET_FILTERS = ("linear", "nearest")
MAX_PROBE_TARGETS = 8  # WebGL2 guarantees 4; desktop GL gives 8
MAX_PROBE_INPUTS = 4  # a probe mode's inputs fill one vec4
GROUP_PREFIX = "@"
CONSTANT_PREFIX = "CONST_"  # a constant NAME's define in GLSL
CONSTANT_TYPES = ("float", "int")
# Where Python's repr and JavaScript's String write a number alike (no exponent), so both
# headers stay byte-identical.
GLSL_CONSTANT_RANGE = (1e-4, 1e15)

_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_-]*$")
_VERSION = re.compile(r"^[0-9]{3}( es)?$")
_PRECISION = re.compile(r"^(lowp|mediump|highp) [A-Za-z_][A-Za-z0-9_]*$")
_FIELD = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?::(int|[1-9][0-9]*))?$")
_DEFINE = re.compile(r"^BP_[A-Z0-9_]+$")
_CONSTANT = re.compile(r"^[A-Z][A-Z0-9_]*$")


def parse_field(spec: str) -> tuple[str, int, bool]:
    """A probe output field "name", "name:K" or "name:int" as (name, slots, integer)."""
    match = _FIELD.match(spec)
    if match is None:
        raise ValueError(f"{spec!r} is not a field ('name', 'name:int' or 'name:K')")
    name, kind = match.groups()
    if kind == "int":
        return name, 1, True
    return name, int(kind) if kind else 1, False


def manifest_path(directory: Path | None = None) -> Path:
    return (directory or shader_dir()) / MANIFEST_FILE


def load_manifest(directory: Path | None = None) -> dict:
    """The manifest, checked; ShaderFolderError with one line naming it and the field."""
    path = manifest_path(directory)
    text = read_folder_text(path.parent, MANIFEST_FILE)
    try:
        manifest = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ShaderFolderError(f"{path}:{exc.lineno}: not valid JSON ({exc.msg})") from None
    except RecursionError:
        raise ShaderFolderError(f"{path}: nested too deeply to be a manifest") from None
    check_manifest(manifest, path)
    return manifest


def program_files(manifest: Mapping, program: str, stage: str) -> list[str]:
    """A checked manifest's file list for one program's stage ("vertex" or "fragment"),
    with each "@group" entry replaced by that group's files."""
    groups = manifest.get("groups", {})
    files = []
    for entry in manifest["programs"][program][stage]:
        files += groups[entry[1:]] if entry.startswith(GROUP_PREFIX) else [entry]
    return files


def pipeline_spec(name: str, directory: Path | None = None) -> dict:
    """One pipeline of the manifest; ShaderFolderError naming the manifest if it has none."""
    path = manifest_path(directory)
    pipelines = load_manifest(path.parent)["pipelines"]
    if name not in pipelines or name == "comment":
        known = ", ".join(sorted(k for k in pipelines if k != "comment")) or "none"
        raise ShaderFolderError(f"{path}: no pipeline '{name}' (known: {known}) (in pipelines)")
    return pipelines[name]


def constant_values(manifest: Mapping) -> dict[str, float | int]:
    """A checked manifest's constants, name -> value."""
    return {name: spec["value"] for name, spec in manifest.get("constants", {}).items() if name != "comment"}


def constant_defines(manifest: Mapping) -> list[tuple[str, str]]:
    """The header's `#define CONST_NAME value` pairs, one per constant with a glsl type, in
    manifest order: a float always with a point or an exponent (web/shader-assembly.js
    formats them the same way)."""
    out = []
    for name, spec in manifest.get("constants", {}).items():
        if name == "comment" or "glsl" not in spec:
            continue
        value = spec["value"]
        if spec["glsl"] == "int":
            text = str(int(value))
        else:
            text = repr(float(value)) if not float(value).is_integer() else f"{int(value)}.0"
        out.append((CONSTANT_PREFIX + name, text))
    return out


@functools.cache
def shipped_manifest() -> dict:
    """The manifest of the package's own shader folder (not BLOOM_PASSAGE_SHADER_DIR's), read
    once: where Python takes the values it shares with the page at import (constants, the
    pipeline and stage names), so that a broken working shader folder is still reported by
    the command that reads it, one line, rather than at import."""
    return load_manifest(shipped_shader_dir())


def constants() -> dict[str, float | int]:
    """The shared constants (manifest "constants"), name -> value."""
    return constant_values(shipped_manifest())


def pipeline_names() -> tuple[str, ...]:
    """The manifest's pipelines, in manifest order."""
    return tuple(name for name in shipped_manifest()["pipelines"] if name != "comment")


def default_pipeline() -> str:
    """The pipeline the page shows and the CLI renders unless told otherwise (manifest
    "default_pipeline"; the first pipeline where the manifest names none)."""
    return shipped_manifest().get("default_pipeline") or pipeline_names()[0]


def stage_defines() -> dict[str, str]:
    """The switchable stages (manifest "stages"), stage name -> the BP_* switch it sets."""
    return {name: define for name, define in shipped_manifest().get("stages", {}).items() if name != "comment"}


# --------------------------------------------------------------------------- the schema


class _Refused(Exception):
    def __init__(self, field: str, problem: str):
        super().__init__(problem)
        self.field, self.problem = field, problem


def _table(
    value, field: str, required: tuple[str, ...] = (), optional: tuple[str, ...] = (), open_keys: bool = False
) -> dict:
    if not isinstance(value, dict):
        raise _Refused(field, f"expected a table (a JSON object), got {_kind(value)}")
    for key in required:
        if key not in value:
            raise _Refused(field, f"no '{key}' entry")
    if not open_keys:
        allowed = set(required) | set(optional) | {"comment"}
        for key in value:
            if key not in allowed:
                raise _Refused(f"{field}.{key}", f"unknown entry (expected {', '.join(sorted(allowed))})")
    if "comment" in value and not isinstance(value["comment"], str):
        raise _Refused(f"{field}.comment", f"expected a string, got {_kind(value['comment'])}")
    return value


def _list(value, field: str, allow_empty: bool = False) -> list:
    if not isinstance(value, list):
        raise _Refused(field, f"expected a list, got {_kind(value)}")
    if not value and not allow_empty:
        raise _Refused(field, "an empty list")
    return value


def _string(value, field: str, pattern: re.Pattern | None = None, what: str = "") -> str:
    if not isinstance(value, str):
        raise _Refused(field, f"expected a string, got {_kind(value)}")
    if pattern is not None and not pattern.match(value):
        raise _Refused(field, f"{value!r} is not {what}")
    return value


def _entries(table: dict, field: str):
    """A table's (name, value) pairs, less its comment, with names checked."""
    for name, value in table.items():
        if name == "comment":
            continue
        if not _NAME.match(name):
            raise _Refused(f"{field}.{name}", f"{name!r} is not a name (letters, digits, '_', '-')")
        yield name, value


def _kind(value) -> str:
    return {
        dict: "a table",
        list: "a list",
        str: "a string",
        bool: "true/false",
        type(None): "null",
        int: "a number",
        float: "a number",
    }.get(type(value), type(value).__name__)


def _plain_names(value, field: str, groups: Mapping | None) -> None:
    for i, entry in enumerate(_list(value, field)):
        here = f"{field}[{i}]"
        if isinstance(entry, str) and entry.startswith(GROUP_PREFIX):
            if groups is None:
                raise _Refused(here, f"{entry!r} names a group, and groups do not nest")
            if entry[1:] not in groups:
                raise _Refused(here, f"no group '{entry[1:]}' (known: {', '.join(sorted(groups)) or 'none'})")
            continue
        problem = plain_name_problem(entry)
        if problem is not None:
            raise _Refused(here, problem)


def _check_contract(contract) -> None:
    for group, spec in _entries(_table(contract, "contract", open_keys=True), "contract"):
        here = f"contract.{group}"
        if not _IDENTIFIER.match(group):
            raise _Refused(here, f"{group!r} is not an identifier")
        if isinstance(spec, list):
            for i, name in enumerate(_list(spec, here)):
                _string(name, f"{here}[{i}]", _IDENTIFIER, "an identifier")
            if len(set(spec)) != len(spec):
                raise _Refused(here, "a name appears twice")
            continue
        _table(spec, here, required=("targets", "modes"))
        targets = spec["targets"]
        if isinstance(targets, bool) or not isinstance(targets, int) or not 1 <= targets <= MAX_PROBE_TARGETS:
            raise _Refused(f"{here}.targets", f"expected a whole number in 1..{MAX_PROBE_TARGETS}, got {targets!r}")
        for mode, layout in _entries(_table(spec["modes"], f"{here}.modes", open_keys=True), f"{here}.modes"):
            at = f"{here}.modes.{mode}"
            _table(layout, at, required=("in", "out"))
            inputs = _list(layout["in"], f"{at}.in", allow_empty=True)
            for i, name in enumerate(inputs):
                _string(name, f"{at}.in[{i}]", _IDENTIFIER, "an identifier")
            if len(inputs) > MAX_PROBE_INPUTS:
                raise _Refused(f"{at}.in", f"{len(inputs)} inputs, at most {MAX_PROBE_INPUTS}")
            slots = 0
            for i, item in enumerate(_list(layout["out"], f"{at}.out")):
                _string(item, f"{at}.out[{i}]", _FIELD, "a field ('name', 'name:int' or 'name:K')")
                slots += parse_field(item)[1]
            if slots > 4 * targets:
                raise _Refused(f"{at}.out", f"needs {slots} slots, the probe has {4 * targets}")


def _check_pipelines(pipelines, programs: Mapping) -> None:
    for name, spec in _entries(_table(pipelines, "pipelines", open_keys=True), "pipelines"):
        here = f"pipelines.{name}"
        _table(spec, here, required=("targets", "passes"))
        targets = _table(spec["targets"], f"{here}.targets", open_keys=True)
        for target, info in _entries(targets, f"{here}.targets"):
            at = f"{here}.targets.{target}"
            _table(info, at, required=("format",), optional=("history", "filter", "size"))
            if info.get("size", "output") not in TARGET_SIZES:
                raise _Refused(f"{at}.size", f"{info['size']!r} is not one of {', '.join(TARGET_SIZES)}")
            if info["format"] not in TARGET_FORMATS:
                raise _Refused(f"{at}.format", f"{info['format']!r} is not one of {', '.join(TARGET_FORMATS)}")
            if not isinstance(info.get("history", False), bool):
                raise _Refused(f"{at}.history", f"expected true or false, got {_kind(info['history'])}")
            if info.get("filter", "nearest") not in TARGET_FILTERS:
                raise _Refused(f"{at}.filter", f"{info['filter']!r} is not one of {', '.join(TARGET_FILTERS)}")
        known = {t for t in targets if t != "comment"}
        for i, step in enumerate(_list(spec["passes"], f"{here}.passes")):
            at = f"{here}.passes[{i}]"
            _table(step, at, required=("name", "program", "outputs"), optional=("defines", "inputs"))
            _string(step["name"], f"{at}.name", _NAME, "a name")
            if _string(step["program"], f"{at}.program") not in programs:
                raise _Refused(f"{at}.program", f"no program '{step['program']}'")
            for define, value in _table(step.get("defines", {}), f"{at}.defines", open_keys=True).items():
                _string(define, f"{at}.defines", _DEFINE, "a setting name (BP_...)")
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise _Refused(f"{at}.defines.{define}", f"expected a number, got {_kind(value)}")
            for uniform, source in _table(step.get("inputs", {}), f"{at}.inputs", open_keys=True).items():
                _string(uniform, f"{at}.inputs", _IDENTIFIER, "a uniform name")
                target, _, when = _string(source, f"{at}.inputs.{uniform}").partition(":")
                if target not in known or when not in ("", "previous"):
                    raise _Refused(
                        f"{at}.inputs.{uniform}", f"{source!r} is not a target of {here} ('name' or 'name:previous')"
                    )
                if when and not targets[target].get("history"):
                    raise _Refused(f"{at}.inputs.{uniform}", f"'{target}' keeps no previous frame (no history)")
            for j, target in enumerate(_list(step["outputs"], f"{at}.outputs")):
                if _string(target, f"{at}.outputs[{j}]") not in known:
                    raise _Refused(f"{at}.outputs[{j}]", f"'{target}' is not a target of {here}")


def _check_constants(constants) -> None:
    for name, spec in _entries(_table(constants, "constants", open_keys=True), "constants"):
        here = f"constants.{name}"
        if not _CONSTANT.match(name):
            raise _Refused(here, f"{name!r} is not an upper-case identifier")
        _table(spec, here, required=("value",), optional=("glsl",))
        value = spec["value"]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise _Refused(f"{here}.value", f"expected a finite number, got {_kind(value)} {value!r}")
        if "glsl" in spec:
            kind = _string(spec["glsl"], f"{here}.glsl")
            if kind not in CONSTANT_TYPES:
                raise _Refused(f"{here}.glsl", f"{kind!r} is not one of {', '.join(CONSTANT_TYPES)}")
            if kind == "int" and not float(value).is_integer():
                raise _Refused(f"{here}.value", f"an int constant must be whole, got {value!r}")
            if value != 0 and not GLSL_CONSTANT_RANGE[0] <= abs(value) < GLSL_CONSTANT_RANGE[1]:
                raise _Refused(
                    f"{here}.value",
                    f"a shader constant's magnitude must be 0 or in "
                    f"{GLSL_CONSTANT_RANGE[0]:g}..{GLSL_CONSTANT_RANGE[1]:g}, got {value!r}",
                )


def _check(manifest) -> None:
    _table(manifest, "the manifest", required=("version", "precision", "programs", "pipelines"), open_keys=True)
    _string(manifest["version"], "version", _VERSION, "a GLSL version such as '300 es'")
    for i, line in enumerate(_list(manifest["precision"], "precision")):
        _string(line, f"precision[{i}]", _PRECISION, "'<lowp|mediump|highp> <type>'")
    groups = dict(_entries(_table(manifest.get("groups", {}), "groups", open_keys=True), "groups"))
    for name, files in groups.items():
        _plain_names(files, f"groups.{name}", None)  # groups do not nest
    contract = manifest.get("contract", {})
    _check_contract(contract)
    programs = dict(_entries(_table(manifest["programs"], "programs", open_keys=True), "programs"))
    if not programs:
        raise _Refused("programs", "no program")
    for name, spec in programs.items():
        here = f"programs.{name}"
        _table(spec, here, required=("vertex", "fragment"), optional=("contract",))
        for stage in ("vertex", "fragment"):
            _plain_names(spec[stage], f"{here}.{stage}", groups)
        for i, group in enumerate(_list(spec.get("contract", []), f"{here}.contract", allow_empty=True)):
            if _string(group, f"{here}.contract[{i}]") not in contract or group == "comment":
                raise _Refused(f"{here}.contract[{i}]", f"the contract has no group '{group}'")
    _check_pipelines(manifest["pipelines"], programs)
    if "default_pipeline" in manifest:
        default = _string(manifest["default_pipeline"], "default_pipeline", _NAME, "a pipeline's name")
        if default == "comment" or default not in manifest["pipelines"]:
            raise _Refused("default_pipeline", f"no pipeline '{default}'")
    _check_constants(manifest.get("constants", {}))
    for name, define in _entries(_table(manifest.get("stages", {}), "stages", open_keys=True), "stages"):
        _string(define, f"stages.{name}", _DEFINE, "a setting name (BP_...)")


def check_manifest(manifest, path: Path) -> None:
    """ShaderFolderError `<path>: <problem> (in <field>)` at the first thing the schema refuses."""
    try:
        _check(manifest)
    except _Refused as refused:
        raise ShaderFolderError(f"{path}: {refused.problem} (in {refused.field})") from None
