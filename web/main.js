// main.js: the page's driver. Loads the shader manifest and files, assembles each pass's
// program with the header the headless renderer uses (shader-assembly.js), runs the chosen
// pipeline (pipeline.js: its targets and passes) at the render scale and upscales the result
// to the canvas. The camera is in the shader (u_camZ, u_gaze); this file owns the clock, the
// controls, the URL state and the failure paths.

import { assembleProgram, programFiles } from "./shader-assembly.js";
import { RenderScaleController, scaledSize } from "./render-scale.js";
import { formatState, parseState, SEED_LIMIT } from "./url-state.js";
import { Flight } from "./flight.js";
import { GpuPipeline, STILL_FRAMES, breaksHistory, passPrograms, stageDefines, supported, upsampleFactor } from "./pipeline.js";
import { attachRecorder } from "./recorder.js";

const STAGE_KEYS = { t: "temporal", a: "taa", m: "blur", p: "prefilter" };
const DPR_CAP = 2;                 // beyond 2x the march costs 4x more for little visible gain
const URL_WRITE_MS = 1000;         // while flying; discrete changes are written sooner
const URL_WRITE_SOON_MS = 200;
const SHADER_BASES = ["shaders/", "../shaders/"];   // served by `bloom-passage serve`, or a checkout
const LIVE_RELOAD_HEADER = "X-Bloom-Live-Reload";   // set by `bloom-passage serve`: the stream's path
const MIN_GAP = 0.1;               // metres kept between Near bloom and Far bud limit

const $ = (id) => document.getElementById(id);
const canvas = $("view");
const ui = {
  stats: $("stats"), panel: $("panel"), message: $("message"), shaderError: $("shader-error"),
  speed: $("speed"), near: $("near"), far: $("far"), newCavern: $("new-cavern"),
  speedValue: $("speed-value"), nearValue: $("near-value"), farValue: $("far-value"),
  stages: { temporal: $("stage-temporal"), taa: $("stage-taa"), blur: $("stage-blur"), prefilter: $("stage-prefilter") },
};

const parsed = parseState(location.search);
for (const problem of parsed.problems) console.warn(`Bloom Passage URL: ${problem}`);
const initial = parsed.state;

const flight = new Flight(initial);
const view = {
  seed: initial.seed, near: initial.near, far: initial.far,
  fixedSize: initial.w !== null ? [initial.w, initial.h] : null,
  fixedScale: initial.scale,
  pipeline: initial.pipeline,
  stages: { prefilter: initial.prefilter, taa: initial.taa, blur: initial.blur },
  fps: initial.fps,            // a fixed clock, or null for the wall clock
  frames: initial.frames,      // with fps: stop after this many frames
};
const scaleControl = initial.scale !== null
  ? new RenderScaleController({ scale: initial.scale, min: initial.scale, max: initial.scale })
  : new RenderScaleController();

// What tests and the console can read: status, frames drawn, the current state.
const page = {
  status: "loading",        // loading | running | no-webgl2 | context-lost | failed
  shaderError: null,        // text of the overlay, or null
  frames: 0,
  compiles: 0,
  renderer: null,
  framebuffer: [0, 0],
  pipeline: null,           // the pipeline drawing: "raw" or "temporal"
  fallback: null,           // why the temporal pipeline could not run, or null
  held: false,              // a fixed-clock run of `frames` frames has ended
  stillFrames: 0,           // frames accumulated since the image last moved
  state: () => currentState(),
  recording: {},            // the Record button's status (recorder.js)
};
window.bloomPassage = page;

let gl = null;
let gpu = null;                // GL objects; rebuilt after a context restore
let sources = null;            // { base, manifest, texts } last fetched
let lastGood = null;           // the assembled pipeline running: {name, manifest, programs}
let queued = null;             // assembled while the context was lost; tried on restore
let dirty = true;              // the image must be redrawn even if paused
let lastNow = null;
let measureNext = false;       // was the previous animation frame a drawn one?
let urlDue = 0;
let reloading = Promise.resolve();
let liveReloadPath = null;     // the dev server's event stream, when it announces one

function currentState() {
  return {
    seed: view.seed, z: flight.z, t: flight.t, speed: flight.speed,
    near: view.near, far: view.far, gx: flight.gx, gy: flight.gy,
    w: view.fixedSize ? view.fixedSize[0] : null, h: view.fixedSize ? view.fixedSize[1] : null,
    scale: view.fixedScale, paused: flight.paused,
    pipeline: view.pipeline, ...view.stages, fps: view.fps, frames: view.frames,
  };
}

