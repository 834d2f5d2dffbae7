// constants.js: the numbers the page shares with the shaders and bloom_passage, read from
// their one home, the "constants" block of shaders/manifest.json (bloom_passage/manifest.py
// reads the same block; the shaders get those with a glsl type as CONST_NAME defines).
// The module is imported once, before the page starts: `bloom-passage serve` puts shaders/
// at /shaders/, a checkout keeps them beside web/, and "../shaders/" names both.

import manifest from "../shaders/manifest.json" with { type: "json" };

// name -> value, e.g. CONSTANTS.DEFAULT_SPEED.
export const CONSTANTS = Object.freeze(Object.fromEntries(
  Object.entries(manifest.constants).filter(([name]) => name !== "comment").map(([name, spec]) => [name, spec.value]),
));

export function constant(name) {
  if (!(name in CONSTANTS)) throw new Error(`shaders/manifest.json: no constant '${name}' (in constants)`);
  return CONSTANTS[name];
}

// The manifest's pipelines, in its order ("raw", "temporal"), and the one the page shows unless
// told otherwise (the first where the manifest names none, as bloom_passage/manifest.py reads it).
export const PIPELINES = Object.freeze(Object.keys(manifest.pipelines).filter((name) => name !== "comment"));
export const DEFAULT_PIPELINE = manifest.default_pipeline || PIPELINES[0];

// The stages the page switches (H panel, URL) and the settings.glsl switch each sets.
export const STAGES = Object.freeze(Object.fromEntries(
  Object.entries(manifest.stages).filter(([name]) => name !== "comment"),
));
