// shader-loader.js: fetches the shader manifest and every file the page's pipelines name,
// from where `bloom-passage serve` puts them or from a checkout, and notes the dev server's
// live-reload stream. No GL and no DOM: `fetch` is injected, so `node --test` runs it.

import { passPrograms } from "./pipeline.js";
import { programFiles } from "./shader-assembly.js";

export const SHADER_BASES = ["shaders/", "../shaders/"];   // served by `bloom-passage serve`, or a checkout
export const LIVE_RELOAD_HEADER = "X-Bloom-Live-Reload";   // set by `bloom-passage serve`: the stream's path
export const PAGE_PIPELINES = ["raw", "temporal"];         // the page loads both: it switches between them

export class ShaderLoader {
  constructor({ fetch: get = (...args) => globalThis.fetch(...args), bases = SHADER_BASES } = {}) {
    this.fetch = get;
    this.bases = bases;
    this.base = null;                // the base that answered first, kept for reloads
    this.liveReloadPath = null;      // the dev server's event stream, when it announces one
  }

  async text(url) {
    const response = await this.fetch(url, { cache: "no-store" });
    if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
    return response.text();
  }

  async findBase() {
    let lastError = null;
    for (const base of this.bases) {
      try {
        const response = await this.fetch(`${base}manifest.json`, { cache: "no-store" });
        if (response.ok) {
          this.liveReloadPath = response.headers.get(LIVE_RELOAD_HEADER);
          this.base = base;
          return await response.json();
        }
        lastError = new Error(`${base}manifest.json: HTTP ${response.status}`);
      } catch (error) {
        lastError = error;
      }
    }
    throw lastError;
  }

  // { base, manifest, texts: {file name: text} } for every program of PAGE_PIPELINES.
  async load() {
    const manifest = this.base ? JSON.parse(await this.text(`${this.base}manifest.json`)) : await this.findBase();
    const programs = new Set();
    for (const name of PAGE_PIPELINES) for (const p of passPrograms(manifest, name)) programs.add(p.program);
    const names = new Set();
    for (const program of programs) {
      const spec = programFiles(manifest, program);     // the files each program is assembled from
      for (const file of [...spec.vertex, ...spec.fragment]) names.add(file);
    }
    const files = [...names];
    const bodies = await Promise.all(files.map((name) => this.text(`${this.base}${name}`)));
    return { base: this.base, manifest, texts: Object.fromEntries(files.map((name, i) => [name, bodies[i]])) };
  }
}
