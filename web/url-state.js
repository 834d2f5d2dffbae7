// url-state.js: the view's state in the URL query, with the keys and the grammar
// `bloom-passage render --state` reads (bloom_passage/query.py), so a shared link and the CLI
// give the same frame.
// No DOM: parse a query string, format one, and word what it refused as the CLI does.

import { DEFAULT_SPEED, GAZE_LIMIT, SPEED_LIMIT, TIME_LIMIT, Z_LIMIT } from "./flight.js";
import { SCALE_MAX, SCALE_MIN } from "./render-scale.js";
import { DEFAULT_PIPELINE } from "./pipeline.js";
import { CONSTANTS, PIPELINES, STAGES } from "./constants.js";

export { PIPELINES };   // the manifest's pipelines

export const DEFAULTS = Object.freeze({
  seed: 1, z: 6.0, t: 0.0, speed: DEFAULT_SPEED, near: CONSTANTS.DEFAULT_NEAR, far: CONSTANTS.DEFAULT_FAR,
  gx: 0.0, gy: 0.0,
  w: null, h: null,            // fixed framebuffer size (pixels); null: follow the window
  scale: null,                 // fixed render scale; null: adaptive (SPEC §8)
  paused: false,
  pipeline: DEFAULT_PIPELINE,  // raw | temporal
  ...Object.fromEntries(Object.keys(STAGES).map((stage) => [stage, true])),   // the stages (manifest "stages")
  fps: null,                   // a fixed clock: each drawn frame is 1/fps s later; null: the wall clock
  frames: null,                // with fps: stop after this many frames
});

export const SEED_LIMIT = CONSTANTS.SEED_LIMIT;   // seeds are 0..SEED_LIMIT-1, as in the CLI
export const SPEED_MAX = 1.25;               // the slider's top (SPEC §9)
export const MAX_SIZE = CONSTANTS.MAX_SIZE;       // pixels per side, as FrameState.validate
export { GAZE_LIMIT, SPEED_LIMIT, TIME_LIMIT, Z_LIMIT };    // flight.js's, from the manifest's constants
export const SCALE_RANGE = [SCALE_MIN, SCALE_MAX];   // SPEC §8

