"""One home per shared value: the numbers GLSL, Python and JavaScript share live in the
manifest's "constants", the pipeline and stage names (and the default pipeline) in its
"pipelines", "stages" and "default_pipeline", the version in pyproject.toml.
The modules that once held a copy are read for it here, literal by literal (comments and
strings left out), so a copy written back fails; every number of the shaders' code that the
Python and JavaScript write is reviewed (COINCIDENCES: a copy has no place there, so a new
one fails); and the manifest's schema refuses a malformed block before anything reads it."""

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
    "DEFAULT_SPEED": [
        "bloom_passage/state.py",
        "web/flight.js",
        "web/url-state.js",
        "bloom_passage/diagnostics/flicker.py",
        "bloom_passage/commands/flicker.py",
        *TEMPORAL,
    ],
    "STILL_FRAMES": ["bloom_passage/pipeline.py", "web/pipeline.js", *TEMPORAL],
    "DEFAULT_NEAR": ["bloom_passage/state.py", "web/url-state.js"],
    "DEFAULT_FAR": ["bloom_passage/state.py", "web/url-state.js"],
    "CAMERA_FOCAL": ["web/flight.js", "shaders/cavern.glsl"],
    "CAMERA_LOOK_AHEAD": ["web/flight.js", "shaders/cavern.glsl"],
    **{
        name: ["bloom_passage/state.py", "web/flight.js", "web/url-state.js"]
        for name in ("Z_LIMIT", "TIME_LIMIT", "GAZE_LIMIT", "SEED_LIMIT", "MAX_SIZE")
    },
    "RENDER_SCALE_MIN": ["bloom_passage/query.py", "web/render-scale.js"],
}
FORMER_COPIES["DEFAULT_SPEED"].append("tools/float32_ranges.py")  # its camera step per 1/960 s