function showMessage(text) {
  ui.message.textContent = text;
  ui.message.hidden = false;
}

function hideMessage() {
  ui.message.hidden = true;
}

function showShaderError(text) {
  page.shaderError = text;
  ui.shaderError.textContent = lastGood
    ? `${text}\n\n(the last working shader keeps running; fix the file and save)`
    : text;
  ui.shaderError.hidden = false;
  console.warn(`Bloom Passage shader error:\n${text}`);
}

function hideShaderError() {
  page.shaderError = null;
  ui.shaderError.hidden = true;
}

// ------------------------------------------------------------------ shaders

async function fetchText(url) {
  const response = await fetch(url, { cache: "no-store" });
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return response.text();
}

async function findShaderBase() {
  let lastError = null;
  for (const base of SHADER_BASES) {
    try {
      const response = await fetch(`${base}manifest.json`, { cache: "no-store" });
      if (response.ok) {
        liveReloadPath = response.headers.get(LIVE_RELOAD_HEADER);
        return { base, manifest: await response.json() };
      }
      lastError = new Error(`${base}manifest.json: HTTP ${response.status}`);
    } catch (error) {
      lastError = error;
    }
  }
  throw lastError;
}

async function loadSources() {
  const { base, manifest } = sources
    ? { base: sources.base, manifest: JSON.parse(await fetchText(`${sources.base}manifest.json`)) }
    : await findShaderBase();
  const programs = new Set();
  for (const name of ["raw", "temporal"]) for (const p of passPrograms(manifest, name)) programs.add(p.program);
  const names = new Set();
  for (const program of programs) {
    const spec = programFiles(manifest, program);     // groups ("@scene") expanded
    for (const file of [...spec.vertex, ...spec.fragment]) names.add(file);
  }
  const files = [...names];
  const bodies = await Promise.all(files.map((name) => fetchText(`${base}${name}`)));
  const texts = Object.fromEntries(files.map((name, i) => [name, bodies[i]]));
  return { base, manifest, texts };
}

class ShaderError extends Error {}

function compileStage(type, assembled, stage) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, assembled.text);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS) && !gl.isContextLost()) {
    const log = gl.getShaderInfoLog(shader) || "";
    gl.deleteShader(shader);
    throw new ShaderError(assembled.explain(log, stage));
  }
  return shader;
}

// Compile and link; throws ShaderError with file:line and an excerpt.
function buildProgram(assembled) {
  const vertex = compileStage(gl.VERTEX_SHADER, assembled.vertex, "vertex");
  let fragment;
  try {
    fragment = compileStage(gl.FRAGMENT_SHADER, assembled.fragment, "fragment");
  } catch (error) {
    gl.deleteShader(vertex);
    throw error;
  }
  const program = gl.createProgram();
  gl.attachShader(program, vertex);
  gl.attachShader(program, fragment);
  gl.linkProgram(program);
  gl.deleteShader(vertex);
  gl.deleteShader(fragment);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS) && !gl.isContextLost()) {
    const log = gl.getProgramInfoLog(program) || "";
    gl.deleteProgram(program);
    throw new ShaderError(`link: ${log.trim() || "failed"}`);
  }
  return program;
}

// The pipeline the view asks for, if the GPU can run it (float targets), else raw.
function pipelineName(manifest) {
  page.fallback = null;
  if (view.pipeline !== "temporal") return "raw";
  if (supported(gl, manifest, "temporal")) return "temporal";
  page.fallback = "no float render targets (EXT_color_buffer_float): raw pipeline";
  return "raw";
}

// Every pass's program of the pipeline, assembled with the stage switches as defines.
function assemblePipeline(manifest, texts) {
  const name = pipelineName(manifest);
  const programs = passPrograms(manifest, name, stageDefines(view.stages))
    .map((p) => ({ pass: p.pass, assembled: assembleProgram(manifest, texts, p.program, p.defines) }));
  const upsample = upsampleFactor(texts["settings.glsl"], stageDefines(view.stages));
  return { name, manifest, programs, upsample };
}

