// node --test: the bench's statistics and overlay text (bench.js); the browser test runs it.
import { test } from "node:test";
import assert from "node:assert/strict";
import { BENCH_PIPELINES, benchText, quantile, summarize } from "../../web/bench.js";

test("median and 95th percentile are measured values (nearest rank)", () => {
  const samples = [5, 1, 4, 2, 3];
  assert.equal(quantile(samples, 0.5), 3);
  assert.equal(quantile(samples, 0.95), 5);
  const twenty = Array.from({ length: 20 }, (_, i) => i + 1);
  assert.equal(quantile(twenty, 0.95), 19);
  assert.equal(quantile(twenty, 0.5), 10);
  assert.throws(() => quantile([], 0.5), /no samples/);
  assert.deepEqual(samples, [5, 1, 4, 2, 3]);            // not sorted in place
  assert.deepEqual(summarize([2, 8]), { median: 2, p95: 8, frames: 2, samples: [2, 8] });
});

test("the overlay names each pipeline's figures", () => {
  assert.deepEqual(BENCH_PIPELINES, ["raw", "temporal"]);
  const text = benchText({ size: [160, 90], fps: 60, frames: 16, pipelines: {
    raw: summarize([10, 12]), temporal: { skipped: "no float render targets" } } });
  assert.equal(text, "bench 160×90, 16 frames on the 1/60 s clock\nraw: median 10.0 ms, p95 12.0 ms\n"
    + "temporal: not run (no float render targets)");
});