# The shaders' numbers (the GLSL is the model's one home) and the Python and JavaScript
# that must not copy them: every number of two or more significant digits in a shader's
# code (0.12, 0.0355, 2.28; not 0.5 or 1e-5, nor whole numbers), wherever it is written in
# the code of these folders, is a number reviewed here: a copy of the shader's
# quantity gets one home (the manifest's constants, or settings.glsl through settings.py);
# a coincidence is listed with its reason and its count in each file. A new occurrence, a
# copy written back or another number, fails until it is given a home or a reason here.
SHADER_READERS = ("bloom_passage", "web", "tools")
COINCIDENCES = {
    0.12: (
        "a stem's sampling radius (steps.py); bitcheck's scatter around heads and the disc radius it "
        "queries: probe inputs, not ANCHOR_INSET, PETAL_WIDTH_SPREAD or a colour",
        {"bloom_passage/diagnostics/steps.py": 1, "tools/bitcheck.py": 7},
    ),
    0.16: (
        "a fixed step length of the sweep's grid (0.32 .. 0.02 m), not Z_JITTER_MAX or Newton's clamp",
        {"bloom_passage/diagnostics/sweep.py": 2},
    ),
    0.25: (
        "shares and seconds: the dark/bright split's share, botany's spectral family share, the "
        "server's poll interval; film_floor.py's first bin of optical flow, px a frame; not the "
        "YCoCg weights",
        {
            "bloom_passage/diagnostics/botany.py": 1,
            "bloom_passage/diagnostics/budget.py": 1,
            "bloom_passage/diagnostics/metrics.py": 1,
            "bloom_passage/server/live_reload.py": 1,
            "tools/film_floor.py": 1,
        },
    ),
    0.35: (
        "the article's slower flight speeds, m/s (flicker.py's sweep and its table; methods.py's "
        "SLOW_SPEED) and a heatmap's alpha; not BP_OPTICAL_STEP or PETAL_DROOP_SPREAD",
        {
            "bloom_passage/diagnostics/common.py": 1,
            "bloom_passage/diagnostics/flicker.py": 2,
            "bloom_passage/diagnostics/temporal/methods.py": 1,
        },
    ),
    0.45: (
        "a step factor of the sweeps' grids and a heatmap's grey",
        {
            "bloom_passage/diagnostics/common.py": 1,
            "bloom_passage/diagnostics/steps.py": 1,
            "bloom_passage/diagnostics/sweep.py": 1,
        },
    ),
    0.55: (
        "the article's flight speeds, m/s (flicker.py's sweep and its table), not a lobe of Henyey-Greenstein "
        "or a wave of the path",
        {"bloom_passage/diagnostics/flicker.py": 2},
    ),
    0.65: ("a heatmap's alpha", {"bloom_passage/diagnostics/common.py": 1}),
    0.75: (
        "a step factor of the sweeps' grids, not FILTER_FADE_START",
        {"bloom_passage/diagnostics/steps.py": 1, "bloom_passage/diagnostics/sweep.py": 1},
    ),
    0.85: (
        "a step factor of the sweeps' grids and a plot's alpha",
        {
            "bloom_passage/diagnostics/steps.py": 1,
            "bloom_passage/diagnostics/sweep.py": 4,
            "bloom_passage/diagnostics/sweep_chart.py": 2,
        },
    ),
    0.95: (
        "botany's bloom range and bench.js's 95th percentile",
        {"bloom_passage/diagnostics/botany.py": 1, "web/bench.js": 1},
    ),
    1.05: ("bitcheck's width-scale input", {"tools/bitcheck.py": 1}),
    1.2: ("bitcheck's scatter around the camera, m", {"tools/bitcheck.py": 1}),
    1.25: ("the speed slider's top, m/s, and bitcheck's wind time, s", {"web/url-state.js": 1, "tools/bitcheck.py": 1}),
    1.3: ("a plot's x-limit factor", {"bloom_passage/diagnostics/sweep_chart.py": 1}),
    1.5: (
        "the wall stratum's sampling band, m from the path (1.5 .. 2.9), not FILTER_FADE_END",
        {"bloom_passage/diagnostics/steps.py": 1},
    ),
    2.5: (
        "the literature's distal/basal expansion (Liang & Mahadevan), which botany checks the shader's "
        "against, a gaze of float32_ranges' grid, m, the check's bootstrap interval's lower percentile, "
        "and the wind time of the picture protocol's second view, s (film_baseline.py PROTOCOL_VIEWS)",
        {
            "bloom_passage/diagnostics/botany.py": 1,
            "tools/float32_ranges.py": 1,
            "bloom_passage/check/decide.py": 1,
            "tools/film_baseline.py": 1,
        },
    ),
    2.9: (
        "the article's popPct at 1/60 s (flicker.py) and the wall stratum's sampling band (steps.py)",
        {"bloom_passage/diagnostics/flicker.py": 1, "bloom_passage/diagnostics/steps.py": 1},
    ),
    # The literature's side of a check on the shader: botany compares acesToneMap with
    # Narkowicz's published curve, so it keeps the published coefficients (0.03 is one digit).
    **{
        value: (
            "Narkowicz's published ACES fit, the reference botany checks acesToneMap against",
            {"bloom_passage/diagnostics/botany.py": 1},
        )
        for value in (2.51, 2.43, 0.59, 0.14)
    },
    # The article's measured popPct (flicker.py ARTICLE_DT), a literature table.
    **{
        value: ("the article's measured popPct (flicker.py ARTICLE_DT)", {"bloom_passage/diagnostics/flicker.py": 1})
        for value in (0.22, 0.62, 0.67, 0.96)
    },
}
# Files that held the pipeline list or the stage -> switch table.
NAME_COPIES = [
    "bloom_passage/sequence.py",
    *CLIUTIL,
    "bloom_passage/query.py",
    "web/url-state.js",
    "web/pipeline.js",
    "web/shader-loader.js",
    "web/bench.js",
    "web/main.js",
    "web/controls.js",
    "web/page-state.js",
]

_C_NUMBER = re.compile(r"(?<![\w.])(\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?(?![\w.])")
_C_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_C_STRING = re.compile(r"`(?:\\.|[^`\\])*`|\"(?:\\.|[^\"\\])*\"|'(?:\\.|[^'\\])*'")


