"""A contained shader folder: the manifest names plain files inside the folder,
each a regular UTF-8 file under resources.MAX_FILE_BYTES; the manifest is checked against
manifest.py's schema (one line naming the folder's manifest and the field); settings.glsl's
ranges have LO <= HI and its faults are the folder's, never the --define's; "@group" entries
(the shared format of the manifest's "groups") expand in place."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import threading
import time

import pytest

from bloom_passage import contract, settings
from bloom_passage import manifest as manifest_module
from bloom_passage.assembly import assemble_program
from bloom_passage.manifest import load_manifest, program_files
from bloom_passage.resources import MAX_FILE_BYTES, ShaderFolderError, read_folder_text, shader_dir

PASSWD_LINE = "root:"  # the first field of /etc/passwd's first line


@pytest.fixture
def folder(tmp_path):
    target = tmp_path / "shaders"
    shutil.copytree(shader_dir(), target)
    return target


def edit_manifest(folder, edit):
    path = folder / "manifest.json"
    data = json.loads(path.read_text())
    edit(data)
    path.write_text(json.dumps(data))
    return data


def refused(folder, call=None) -> str:
    with pytest.raises(ShaderFolderError) as info:
        (call or (lambda: assemble_program("render", directory=folder)))()
    message = str(info.value)
    assert "\n" not in message and str(folder) in message, message
    return message


def cli(folder, *args, timeout=60):
    env = dict(os.environ, BLOOM_PASSAGE_SHADER_DIR=str(folder))
    return subprocess.run(
        [sys.executable, "-m", "bloom_passage", *args], capture_output=True, text=True, env=env, timeout=timeout
    )


# --------------------------------------------------------------------------- names inside the folder


@pytest.mark.parametrize(
    "entry",
    ["../../../../etc/passwd", "/etc/hostname", "..", "sub/common.glsl", "common.glsl\\..", "a\nb.glsl", 7, None],
    ids=["dotdot", "absolute", "parent", "subfolder", "backslash", "newline", "number", "null"],
)
def test_a_manifest_entry_must_be_a_plain_name(folder, entry):
    edit_manifest(folder, lambda m: m["programs"]["render"]["fragment"].insert(0, entry))
    message = refused(folder)
    assert "(in programs.render.fragment[0])" in message and PASSWD_LINE not in message, message


def test_a_symlink_out_of_the_folder_is_refused(folder):
    (folder / "common.glsl").unlink()
    (folder / "common.glsl").symlink_to("/etc/passwd")
    message = refused(folder)
    assert "outside the shader folder" in message and PASSWD_LINE not in message, message


def test_the_cli_prints_no_line_of_a_file_outside(folder):
    """The shape of the issue's run: /etc/passwd listed, and its lines once quoted back."""
    edit_manifest(folder, lambda m: m["programs"]["render"]["fragment"].insert(0, "../../../../etc/passwd"))
    result = cli(folder, "render", "--width", "8", "--height", "8", "--out", str(folder.parent / "x.png"))
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "manifest.json" in lines[0] and PASSWD_LINE not in result.stderr, result.stderr
    assert not (folder.parent / "x.png").exists()


# --------------------------------------------------------------------------- regular, capped, UTF-8


def test_a_fifo_is_refused_without_waiting_on_it(folder):
    """A FIFO as a shader file once hung the command (nothing ever writes to it)."""
    (folder / "common.glsl").unlink()
    os.mkfifo(folder / "common.glsl")
    outcome = []
    thread = threading.Thread(target=lambda: outcome.append(refused(folder)), daemon=True)
    thread.start()
    thread.join(20)
    assert outcome and "not a regular file" in outcome[0], outcome


def test_a_file_over_the_cap_is_refused_unread(folder):
    """A 300 MB file was once read whole (17 s, 2.1 GB). A sparse 300 MB file is refused from
    its size, before any byte is read."""
    with open(folder / "flower.glsl", "r+b") as fh:
        fh.truncate(300 << 20)
    started = time.monotonic()
    message = refused(folder)
    assert f"over the {MAX_FILE_BYTES >> 10} KiB" in message and "flower.glsl" in message, message
    assert time.monotonic() - started < 5


def test_the_cap_holds_for_a_file_that_grows_while_read(folder):
    """The size is checked again on what was read (a file may grow after fstat)."""
    (folder / "big.glsl").write_bytes(b"/" * (MAX_FILE_BYTES + 1))
    assert "over the" in refused(folder, lambda: read_folder_text(folder, "big.glsl"))
    (folder / "edge.glsl").write_bytes(b"/" * MAX_FILE_BYTES)
    assert len(read_folder_text(folder, "edge.glsl")) == MAX_FILE_BYTES


@pytest.mark.parametrize(
    "content,needle",
    [
        (b"void f() {}\n\x00\x00void main() {}\n", "render.frag:2: holds a NUL byte"),
        (b"// caf\xe9\nvoid main() {}\n", "render.frag:1: not UTF-8 text"),
    ],
    ids=["nul", "latin-1"],
)
def test_a_shader_file_must_be_utf8_text(folder, content, needle):
    """NUL bytes once gave a misleading "lacks 'main'" from the compiler."""
    (folder / "render.frag").write_bytes(content)
    message = refused(folder)
    assert needle in message and "main" not in message, message


