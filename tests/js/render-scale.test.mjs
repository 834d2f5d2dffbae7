// node --test: the adaptive render scale of SPEC §8 against model GPUs.
import { test } from "node:test";
import assert from "node:assert/strict";
import {
  RenderScaleController, scaledSize, SCALE_MIN, SCALE_MAX, DROP_FPS, RAISE_FPS, RAISE_TICKS,
  TICK_SECONDS,
} from "../../web/render-scale.js";

// A deterministic noise source so a failing run can be replayed.
function lcg(seed) {
  let state = seed >>> 0;
  return () => {
    state = (Math.imul(state, 1664525) + 1013904223) >>> 0;
    return state / 2 ** 32;
  };
}

// Run `ticks` decisions against fps = model(scale); returns the scale after each tick.
function fly(controller, model, ticks) {
  const history = [];
  for (let i = 0; i < ticks; i++) {
    controller.tick(model(controller.scale, i));
    history.push(controller.scale);
  }
  return history;
}

const changes = (history) => history.filter((s, i) => i > 0 && s !== history[i - 1]).length;
const drops = (history) => history.filter((s, i) => i > 0 && s < history[i - 1]).length;

test("starts at full scale and stays within 34..100% whatever the fps", () => {
  const controller = new RenderScaleController();
  assert.equal(controller.scale, SCALE_MAX);
  const random = lcg(7);
  for (let i = 0; i < 2000; i++) {
    controller.tick(random() * 120);
    assert.ok(controller.scale >= SCALE_MIN - 1e-9 && controller.scale <= SCALE_MAX + 1e-9,
      `scale ${controller.scale} out of range at tick ${i}`);
  }
});

test("one tick below 24 fps drops at once and lowers the ceiling", () => {
  const controller = new RenderScaleController();
  assert.equal(controller.tick(DROP_FPS - 1), true);
  assert.ok(controller.scale < 0.9, `dropped only to ${controller.scale}`);
  assert.ok(controller.ceiling < SCALE_MAX);
  assert.ok(controller.ceiling >= controller.scale);
});

test("a very slow GPU goes straight to the 34% floor", () => {
  const controller = new RenderScaleController();
  controller.tick(0.4);              // SwiftShader at 192x108 measured about 0.3 fps
  assert.equal(controller.scale, SCALE_MIN);
  controller.tick(0.4);
  assert.equal(controller.scale, SCALE_MIN);
});

test("exactly 24 fps is not a drop and exactly 52 fps is not a raise", () => {
  const controller = new RenderScaleController({ scale: 0.5 });
  for (let i = 0; i < 10; i++) controller.tick(DROP_FPS);
  assert.equal(controller.scale, 0.5);
  for (let i = 0; i < 10; i++) controller.tick(RAISE_FPS);
  assert.equal(controller.scale, 0.5);
});

test("raising needs 3 consecutive ticks above 52 fps", () => {
  const controller = new RenderScaleController({ scale: 0.5 });
  controller.tick(60);
  controller.tick(60);
  controller.tick(40);               // breaks the streak
  controller.tick(60);
  controller.tick(60);
  assert.equal(controller.scale, 0.5);
  controller.tick(60);
  assert.equal(RAISE_TICKS, 3);
  assert.ok(controller.scale > 0.5 && controller.scale <= 0.56, `raised to ${controller.scale}`);
});

test("the ratchet: after a drop the scale never returns to the one that was too slow", () => {
  const controller = new RenderScaleController();
  controller.tick(20);               // too slow at 100%
  const ceiling = controller.ceiling;
  const history = fly(controller, () => 200, 300);   // then everything looks fast
  assert.ok(Math.max(...history) <= ceiling + 1e-9);
  assert.ok(history.at(-1) < SCALE_MAX);
});