function installPipeline(assembled) {
  const built = {};
  try {
    for (const { pass, assembled: source } of assembled.programs) built[pass] = buildProgram(source);
  } catch (error) {
    for (const program of Object.values(built)) gl.deleteProgram(program);
    throw error;
  }
  if (gpu.pipeline) gpu.pipeline.dispose();
  gpu.pipeline = new GpuPipeline(gl, assembled.manifest, assembled.name, built, assembled.upsample);
  page.pipeline = assembled.name;
  lastGood = assembled;
  page.compiles += 1;
  if (page.status === "failed") page.status = "running";
  dirty = true;
  scaleControl.resetWindow();   // a compile stalls the frame; that is not frame time
  measureNext = false;
}

// Fetch, assemble and compile the shader files; on failure show the overlay and keep the
// program that was running (glslViewer's revert-to-previous).
function reloadShaders() {
  reloading = reloading.then(async () => {
    try {
      sources = await loadSources();
      rebuildPipeline();
    } catch (error) {
      if (error instanceof ShaderError) {
        showShaderError(error.message);
      } else {
        showShaderError(`could not load the shaders: ${error.message}`);
      }
    }
  });
  return reloading;
}

// Assemble and compile the pipeline for the current sources and switches; a failure shows
// the overlay while the last working pipeline keeps running.
function rebuildPipeline() {
  if (!sources) return;
  try {
    const assembled = assemblePipeline(sources.manifest, sources.texts);
    if (!gl || gl.isContextLost() || !gpu) {
      queued = assembled;
      return;
    }
    installPipeline(assembled);
    hideShaderError();
  } catch (error) {
    showShaderError(error instanceof ShaderError ? error.message : `could not build the pipeline: ${error.message}`);
  }
}

// ------------------------------------------------------------------ GL resources

function createGpu() {
  gpu = { pipeline: null };
}

// Drawing buffer follows the window, devicePixelRatio capped; returns true if it changed.
function resizeCanvas() {
  const ratio = Math.min(window.devicePixelRatio || 1, DPR_CAP);
  const width = Math.max(1, Math.round(canvas.clientWidth * ratio));
  const height = Math.max(1, Math.round(canvas.clientHeight * ratio));
  if (canvas.width === width && canvas.height === height) return false;
  canvas.width = width;
  canvas.height = height;
  return true;
}

function framebufferSize() {
  if (view.fixedSize) return view.fixedSize;
  return scaledSize(canvas.width, canvas.height, scaleControl.scale);
}

function draw() {
  const [width, height] = framebufferSize();
  const pipeline = gpu.pipeline;
  pipeline.resize(width, height);          // a new size (or render scale) starts a new history
  page.framebuffer = [width, height];
  const state = currentState();
  if (pipeline.previous && breaksHistory(pipeline.previous, state)) pipeline.reset();
  const display = pipeline.render(state);

  gl.bindFramebuffer(gl.READ_FRAMEBUFFER, display);
  gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, null);
  const same = width === canvas.width && height === canvas.height;
  gl.blitFramebuffer(0, 0, width, height, 0, 0, canvas.width, canvas.height,
    gl.COLOR_BUFFER_BIT, same ? gl.NEAREST : gl.LINEAR);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
}

// ------------------------------------------------------------------ loop

let lastTick = null;

// What the overlay says the image is made of.
function stagesText() {
  const on = [];
  if (page.pipeline === "temporal") {
    if (view.stages.taa) on.push("TAA");
    if (view.stages.blur) on.push("motion blur");
  }
  if (view.stages.prefilter) on.push("prefilter");
  const name = page.pipeline || view.pipeline;
  return `${name}${on.length ? ": " + on.join(" + ") : ""}${page.fallback ? ` (${page.fallback})` : ""}`;
}

function updateStats(tick = lastTick) {
  lastTick = tick;
  const [width, height] = framebufferSize();
  const scale = view.fixedSize ? "fixed" : `${Math.round(scaleControl.scale * 100)}%`;
  const timing = tick ? `${tick.fps.toFixed(1)} fps  ${tick.ms.toFixed(1)} ms` : "– fps";
  const clock = view.fps ? `  clock 1/${view.fps}` : "";
  ui.stats.textContent = `${timing}  scale ${scale} (${width}×${height})${flight.paused ? "  paused" : ""}`
    + `${page.held ? "  held" : ""}${clock}\n${stagesText()}`;
}

function writeUrl() {
  const query = formatState(currentState());
  if (location.search.slice(1) !== query) history.replaceState(null, "", `?${query}`);
}

