// main.js: the page. Loads the shader manifest and files, assembles them with the header the
// headless renderer uses (shader-assembly.js), draws the render program into a render-scale
// framebuffer and upscales it to the canvas. The camera is in the shader (u_camZ, u_gaze);
// this file owns the clock, the controls, the URL state and the failure paths.

import { assembleProgram } from "./shader-assembly.js";
import { RenderScaleController, scaledSize } from "./render-scale.js";
import { formatState, parseState, SEED_LIMIT } from "./url-state.js";
import { Flight } from "./flight.js";
import { attachRecorder } from "./recorder.js";

const PROGRAM = "render";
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
};

const parsed = parseState(location.search);
for (const problem of parsed.problems) console.warn(`Bloom Passage URL: ${problem}`);
const initial = parsed.state;

const flight = new Flight(initial);
const view = {
  seed: initial.seed, near: initial.near, far: initial.far,
  fixedSize: initial.w !== null ? [initial.w, initial.h] : null,
  fixedScale: initial.scale,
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
  state: () => currentState(),
  recording: {},            // the Record button's status (recorder.js)
};
window.bloomPassage = page;

let gl = null;
let gpu = null;                // GL objects; rebuilt after a context restore
let sources = null;            // { base, manifest, texts } last fetched
let lastGood = null;           // assembled {vertex, fragment} of the running program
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
  const spec = manifest.programs[PROGRAM];
  if (!spec) throw new Error(`manifest.json has no program '${PROGRAM}'`);
  const names = [...new Set([...spec.vertex, ...spec.fragment])];
  const bodies = await Promise.all(names.map((name) => fetchText(`${base}${name}`)));
  const texts = Object.fromEntries(names.map((name, i) => [name, bodies[i]]));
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
  const names = ["u_resolution", "u_camZ", "u_gaze", "u_time", "u_seed", "u_near", "u_far"];
  const uniforms = Object.fromEntries(names.map((name) => [name, gl.getUniformLocation(program, name)]));
  return { program, uniforms };
}

function installProgram(assembled) {
  const built = buildProgram(assembled);
  if (gpu.program) gl.deleteProgram(gpu.program.program);
  gpu.program = built;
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
      const assembled = assembleProgram(sources.manifest, sources.texts, PROGRAM);
      if (!gl || gl.isContextLost() || !gpu) {
        queued = assembled;
        return;
      }
      installProgram(assembled);
      hideShaderError();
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

// ------------------------------------------------------------------ GL resources

function createGpu() {
  gpu = { program: null, vao: gl.createVertexArray(), fbo: null, color: null, size: [0, 0] };
}

function ensureTarget(width, height) {
  if (gpu.fbo && gpu.size[0] === width && gpu.size[1] === height) return;
  if (gpu.fbo) {
    gl.deleteFramebuffer(gpu.fbo);
    gl.deleteRenderbuffer(gpu.color);
  }
  gpu.color = gl.createRenderbuffer();
  gl.bindRenderbuffer(gl.RENDERBUFFER, gpu.color);
  gl.renderbufferStorage(gl.RENDERBUFFER, gl.RGBA8, width, height);
  gpu.fbo = gl.createFramebuffer();
  gl.bindFramebuffer(gl.FRAMEBUFFER, gpu.fbo);
  gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.RENDERBUFFER, gpu.color);
  gpu.size = [width, height];
  page.framebuffer = [width, height];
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
  ensureTarget(width, height);
  const { program, uniforms } = gpu.program;
  gl.bindFramebuffer(gl.FRAMEBUFFER, gpu.fbo);
  gl.viewport(0, 0, width, height);
  gl.useProgram(program);
  gl.uniform2f(uniforms.u_resolution, width, height);
  gl.uniform1f(uniforms.u_camZ, flight.z);
  gl.uniform2f(uniforms.u_gaze, flight.gx, flight.gy);
  gl.uniform1f(uniforms.u_time, flight.t);
  gl.uniform1i(uniforms.u_seed, view.seed);
  gl.uniform1f(uniforms.u_near, view.near);
  gl.uniform1f(uniforms.u_far, view.far);
  gl.bindVertexArray(gpu.vao);
  gl.drawArrays(gl.TRIANGLES, 0, 3);       // one full-screen triangle from gl_VertexID
  gl.bindVertexArray(null);

  gl.bindFramebuffer(gl.READ_FRAMEBUFFER, gpu.fbo);
  gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, null);
  const same = width === canvas.width && height === canvas.height;
  gl.blitFramebuffer(0, 0, width, height, 0, 0, canvas.width, canvas.height,
    gl.COLOR_BUFFER_BIT, same ? gl.NEAREST : gl.LINEAR);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
}

// ------------------------------------------------------------------ loop

let lastTick = null;

function updateStats(tick = lastTick) {
  lastTick = tick;
  const [width, height] = framebufferSize();
  const scale = view.fixedSize ? "fixed" : `${Math.round(scaleControl.scale * 100)}%`;
  const timing = tick ? `${tick.fps.toFixed(1)} fps  ${tick.ms.toFixed(1)} ms` : "– fps";
  ui.stats.textContent = `${timing}  scale ${scale} (${width}×${height})${flight.paused ? "  paused" : ""}`;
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
  if (flight.advance(seconds)) dirty = true;
  if (urlDue && now >= urlDue) {
    writeUrl();
    urlDue = flight.paused ? 0 : now + URL_WRITE_MS;
  }
  if (!gl || gl.isContextLost() || !gpu || !gpu.program) return;
  if (resizeCanvas()) {
    scaleControl.resetCeiling();
    dirty = true;
  }
  if (!dirty) {
    measureNext = false;       // paused and unchanged: the last image stays on the canvas
    return;
  }
  draw();
  dirty = false;
  page.frames += 1;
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
        installProgram(assembled);
        if (assembled === queued) hideShaderError();
        break;
      } catch (error) {
        showShaderError(error.message);
      }
    }
    queued = null;
    scaleControl.resetWindow();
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
  if (!gpu.program && !page.shaderError) showShaderError("the render program did not compile");
  page.status = gpu.program ? "running" : "failed";
  installLiveReload();
  urlSoon();
  requestAnimationFrame(frame);
}

start().catch((error) => {
  page.status = "failed";
  showMessage(`Bloom Passage could not start: ${error.message}`);
  console.error(error);
});