def code_numbers(text: str, suffix: str) -> list[float]:
    """The number literals of a source's code (comments and strings left out); `2 ** 31`
    counts as the number it is."""
    if suffix == ".py":
        tokens = [
            t
            for t in tokenize.generate_tokens(io.StringIO(text).readline)
            if t.type not in (tokenize.COMMENT, tokenize.STRING)
        ]
        values, words = [], [t.string for t in tokens]
        for i, token in enumerate(tokens):
            if token.type == tokenize.NUMBER:
                values.append(float(eval(token.string)))  # a Python literal: 1_000, 0x10, 2.5
                if i + 2 < len(words) and words[i + 1] == "**" and tokens[i + 2].type == tokenize.NUMBER:
                    values.append(float(eval(token.string)) ** float(eval(words[i + 2])))
        return values
    code = _C_STRING.sub('""', _C_COMMENT.sub(" ", text))
    values = [float(m.group(0)) for m in _C_NUMBER.finditer(code)]
    values += [float(a) ** float(b) for a, b in re.findall(r"(\d+)\s*\*\*\s*(\d+)", code)]
    return values


def significant_digits(value: float) -> int:
    """How many significant digits `value` is written with (0.12: 2, 0.05: 1, 0.0355: 3)."""
    return len(f"{value:.15g}".split("e")[0].replace(".", "").replace("-", "").strip("0"))


def shader_numbers(folder: Path) -> set[float]:
    """The numbers of two or more significant digits, not whole, in the shaders' code."""
    return {
        v
        for path in sorted(folder.iterdir())
        if path.suffix in (".glsl", ".frag", ".vert")
        for v in code_numbers(path.read_text(), path.suffix)
        if v != int(v) and significant_digits(v) >= 2
    }


def shader_number_uses(root: Path, folders=SHADER_READERS) -> dict[float, dict[str, int]]:
    """value -> {path: how often its code writes it} for each shader number (shader_numbers)
    that the Python and JavaScript of `folders` under `root` write."""
    numbers = shader_numbers(root / "shaders")
    uses: dict[float, dict[str, int]] = {}
    for folder in folders:
        for path in sorted((root / folder).rglob("*")):
            if path.suffix in (".py", ".js"):
                for value in code_numbers(path.read_text(), path.suffix):
                    if value in numbers:
                        counts = uses.setdefault(value, {})
                        name = path.relative_to(root).as_posix()
                        counts[name] = counts.get(name, 0) + 1
    return uses


def unreviewed(uses: dict, reviewed: dict) -> list[str]:
    """Each use of a shader number that `reviewed` (value -> (reason, {path: count})) does not
    list, and each listed use that is gone (the list is kept exact)."""
    problems = []
    for value, (reason, listed) in sorted(reviewed.items()):
        if not reason.strip():
            problems.append(f"{value!r} is listed without its reason")
        if not listed:
            problems.append(f"{value!r} is listed without a use")
    for value in sorted(set(uses) | set(reviewed)):
        found, listed = uses.get(value, {}), reviewed.get(value, ("", {}))[1]
        for path in sorted(set(found) | set(listed)):
            if found.get(path, 0) != listed.get(path, 0):
                problems.append(
                    f"{path} writes {value!r} {found.get(path, 0)} time(s), reviewed "
                    f"{listed.get(path, 0)}: a copy of a shader's number gets one home (the "
                    f"manifest's constants, settings.glsl); a coincidence goes in COINCIDENCES"
                )
    return problems


def name_lists(text: str, names: list[str]) -> list[str]:
    """Quoted lists or tables of two or more of `names` written in a row (a copied list)."""
    quoted = "|".join(re.escape(n) for n in names)
    item = rf"[\"']({quoted})[\"']\s*(?::\s*[\"'][A-Z_]+[\"'])?"
    return [m.group(0) for m in re.finditer(rf"{item}\s*,\s*{item}", text)]


def stage_pairs(text: str, stages: dict) -> list[str]:
    """`stage: "BP_SWITCH"` pairs of the manifest's stages written in a source (a copied table)."""
    return [
        m.group(0)
        for stage, switch in stages.items()
        if stage != "comment"
        for m in re.finditer(rf"\b{stage}[\"']?\s*:\s*[\"']{switch}[\"']", text)
    ]


