// bench.js: `?bench=1`. Flies a fixed path (the URL's start state, stepped on the 1/60 s
// clock) through each pipeline at the page's current size and reports milliseconds per frame,
// median and 95th percentile, on the overlay, on the console and as bloomPassage.bench. Each
// frame is timed from its first GL call to a one-pixel read of the canvas, which waits until
// the GPU has finished it. The statistics are pure: `node --test` runs them.

import { Flight } from "./flight.js";
import { GpuPipeline, supported } from "./pipeline.js";

export const BENCH_PIPELINES = ["raw", "temporal"];
export const BENCH_FPS = 60;          // the fixed clock: frame k is k/60 s after the start
export const BENCH_WARMUP = 2;        // untimed frames first (the driver finishes compiling)
export const BENCH_FRAMES = 16;       // timed frames per pipeline

// The q-quantile (0..1) of `samples`, nearest rank: a value that was measured.
export function quantile(samples, q) {
  if (!samples.length) throw new Error("no samples");
  const sorted = [...samples].sort((a, b) => a - b);
  const rank = Math.min(sorted.length, Math.max(1, Math.ceil(q * sorted.length)));
  return sorted[rank - 1];
}

export function summarize(samples) {
  return { median: quantile(samples, 0.5), p95: quantile(samples, 0.95), frames: samples.length, samples };
}

// The overlay's lines for a (partial) result.
export function benchText(result) {
  const [width, height] = result.size;
  const lines = [`bench ${width}×${height}, ${result.frames} frames on the 1/${result.fps} s clock`];
  for (const name of BENCH_PIPELINES) {
    const figures = result.pipelines[name];
    if (!figures) lines.push(`${name}: …`);
    else if (figures.skipped) lines.push(`${name}: not run (${figures.skipped})`);
    else lines.push(`${name}: median ${figures.median.toFixed(1)} ms, p95 ${figures.p95.toFixed(1)} ms`);
  }
  return lines.join("\n");
}

const nextFrame = () => new Promise((resolve) => requestAnimationFrame(resolve));

// main.js's pieces: `assemble(name)`, `buildPrograms(gl, programs)`, `draw(pipeline, state)`,
// `framebufferSize()`, the page state `view` (its URL start state) and the overlay `stats`.
export async function runBench({ gl, view, assemble, buildPrograms, draw, framebufferSize, stats,
  now = () => performance.now() }) {
  const result = { size: framebufferSize(), fps: BENCH_FPS, frames: BENCH_FRAMES, warmup: BENCH_WARMUP,
    pipelines: {}, done: false };
  const show = () => { stats.textContent = benchText(result); };
  show();
  const pixel = new Uint8Array(4);
  for (const name of BENCH_PIPELINES) {
    const assembled = assemble(name);
    if (!supported(gl, assembled.manifest, name)) {
      result.pipelines[name] = { skipped: "no float render targets (EXT_color_buffer_float)" };
      continue;
    }
    const pipeline = new GpuPipeline(gl, assembled.manifest, name, buildPrograms(gl, assembled.programs),
                                     assembled.upsample);
    const flight = new Flight({ ...view.state(), paused: false });
    const samples = [];
    for (let k = 0; k < BENCH_WARMUP + BENCH_FRAMES; k++) {
      await nextFrame();
      const begun = now();
      draw(pipeline, { ...view.state(), z: flight.z, t: flight.t, gx: flight.gx, gy: flight.gy });
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      if (k >= BENCH_WARMUP) samples.push(now() - begun);
      flight.step(1 / BENCH_FPS);
    }
    pipeline.dispose();
    result.pipelines[name] = summarize(samples);
    show();
  }
  result.done = true;
  console.log(`Bloom Passage ${benchText(result)}`);
  return result;
}
