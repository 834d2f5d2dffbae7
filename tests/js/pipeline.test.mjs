// node --test: the DOM-free parts of web/pipeline.js (the GL parts run in tests/test_browser.py;
// tests/test_page_js.py compares the frame uniforms with bloom_passage/pipeline.py's).
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import {
  JUMP_METRES, STAGES, breaksHistory, frameUniforms, passPrograms, stageDefines,
} from "../../web/pipeline.js";

const manifest = JSON.parse(readFileSync(new URL("../../shaders/manifest.json", import.meta.url), "utf8"));
const state = { seed: 3, z: 6, t: 1, gx: 0.1, gy: -0.2, near: 1.6, far: 10.8 };

test("the first frame after a reset has no history and no motion", () => {
  const u = frameUniforms(state, null, 0, 96, 54);
  assert.equal(u.u_historyValid, 0);
  assert.equal(u.u_prevCamZ, 6);
  assert.deepEqual(u.u_prevGaze, [0.1, -0.2]);
  assert.equal(u.u_held, 1);
  assert.equal(u.u_shutter, 1);
});

test("a moving camera is not held; the previous frame's camera reprojects", () => {
  const later = { ...state, z: 6.01, t: 1.02 };
  const u = frameUniforms(later, state, 5, 96, 54, 180);
  assert.deepEqual([u.u_historyValid, u.u_held, u.u_frameIndex], [1, 0, 5]);
  assert.equal(u.u_prevCamZ, 6);
  assert.equal(u.u_shutter, 0.5);
});

test("a new cavern, other bloom distances or a jump along the path break the history", () => {
  assert.equal(breaksHistory(null, state), true);
  assert.equal(breaksHistory(state, { ...state, z: 6 + JUMP_METRES / 2 }), false);
  assert.equal(breaksHistory(state, { ...state, z: 6 + 2 * JUMP_METRES }), true);
  assert.equal(breaksHistory(state, { ...state, seed: 4 }), true);
  assert.equal(breaksHistory(state, { ...state, near: 2 }), true);
  assert.equal(breaksHistory(state, { ...state, gx: 1 }), false);   // a drag is reprojected
});

test("stage switches become the settings' defines; every pass gets them", () => {
  assert.deepEqual(stageDefines({ prefilter: true, taa: false, blur: true }),
    { BP_PREFILTER: 1, BP_TAA: 0, BP_MOTION_BLUR: 1 });
  assert.deepEqual(Object.keys(STAGES), ["prefilter", "taa", "blur"]);
  const passes = passPrograms(manifest, "temporal", { BP_TAA: 0 });
  assert.deepEqual(passes.map((p) => p.program), ["render", "resolve", "blur"]);
  assert.equal(passes[0].defines.BP_TEMPORAL_OUTPUT, 1);
  assert.ok(passes.every((p) => p.defines.BP_TAA === 0));
  assert.throws(() => passPrograms(manifest, "film"), /no pipeline 'film'/);
});

test("temporal upsampling: the factor follows settings.glsl and the defines, and sizes the march's targets", async () => {
  const { upsampleFactor, targetSize } = await import("../../web/pipeline.js");
  const settings = readFileSync(new URL("../../shaders/settings.glsl", import.meta.url), "utf8");
  const fallback = Number(settings.match(/^#define\s+BP_TAA_UPSAMPLE\s+(\d+)/m)[1]);
  assert.equal(upsampleFactor(settings, {}), fallback);
  assert.equal(upsampleFactor(settings, { BP_TAA_UPSAMPLE: 3 }), 3);
  assert.equal(upsampleFactor(settings, { BP_TAA: 0, BP_TAA_UPSAMPLE: 3 }), 1);   // nothing fills the rest
  const targets = manifest.pipelines.temporal.targets;
  assert.deepEqual(targetSize(targets.frame, 23, 13, 2), [12, 7]);
  assert.deepEqual(targetSize(targets.motion, 23, 13, 2), [12, 7]);
  assert.deepEqual(targetSize(targets.history, 23, 13, 2), [23, 13]);
  assert.deepEqual(targetSize(targets.display, 23, 13, 2), [23, 13]);
});
