// url-state.js: the view's state in the URL query, with the keys `bloom-passage render --state`
// reads (bloom_passage/cliutil.py STATE_KEYS), so a shared link and the CLI give the same frame.
// No DOM: parse a query string, format one.

import { DEFAULT_SPEED, GAZE_LIMIT, TIME_LIMIT, Z_LIMIT } from "./flight.js";
import { SCALE_MAX, SCALE_MIN } from "./render-scale.js";
import { DEFAULT_PIPELINE } from "./pipeline.js";

export const PIPELINES = ["raw", "temporal"];  // the manifest's pipelines

export const DEFAULTS = Object.freeze({
  seed: 1, z: 6.0, t: 0.0, speed: DEFAULT_SPEED, near: 1.6, far: 10.8, gx: 0.0, gy: 0.0,
  w: null, h: null,            // fixed framebuffer size (pixels); null: follow the window
  scale: null,                 // fixed render scale; null: adaptive (SPEC §8)
  paused: false,
  pipeline: DEFAULT_PIPELINE,  // raw | temporal
  prefilter: true, taa: true, blur: true,   // the temporal stages (settings.glsl switches)
  fps: null,                   // a fixed clock: each drawn frame is 1/fps s later; null: the wall clock
  frames: null,                // with fps: stop after this many frames
});

export const SEED_LIMIT = 2 ** 31;           // seeds are 0..2^31-1, as in the CLI
export const SPEED_MAX = 1.25;               // the slider's top (SPEC §9)
export const MAX_SIZE = 8192;                // FrameState.validate's bound
export { GAZE_LIMIT, TIME_LIMIT, Z_LIMIT };    // flight.js's; state.py holds the same
export const SCALE_RANGE = [SCALE_MIN, SCALE_MAX];   // SPEC §8

const finite = (x) => Number.isFinite(x);

// Each key: how to read its text, and what makes the value acceptable.
const FIELDS = {
  seed: { read: readInt, ok: (v) => v >= 0 && v < SEED_LIMIT, rule: "an integer in 0..2147483647" },
  z: { read: Number, ok: (v) => finite(v) && Math.abs(v) <= Z_LIMIT, rule: `a number in ${-Z_LIMIT}..${Z_LIMIT}` },
  t: { read: Number, ok: (v) => finite(v) && v >= 0 && v <= TIME_LIMIT, rule: `a number in 0..${TIME_LIMIT}` },
  speed: { read: Number, ok: (v) => finite(v) && v >= 0, rule: "a number >= 0" },
  near: { read: Number, ok: (v) => finite(v) && v >= 0, rule: "a number >= 0" },
  far: { read: Number, ok: (v) => finite(v) && v > 0, rule: "a number > 0" },
  gx: { read: Number, ok: (v) => finite(v) && Math.abs(v) <= GAZE_LIMIT, rule: `a number in ${-GAZE_LIMIT}..${GAZE_LIMIT}` },
  gy: { read: Number, ok: (v) => finite(v) && Math.abs(v) <= GAZE_LIMIT, rule: `a number in ${-GAZE_LIMIT}..${GAZE_LIMIT}` },
  w: { read: readInt, ok: (v) => v >= 1 && v <= MAX_SIZE, rule: `an integer in 1..${MAX_SIZE}` },
  h: { read: readInt, ok: (v) => v >= 1 && v <= MAX_SIZE, rule: `an integer in 1..${MAX_SIZE}` },
  scale: { read: Number, ok: (v) => v >= SCALE_RANGE[0] && v <= SCALE_RANGE[1], rule: `a number in ${SCALE_MIN}..${SCALE_MAX}` },
  paused: { read: readFlag, ok: (v) => v !== null, rule: "0 or 1" },
  pipeline: { read: String, ok: (v) => PIPELINES.includes(v), rule: PIPELINES.join(" or ") },
  prefilter: { read: readFlag, ok: (v) => v !== null, rule: "0 or 1" },
  taa: { read: readFlag, ok: (v) => v !== null, rule: "0 or 1" },
  blur: { read: readFlag, ok: (v) => v !== null, rule: "0 or 1" },
  fps: { read: Number, ok: (v) => finite(v) && v > 0 && v <= 1000, rule: "a number in (0, 1000]" },
  frames: { read: readInt, ok: (v) => v >= 1, rule: "a positive integer" },
};

function readInt(text) {
  return /^\s*[+-]?\d+\s*$/.test(text) ? Number(text) : NaN;
}

function readFlag(text) {
  if (text === "1" || text === "true" || text === "") return true;
  if (text === "0" || text === "false") return false;
  return null;
}

// Parse a query string ("?seed=3&z=12.5" or a full URL). Unknown keys and bad values are
// reported in `problems` and leave the default in place: a mistyped link still opens.
export function parseState(query, defaults = DEFAULTS) {
  let text = String(query ?? "");
  if (text.includes("?")) text = text.slice(text.indexOf("?") + 1);
  text = text.split("#")[0];
  const state = { ...defaults };
  const problems = [];
  for (const [key, raw] of new URLSearchParams(text)) {
    const field = FIELDS[key];
    if (!field) {
      problems.push(`unknown field '${key}'`);
      continue;
    }
    const value = field.read(raw.trim());
    if (!field.ok(value)) {
      problems.push(`${key}=${raw}: must be ${field.rule}`);
      continue;
    }
    state[key] = value;
  }
  if (!(state.near < state.far)) {
    problems.push(`near (${state.near}) must be less than far (${state.far}); using defaults`);
    state.near = defaults.near;
    state.far = defaults.far;
  }
  if (Math.hypot(state.gx, state.gy) > GAZE_LIMIT) {
    problems.push(`gaze (${state.gx}, ${state.gy}) is more than ${GAZE_LIMIT} m off the path; using defaults`);
    state.gx = defaults.gx;
    state.gy = defaults.gy;
  }
  if ((state.w === null) !== (state.h === null)) {
    problems.push("w and h go together; ignoring the one given");
    state.w = null;
    state.h = null;
  }
  return { state, problems };
}

// Millimetre resolution is far below a pixel at any distance the camera sees.
export function formatNumber(value, decimals = 3) {
  const rounded = Number(value.toFixed(decimals));
  return String(Object.is(rounded, -0) ? 0 : rounded);
}

// The query string (without "?") for a state; page-only fields only when they are set.
export function formatState(state) {
  const params = new URLSearchParams();
  params.set("seed", String(state.seed));
  params.set("z", formatNumber(state.z));
  params.set("t", formatNumber(state.t));
  params.set("speed", formatNumber(state.speed));
  params.set("near", formatNumber(state.near));
  params.set("far", formatNumber(state.far));
  if (state.gx !== 0 || state.gy !== 0) {
    params.set("gx", formatNumber(state.gx));
    params.set("gy", formatNumber(state.gy));
  }
  if (state.w !== null && state.h !== null) {
    params.set("w", String(state.w));
    params.set("h", String(state.h));
  }
  if (state.scale !== null) params.set("scale", formatNumber(state.scale, 2));
  if (state.paused) params.set("paused", "1");
  if (state.pipeline !== DEFAULTS.pipeline) params.set("pipeline", state.pipeline);
  for (const stage of ["prefilter", "taa", "blur"]) if (!state[stage]) params.set(stage, "0");
  if (state.fps !== null) params.set("fps", formatNumber(state.fps, 6));
  if (state.frames !== null) params.set("frames", String(state.frames));
  return params.toString();
}
