"""The page's pure JavaScript: `node --test` on tests/js, and parity with the Python side
(the assembled shader text, error explanations, and URL state read by `render --state`)."""

from __future__ import annotations

import json
import shutil
import subprocess
from argparse import Namespace
from pathlib import Path

import pytest

from bloom_passage.assembly import assemble_program
from bloom_passage.cliutil import state_from_args
from bloom_passage.query import FIELDS, parse_query
from bloom_passage.resources import shader_dir

ROOT = Path(__file__).resolve().parent.parent
JS_TESTS = sorted((ROOT / "tests" / "js").glob("*.test.mjs"))
NODE = shutil.which("node")
needs_node = pytest.mark.skipif(NODE is None, reason="node not installed (Debian: apt-get install nodejs)")


def run_node_module(code: str) -> str:
    """Run an ES-module snippet; the page's modules are importable as web/<name>."""
    web = (ROOT / "web").as_uri()
    result = subprocess.run(
        [NODE, "--input-type=module", "-e", code.replace("WEB/", web + "/")], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    return result.stdout


@needs_node
def test_node_test_suites_pass():
    assert len(JS_TESTS) >= 4, JS_TESTS  # render-scale, url-state, flight, assembly
    result = subprocess.run(
        [NODE, "--test", *map(str, JS_TESTS)], capture_output=True, text=True, timeout=120, cwd=ROOT
    )
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]
    assert "# fail 0" in result.stdout
    passed = int(result.stdout.split("# pass ", 1)[1].split()[0])
    assert passed >= 30, result.stdout[-2000:]  # 34 tests when written


ANGLE_LOG = "ERROR: 0:{line}: 'foo' : undeclared identifier\nERROR: 0:{line}: '=' : dimension mismatch\n"
MESA_LOG = "0:{line}(7): error: `foo' undeclared\n"


# Integral values for float settings must come out as floats on both sides.
ASSEMBLY_DEFINES = {"BP_STEP_FACTOR": 1, "BP_MAX_STEPS": 64, "BP_MIN_STEP": 0.007, "BP_FOG_CONE": 0}


@needs_node
@pytest.mark.parametrize("program", ["render", "probe"])
def test_js_assembly_is_byte_identical_to_python(program):
    vertex, fragment = assemble_program(program, ASSEMBLY_DEFINES)
    assert "#define BP_STEP_FACTOR 1.0\n" in fragment.text
    # A line well inside a later file, so the map has to cross file boundaries.
    line = next(i for i, (name, _) in enumerate(fragment.line_map, 1) if name == "flower.glsl") + 40
    code = f"""
import {{ readFileSync }} from "node:fs";
import {{ assembleProgram, programFiles }} from "WEB/shader-assembly.js";
const dir = {json.dumps(str(shader_dir()))};
const manifest = JSON.parse(readFileSync(dir + "/manifest.json", "utf8"));
const spec = programFiles(manifest, {json.dumps(program)});
const texts = {{}};
for (const name of [...spec.vertex, ...spec.fragment]) texts[name] = readFileSync(dir + "/" + name, "utf8");
const {{ vertex, fragment }} = assembleProgram(manifest, texts, {json.dumps(program)}, {json.dumps(ASSEMBLY_DEFINES)});
process.stdout.write(JSON.stringify({{
  vertex: vertex.text, fragment: fragment.text,
  angle: fragment.explain({json.dumps(ANGLE_LOG.format(line=line))}, "fragment"),
  mesa: fragment.explain({json.dumps(MESA_LOG.format(line=line))}, "fragment"),
  vertexLines: vertex.lineMap.length,
}}));
"""
    out = json.loads(run_node_module(code))
    assert out["vertex"] == vertex.text
    assert out["fragment"] == fragment.text
    assert out["vertexLines"] == len(vertex.line_map)
    assert out["angle"] == fragment.explain(ANGLE_LOG.format(line=line), "fragment")
    assert out["mesa"] == fragment.explain(MESA_LOG.format(line=line), "fragment")
    assert out["angle"].startswith("fragment shader: flower.glsl:41: 'foo'")


def _cli_accepts(query: str) -> bool:
    try:
        state_from_args(_render_args(state=query))
    except ValueError:
        return False
    return True


# Each side of every range edge, and the gaze's length (each component in range, 2.83 m together).
EDGE_QUERIES = [
    "z=4096",
    "z=-4096",
    "z=4096.001",
    "z=-4096.5",
    "z=1e9",
    "z=-inf",
    "t=0",
    "t=8192",
    "t=8192.01",
    "t=-0.5",
    "t=1e39",
    "gx=2.5",
    "gy=-2.5",
    "gx=2.501",
    "gx=1e40",
    "gx=2&gy=2",
    "gx=1.7&gy=1.7",
    "gx=nan",
    "seed=2147483647",
    "seed=2147483648",
    "w=8192&h=8192",
    "w=8193&h=9",
]


@needs_node
def test_page_and_cli_accept_the_same_url_states():
    """Behaviour, not only constants: every edge query is accepted by both or refused by both."""
    page = json.loads(
        run_node_module(f"""
import {{ parseState }} from "WEB/url-state.js";
const queries = {json.dumps(EDGE_QUERIES)};
process.stdout.write(JSON.stringify(queries.map((q) => parseState(q).problems.length === 0)));
""")
    )
    cli = [_cli_accepts(query) for query in EDGE_QUERIES]
    assert dict(zip(EDGE_QUERIES, page)) == dict(zip(EDGE_QUERIES, cli))
    assert 6 <= sum(cli) <= len(cli) - 6  # both sides of the edges are in the list


