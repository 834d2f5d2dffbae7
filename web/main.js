// main.js: the page's wiring. The shader files come from shader-loader.js; pipeline-host.js
// assembles and builds the pipeline on the GPU (programs.js, pipeline.js); what to draw and
// when is page-state.js's (no DOM); controls.js takes the inputs. This file joins them to the
// canvas: the frame loop, the upscale, the overlay, the URL, context loss and live reload.
// `?bench=1` hands the canvas to bench.js instead.

import { RenderScaleController, SCALE_MIN, scaledSize } from "./render-scale.js";
import { formatState, parseState, refusalText } from "./url-state.js";
import { breaksHistory } from "./pipeline.js";
import { attachRecorder } from "./recorder.js";
import { ShaderLoader } from "./shader-loader.js";
import { buildPrograms } from "./programs.js";
import { PageState, splitPageFlags } from "./page-state.js";
import { PipelineHost } from "./pipeline-host.js";
import { runBench } from "./bench.js";
import { attachControls, syncControls } from "./controls.js";

const DPR_CAP = 2;                 // beyond 2x the march costs 4x more for little visible gain
const URL_WRITE_MS = 1000;         // while flying; discrete changes are written sooner
const URL_WRITE_SOON_MS = 200;

const $ = (id) => document.getElementById(id);
const canvas = $("view");
const ui = {
  stats: $("stats"), panel: $("panel"), message: $("message"), shaderError: $("shader-error"), refused: $("url-error"),
  speed: $("speed"), near: $("near"), far: $("far"), newCavern: $("new-cavern"),
  speedValue: $("speed-value"), nearValue: $("near-value"), farValue: $("far-value"),
  stages: { temporal: $("stage-temporal"), taa: $("stage-taa"), blur: $("stage-blur"), prefilter: $("stage-prefilter") },
};

const { query, flags } = splitPageFlags(location.search);
const parsed = parseState(query);
for (const problem of parsed.problems) console.warn(`Bloom Passage URL: ${problem}`);
showRefused(parsed.problems);   // on screen before anything loads: the default view follows
const view = new PageState(parsed.state);
// The adaptive scale starts at its floor and climbs as frames come in, so the first frame
// costs the same whatever the window's size.
const scaleControl = parsed.state.scale !== null
  ? new RenderScaleController({ scale: parsed.state.scale, min: parsed.state.scale, max: parsed.state.scale })
  : new RenderScaleController({ scale: SCALE_MIN });
const loader = new ShaderLoader();

// What tests and the console can read: status, frames drawn, the current state.
const page = {
  status: "loading",        // loading | running | no-webgl2 | context-lost | failed
  shaderError: null,        // text of the overlay, or null
  refused: parsed.problems, // what the page refused in its address (shown at the top until clicked)
  get compiles() { return host.compiles; },          // pipelines built as the view asks (not the interim)
  renderer: null,
  framebuffer: [0, 0],      // the pixels marched: the render scale's share of the output
  output: [0, 0],           // the image resolved and shown (temporal upsampling), or scaled up
  get shown() { return host.shown; },                // [{pipeline, at}]: each put on screen, from which frame
  firstFrameMs: null,       // performance.now() when the first frame was drawn
  get frames() { return view.drawn; },                // frames of the pipeline the view asks for
  get interimFrames() { return view.interimDrawn; },  // frames drawn while it compiled
  get pipeline() { return view.running; },            // the pipeline drawing: "raw" or "temporal"
  get compiling() { return view.compiling; },         // the pipeline compiling meanwhile, or null
  get fallback() { return view.fallback; },           // why the temporal pipeline could not run
  get held() { return view.held; },                   // a fixed-clock run of `frames` has ended
  get stillFrames() { return view.stillFrames; },     // frames accumulated since the image moved
  state: () => view.state(),
  recording: {},            // the Record button's status (recorder.js)
  bench: null,              // ?bench=1: the figures (bench.js)
};
window.bloomPassage = page;

let gl = null;
const clock = { lastNow: null, measureNext: false, urlDue: 0, lastTick: null };
const host = new PipelineHost({
  view, loader,
  onInstalled: () => {
    if (page.status === "failed") page.status = "running";
    scaleControl.resetWindow();   // a compile stalls the frame; that is not frame time
    clock.measureNext = false;
    updateStats();
  },
  onError: (text) => {
    page.shaderError = text;
    ui.shaderError.textContent = host.lastGood || host.pipeline
      ? `${text}\n\n(the last working shader keeps running; fix the file and save)` : text;
    ui.shaderError.hidden = false;
    console.warn(`Bloom Passage shader error:\n${text}`);
  },
  onErrorCleared: () => {
    page.shaderError = null;
    ui.shaderError.hidden = true;
  },
});

// The address's refusals in the overlay's error style, naming each field and its range as
// the CLI does; a click puts them away.
function showRefused(problems) {
  ui.refused.textContent = refusalText(problems);
  ui.refused.hidden = problems.length === 0;
}
ui.refused.addEventListener("click", () => { ui.refused.hidden = true; });

function showMessage(text) {
  ui.message.textContent = text;
  ui.message.hidden = false;
}

// ------------------------------------------------------------------ drawing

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

// The image's size (the URL's w x h, or the drawing buffer) and the render scale (the URL's,
// or the adaptive one; a fixed size takes only the URL's).
function outputSize() {
  return view.fixedSize || [canvas.width, canvas.height];
}

function renderScale() {
  return view.fixedSize ? (view.fixedScale ?? 1) : scaleControl.scale;
}

