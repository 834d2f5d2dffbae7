// page-state.js: the page's state without a DOM or GL, so `node --test` runs it: the view
// (seed, bloom distances, size, pipeline and stages, clock), the flight, when a frame must be
// drawn (the still-accumulation rule, the fixed clock's end), which pipeline runs (the
// fallback without float targets, raw shown while the temporal programs compile), and the
// overlay's text. main.js wires it to the canvas, the controls and the GL objects.

import { Flight } from "./flight.js";
import { STAGES, STILL_FRAMES } from "./pipeline.js";
import { SEED_LIMIT } from "./url-state.js";

export const MIN_GAP = 0.1;        // metres kept between Near bloom and Far bud limit
export const STAGE_KEYS = Object.freeze({ t: "temporal", a: "taa", m: "blur", p: "prefilter" });
export const INTERIM_PIPELINE = "raw";   // drawn while a slower pipeline's programs compile
// A compile that blocks (no KHR_parallel_shader_compile) starts once the interim pipeline has
// drawn this many frames and the overlay has reported a frame time: the first frames issue at
// once and queue on a software GPU, so a fixed count started the compile before any was
// timed (measured at 480x270: the first reported frame time came at 199-251 s, after temporal).
export const INTERIM_LEAD = 2;
export const PAGE_FLAGS = ["bench"];     // page modes read here, not part of the view's state

// Split the page-only flags (`bench=1`) from the view's query, which url-state.js parses.
export function splitPageFlags(search) {
  const text = String(search ?? "").replace(/^\?/, "");
  const params = new URLSearchParams(text);
  const flags = {};
  for (const flag of PAGE_FLAGS) {
    flags[flag] = params.has(flag) && params.get(flag) !== "0";
    params.delete(flag);
  }
  return { query: params.toString(), flags };
}

export class PageState {
  // `initial`: a parsed url-state (parseState(...).state).
  constructor(initial) {
    this.flight = new Flight(initial);
    this.seed = initial.seed;
    this.near = initial.near;
    this.far = initial.far;
    this.fixedSize = initial.w !== null ? [initial.w, initial.h] : null;
    this.fixedScale = initial.scale;
    this.pipeline = initial.pipeline;          // the pipeline the view asks for
    this.stages = Object.fromEntries(Object.keys(STAGES).map((stage) => [stage, initial[stage]]));
    this.fps = initial.fps;                    // a fixed clock, or null for the wall clock
    this.frames = initial.frames;              // with fps: stop after this many frames
    this.running = null;                       // the pipeline drawing: "raw" or "temporal"
    this.fallback = null;                      // why the asked-for pipeline cannot run, or null
    this.compiling = null;                     // the pipeline compiling while `running` is shown
    this.dirty = true;                         // the image must be redrawn even if paused
    this.drawn = 0;                            // frames drawn by the asked-for pipeline
    this.interimDrawn = 0;                     // frames drawn meanwhile by INTERIM_PIPELINE
    this.stillFrames = 0;                      // frames accumulated since the image last moved
    this.held = false;                         // a fixed-clock run of `frames` frames has ended
    this.timed = false;                        // a frame time has been reported
  }

  // The url-state fields of what is on screen now.
  state() {
    const f = this.flight;
    return {
      seed: this.seed, z: f.z, t: f.t, speed: f.speed, near: this.near, far: this.far, gx: f.gx, gy: f.gy,
      w: this.fixedSize ? this.fixedSize[0] : null, h: this.fixedSize ? this.fixedSize[1] : null,
      scale: this.fixedScale, paused: f.paused,
      pipeline: this.pipeline, ...this.stages, fps: this.fps, frames: this.frames,
    };
  }

  // The pipeline to build for the view: the one asked for if the GPU runs it (`floatTargets`:
  // whether it has EXT_color_buffer_float, needed by "temporal"), else raw, with the reason.
  choosePipeline(floatTargets) {
    this.fallback = null;
    if (this.pipeline !== "temporal") return "raw";
    if (floatTargets) return "temporal";
    this.fallback = "no float render targets (EXT_color_buffer_float): raw pipeline";
    return "raw";
  }

  // Whether to show INTERIM_PIPELINE while `name` compiles: only where it differs, and not on
  // a fixed clock, whose frames are the pipeline's sequence (frame k = the CLI's frame k).
  wantsInterim(name) {
    return name !== INTERIM_PIPELINE && this.fps === null;
  }

  // Whether a blocking compile behind the interim pipeline may start now.
  compileDue() {
    return this.interimDrawn >= INTERIM_LEAD && this.timed;
  }

