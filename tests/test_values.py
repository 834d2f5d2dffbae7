"""One home per shared value (issue 18): the numbers GLSL, Python and JavaScript share live in
the manifest's "constants", the pipeline and stage names in its "pipelines" and "stages".
The modules that once held a copy are read for it here, literal by literal (comments and
strings left out), so a copy written back fails; and the manifest's schema refuses a
malformed block before anything reads it."""

from __future__ import annotations

import io
import json
import re
import tokenize
from pathlib import Path

import pytest

from bloom_passage.manifest import check_manifest
from bloom_passage.resources import ShaderFolderError

ROOT = Path(__file__).resolve().parent.parent
MANIFEST = json.loads((ROOT / "shaders" / "manifest.json").read_text())
CONSTANTS = {k: v["value"] for k, v in MANIFEST["constants"].items() if k != "comment"}

# diagnostics/temporal.py and cliutil.py are packages now: each of their modules is checked, and
# the temporal and flicker commands moved to commands/.
TEMPORAL = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "bloom_passage/diagnostics/temporal").glob("*.py"))
TEMPORAL.append("bloom_passage/commands/temporal.py")
CLIUTIL = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "bloom_passage/cliutil").glob("*.py"))
assert TEMPORAL and CLIUTIL

# Each constant and the files that wrote it as a literal before it had one home.
FORMER_COPIES = {
    "DEFAULT_SPEED": ["bloom_passage/state.py", "web/flight.js", "web/url-state.js",
                      "bloom_passage/diagnostics/flicker.py", "bloom_passage/commands/flicker.py", *TEMPORAL],
    "STILL_FRAMES": ["bloom_passage/pipeline.py", "web/pipeline.js", *TEMPORAL],
    "DEFAULT_NEAR": ["bloom_passage/state.py", "web/url-state.js"],
    "DEFAULT_FAR": ["bloom_passage/state.py", "web/url-state.js"],
    "CAMERA_FOCAL": ["web/flight.js", "shaders/cavern.glsl"],
    "CAMERA_LOOK_AHEAD": ["web/flight.js", "shaders/cavern.glsl"],
    **{name: ["bloom_passage/state.py", "web/flight.js", "web/url-state.js"]
       for name in ("Z_LIMIT", "TIME_LIMIT", "GAZE_LIMIT", "SEED_LIMIT", "MAX_SIZE")},
}
# Files that held the pipeline list or the stage -> switch table.
NAME_COPIES = ["bloom_passage/sequence.py", *CLIUTIL, "bloom_passage/query.py",
               "web/url-state.js", "web/pipeline.js", "web/shader-loader.js", "web/bench.js", "web/main.js",
               "web/controls.js", "web/page-state.js"]

_C_NUMBER = re.compile(r"(?<![\w.])(\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?(?![\w.])")
_C_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_C_STRING = re.compile(r"`(?:\\.|[^`\\])*`|\"(?:\\.|[^\"\\])*\"|'(?:\\.|[^'\\])*'")


def code_numbers(text: str, suffix: str) -> list[float]:
    """The number literals of a source's code (comments and strings left out); `2 ** 31`
    counts as the number it is."""
    if suffix == ".py":
        tokens = [t for t in tokenize.generate_tokens(io.StringIO(text).readline)
                  if t.type not in (tokenize.COMMENT, tokenize.STRING)]
        values, words = [], [t.string for t in tokens]
        for i, token in enumerate(tokens):
            if token.type == tokenize.NUMBER:
                values.append(float(eval(token.string)))     # a Python literal: 1_000, 0x10, 2.5
                if i + 2 < len(words) and words[i + 1] == "**" and tokens[i + 2].type == tokenize.NUMBER:
                    values.append(float(eval(token.string)) ** float(eval(words[i + 2])))
        return values
    code = _C_STRING.sub('""', _C_COMMENT.sub(" ", text))
    values = [float(m.group(0)) for m in _C_NUMBER.finditer(code)]
    values += [float(a) ** float(b) for a, b in re.findall(r"(\d+)\s*\*\*\s*(\d+)", code)]
    return values


def name_lists(text: str, names: list[str]) -> list[str]:
    """Quoted lists or tables of two or more of `names` written in a row (a copied list)."""
    quoted = "|".join(re.escape(n) for n in names)
    item = rf"[\"']({quoted})[\"']\s*(?::\s*[\"'][A-Z_]+[\"'])?"
    return [m.group(0) for m in re.finditer(rf"{item}\s*,\s*{item}", text)]


def stage_pairs(text: str, stages: dict) -> list[str]:
    """`stage: "BP_SWITCH"` pairs of the manifest's stages written in a source (a copied table)."""
    return [m.group(0) for stage, switch in stages.items() if stage != "comment"
            for m in re.finditer(rf"\b{stage}[\"']?\s*:\s*[\"']{switch}[\"']", text)]