// The regression of SPEC §11 ("resolution pulsing every 0.7 s"): a GPU that is fast enough
// just below some scale and too slow just above it. Without the ratchet the controller
// raised into the slow scale, dropped, waited 3 ticks and raised again, for ever.
test("near-threshold GPU: no pulsing between a fast and a slow scale", () => {
  const cliff = (scale) => (scale <= 0.7 + 1e-9 ? RAISE_FPS + 3 : DROP_FPS - 1);
  const controller = new RenderScaleController({ scale: 0.6 });
  const history = fly(controller, cliff, 400);       // 400 ticks = 200 s of flight
  // It raises 0.6 -> 0.75 (9 ticks), drops once (aiming low, to 0.6), climbs back to the
  // ratchet's ceiling 0.70 and stays: measured 1 drop, settled by tick 15.
  assert.equal(drops(history), 1, `dropped ${drops(history)} times: ${history.slice(0, 30)}`);
  const settled = history.slice(30);
  assert.ok(settled.every((s) => s === settled[0]), "scale still moving after 10 s");
  assert.ok(settled[0] <= 0.7 + 1e-9, `settled at a scale that runs at ${cliff(settled[0])} fps`);
});

test("near-threshold GPU with noise around 24 fps only ever steps down, then holds", () => {
  // fps proportional to 1/pixels, 24 fps at scale 0.9, with +-1.5 fps of jitter.
  const random = lcg(11);
  const model = (scale) => 24 * (0.9 / scale) ** 2 + (random() - 0.5) * 3;
  const controller = new RenderScaleController();
  const history = fly(controller, model, 400);
  for (let i = 1; i < history.length; i++) {
    assert.ok(history[i] <= history[i - 1] + 1e-9, `raised at tick ${i}: ${history[i - 1]} -> ${history[i]}`);
  }
  assert.ok(changes(history) <= 3, `scale changed ${changes(history)} times`);
  assert.ok(history.at(-1) >= SCALE_MIN && history.at(-1) < 0.9);
});

test("a fast GPU climbs back one step per 3 ticks up to the ceiling", () => {
  const controller = new RenderScaleController({ scale: SCALE_MIN });
  const history = fly(controller, () => 120, 60);
  assert.equal(history.at(-1), SCALE_MAX);
  assert.ok(changes(history) >= 10);            // 0.34 -> 1.00 in 0.05 steps
  for (let i = 1; i < history.length; i++) assert.ok(history[i] - history[i - 1] <= 0.05 + 1e-9);
});

test("frame(): 64 fps frames close a tick every half second", () => {
  const controller = new RenderScaleController({ scale: 0.5 });
  const ticks = [];
  for (let i = 0; i < 128; i++) {   // 2 s in frames of 1/64 s (exact in binary)
    const tick = controller.frame(1 / 64);
    if (tick) ticks.push(tick);
  }
  assert.equal(ticks.length, 2 / TICK_SECONDS);
  for (const tick of ticks) {
    assert.ok(Math.abs(tick.fps - 64) < 1e-9, `fps ${tick.fps}`);
    assert.ok(Math.abs(tick.ms - 1000 / 64) < 1e-9);
  }
  assert.ok(controller.scale > 0.5);            // 4 ticks above 52: one raise
});

test("frame(): a single slow frame is a whole tick and drops at once", () => {
  const controller = new RenderScaleController();
  const tick = controller.frame(3.0);
  assert.ok(tick && tick.changed);
  assert.equal(controller.scale, SCALE_MIN);
  assert.equal(controller.frame(0), null);
  assert.equal(controller.frame(Number.NaN), null);
});

test("resetCeiling forgets the ratchet (a new window size)", () => {
  const controller = new RenderScaleController();
  controller.tick(10);
  assert.ok(controller.ceiling < SCALE_MAX);
  controller.resetCeiling();
  assert.equal(controller.ceiling, SCALE_MAX);
});

test("a fixed scale (URL scale=) never moves", () => {
  const controller = new RenderScaleController({ scale: 0.5, min: 0.5, max: 0.5 });
  fly(controller, (s, i) => (i % 2 ? 5 : 200), 50);
  assert.equal(controller.scale, 0.5);
  assert.throws(() => new RenderScaleController({ min: 0.8, max: 0.5 }), RangeError);
});

test("scaledSize rounds and never reaches zero", () => {
  assert.deepEqual(scaledSize(1920, 1080, 0.5), [960, 540]);
  assert.deepEqual(scaledSize(2, 1, 0.34), [1, 1]);
});