function urlSoon() {
  urlDue = Math.min(urlDue || Infinity, performance.now() + URL_WRITE_SOON_MS);
}

function frame(now) {
  requestAnimationFrame(frame);
  const seconds = lastNow === null ? 0 : (now - lastNow) / 1000;
  lastNow = now;
  if (!gl || gl.isContextLost() || !gpu || !gpu.pipeline) return;
  if (resizeCanvas()) {
    scaleControl.resetCeiling();
    dirty = true;
  }
  if (view.frames !== null && page.frames >= view.frames) {
    page.held = true;              // a fixed-clock run of `frames` frames shows its last one
    return;
  }
  // On a fixed clock every drawn frame is 1/fps later (frame 0 is the start state).
  const moved = view.fps ? page.frames > 0 && flight.step(1 / view.fps) : flight.advance(seconds);
  if (moved) {
    dirty = true;
    page.stillFrames = 0;
  } else if (page.pipeline === "temporal" && view.stages.taa && page.stillFrames < STILL_FRAMES) {
    dirty = true;                  // held still: the history keeps converging, then rests
  }
  if (urlDue && now >= urlDue) {
    writeUrl();
    urlDue = flight.paused ? 0 : now + URL_WRITE_MS;
  }
  if (!dirty) {
    measureNext = false;       // paused and unchanged: the last image stays on the canvas
    return;
  }
  draw();
  dirty = false;
  page.frames += 1;
  page.stillFrames += 1;
  const tick = measureNext ? scaleControl.frame(seconds) : null;
  measureNext = true;
  if (tick) {
    if (tick.changed) dirty = true;
    updateStats(tick);
  } else if (page.frames === 1) {
    updateStats();
  }
}

// ------------------------------------------------------------------ controls

function syncControls() {
  ui.stages.temporal.checked = view.pipeline === "temporal";
  for (const stage of ["taa", "blur", "prefilter"]) ui.stages[stage].checked = view.stages[stage];
  ui.stages.taa.disabled = ui.stages.blur.disabled = view.pipeline !== "temporal";
  ui.speed.value = String(flight.speed);
  ui.near.value = String(view.near);
  ui.far.value = String(view.far);
  ui.speedValue.textContent = flight.speed.toFixed(2);
  ui.nearValue.textContent = view.near.toFixed(2);
  ui.farValue.textContent = view.far.toFixed(1);
}

function onSlider(event) {
  const value = Number(event.target.value);
  if (event.target === ui.speed) flight.speed = value;
  if (event.target === ui.near) view.near = Math.min(value, view.far - MIN_GAP);
  if (event.target === ui.far) view.far = Math.max(value, view.near + MIN_GAP);
  syncControls();
  dirty = true;
  urlSoon();
}

// A stage switched on or off: the pipeline is rebuilt (its programs take the switches as
// defines) and starts a new history.
function setStage(stage, on) {
  if (stage === "temporal") view.pipeline = on ? "temporal" : "raw";
  else view.stages[stage] = on;
  syncControls();
  rebuildPipeline();
  page.stillFrames = 0;
  dirty = true;
  updateStats();
  urlSoon();
}

function newCavern() {
  const random = new Uint32Array(1);
  do {
    crypto.getRandomValues(random);
  } while (random[0] % SEED_LIMIT === view.seed);
  view.seed = random[0] % SEED_LIMIT;
  dirty = true;
  urlSoon();
}

function togglePause() {
  flight.togglePause();
  updateStats();
  urlSoon();
}

function onKey(event) {
  if (event.ctrlKey || event.metaKey || event.altKey) return;
  if (event.code === "Space" || event.key === " ") {
    event.preventDefault();        // no page scroll, no click on a focused button
    if (!event.repeat) togglePause();
  } else if (event.key === "h" || event.key === "H") {
    ui.panel.hidden = !ui.panel.hidden;
  } else if ((event.key === "r" || event.key === "R") && !event.repeat) {
    recording.toggle();
  } else if (event.key.toLowerCase() in STAGE_KEYS && !event.repeat) {
    const stage = STAGE_KEYS[event.key.toLowerCase()];
    setStage(stage, stage === "temporal" ? view.pipeline !== "temporal" : !view.stages[stage]);
  }
}

let recording = null;