@pytest.mark.parametrize("name", sorted(FORMER_COPIES))
def test_no_former_copy_writes_the_constant(name):
    value = CONSTANTS[name]
    for path in FORMER_COPIES[name]:
        source = ROOT / path
        assert value not in code_numbers(source.read_text(), source.suffix), \
            f"{path} writes {name} = {value} as a literal: read it from shaders/manifest.json constants"


def test_no_module_copies_the_pipeline_or_stage_names():
    pipelines = [k for k in MANIFEST["pipelines"] if k != "comment"]
    stages = [k for k in MANIFEST["stages"] if k != "comment"]
    for path in NAME_COPIES:
        text = (ROOT / path).read_text()
        assert name_lists(text, pipelines) == [] and name_lists(text, stages) == [], path
        assert stage_pairs(text, MANIFEST["stages"]) == [], f"{path} copies the stage -> switch table"


def test_the_scanners_find_a_copy():
    """The checks above can fail: each finds a copy written back the ways they were written."""
    assert 0.82 in code_numbers("DEFAULT_SPEED = 0.82  # m/s\n", ".py")
    assert 0.82 not in code_numbers("X = 1  # the article's 0.82\ns = '0.82'\n", ".py")
    assert 2 ** 31 in code_numbers("SEED_LIMIT = 2**31\n", ".py")
    assert 2 ** 31 in code_numbers("export const SEED_LIMIT = 2 ** 31;  // 0.82\n", ".js")
    assert 1.78 in code_numbers("const float CAMERA_FOCAL = 1.78;   // 3.35\n", ".glsl")
    assert 3.35 not in code_numbers("const float A = B;   // 3.35\n", ".glsl")
    assert name_lists('export const PIPELINES = ["raw", "temporal"];', ["raw", "temporal"])
    assert name_lists('STAGES = { prefilter: "BP_PREFILTER", taa: "BP_TAA" }', ["prefilter", "taa"]) == []
    assert name_lists("PIPELINES = ('raw', 'temporal')", ["raw", "temporal"])
    assert stage_pairs('STAGE_DEFINES = {"prefilter": "BP_PREFILTER"}', {"prefilter": "BP_PREFILTER"})
    assert stage_pairs('const STAGES = { taa: "BP_TAA" };', {"taa": "BP_TAA"})
    assert stage_pairs('defines = {"BP_TAA": 0}', {"taa": "BP_TAA"}) == []


def test_python_and_the_page_read_the_manifest():
    from bloom_passage import pipeline, sequence, state
    from bloom_passage.cliutil import STAGE_DEFINES

    assert (state.DEFAULT_SPEED, state.Z_LIMIT, pipeline.STILL_FRAMES) == \
        (CONSTANTS["DEFAULT_SPEED"], CONSTANTS["Z_LIMIT"], CONSTANTS["STILL_FRAMES"])
    assert list(sequence.PIPELINES) == [k for k in MANIFEST["pipelines"] if k != "comment"]
    assert STAGE_DEFINES == {k: v for k, v in MANIFEST["stages"].items() if k != "comment"}
    assert "constants.js" in (ROOT / "web" / "flight.js").read_text()


@pytest.mark.parametrize("constants, problem", [
    ({"speed": {"value": 1}}, "not an upper-case identifier (in constants.speed)"),
    ({"A": {"value": "1"}}, "expected a finite number (in constants.A.value)"),
    ({"A": {"value": True}}, "expected a finite number (in constants.A.value)"),
    ({"A": {"value": 1, "glsl": "vec3"}}, "is not one of float, int (in constants.A.glsl)"),
    ({"A": {"value": 1.5, "glsl": "int"}}, "must be whole (in constants.A.value)"),
    ({"A": {"value": 1e-9, "glsl": "float"}}, "magnitude must be 0 or in (in constants.A.value)"),
    ({"A": {"value": 1, "unit": "m"}}, "unknown entry (in constants.A.unit)"),
    ({"A": 1}, "expected a table (in constants.A)"),
])
def test_the_schema_refuses_a_bad_constant(constants, problem):
    bad = {**MANIFEST, "constants": constants}
    with pytest.raises(ShaderFolderError) as caught:
        check_manifest(bad, Path("manifest.json"))
    message = str(caught.value)
    head, _, field = problem.partition(" (in ")
    assert head in message and f"(in {field}" in message, message


def test_the_schema_refuses_a_stage_that_is_no_setting():
    with pytest.raises(ShaderFolderError, match=r"not a setting name .*\(in stages\.taa\)"):
        check_manifest({**MANIFEST, "stages": {"taa": "TAA"}}, Path("manifest.json"))
