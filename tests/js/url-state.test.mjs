// node --test: the page's URL state, with the keys `bloom-passage render --state` reads.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { DEFAULTS, formatNumber, formatState, GAZE_LIMIT, parseQuery, parseState, TIME_LIMIT, Z_LIMIT } from "../../web/url-state.js";

// The URL grammar's shared cases; tests/test_url_grammar.py runs the same against the CLI.
const GRAMMAR = JSON.parse(readFileSync(new URL("../data/url-grammar.json", import.meta.url), "utf-8"));

test("no query gives the defaults, which match the CLI's", () => {
  const { state, problems } = parseState("");
  assert.deepEqual(problems, []);
  assert.deepEqual(state, { ...DEFAULTS });
  // bloom_passage/renderer.py DEFAULT_SPEED/NEAR/FAR and cliutil's --z/--seed defaults.
  assert.equal(state.speed, 0.82);
  assert.equal(state.near, 1.6);
  assert.equal(state.far, 10.8);
  assert.equal(state.z, 6);
  assert.equal(state.seed, 1);
});

test("every CLI key is read", () => {
  const { state, problems } = parseState(
    "?seed=3&z=12.5&t=1&speed=0.8&near=2&far=9&gx=0.25&gy=-0.5&w=160&h=90&paused=1&scale=0.5");
  assert.deepEqual(problems, []);
  assert.deepEqual(state, {
    ...DEFAULTS, seed: 3, z: 12.5, t: 1, speed: 0.8, near: 2, far: 9, gx: 0.25, gy: -0.5, w: 160, h: 90,
    paused: true, scale: 0.5,
  });
});

test("the pipeline, its stages and a fixed clock round-trip; defaults stay out of the URL", () => {
  const query = "pipeline=raw&prefilter=0&taa=0&blur=1&fps=60&frames=12";
  const { state, problems } = parseState(query);
  assert.deepEqual(problems, []);
  assert.equal(state.pipeline, "raw");
  assert.deepEqual([state.prefilter, state.taa, state.blur], [false, false, true]);
  assert.deepEqual([state.fps, state.frames], [60, 12]);
  const again = formatState(state);
  assert.ok(again.includes("pipeline=raw&prefilter=0&taa=0&fps=60&frames=12"), again);
  assert.ok(!formatState(DEFAULTS).includes("pipeline"));
  assert.ok(parseState("pipeline=film").problems[0].includes("raw or temporal"));
  assert.ok(parseState("fps=0").problems[0].includes("(0, 1000]"));
});

test("a full URL with a fragment is accepted", () => {
  const { state } = parseState("http://127.0.0.1:8000/?seed=9&z=1#ignored");
  assert.equal(state.seed, 9);
  assert.equal(state.z, 1);
});

test("format then parse is the identity at millimetre resolution", () => {
  const original = { ...DEFAULTS, seed: 123456, z: 41.23456, t: 7.5, speed: 1.25, gx: 0.1, gy: -0.2, paused: true };
  const { state, problems } = parseState(formatState(original));
  assert.deepEqual(problems, []);
  assert.equal(state.seed, 123456);
  assert.equal(state.z, 41.235);
  assert.equal(state.t, 7.5);
  assert.equal(state.gx, 0.1);
  assert.equal(state.gy, -0.2);
  assert.equal(state.paused, true);
});

test("the formatted query holds seed, z, speed, near and far; page-only keys only when set", () => {
  const query = formatState({ ...DEFAULTS, z: 12.5 });
  assert.equal(query, "seed=1&z=12.5&t=0&speed=0.82&near=1.6&far=10.8");
  const fixed = formatState({ ...DEFAULTS, w: 64, h: 36, scale: 0.5, paused: true });
  assert.match(fixed, /&w=64&h=36&scale=0.5&paused=1$/);
});

