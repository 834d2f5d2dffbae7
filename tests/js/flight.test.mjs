// node --test: the camera clock and the drag-steered gaze (the camera itself is in the shader).
import { test } from "node:test";
import assert from "node:assert/strict";
import { Flight, FOCAL, GAZE_LIMIT, LOOK_AHEAD, MAX_STEP_SECONDS, SPEED_LIMIT, TIME_LIMIT, Z_LIMIT } from "../../web/flight.js";

const close = (a, b, tolerance = 1e-12) => assert.ok(Math.abs(a - b) <= tolerance, `${a} != ${b}`);

test("z advances by speed*dt and the wind clock by dt", () => {
  const flight = new Flight({ z: 6, t: 0, speed: 0.5 });
  for (let i = 0; i < 60; i++) assert.equal(flight.advance(1 / 60), true);
  close(flight.z, 6.5, 1e-9);
  close(flight.t, 1, 1e-9);
});

test("paused freezes both z and time", () => {
  const flight = new Flight({ z: 3, t: 2, paused: true });
  assert.equal(flight.advance(0.05), false);
  assert.equal(flight.z, 3);
  assert.equal(flight.t, 2);
  assert.equal(flight.togglePause(), false);
  assert.equal(flight.advance(0.05), true);
  assert.ok(flight.z > 3 && flight.t > 2);
});

test("a long frame is clamped: the camera slows, it does not jump", () => {
  const flight = new Flight({ z: 0, t: 0, speed: 1 });
  flight.advance(5);
  close(flight.z, MAX_STEP_SECONDS);
  close(flight.t, MAX_STEP_SECONDS);
  assert.equal(flight.advance(-1), false);
  assert.equal(flight.advance(Number.NaN), false);
});

// LOOK_AHEAD and FOCAL are the shader's (tests/test_page_js.py checks them against the probe).
test("a drag moves the look-ahead target by what the pixels subtend at the look-ahead distance", () => {
  const flight = new Flight();
  flight.drag(10, 0, 500);
  close(flight.gx, (10 * 2 * LOOK_AHEAD) / (500 * FOCAL));
  assert.equal(flight.gy, 0);
  flight.drag(0, 10, 500);             // pointer down: target moves down (u is up)
  assert.ok(flight.gy < 0);
});

test("the gaze stays within GAZE_LIMIT metres and recentres", () => {
  const flight = new Flight();
  flight.drag(100000, -100000, 100);
  close(Math.hypot(flight.gx, flight.gy), GAZE_LIMIT, 1e-9);
  assert.ok(flight.gx > 0 && flight.gy > 0);
  flight.recentre();
  assert.equal(flight.gx, 0);
  assert.equal(flight.gy, 0);
  flight.drag(5, 5, 0);                // a zero-height view does nothing
  assert.equal(flight.gx, 0);
});

test("a long session wraps z and the clock before float32 degrades them", () => {
  const flight = new Flight({ z: Z_LIMIT - 0.01, t: TIME_LIMIT - 0.01, speed: 0.5 });
  assert.equal(flight.advance(0.05), true);
  close(flight.z, Z_LIMIT - 0.01 + 0.025 - Z_LIMIT, 1e-9);
  close(flight.t, 0.04, 1e-9);
  // Flown at 0.5 m/s and 60 fps from the start, every value stays in range.
  const long = new Flight({ z: 6, t: 0, speed: 0.5 });
  let zMax = 0;
  let tMax = 0;
  for (let i = 0; i < 60 * 3 * 3600; i++) {      // three hours of frames
    long.advance(1 / 60);
    zMax = Math.max(zMax, Math.abs(long.z));
    tMax = Math.max(tMax, long.t);
  }
  assert.ok(zMax <= Z_LIMIT && tMax <= TIME_LIMIT, `${zMax} ${tMax}`);
  assert.ok(long.t < 3 * 3600 - TIME_LIMIT + 1);   // it did wrap once
});

test("a frame at the top speed stays short of the look-ahead, and any step wraps into range", () => {
  // The speed's bound: the page's longest frame moves the camera less than it looks ahead.
  assert.ok(SPEED_LIMIT * MAX_STEP_SECONDS < LOOK_AHEAD, `${SPEED_LIMIT * MAX_STEP_SECONDS} m`);
  const fast = new Flight({ z: Z_LIMIT - 1, t: 0, speed: SPEED_LIMIT });
  fast.step(1000);                     // a fixed clock of 0.001 fps: 32 km in one frame
  assert.ok(fast.z > 0 && fast.z <= Z_LIMIT, `${fast.z}`);
  close(fast.z, (Z_LIMIT - 1 + SPEED_LIMIT * 1000) % Z_LIMIT, 1e-6);
  const slow = new Flight({ t: TIME_LIMIT - 1, speed: 0 });
  slow.step(3 * TIME_LIMIT);
  assert.ok(slow.t > 0 && slow.t <= TIME_LIMIT, `${slow.t}`);
});
