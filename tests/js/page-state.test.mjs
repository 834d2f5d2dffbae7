// node --test: the page's DOM-free state (page-state.js): what is drawn when, which pipeline
// runs, what the overlay says.
import { test } from "node:test";
import assert from "node:assert/strict";
import { INTERIM_LEAD, INTERIM_PIPELINE, MIN_GAP, PageState, splitPageFlags } from "../../web/page-state.js";
import { STILL_FRAMES } from "../../web/pipeline.js";
import { DEFAULTS, parseState } from "../../web/url-state.js";

const pageAt = (query) => new PageState(parseState(query).state);

test("page flags are split from the view's query", () => {
  assert.deepEqual(splitPageFlags("?bench=1&seed=3"), { query: "seed=3", flags: { bench: true } });
  assert.deepEqual(splitPageFlags("seed=3&bench=0"), { query: "seed=3", flags: { bench: false } });
  assert.deepEqual(splitPageFlags(""), { query: "", flags: { bench: false } });
});

test("the state reads back as the URL gave it", () => {
  const view = pageAt("seed=4&z=9&w=64&h=36&pipeline=raw&blur=0&paused=1");
  const state = view.state();
  assert.equal(state.seed, 4);
  assert.equal(state.z, 9);
  assert.deepEqual([state.w, state.h], [64, 36]);
  assert.equal(state.pipeline, "raw");
  assert.equal(state.blur, false);
  assert.equal(state.paused, true);
  assert.deepEqual(pageAt("").state(), { ...DEFAULTS, z: DEFAULTS.z });
});

test("the pipeline falls back to raw without float targets, and says why", () => {
  const view = pageAt("");
  assert.equal(view.choosePipeline(true), "temporal");
  assert.equal(view.fallback, null);
  assert.equal(view.choosePipeline(false), "raw");
  assert.match(view.fallback, /EXT_color_buffer_float/);
  assert.equal(pageAt("pipeline=raw").choosePipeline(false), "raw");
  assert.equal(pageAt("pipeline=raw").fallback, null);
});

test("raw stands in while temporal compiles, except on a fixed clock", () => {
  assert.equal(INTERIM_PIPELINE, "raw");
  assert.equal(pageAt("").wantsInterim("temporal"), true);
  assert.equal(pageAt("").wantsInterim("raw"), false);
  assert.equal(pageAt("fps=60&frames=6").wantsInterim("temporal"), false);
});

test("interim frames are counted apart; the switch starts a new accumulation", () => {
  const view = pageAt("paused=1");
  view.installed("raw", { compiling: "temporal" });
  assert.equal(view.stagesText(), "temporal: compiling, raw shown; raw: prefilter");
  assert.equal(view.frame(0), true);
  view.frameDrawn();
  for (let i = 1; i < INTERIM_LEAD + 3; i++) {
    assert.equal(view.compileDue(), false);      // not before a frame time is reported
    assert.equal(view.frame(0.016), true);       // held still, it draws the lead the compile waits for
    view.frameDrawn();
  }
  view.frameTimed();
  assert.equal(view.compileDue(), true);
  assert.equal(view.frame(0.016), false);        // raw held still: nothing to accumulate
  assert.deepEqual([view.drawn, view.interimDrawn], [0, INTERIM_LEAD + 3]);
  view.installed("temporal");
  assert.equal(view.stagesText(), "temporal: TAA + motion blur + prefilter");
  assert.equal(view.stillFrames, 0);
  let drawn = 0;
  for (let i = 0; i < 100; i++) if (view.frame(0.016)) { view.frameDrawn(); drawn += 1; }
  assert.equal(drawn, STILL_FRAMES);              // the history converges, then rests
  assert.deepEqual([view.drawn, view.interimDrawn], [STILL_FRAMES, INTERIM_LEAD + 3]);
});

test("a fixed clock steps 1/fps per drawn frame and holds after `frames`", () => {
  const view = pageAt("z=6&t=0&speed=0.5&fps=10&frames=3");
  view.installed("temporal");
  const zs = [];
  for (let i = 0; i < 6; i++) {
    if (view.frame(5)) { zs.push(view.state().z); view.frameDrawn(); }
  }
  assert.deepEqual(zs.map((z) => Number(z.toFixed(6))), [6, 6.05, 6.1]);
  assert.equal(view.held, true);
});

test("sliders keep near below far; keys name stages; a new seed differs", () => {
  const view = pageAt("near=1.6&far=10.8");
  view.setSlider("near", 20);
  assert.equal(view.near, 10.8 - MIN_GAP);
  view.setSlider("far", 0);
  assert.equal(view.far, view.near + MIN_GAP);
  assert.deepEqual(view.stageForKey("T"), { stage: "temporal", on: false });
  assert.deepEqual(view.stageForKey("m"), { stage: "blur", on: false });
  assert.equal(view.stageForKey("x"), null);
  view.setStage("temporal", false);
  assert.equal(view.pipeline, "raw");
  const seeds = [view.seed, view.seed, 7];
  view.newSeed(() => seeds.shift());
  assert.equal(view.seed, 7);
});

test("the overlay names size, scale, clock and fallback", () => {
  const view = pageAt("w=64&h=36&fps=60&paused=1");
  view.choosePipeline(false);
  view.installed("raw");
  assert.equal(view.statsText(null, { scale: 1, marched: [64, 36] }),
    "– fps  scale fixed (64×36)  paused  clock 1/60\nraw: prefilter (no float render targets (EXT_color_buffer_float): raw pipeline)");
  // below 100%: the overlay says whether the temporal pipeline upsamples or an image is scaled up
  const grid = { scale: 0.34, marched: [54, 31], output: [160, 90] };
  assert.match(pageAt("").statsText({ fps: 2, ms: 500 }, { ...grid, upsampled: true }),
    /^2\.0 fps  500\.0 ms  scale 34% \(54×31, upsampled to 160×90\)/);
  assert.match(pageAt("").statsText(null, grid), /scale 34% \(54×31, scaled up\)/);
  assert.match(pageAt("w=64&h=36&scale=0.5").statsText(null, { scale: 0.5, marched: [32, 18], output: [64, 36] }),
    /scale 50% \(32×18, scaled up\)/);
});