// Below 100% the temporal pipeline scales down temporally: it marches the scale's share of
// the pixels and resolves at the output's size, and a scale change keeps its history. Raw
// (and the temporal pipeline without its accumulation) draws a smaller image, scaled up.
function upsamples(pipeline) {
  return pipeline?.name === "temporal" && view.stages.taa;
}

// The size the pipeline draws at (bench.js reports it).
function framebufferSize(pipeline = host.pipeline) {
  const [width, height] = outputSize();
  return upsamples(pipeline) ? [width, height] : scaledSize(width, height, renderScale());
}

// Draw the pipeline's next frame of `state` and blit it to the canvas (scaled up if smaller).
function draw(pipeline, state) {
  const [width, height] = framebufferSize(pipeline);
  if (upsamples(pipeline)) pipeline.setScale(renderScale());
  pipeline.resize(width, height);          // a new size starts a new history (a new scale does not)
  page.output = [width, height];
  page.framebuffer = upsamples(pipeline) ? pipeline.marchSize() : [width, height];
  if (pipeline.previous && breaksHistory(pipeline.previous, state)) pipeline.reset();
  gl.bindFramebuffer(gl.READ_FRAMEBUFFER, pipeline.render(state));
  gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, null);
  const same = width === canvas.width && height === canvas.height;
  gl.blitFramebuffer(0, 0, width, height, 0, 0, canvas.width, canvas.height,
    gl.COLOR_BUFFER_BIT, same ? gl.NEAREST : gl.LINEAR);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
}

function updateStats(tick = clock.lastTick) {
  clock.lastTick = tick;
  const [width, height] = outputSize();
  ui.stats.textContent = view.statsText(tick, {
    scale: renderScale(), marched: page.framebuffer[0] ? page.framebuffer : scaledSize(width, height, renderScale()),
    output: [width, height], upsampled: upsamples(host.pipeline),
  });
}

function writeUrl() {
  const text = formatState(view.state());
  if (location.search.slice(1) !== text) history.replaceState(null, "", `?${text}`);
}

function urlSoon() {
  clock.urlDue = Math.min(clock.urlDue || Infinity, performance.now() + URL_WRITE_SOON_MS);
}

function frame(now) {
  requestAnimationFrame(frame);
  const seconds = clock.lastNow === null ? 0 : (now - clock.lastNow) / 1000;
  clock.lastNow = now;
  if (!gl || gl.isContextLost() || !host.pipeline) return;
  host.poll();
  if (resizeCanvas()) {
    scaleControl.resetCeiling();
    view.invalidate();
  }
  const drawNow = view.frame(seconds);
  if (view.held) return;           // a fixed-clock run of `frames` frames shows its last one
  if (clock.urlDue && now >= clock.urlDue) {
    writeUrl();
    clock.urlDue = view.flight.paused ? 0 : now + URL_WRITE_MS;
  }
  if (!drawNow) {
    clock.measureNext = false;     // paused and unchanged: the last image stays on the canvas
    return;
  }
  draw(host.pipeline, view.state());
  view.frameDrawn();
  page.firstFrameMs ??= performance.now();
  const tick = clock.measureNext ? scaleControl.frame(seconds) : null;
  clock.measureNext = true;
  if (tick) {
    view.frameTimed();
    if (tick.changed) view.invalidate();
    updateStats(tick);
  } else if (view.drawn + view.interimDrawn === 1) {
    updateStats();
  }
}

// ------------------------------------------------------------------ controls

// A stage switched: the pipeline is rebuilt (its programs take the switches as defines).
function setStage(stage, on) {
  view.setStage(stage, on);
  syncControls(ui, view);
  host.rebuild();
  updateStats();
  urlSoon();
}

function installControls() {
  const recording = attachRecorder({
    canvas, button: $("record"), length: $("record-length"), indicator: $("recording"),
    query: () => formatState(view.state()),
    report: (status) => Object.assign(page.recording, status),
  });
  attachControls({
    canvas, ui, view, onStage: setStage, onRecord: () => recording.toggle(), onChange: urlSoon,
    onPause: () => {
      view.flight.togglePause();
      updateStats();
      urlSoon();
    },
    onVisibility: () => {
      scaleControl.resetWindow();    // time spent hidden is not frame time
      clock.measureNext = false;
    },
  });
}

// ------------------------------------------------------------------ context loss, live reload

function installContextHandlers() {
  canvas.addEventListener("webglcontextlost", (event) => {
    event.preventDefault();        // tell the browser we want the context back
    host.lost();
    page.status = "context-lost";
    showMessage("The GPU context was lost. Waiting for the browser to restore it…");
  });
  canvas.addEventListener("webglcontextrestored", () => {
    ui.message.hidden = true;
    page.status = "running";
    host.restored();
    scaleControl.resetWindow();
    view.invalidate({ history: true });   // a new history: a held view accumulates again
  });
}

function installLiveReload() {
  const path = loader.liveReloadPath;
  if (!path || !path.startsWith("/") || typeof EventSource === "undefined") return;
  const events = new EventSource(path);
  events.addEventListener("shaders", () => host.reload());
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
  host.gl = gl;
  page.renderer = gl.getParameter(gl.RENDERER);
  installContextHandlers();
  resizeCanvas();
  if (flags.bench) {
    host.sources = await loader.load();
    page.status = "running";
    page.bench = await runBench({ gl, view, assemble: (name) => host.assemble(name), buildPrograms, draw,
      framebufferSize, stats: ui.stats });
    return;
  }
  await host.reload({ interim: true });
  if (!host.pipeline && !page.shaderError) host.onError("the pipeline did not compile");
  page.status = host.pipeline ? "running" : "failed";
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