GRAMMAR = json.loads((ROOT / "tests" / "data" / "url-grammar.json").read_text())
# Extra refusals for the quoting (Python's repr: a quote inside, both quotes, a tab, a no-break
# space, a backslash, a character outside the BMP, a format character).
QUOTING_QUERIES = ["z=it%27s", "z=a%27%22b", "z=%091", "z=%C2%A0", "z=%5C", "z=%F0%9F%8C%B8", "z=1%E2%80%8B"]


@pytest.fixture(scope="module")
def page_refusals() -> dict[str, list[str]]:
    """parseQuery's messages for every refused query of the grammar table and the ones above."""
    queries = [case["query"] for case in GRAMMAR["refuse"]] + QUOTING_QUERIES
    return json.loads(
        run_node_module(f"""
import {{ parseQuery }} from "WEB/url-state.js";
const queries = {json.dumps(queries)};
const messages = (q) => parseQuery(q).problems.map((p) => p.message);
process.stdout.write(JSON.stringify(Object.fromEntries(queries.map((q) => [q, messages(q)]))));
""")
    )


@needs_node
@pytest.mark.parametrize(
    "query",
    [
        pytest.param(
            q,
            marks=pytest.mark.xfail(
                any(k in FIELDS and "e+" in FIELDS[k].rule() for k, _ in parse_query(q).problems),
                reason="query.py prints the seed's range as 0..2.14748e+09; the page as an integer",
                strict=True,
            ),
        )
        for q in [case["query"] for case in GRAMMAR["refuse"]] + QUOTING_QUERIES
    ],
    ids=ascii,
)
def test_the_page_refuses_in_the_clis_words(page_refusals, query):
    """The page's overlay shows these lines; `render --state` prints the same after "--state "."""
    assert page_refusals[query] == [message for _, message in parse_query(query).problems]


def _render_args(**overrides) -> Namespace:
    values = dict(
        width=320, height=180, z=6.0, time=0.0, seed=1, speed=0.5, near=1.6, far=10.8, gaze=(0.0, 0.0), state=None
    )
    values.update(overrides)
    return Namespace(**values)


@needs_node
def test_page_url_state_is_read_by_the_cli():
    query = run_node_module("""
import { formatState, DEFAULTS } from "WEB/url-state.js";
process.stdout.write(formatState({ ...DEFAULTS, seed: 77, z: 31.4159, t: 2.5, speed: 0.9,
  near: 2.2, far: 8.5, gx: 0.3, gy: -0.125, w: 160, h: 90, scale: 0.5, paused: true }));
""")
    state = state_from_args(_render_args(state=f"http://127.0.0.1:8000/?{query}"))
    assert (state.seed, state.z, state.time, state.speed) == (77, 31.416, 2.5, 0.9)
    assert (state.near, state.far, state.gaze) == (2.2, 8.5, (0.3, -0.125))
    assert (state.width, state.height) == (160, 90)


def test_cli_accepts_and_ignores_page_only_keys():
    state = state_from_args(_render_args(state="seed=4&paused=1&scale=0.5"))
    assert state.seed == 4
    assert state == state_from_args(_render_args(state="seed=4"))
    with pytest.raises(ValueError, match=r"unknown state field.*bogus"):
        state_from_args(_render_args(state="seed=4&bogus=1"))


@needs_node
@pytest.mark.parametrize("module", sorted(p.name for p in (ROOT / "web").glob("*.js")))
def test_page_modules_parse(module):
    # main.js needs a DOM, so node only checks its syntax; the browser tests run it.
    result = subprocess.run([NODE, "--check", str(ROOT / "web" / module)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr


@needs_node
def test_page_and_python_give_every_pass_the_same_frame_uniforms(gl_context):
    """web/pipeline.js frameUniforms and bloom_passage/pipeline.py frame_uniforms: the same
    names and values for the same frame, held and moving."""
    from bloom_passage.pipeline import Pipeline
    from bloom_passage.state import FrameState

    page = json.loads(
        run_node_module("""
import { frameUniforms } from "WEB/pipeline.js";
const a = { seed: 3, z: 6, t: 1, gx: 0.1, gy: -0.2, near: 1.6, far: 10.8 };
const b = { ...a, z: 6.5, t: 1.25 };
process.stdout.write(JSON.stringify({ first: frameUniforms(a, null, 0, 96, 54, 180),
  next: frameUniforms(b, a, 1, 96, 54, 180) }));
""")
    )
    pipeline = Pipeline("temporal", shutter_angle=180.0)
    a = FrameState(width=96, height=54, seed=3, z=6.0, time=1.0, gaze=(0.1, -0.2))
    first = pipeline.frame_uniforms(a)
    pipeline.previous, pipeline.frame_index = a, 1
    b = FrameState(width=96, height=54, seed=3, z=6.5, time=1.25, gaze=(0.1, -0.2))
    following = pipeline.frame_uniforms(b)
    for js, py in ((page["first"], first), (page["next"], following)):
        assert set(js) == set(py)
        for key, value in py.items():
            assert js[key] == pytest.approx(list(value) if isinstance(value, tuple) else value), key
