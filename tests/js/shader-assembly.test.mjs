// node --test: header, line map and error explanations of web/shader-assembly.js.
// (tests/test_shader_assembly_js.py checks the assembled text against Python's.)
import { test } from "node:test";
import assert from "node:assert/strict";
import {
  assemble, assembleProgram, buildHeader, contractDefines, expandGroups, floatSettings, formatDefine,
  programFiles,
} from "../../web/shader-assembly.js";

const manifest = {
  version: "300 es",
  precision: ["highp float", "highp int"],
  programs: { render: { vertex: ["a.vert"], fragment: ["lib.glsl", "main.frag"] } },
};
const texts = {
  "a.vert": "void main() {}\n",
  "lib.glsl": "float one() {\n    return 1.0;\n}\n",
  "main.frag": "out vec4 c;\nvoid main() {\n    c = vec4(one());\n    c = oops;\n}\n",
};

test("header: version, precision, then defines", () => {
  assert.deepEqual(buildHeader(manifest, { BP_STEPS: 64, BP_DEBUG: true, BP_F: "1.0" }), [
    "#version 300 es", "precision highp float;", "precision highp int;",
    "#define BP_STEPS 64", "#define BP_DEBUG 1", "#define BP_F 1.0",
  ]);
  assert.throws(() => buildHeader(manifest, { "BAD NAME": 1 }), /not a valid define name/);
  assert.equal(formatDefine(false), "0");
});

test("a float setting keeps its point; settings.glsl says which are floats", () => {
  const floats = floatSettings("#define BP_F 0.60   // float 0..2: a factor\n"
    + "#define BP_N 128   // int 1..9: a count\n#define BP_S 1 // addition: a switch\n");
  assert.deepEqual([...floats], ["BP_F"]);
  assert.equal(formatDefine(1, true), "1.0");
  assert.equal(formatDefine(0.75, true), "0.75");
  assert.equal(formatDefine(64, false), "64");
  const header = buildHeader(manifest, { BP_F: 1, BP_N: 64 }, null, floats);
  assert.deepEqual(header.slice(3), ["#define BP_F 1.0", "#define BP_N 64"]);
});

test("contract: enums and the probe layout become defines", () => {
  const withContract = {
    ...manifest,
    programs: { p: { vertex: [], fragment: [], contract: ["END", "PROBE"] } },
    contract: {
      END: ["t_cutoff", "step_cap"],
      PROBE: { targets: 2, modes: { scene: { in: ["x"], out: ["d", "ids:int", "rgb:3", "e"] }, one: { in: [], out: ["v"] } } },
    },
  };
  assert.deepEqual(contractDefines(withContract, "p"), [
    ["END_T_CUTOFF", 0], ["END_STEP_CAP", 1], ["PROBE_TARGETS", 2], ["PROBE_SLOTS", 8],
    ["PROBE_MODE_SCENE", 0], ["PROBE_SCENE_D", 0], ["PROBE_SCENE_IDS", 1], ["PROBE_SCENE_RGB", 2],
    ["PROBE_SCENE_E", 5], ["PROBE_MODE_ONE", 1], ["PROBE_ONE_V", 0],
  ]);
  assert.throws(() => contractDefines({ ...withContract, contract: {} }, "p"), /END.*not defined/);
});

test("files joined in order, trailing newlines dropped, one final newline", () => {
  const { fragment } = assembleProgram(manifest, texts, "render");
  assert.equal(fragment.text,
    "#version 300 es\nprecision highp float;\nprecision highp int;\n"
    + "float one() {\n    return 1.0;\n}\nout vec4 c;\nvoid main() {\n    c = vec4(one());\n    c = oops;\n}\n");
  assert.deepEqual(fragment.locate(1), ["<header>", 1]);
  assert.deepEqual(fragment.locate(4), ["lib.glsl", 1]);
  assert.deepEqual(fragment.locate(10), ["main.frag", 4]);
  assert.deepEqual(fragment.locate(99), ["<assembled>", 99]);
});

test("a file without a trailing newline assembles the same", () => {
  const a = assemble(["lib.glsl"], { "lib.glsl": "x\ny\n" }, manifest).text;
  const b = assemble(["lib.glsl"], { "lib.glsl": "x\ny" }, manifest).text;
  assert.equal(a, b);
});

test("ANGLE log -> file:line: message and a +-2 line excerpt", () => {
  const { fragment } = assembleProgram(manifest, texts, "render");
  const log = "ERROR: 0:10: 'oops' : undeclared identifier\nERROR: 0:10: 'assign' : cannot convert\n";
  const text = fragment.explain(log, "fragment");
  const lines = text.split("\n");
  assert.equal(lines[0], "fragment shader: main.frag:4: 'oops' : undeclared identifier");
  assert.equal(lines[1], "main.frag:4: 'assign' : cannot convert");
  assert.equal(lines[2], "  main.frag:2   | void main() {");
  assert.ok(lines.includes("> main.frag:4   |     c = oops;"), text);
  assert.equal(lines.length, 2 + 5);
});

test("Mesa log -> the same mapping", () => {
  const { fragment } = assembleProgram(manifest, texts, "render");
  const text = fragment.explain("0:5(12): error: `x' undeclared\n", "fragment");
  assert.match(text, /^fragment shader: lib\.glsl:2: error: `x' undeclared\n/);
  assert.match(text, /> lib\.glsl:2   \|     return 1\.0;/);
});

test("an unparsable log is passed through; a missing file is an error", () => {
  const { vertex } = assembleProgram(manifest, texts, "render");
  assert.equal(vertex.explain("something odd", "vertex"), "vertex shader: something odd");
  assert.equal(vertex.explain("", "vertex"), "vertex shader: failed to compile");
  assert.throws(() => assemble(["nope.glsl"], texts, manifest), /not loaded: nope\.glsl/);
  assert.throws(() => assembleProgram(manifest, texts, "probe"), /no program 'probe'.*known: render/);
});

test("an @group entry expands in place to the group's files, in order", () => {
  const grouped = {
    ...manifest,
    groups: { lib: ["lib.glsl"], pair: ["x.glsl", "y.glsl"] },
    programs: { render: { vertex: ["a.vert"], fragment: ["@lib", "main.frag"] },
                other: { vertex: ["a.vert"], fragment: ["first.glsl", "@pair", "last.glsl"] } },
  };
  assert.deepEqual(expandGroups(grouped, ["first.glsl", "@pair", "last.glsl"]),
                   ["first.glsl", "x.glsl", "y.glsl", "last.glsl"]);
  assert.deepEqual(programFiles(grouped, "other").fragment, ["first.glsl", "x.glsl", "y.glsl", "last.glsl"]);
  // the grouped program assembles to exactly the text of the one that lists the files
  assert.equal(assembleProgram(grouped, texts, "render").fragment.text,
               assembleProgram(manifest, texts, "render").fragment.text);
  assert.deepEqual(assembleProgram(grouped, texts, "render").fragment.locate(4), ["lib.glsl", 1]);
});

test("an unknown or nested group is refused, naming it", () => {
  const grouped = { ...manifest, groups: { lib: ["lib.glsl"], outer: ["@lib"] } };
  assert.throws(() => expandGroups(grouped, ["@nope"]), /no file group 'nope' \(known: lib, outer\)/);
  assert.throws(() => expandGroups(grouped, ["@outer"]), /group 'outer' holds '@lib'/);
  assert.throws(() => expandGroups(manifest, ["@lib"]), /no file group 'lib' \(known: none\)/);
});