# --------------------------------------------------------------------------- the manifest's schema


def _set(path, value):
    def edit(m):
        node = m
        for key in path[:-1]:
            node = node[key]
        if value is DELETE:
            del node[path[-1]]
        else:
            node[path[-1]] = value

    return edit


DELETE = object()

SCHEMA_CASES = [
    (("version",), 300, "version", "expected a string"),
    (("version",), "300 es\n#define X", "version", "not a GLSL version"),
    (("precision",), "highp float", "precision", "expected a list"),
    (("precision", 0), "highp float;discard", "precision[0]", "is not"),
    (("programs",), [], "programs", "expected a table"),
    (("programs", "render", "vertex"), 5, "programs.render.vertex", "expected a list"),
    (("programs", "render", "fragment"), [], "programs.render.fragment", "an empty list"),
    (("programs", "render", "contract"), "OWNER", "programs.render.contract", "expected a list"),
    (("programs", "render", "contract", 0), "NOPE", "programs.render.contract[0]", "the contract has no group 'NOPE'"),
    (("programs", "render", "extra"), 1, "programs.render.extra", "unknown entry"),
    (("pipelines",), DELETE, "the manifest", "no 'pipelines' entry"),
    (("pipelines", "raw", "passes"), {"march": 1}, "pipelines.raw.passes", "expected a list"),
    (("pipelines", "raw", "passes", 0, "program"), "nope", "pipelines.raw.passes[0].program", "no program 'nope'"),
    (("pipelines", "raw", "passes", 0, "outputs"), ["nowhere"], "pipelines.raw.passes[0].outputs[0]", "not a target"),
    (
        ("pipelines", "raw", "targets", "display", "format"),
        "rgba32f",
        "pipelines.raw.targets.display.format",
        "not one of",
    ),
    (
        ("pipelines", "temporal", "targets", "history", "history"),
        "yes",
        "pipelines.temporal.targets.history.history",
        "expected true or false",
    ),
    (
        ("pipelines", "temporal", "passes", 1, "inputs", "u_frame"),
        "frame:previous",
        "pipelines.temporal.passes[1].inputs.u_frame",
        "keeps no previous frame",
    ),
    (
        ("pipelines", "temporal", "passes", 0, "defines", "BP_TEMPORAL_OUTPUT"),
        "1",
        "pipelines.temporal.passes[0].defines.BP_TEMPORAL_OUTPUT",
        "expected a number",
    ),
    (("contract", "END"), ["a", "a"], "contract.END", "appears twice"),
    (("contract", "END", 0), 3, "contract.END[0]", "expected a string"),
    (("contract", "PROBE", "targets"), "6", "contract.PROBE.targets", "a whole number in 1..8"),
    (("contract", "PROBE", "targets"), 1, "contract.PROBE.modes.scene.out", "needs"),
    (
        ("contract", "PROBE", "modes", "ign", "in"),
        ["a", "b", "c", "d", "e"],
        "contract.PROBE.modes.ign.in",
        "at most 4",
    ),
    (("contract", "PROBE", "modes", "ign", "out", 0), "value:many", "contract.PROBE.modes.ign.out[0]", "not a field"),
    (("groups",), ["common.glsl"], "groups", "expected a table"),
]


@pytest.mark.parametrize(
    "path,value,field,problem", SCHEMA_CASES, ids=[f"{'.'.join(map(str, c[0]))}={c[1]!r}"[:60] for c in SCHEMA_CASES]
)
def test_the_schema_names_the_folder_and_the_field(folder, path, value, field, problem):
    """Wrong types once gave `internal error: TypeError` (or passed, to fail later)."""
    edit_manifest(folder, _set(path, value))
    message = refused(folder, lambda: load_manifest(folder))
    assert message.startswith(str(folder / "manifest.json") + ": "), message
    assert f"(in {field})" in message and problem in message, message


def test_deep_nesting_is_one_line(folder):
    """200,000 nested lists once raised RecursionError."""
    (folder / "manifest.json").write_text("[" * 200_000 + "]" * 200_000)
    assert "nested too deeply" in refused(folder, lambda: load_manifest(folder))


def test_a_missing_pipelines_names_the_folder_in_the_cli(folder):
    """Once "no pipeline 'raw' in shaders/manifest.json", exit 2, naming neither the folder nor
    the fault (a user's bad input)."""
    edit_manifest(folder, _set(("pipelines",), DELETE))
    result = cli(folder, "render", "--width", "8", "--height", "8", "--out", str(folder.parent / "x.png"))
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and str(folder / "manifest.json") in lines[0] and "pipelines" in lines[0], lines


def test_the_packaged_manifest_passes_the_schema():
    manifest = load_manifest()
    assert set(manifest["programs"]) >= {"render", "probe", "resolve", "blur"}


