// flight.js: the camera's clock and the drag-steered gaze. No DOM, no GL.
// The camera itself (path, look-ahead 3.35, roll; SPEC §9) is computed in the shader from
// u_camZ and u_gaze, so there is no second copy of the formula here: this module only says
// where along the path the camera is, what the wind clock reads, and how far the drag has
// moved the look-ahead target.

import { CONSTANTS } from "./constants.js";

// The shader's camera (the manifest's constants, which the shaders get as CONST_* defines).
export const LOOK_AHEAD = CONSTANTS.CAMERA_LOOK_AHEAD;   // m, SPEC §9
export const FOCAL = CONSTANTS.CAMERA_FOCAL;             // in half-heights of the image
export const GAZE_LIMIT = CONSTANTS.GAZE_LIMIT;          // metres off the path at the target (about 37 degrees)
export const MAX_STEP_SECONDS = 0.1; // a slower frame moves the camera less, never jumps it
// Where the shader's float32 still renders the scene (measured by tools/float32_ranges.py;
// the manifest's constants, which bloom_passage/state.py reads too).
// A long session wraps before it gets there.
export const Z_LIMIT = CONSTANTS.Z_LIMIT;                // |z| <= Z_LIMIT, m
export const TIME_LIMIT = CONSTANTS.TIME_LIMIT;          // 0 <= t <= TIME_LIMIT, s
export const DEFAULT_SPEED = CONSTANTS.DEFAULT_SPEED;    // m/s, the article's flight speed
export const SPEED_LIMIT = CONSTANTS.SPEED_LIMIT;        // 0 <= speed <= SPEED_LIMIT, m/s: the look-ahead's bound

export class Flight {
  constructor({ z = 6, t = 0, speed = DEFAULT_SPEED, gx = 0, gy = 0, paused = false } = {}) {
    this.z = z;
    this.t = t;
    this.speed = speed;
    this.gx = gx;
    this.gy = gy;
    this.paused = paused;
  }

  // Advance camera z by speed*dt and the wind clock by dt; Space (paused) freezes both.
  // Past Z_LIMIT the flight goes on Z_LIMIT metres back (a cut to another stretch of the
  // cavern), past TIME_LIMIT the wind clock TIME_LIMIT seconds back (the sway jumps once),
  // so the values stay where float32 keeps slow flight and the wind smooth; a step longer
  // than the range (a slow fixed clock) goes back as many whole ranges as it takes.
  // Returns whether anything the image depends on moved.
  advance(seconds) {
    return this.step(Math.min(seconds, MAX_STEP_SECONDS));
  }

  // One tick of a fixed clock (the URL's fps): exactly `seconds`, never clamped, so frame k
  // is where `bloom-passage render --frames` puts it.
  step(seconds) {
    if (this.paused || !(seconds > 0)) return false;
    this.z += this.speed * seconds;
    this.t += seconds;
    if (this.z > Z_LIMIT) this.z -= Z_LIMIT * Math.ceil((this.z - Z_LIMIT) / Z_LIMIT);
    if (this.t > TIME_LIMIT) this.t -= TIME_LIMIT * Math.ceil((this.t - TIME_LIMIT) / TIME_LIMIT);
    return true;
  }

  togglePause() {
    this.paused = !this.paused;
    return this.paused;
  }

  // A drag of (dx, dy) CSS pixels over a view `viewHeight` pixels tall moves the look-ahead
  // target along s (right) and u (up) by what those pixels subtend at the target's distance,
  // so the point under the pointer follows it. Screen y grows downwards, u upwards.
  drag(dx, dy, viewHeight) {
    if (!(viewHeight > 0)) return;
    const metresPerPixel = (2 * LOOK_AHEAD) / (viewHeight * FOCAL);
    let gx = this.gx + dx * metresPerPixel;
    let gy = this.gy - dy * metresPerPixel;
    const length = Math.hypot(gx, gy);
    if (length > GAZE_LIMIT) {
      gx *= GAZE_LIMIT / length;
      gy *= GAZE_LIMIT / length;
    }
    this.gx = gx;
    this.gy = gy;
  }

  recentre() {
    this.gx = 0;
    this.gy = 0;
  }
}