// The URL grammar, the same as bloom_passage/query.py's (the shared table
// tests/data/url-grammar.json holds both to it):
// - the query follows the first "?" up to "#"; "&"-separated key=value pairs, form-decoded
//   ("+" is a space: a plus sign is "%2B");
//   empty pairs skipped; a key given twice counts once, its last value;
// - a number is ASCII decimal [+-]?[0-9]+(.[0-9]+)?([eE][+-]?[0-9]+)?, finite: no whitespace,
//   "_", 0x/0b/0o prefixes, other scripts' digits, Infinity, NaN or empty values;
// - an integer is [+-]?[0-9]+; a switch is 1, true, 0, false or empty (on);
// - each value in its field's range; w and h go together (both or neither).
const NUMBER = /^[+-]?[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?$/;
const INTEGER = /^[+-]?[0-9]+$/;
const SWITCH = new Map([["1", true], ["true", true], ["", true], ["0", false], ["false", false]]);
const PAIRED = ["w", "h"];

function number(low, high = null, lowOpen = false) {
  return { pattern: NUMBER, low, high, lowOpen, noun: "a number" };
}
function integer(low, high = null) {
  return { pattern: INTEGER, low, high, lowOpen: false, noun: "an integer" };
}
const SWITCH_FIELD = { switch: true };

// Each key: its kind and range (bloom_passage/query.py FIELDS holds the same).
const FIELDS = {
  seed: integer(0, SEED_LIMIT - 1),
  z: number(-Z_LIMIT, Z_LIMIT),
  t: number(0, TIME_LIMIT),
  speed: number(0, SPEED_LIMIT),
  near: number(0),
  far: number(0, null, true),
  gx: number(-GAZE_LIMIT, GAZE_LIMIT),
  gy: number(-GAZE_LIMIT, GAZE_LIMIT),
  w: integer(1, MAX_SIZE),
  h: integer(1, MAX_SIZE),
  scale: number(SCALE_MIN, SCALE_MAX),
  paused: SWITCH_FIELD,
  pipeline: { choices: PIPELINES },
  ...Object.fromEntries(Object.keys(STAGES).map((stage) => [stage, SWITCH_FIELD])),
  fps: number(0, 1000, true),
  frames: integer(1),
};

// A text quoted as Python's repr() quotes it, so a refusal reads as the CLI's (query.py) does:
// single quotes unless the text holds one and no double quote; backslash escapes for the
// quote, the backslash, \t \n \r and characters Python does not print (controls, format
// characters, separators other than the space, unassigned and private-use code points).
const UNPRINTABLE = /[\p{Cc}\p{Cf}\p{Co}\p{Cn}\p{Cs}\p{Zl}\p{Zp}\p{Zs}]/u;
const ESCAPES = new Map([["\\", "\\\\"], ["\t", "\\t"], ["\n", "\\n"], ["\r", "\\r"]]);
export function quoted(text) {
  const quote = text.includes("'") && !text.includes('"') ? '"' : "'";
  let inner = "";
  for (const ch of text) {
    const code = ch.codePointAt(0);
    if (ESCAPES.has(ch)) inner += ESCAPES.get(ch);
    else if (ch === quote) inner += `\\${ch}`;
    else if (ch !== " " && UNPRINTABLE.test(ch)) {
      const [prefix, width] = code < 0x100 ? ["x", 2] : code < 0x10000 ? ["u", 4] : ["U", 8];
      inner += `\\${prefix}${code.toString(16).padStart(width, "0")}`;
    } else inner += ch;
  }
  return quote + inner + quote;
}

function rule(field) {
  if (field.switch) return "0 or 1 (or true, false; empty is on)";
  if (field.choices) return field.choices.join(" or ");
  if (field.high === null) return `${field.lowOpen ? ">" : ">="} ${field.low} (${field.noun})`;
  if (field.lowOpen) return `in (${field.low}, ${field.high}] (${field.noun})`;
  return `in ${field.low}..${field.high} (${field.noun})`;
}

// A field's value for a text, or undefined where the grammar or the range refuses it.
function read(field, text) {
  if (field.switch) return SWITCH.get(text);
  if (field.choices) return field.choices.includes(text) ? text : undefined;
  if (!field.pattern.test(text)) return undefined;
  const value = Number(text);
  if (!Number.isFinite(value) || value < field.low || (field.lowOpen && value === field.low)) return undefined;
  if (field.high !== null && value > field.high) return undefined;
  return value;
}

export function queryText(query) {
  let text = String(query ?? "");
  if (text.includes("?")) text = text.slice(text.indexOf("?") + 1);
  return text.split("#")[0];
}

// The grammar alone: { values: {key: value}, texts: {key: text}, problems: [{key, message}] },
// each message in the words of bloom_passage/query.py's (the CLI prints it after "--state ").
export function parseQuery(query) {
  const texts = new Map();
  for (const [key, text] of new URLSearchParams(queryText(query))) {
    texts.delete(key);                 // the last one counts, in its own place
    texts.set(key, text);
  }
  const values = {};
  const problems = [];
  for (const [key, text] of texts) {
    const field = Object.hasOwn(FIELDS, key) ? FIELDS[key] : null;
    const known = Object.keys(FIELDS).join(", ");
    if (key === "") {
      problems.push({ key, message: `a field without a name; give key=value pairs joined by &, the keys being ${known}` });
      continue;
    }
    if (!field) {
      problems.push({ key, message: `unknown state field ${quoted(key)} (known: ${known})` });
      continue;
    }
    const value = read(field, text);
    if (value === undefined) {
      problems.push({ key, message: `field ${key}: must be ${rule(field)}, got ${quoted(text)}` });
      continue;
    }
    values[key] = value;
  }
  const given = PAIRED.filter((key) => texts.has(key));
  if (given.length === 1) {
    delete values[given[0]];
    problems.push({ key: given[0], message: `fields ${PAIRED.join(" and ")}: go together (a fixed size is both or neither), got ${given[0]} alone` });
  }
  return { values, texts: Object.fromEntries(texts), problems };
}

// Parse a query string ("?seed=3&z=12.5" or a full URL). Unknown keys and bad values are
// reported in `problems` and leave the default in place: a mistyped link still opens.
export function parseState(query, defaults = DEFAULTS) {
  const { values, problems: found } = parseQuery(query);
  const state = { ...defaults, ...values };
  const problems = found.map((p) => p.message);
  if (found.some((p) => PAIRED.includes(p.key))) {    // a size is both or neither
    state.w = defaults.w;
    state.h = defaults.h;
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
  return { state, problems };
}

// What the page shows over the default view when it refused part of its address: a line
// saying so, then each problem (parseState's), the grammar's in the CLI's words.
export const REFUSED_HEADING = "Part of this address was refused; the default is shown in its place:";
export function refusalText(problems) {
  return problems.length ? [REFUSED_HEADING, ...problems].join("\n") : "";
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
  for (const stage of Object.keys(STAGES)) if (!state[stage]) params.set(stage, "0");
  if (state.fps !== null) params.set("fps", formatNumber(state.fps, 6));
  if (state.frames !== null) params.set("frames", String(state.frames));
  return params.toString();
}