# --------------------------------------------------------------------------- groups (/work/coord/groups.md)


def test_groups_expand_in_place_to_the_same_text(folder):
    plain = assemble_program("probe", directory=folder)
    original = load_manifest(folder)
    scene = program_files(original, "probe", "fragment")[:-1]  # the packaged manifest's own "@scene", written out

    def use_group(m):
        m["groups"] = {"scene": scene}
        for name in ("render", "probe"):
            m["programs"][name]["fragment"] = ["@scene", m["programs"][name]["fragment"][-1]]

    data = edit_manifest(folder, use_group)
    assert program_files(data, "probe", "fragment") == program_files(original, "probe", "fragment")
    grouped = assemble_program("probe", directory=folder)
    assert [s.text for s in grouped] == [s.text for s in plain]
    assert grouped[1].line_map == plain[1].line_map


@pytest.mark.parametrize(
    "groups,entry,field,problem",
    [
        ({"scene": ["common.glsl"]}, "@other", "programs.render.fragment[0]", "no group 'other'"),
        ({"scene": ["@inner"], "inner": ["common.glsl"]}, "@scene", "groups.scene[0]", "groups do not nest"),
        ({"scene": ["../x.glsl"]}, "@scene", "groups.scene[0]", "not a plain file name"),
        ({"scene": []}, "@scene", "groups.scene", "an empty list"),
    ],
    ids=["unknown", "nested", "outside", "empty"],
)
def test_groups_are_checked(folder, groups, entry, field, problem):
    def edit(m):
        m["groups"] = groups
        m["programs"]["render"]["fragment"].insert(0, entry)

    edit_manifest(folder, edit)
    message = refused(folder, lambda: load_manifest(folder))
    assert f"(in {field})" in message and problem in message, message


# --------------------------------------------------------------------------- settings.glsl


def test_a_binary_settings_file_is_the_folders_fault_not_the_defines(folder):
    """A binary settings.glsl was once reported as a bad --define (exit 2)."""
    (folder / settings.SETTINGS_FILE).write_bytes(b"\xff\xfe#define BP_MAX_STEPS 128\n")
    with pytest.raises(ShaderFolderError, match=r"settings\.glsl:1: not UTF-8 text"):
        settings.resolve({"BP_MAX_STEPS": 64}, folder)
    result = cli(folder, "steps", "--define", "BP_MAX_STEPS=64")
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "settings.glsl" in lines[0] and "--define" not in lines[0], lines


def test_an_unknown_setting_names_the_folders_settings_file(folder):
    with pytest.raises(ValueError, match=f"listed in {folder / settings.SETTINGS_FILE}"):
        settings.resolve({"BP_NO_SUCH_SETTING": 1}, folder)


@pytest.mark.parametrize(
    "line,problem",
    [
        ("#define BP_MAX_STEPS 128 // int 2..1: cap", "the range 2..1 is inverted"),
        ("#define BP_MAX_STEPS 128 // int 1..64: cap", "the default 128 is outside its range 1..64"),
        ("#define BP_MAX_STEPS 128 // int 1..1e3x: cap", "'1e3x' is not an integer"),
        ("#define BP_MAX_STEPS 12.5 // int 1..100: cap", "'12.5' is not an integer"),
        ("#define BP_STEP_FACTOR 0.6 // float 0.05..nan: scale", "'nan' is not a number"),
        ("#define BP_TAA 2 // switch: taa", "a switch's default is 0 or 1"),
    ],
    ids=["inverted", "default-outside", "not-a-number", "float-for-int", "nan", "switch-default"],
)
def test_settings_lines_are_checked(line, problem):
    """An inverted range (2..1) was once accepted, and every value refused against it."""
    with pytest.raises(ShaderFolderError) as info:
        settings.parse_settings(line + "\n", "/x/settings.glsl")
    assert str(info.value).startswith("/x/settings.glsl:1: ") and problem in str(info.value), str(info.value)


@pytest.mark.parametrize(
    "group,value,call",
    [
        ("END", {"targets": 1, "modes": {}}, lambda folder: contract.enum_of("END", folder)),
        ("PROBE", ["a", "b"], lambda folder: contract.probe_layout(folder)),
    ],
    ids=["enum-as-layout", "layout-as-enum"],
)
def test_a_contract_group_of_the_other_kind_is_one_line(folder, group, value, call):
    edit_manifest(folder, _set(("contract", group), value))
    assert f"(in contract.{group})" in refused(folder, lambda: call(folder))


# --------------------------------------------------------------------------- one home, no cycle


def test_the_contract_reads_the_manifest_without_assembly():
    """contract.py once imported assembly.load_manifest inside a function (a hidden cycle)."""
    code = (
        "import sys; from bloom_passage import contract; contract.names_of('END'); "
        "print('bloom_passage.assembly' in sys.modules)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.stdout.strip() == "False", result.stdout + result.stderr
    assert not hasattr(manifest_module, "assemble")