function installControls() {
  syncControls();
  recording = attachRecorder({
    canvas, button: $("record"), length: $("record-length"), indicator: $("recording"),
    query: () => formatState(currentState()),
    report: (status) => Object.assign(page.recording, status),
  });
  for (const slider of [ui.speed, ui.near, ui.far]) slider.addEventListener("input", onSlider);
  for (const [stage, box] of Object.entries(ui.stages)) {
    box.addEventListener("change", () => {
      setStage(stage, box.checked);
      box.blur();                  // Space must keep meaning pause
    });
  }
  ui.newCavern.addEventListener("click", () => {
    newCavern();
    ui.newCavern.blur();           // Space must keep meaning pause, not "press again"
  });
  window.addEventListener("keydown", onKey);
  window.addEventListener("keyup", (event) => {
    if (event.code === "Space") event.preventDefault();
  });

  // Drag moves only the look-ahead target (SPEC §9); pointer events cover mouse, pen, touch.
  let dragging = null;
  canvas.addEventListener("pointerdown", (event) => {
    if (dragging !== null || (event.pointerType === "mouse" && event.button !== 0)) return;
    dragging = { id: event.pointerId, x: event.clientX, y: event.clientY };
    canvas.setPointerCapture(event.pointerId);
    event.preventDefault();
  });
  canvas.addEventListener("pointermove", (event) => {
    if (!dragging || event.pointerId !== dragging.id) return;
    flight.drag(event.clientX - dragging.x, event.clientY - dragging.y, canvas.clientHeight);
    dragging.x = event.clientX;
    dragging.y = event.clientY;
    dirty = true;
  });
  const endDrag = (event) => {
    if (!dragging || event.pointerId !== dragging.id) return;
    dragging = null;
    urlSoon();
  };
  canvas.addEventListener("pointerup", endDrag);
  canvas.addEventListener("pointercancel", endDrag);
  canvas.addEventListener("dblclick", () => {
    flight.recentre();
    dirty = true;
    urlSoon();
  });

  document.addEventListener("visibilitychange", () => {
    scaleControl.resetWindow();    // time spent hidden is not frame time
    measureNext = false;
  });
}

// ------------------------------------------------------------------ context loss, live reload

function installContextHandlers() {
  canvas.addEventListener("webglcontextlost", (event) => {
    event.preventDefault();        // tell the browser we want the context back
    gpu = null;
    page.status = "context-lost";
    showMessage("The GPU context was lost. Waiting for the browser to restore it…");
  });
  canvas.addEventListener("webglcontextrestored", () => {
    createGpu();
    hideMessage();
    page.status = "running";
    for (const assembled of [queued, lastGood]) {
      if (!assembled) continue;
      try {
        installPipeline(assembled);      // a new context: new targets, a new history
        if (assembled === queued) hideShaderError();
        break;
      } catch (error) {
        showShaderError(error.message);
      }
    }
    queued = null;
    scaleControl.resetWindow();
    page.stillFrames = 0;          // a new history: a held view accumulates again
    dirty = true;
  });
}

function installLiveReload() {
  if (!liveReloadPath || !liveReloadPath.startsWith("/") || typeof EventSource === "undefined") return;
  const events = new EventSource(liveReloadPath);
  events.addEventListener("shaders", () => reloadShaders());
  events.addEventListener("page", () => {
    writeUrl();                    // the reloaded page starts where this one is
    location.reload();
  });
}

async function start() {
  installControls();
  gl = canvas.getContext("webgl2", {
    antialias: false,              // blitting into a multisampled canvas is not allowed
    depth: false, stencil: false, alpha: false, preserveDrawingBuffer: false,
    powerPreference: "high-performance",
  });
  if (!gl) {
    page.status = "no-webgl2";
    ui.stats.hidden = true;
    showMessage("Bloom Passage needs WebGL2, which this browser or device does not provide. "
      + "Try a current Firefox, Chrome, Edge or Safari, and check that hardware acceleration is on.");
    return;
  }
  page.renderer = gl.getParameter(gl.RENDERER);
  installContextHandlers();
  createGpu();
  resizeCanvas();
  await reloadShaders();
  if (!gpu.pipeline && !page.shaderError) showShaderError("the pipeline did not compile");
  page.status = gpu.pipeline ? "running" : "failed";
  updateStats();
  installLiveReload();
  urlSoon();
  requestAnimationFrame(frame);
}

start().catch((error) => {
  page.status = "failed";
  showMessage(`Bloom Passage could not start: ${error.message}`);
  console.error(error);
});