@pytest.mark.parametrize("name", sorted(FORMER_COPIES))
def test_no_former_copy_writes_the_constant(name):
    value = CONSTANTS[name]
    for path in FORMER_COPIES[name]:
        source = ROOT / path
        assert value not in code_numbers(source.read_text(), source.suffix), (
            f"{path} writes {name} = {value} as a literal: read it from shaders/manifest.json constants"
        )


def test_python_and_javascript_write_no_shader_number_unreviewed():
    assert unreviewed(shader_number_uses(ROOT), COINCIDENCES) == []


def test_a_shader_number_written_again_is_found(tmp_path):
    """The scan finds a shader's number copied into Python or JavaScript, in code only, and
    counts a second copy in a file that holds the number already as a coincidence."""
    (tmp_path / "shaders").mkdir()
    (tmp_path / "shaders" / "petal_sheet.glsl").write_text(
        "const float NEIGHBOUR_GATE_WIDTH = 0.36;  // 0.77\nfloat w = mix(0.023, 0.0355, open) * 0.5;\n"
    )
    (tmp_path / "web").mkdir()
    (tmp_path / "web" / "a.js").write_text("export const GATE = 0.36;  // 0.0355\nconst s = '0.023';\n")
    (tmp_path / "tools").mkdir()
    (tmp_path / "tools" / "b.py").write_text("WIDTH = 0.0355  # 0.36\nHALF = 0.5\n")
    (tmp_path / "bloom_passage").mkdir()
    (tmp_path / "bloom_passage" / "c.py").write_text("X = 0.77\nGATE = 0.36\n")
    uses = shader_number_uses(tmp_path)
    assert uses == {0.36: {"web/a.js": 1, "bloom_passage/c.py": 1}, 0.0355: {"tools/b.py": 1}}
    assert (
        unreviewed(uses, {})
        and unreviewed(uses, {0.36: ("r", {"web/a.js": 1, "bloom_passage/c.py": 1}), 0.0355: ("r", {"tools/b.py": 1})})
        == []
    )
    twice = unreviewed({0.36: {"web/a.js": 2}}, {0.36: ("r", {"web/a.js": 1})})
    assert len(twice) == 1 and "web/a.js writes 0.36 2 time(s), reviewed 1" in twice[0]
    unexplained = unreviewed({0.36: {"web/a.js": 1}}, {0.36: ("", {"web/a.js": 1})})
    assert unexplained == ["0.36 is listed without its reason"]
    assert unreviewed({}, {0.36: ("r", {})}) == ["0.36 is listed without a use"]
    assert [significant_digits(v) for v in (0.12, 0.05, 0.0355, 1e-5, 2.28, 0.5)] == [2, 1, 3, 1, 3, 1]


# Names whose value had a literal of its own in more than one module: each of these now reads
# its one home (the manifest, pyproject.toml), so a literal assigned to it again is a copy.
FORMER_LITERALS = {
    "DEFAULT_PIPELINE": ["bloom_passage/sequence.py", "web/pipeline.js"],
    "DEFAULT_SHUTTER_ANGLE": ["bloom_passage/pipeline.py", "web/pipeline.js"],
    "FILM_SHUTTER_ANGLE": ["bloom_passage/sequence.py"],
    "__version__": ["bloom_passage/__init__.py"],
}
# Names of one meaning that the package once assigned in two modules: one assignment each.
ONE_ASSIGNMENT = ("ARTICLE_SPEED", "DEFAULT_PIPELINE", "DEFAULT_SHUTTER_ANGLE", "LUMA_WEIGHTS", "SPEED_LIMIT")


def literal_assignments(text: str, name: str) -> list[str]:
    """`NAME = <a number or a string>` (or `const NAME = ...`) written in a source's code."""
    literal = r"""(?:[-+]?\.?[0-9][0-9_.eE+-]*|"[^"\n]*"|'[^'\n]*')\s*(?:[;#/]|$)"""
    return re.findall(rf"(?m)^\s*(?:export\s+)?(?:const\s+)?{re.escape(name)}\s*=\s*{literal}", text)


def assignments(name: str) -> list[str]:
    """The package's modules that assign `name` at the top of a line."""
    pattern = re.compile(rf"(?m)^{re.escape(name)}\s*[:=]")
    return sorted(
        str(path.relative_to(ROOT))
        for path in (ROOT / "bloom_passage").rglob("*.py")
        if pattern.search(path.read_text())
    )