test("bad values are reported and keep the default", () => {
  const { state, problems } = parseState("seed=-1&z=abc&t=-2&far=0&w=12.5&h=10&scale=2&paused=maybe&bogus=1");
  assert.equal(state.seed, DEFAULTS.seed);
  assert.equal(state.z, DEFAULTS.z);
  assert.equal(state.t, DEFAULTS.t);
  assert.equal(state.far, DEFAULTS.far);
  assert.equal(state.scale, null);
  assert.equal(state.paused, false);
  assert.equal(state.w, null);        // h alone is dropped too
  assert.equal(state.h, null);
  for (const key of ["seed", "z", "t", "far", "w", "scale", "paused", "bogus"]) {
    assert.ok(problems.some((p) => p.includes(key)), `no problem reported for ${key}: ${problems}`);
  }
});

test("near must stay below far", () => {
  const { state, problems } = parseState("near=12&far=5");
  assert.equal(state.near, DEFAULTS.near);
  assert.equal(state.far, DEFAULTS.far);
  assert.equal(problems.length, 1);
});

test("seeds are integers in 0..2^31-1, as in the CLI", () => {
  assert.equal(parseState("seed=2147483647").state.seed, 2147483647);
  assert.equal(parseState("seed=2147483648").state.seed, DEFAULTS.seed);
  assert.equal(parseState("seed=1.5").state.seed, DEFAULTS.seed);
});

test("formatNumber rounds and never writes -0 or exponents for scene values", () => {
  assert.equal(formatNumber(-0.0001), "0");
  assert.equal(formatNumber(12.3456789), "12.346");
  assert.equal(formatNumber(1000.5), "1000.5");
});

test("z, t and the gaze keep to the CLI's float32 ranges", () => {
  const inRange = parseState(`z=${-Z_LIMIT}&t=${TIME_LIMIT}&gx=${GAZE_LIMIT}&gy=0`);
  assert.deepEqual(inRange.problems, []);
  assert.equal(inRange.state.z, -Z_LIMIT);
  assert.equal(inRange.state.t, TIME_LIMIT);
  const { state, problems } = parseState(`z=${Z_LIMIT + 1}&t=1e39&gx=1e40`);
  assert.equal(state.z, DEFAULTS.z);
  assert.equal(state.t, DEFAULTS.t);
  assert.equal(state.gx, DEFAULTS.gx);
  for (const key of ["z", "t", "gx"]) {
    assert.ok(problems.some((p) => p.startsWith(`field ${key}: `)), `no problem reported for ${key}: ${problems}`);
  }
  const long = parseState("gx=2&gy=2");           // each in range, together 2.83 m off the path
  assert.equal(long.state.gx, DEFAULTS.gx);
  assert.equal(long.state.gy, DEFAULTS.gy);
  assert.equal(long.problems.length, 1);
});

test("the shared grammar table: accepted queries give exactly their values", () => {
  for (const { query, values } of GRAMMAR.accept) {
    const parsed = parseQuery(query);
    assert.deepEqual(parsed.problems, [], query);
    assert.deepEqual(parsed.values, values, query);
    assert.deepEqual(parseState(query).problems, [], query);   // and the page takes them
  }
});

test("the shared grammar table: refused queries are refused at exactly their keys", () => {
  // Before: z=0x10 read 16, z=0b101 5, and z= silently 0.
  for (const { query, keys } of GRAMMAR.refuse) {
    const parsed = parseQuery(query);
    assert.deepEqual(parsed.problems.map((p) => p.key).sort(), [...keys].sort(), query);
    for (const key of keys) assert.ok(!(key in parsed.values), `${query}: ${key} kept`);
    const { state, problems } = parseState(query);
    assert.ok(problems.length > 0, query);
    for (const key of keys) if (key in DEFAULTS) assert.equal(state[key], DEFAULTS[key], `${query}: ${key}`);
  }
});

test("w and h go together: one alone, or one refused, keeps the window's size", () => {
  for (const query of ["w=16", "h=9", "w=12.5&h=10", "w=16&h=0"]) {
    const { state, problems } = parseState(query);
    assert.deepEqual([state.w, state.h], [null, null], query);
    assert.ok(problems.some((p) => p.includes("w") || p.includes("h")), query);
  }
});
