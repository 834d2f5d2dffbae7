// render-scale.js: adaptive internal render scale (SPEC §8). No DOM: main.js feeds it frame
// times and reads the scale back; tests/js/render-scale.test.mjs drives it with model GPUs.
//
// Rules: the scale lives in [MIN, MAX] of the screen. A tick whose fps is below DROP_FPS drops
// the scale at once and lowers the ceiling to just under the scale that was too slow (a
// ratchet), so a later raise can never return to it. Raising needs RAISE_TICKS consecutive
// ticks above RAISE_FPS and goes one STEP at a time, never above the ceiling. Without the
// ratchet a GPU whose fps straddles the thresholds pulsed between two scales every few ticks.

import { CONSTANTS } from "./constants.js";

// The scale's range: the manifest's constants, which bloom_passage/query.py reads for `scale=`.
export const SCALE_MIN = CONSTANTS.RENDER_SCALE_MIN;
export const SCALE_MAX = CONSTANTS.RENDER_SCALE_MAX;
export const DROP_FPS = 24;
export const RAISE_FPS = 52;
export const RAISE_TICKS = 3;
export const SCALE_STEP = 0.05;           // raise increment, and the ratchet's margin
export const TARGET_FPS = 36;             // a drop aims here, between the two thresholds
export const TICK_SECONDS = 0.5;          // one decision per this much frame time

const quantize = (scale) => Math.round(scale / 0.01) * 0.01;
const clamp = (x, lo, hi) => Math.min(hi, Math.max(lo, x));

export class RenderScaleController {
  constructor({ scale = SCALE_MAX, min = SCALE_MIN, max = SCALE_MAX } = {}) {
    if (!(min > 0 && min <= max && max <= 1)) throw new RangeError(`bad scale range ${min}..${max}`);
    this.min = min;
    this.max = max;
    this.ceiling = max;
    this.scale = clamp(scale, min, max);
    this.aboveTicks = 0;
    this.resetWindow();
  }

  // A new drawing-buffer size makes earlier measurements moot: forget the ratchet.
  resetCeiling() {
    this.ceiling = this.max;
    this.aboveTicks = 0;
    this.resetWindow();
  }

  // Call after a pause in rendering (hidden tab, shader compile, context restore): the gap
  // is not frame time.
  resetWindow() {
    this.windowSeconds = 0;
    this.windowFrames = 0;
  }

  // One tick's decision from its mean fps. Returns true when the scale changed.
  tick(fps) {
    const before = this.scale;
    if (fps < DROP_FPS) {
      // Cost is proportional to pixels, i.e. to scale squared.
      const aimed = quantize(this.scale * Math.sqrt(Math.max(fps, 1e-3) / TARGET_FPS));
      this.ceiling = Math.max(this.min, quantize(this.scale - SCALE_STEP));
      this.scale = clamp(Math.min(aimed, this.ceiling), this.min, this.max);
      this.aboveTicks = 0;
    } else if (fps > RAISE_FPS) {
      this.aboveTicks += 1;
      if (this.aboveTicks >= RAISE_TICKS) {
        this.scale = Math.min(this.ceiling, quantize(this.scale + SCALE_STEP));
        this.aboveTicks = 0;
      }
    } else {
      this.aboveTicks = 0;
    }
    return this.scale !== before;
  }

  // One rendered frame of `seconds`. Returns {fps, ms, changed} when it closed a tick, else null.
  frame(seconds) {
    if (!(seconds > 0) || !Number.isFinite(seconds)) return null;
    this.windowSeconds += seconds;
    this.windowFrames += 1;
    if (this.windowSeconds < TICK_SECONDS) return null;
    const fps = this.windowFrames / this.windowSeconds;
    const ms = (1000 * this.windowSeconds) / this.windowFrames;
    this.resetWindow();
    return { fps, ms, changed: this.tick(fps) };
  }
}

// Framebuffer size for a drawing buffer and a scale; never below one pixel.
export function scaledSize(width, height, scale) {
  return [Math.max(1, Math.round(width * scale)), Math.max(1, Math.round(height * scale))];
}