@pytest.mark.parametrize("name", sorted(FORMER_LITERALS))
def test_no_former_home_assigns_a_literal(name):
    for path in FORMER_LITERALS[name]:
        assert literal_assignments((ROOT / path).read_text(), name) == [], f"{path} writes {name} again"


@pytest.mark.parametrize("name", ONE_ASSIGNMENT)
def test_a_shared_name_is_assigned_once(name):
    assert len(assignments(name)) == 1, assignments(name)


def test_the_version_and_the_luma_weights_are_written_once():
    version = re.search(r'(?m)^version = "([^"]+)"', (ROOT / "pyproject.toml").read_text()).group(1)
    copies = [p for p in (ROOT / "bloom_passage").rglob("*.py") if f'"{version}"' in p.read_text()]
    assert copies == [], f"{copies} write the version {version}: it is pyproject.toml's (package metadata)"
    weights = [
        str(p.relative_to(ROOT))
        for folder in ("bloom_passage", "tools", "tests", "web")
        for p in sorted((ROOT / folder).rglob("*"))
        if p.suffix in (".py", ".js", ".mjs") and p.name != "test_values.py"
        if 0.7152 in code_numbers(p.read_text(), ".py" if p.suffix == ".py" else ".js")
    ]
    assert weights == ["bloom_passage/diagnostics/metrics.py"]


def test_the_assignment_scanners_find_a_copy():
    assert literal_assignments('DEFAULT_PIPELINE = "temporal"\n', "DEFAULT_PIPELINE")
    assert literal_assignments("export const DEFAULT_SHUTTER_ANGLE = 360;\n", "DEFAULT_SHUTTER_ANGLE")
    assert literal_assignments("FILM_SHUTTER_ANGLE = 360.0  # degrees\n", "FILM_SHUTTER_ANGLE")
    assert literal_assignments("DEFAULT_SHUTTER_ANGLE = constants()['SHUTTER_ANGLE']\n", "DEFAULT_SHUTTER_ANGLE") == []
    assert literal_assignments("export const DEFAULT_SHUTTER_ANGLE = CONSTANTS.SHUTTER_ANGLE;\n", "X") == []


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
    assert 2**31 in code_numbers("SEED_LIMIT = 2**31\n", ".py")
    assert 2**31 in code_numbers("export const SEED_LIMIT = 2 ** 31;  // 0.82\n", ".js")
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

    assert (state.DEFAULT_SPEED, state.Z_LIMIT, pipeline.STILL_FRAMES) == (
        CONSTANTS["DEFAULT_SPEED"],
        CONSTANTS["Z_LIMIT"],
        CONSTANTS["STILL_FRAMES"],
    )
    assert list(sequence.PIPELINES) == [k for k in MANIFEST["pipelines"] if k != "comment"]
    assert STAGE_DEFINES == {k: v for k, v in MANIFEST["stages"].items() if k != "comment"}
    assert "constants.js" in (ROOT / "web" / "flight.js").read_text()
    from bloom_passage import query

    assert query.SCALE_RANGE == (CONSTANTS["RENDER_SCALE_MIN"], CONSTANTS["RENDER_SCALE_MAX"])
    assert "constants.js" in (ROOT / "web" / "render-scale.js").read_text()


@pytest.mark.parametrize(
    "constants, problem",
    [
        ({"speed": {"value": 1}}, "not an upper-case identifier (in constants.speed)"),
        ({"A": {"value": "1"}}, "expected a finite number (in constants.A.value)"),
        ({"A": {"value": True}}, "expected a finite number (in constants.A.value)"),
        ({"A": {"value": 1, "glsl": "vec3"}}, "is not one of float, int (in constants.A.glsl)"),
        ({"A": {"value": 1.5, "glsl": "int"}}, "must be whole (in constants.A.value)"),
        ({"A": {"value": 1e-9, "glsl": "float"}}, "magnitude must be 0 or in (in constants.A.value)"),
        ({"A": {"value": 1, "unit": "m"}}, "unknown entry (in constants.A.unit)"),
        ({"A": 1}, "expected a table (in constants.A)"),
    ],
)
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