  // The overlay reported a frame time (a render-scale tick).
  frameTimed() {
    this.timed = true;
  }

  // A pipeline was installed; `interim`: it stands in while `compiling` compiles.
  installed(name, { compiling = null } = {}) {
    if (this.compiling && !compiling) this.stillFrames = 0;   // the switch: a new history
    this.running = name;
    this.compiling = compiling;
    this.dirty = true;
  }

  // Something the image shows changed (controls, a new context, a new history).
  invalidate({ history = false } = {}) {
    this.dirty = true;
    if (history) this.stillFrames = 0;
  }

  // One animation frame `seconds` after the last: advances the flight and says whether to draw.
  frame(seconds) {
    if (this.frames !== null && this.drawn >= this.frames) {
      this.held = true;              // a fixed-clock run of `frames` frames shows its last one
      return false;
    }
    // On a fixed clock every drawn frame is 1/fps later (frame 0 is the start state).
    const moved = this.fps ? this.drawn > 0 && this.flight.step(1 / this.fps) : this.flight.advance(seconds);
    if (moved) {
      this.dirty = true;
      this.stillFrames = 0;
    } else if (this.accumulates() && this.stillFrames < STILL_FRAMES) {
      this.dirty = true;             // held still: the history keeps converging, then rests
    } else if (this.compiling && !this.compileDue()) {
      this.dirty = true;             // a held interim view draws its lead too: the compile waits on it
    }
    return this.dirty;
  }

  // Does a held view keep drawing (the temporal pipeline's TAA converges over STILL_FRAMES)?
  accumulates() {
    return this.running === "temporal" && this.stages.taa;
  }

  // A frame was drawn by the running pipeline.
  frameDrawn() {
    this.dirty = false;
    if (this.compiling) this.interimDrawn += 1;
    else this.drawn += 1;
    this.stillFrames += 1;
  }

  setSlider(which, value) {
    if (which === "speed") this.flight.speed = value;
    if (which === "near") this.near = Math.min(value, this.far - MIN_GAP);
    if (which === "far") this.far = Math.max(value, this.near + MIN_GAP);
    this.dirty = true;
  }

  // A stage switched on or off ("temporal" picks the pipeline); the caller rebuilds it.
  setStage(stage, on) {
    if (stage === "temporal") this.pipeline = on ? "temporal" : "raw";
    else this.stages[stage] = on;
    this.invalidate({ history: true });
  }

  // The stage a key switches and its new value, or null.
  stageForKey(key) {
    const stage = STAGE_KEYS[String(key).toLowerCase()];
    if (!stage) return null;
    return { stage, on: stage === "temporal" ? this.pipeline !== "temporal" : !this.stages[stage] };
  }

  // A new cavern: `random()` gives uint32s; never the seed shown now.
  newSeed(random) {
    let value;
    do value = random() % SEED_LIMIT; while (value === this.seed);
    this.seed = value;
    this.dirty = true;
  }

  // What the overlay says the image is made of.
  stagesText() {
    const on = [];
    if (this.running === "temporal") {
      if (this.stages.taa) on.push("TAA");
      if (this.stages.blur) on.push("motion blur");
    }
    if (this.stages.prefilter) on.push("prefilter");
    const name = this.running || this.pipeline;
    const compiling = this.compiling ? `${this.compiling}: compiling, ${name} shown; ` : "";
    return `${compiling}${name}${on.length ? ": " + on.join(" + ") : ""}${this.fallback ? ` (${this.fallback})` : ""}`;
  }

  // The overlay: timing (a render-scale tick, or null), scale, sizes, clock, stages. `grid`:
  // the render scale, the pixels marched, the output's size and whether the temporal pipeline
  // upsamples to it (otherwise a smaller image is scaled up).
  statsText(tick, { scale, marched: [width, height], output = [width, height], upsampled = false }) {
    const fixed = this.fixedSize && this.fixedScale === null;
    const scaleText = fixed ? "fixed" : `${Math.round(scale * 100)}%`;
    const whole = width === output[0] && height === output[1];
    const how = whole ? "" : upsampled ? `, upsampled to ${output[0]}×${output[1]}` : ", scaled up";
    const timing = tick ? `${tick.fps.toFixed(1)} fps  ${tick.ms.toFixed(1)} ms` : "– fps";
    const clock = this.fps ? `  clock 1/${this.fps}` : "";
    return `${timing}  scale ${scaleText} (${width}×${height}${how})${this.flight.paused ? "  paused" : ""}`
      + `${this.held ? "  held" : ""}${clock}\n${this.stagesText()}`;
  }
}
