// pipeline-host.js: which pipeline's programs are on the GPU. Assembles the pipeline the view
// asks for from the loaded shader files (shader-assembly.js), builds it (programs.js) and
// keeps the last one that built: a shader error leaves it running (glslViewer's
// revert-to-previous). At the page's start a slower pipeline compiles behind the interim one
// (page-state.js decides when), and a lost context is rebuilt on restore.

import { assembleProgram } from "./shader-assembly.js";
import { GpuPipeline, historyScaleFactor, passPrograms, stageDefines, supported, upsampleFactor } from "./pipeline.js";
import { ProgramBuild, ShaderError, buildPrograms } from "./programs.js";
import { INTERIM_PIPELINE } from "./page-state.js";

export class PipelineHost {
  // view: a PageState; loader: a ShaderLoader; onInstalled(name) after each install;
  // onError(text) / onErrorCleared() for the shader overlay.
  constructor({ view, loader, onInstalled = () => {}, onError = () => {}, onErrorCleared = () => {} }) {
    Object.assign(this, { view, loader, onInstalled, onError, onErrorCleared });
    this.gl = null;
    this.sources = null;       // { base, manifest, texts } last fetched
    this.pipeline = null;      // the GpuPipeline drawing
    this.pending = null;       // { assembled, build } compiling behind it
    this.lastGood = null;      // the last pipeline built as the view asked
    this.queued = null;        // assembled while the context was lost; built on restore
    this.compiles = 0;         // pipelines built as the view asked (not the interim one)
    this.shown = [];           // [{pipeline, at}]: each put on screen, from which frame
    this.reloading = Promise.resolve();
  }

  // Every pass's program of pipeline `name`, assembled with the stage switches as defines.
  assemble(name) {
    const { manifest, texts } = this.sources;
    const defines = stageDefines(this.view.stages);
    const programs = passPrograms(manifest, name, defines)
      .map((p) => ({ pass: p.pass, assembled: assembleProgram(manifest, texts, p.program, p.defines) }));
    // temporal upsampling: the march's targets are the output's over this; the history's,
    // the output's times historyScale (settings.glsl)
    const upsample = upsampleFactor(texts["settings.glsl"], defines);
    const historyScale = historyScaleFactor(texts["settings.glsl"], defines);
    return { name, manifest, programs, upsample, historyScale };
  }

  // Put built programs on screen; `compiling`: the pipeline this one stands in for.
  install(assembled, built, { compiling = null } = {}) {
    if (this.pipeline) this.pipeline.dispose();
    this.pipeline = new GpuPipeline(this.gl, assembled.manifest, assembled.name, built, assembled.upsample,
      assembled.historyScale);
    this.view.installed(assembled.name, { compiling });
    this.shown.push({ pipeline: assembled.name, at: this.view.drawn + this.view.interimDrawn + 1 });
    if (!compiling) {
      this.lastGood = assembled;
      this.compiles += 1;
    }
    this.onInstalled(assembled.name);
  }

  cancelPending() {
    if (this.pending?.build) this.pending.build.dispose();
    this.pending = null;
  }

  // Assemble and build the pipeline the view asks for. With `interim` (the page's start), a
  // slower one compiles behind INTERIM_PIPELINE, which draws at once (poll). A failure shows
  // the overlay while the last working pipeline keeps running.
  rebuild({ interim = false } = {}) {
    if (!this.sources) return;
    const gl = this.gl;
    try {
      this.cancelPending();
      const assembled = this.assemble(this.view.choosePipeline(supported(gl, this.sources.manifest, "temporal")));
      if (!gl || gl.isContextLost()) {
        this.queued = assembled;
        return;
      }
      if (interim && this.view.wantsInterim(assembled.name)) {
        const shown = this.assemble(INTERIM_PIPELINE);
        this.install(shown, buildPrograms(gl, shown.programs), { compiling: assembled.name });
        // With KHR_parallel_shader_compile it compiles now, off this thread; without, after the
        // first interim frames (INTERIM_LEAD), so they are on screen before the compile blocks.
        const build = gl.getExtension("KHR_parallel_shader_compile") ? new ProgramBuild(gl, assembled.programs) : null;
        this.pending = { assembled, build };
      } else {
        this.install(assembled, buildPrograms(gl, assembled.programs));
      }
      this.onErrorCleared();
    } catch (error) {
      this.onError(error instanceof ShaderError ? error.message : `could not build the pipeline: ${error.message}`);
    }
  }

  // Each animation frame while a pipeline compiles behind the one shown.
  poll() {
    const pending = this.pending;
    if (!pending) return;
    if (!pending.build) {
      if (this.view.compileDue()) pending.build = new ProgramBuild(this.gl, pending.assembled.programs);
      return;
    }
    if (pending.build.parallel && !pending.build.ready) return;
    this.pending = null;
    try {
      this.install(pending.assembled, pending.build.finish());
    } catch (error) {
      const view = this.view;
      view.installed(view.running);           // the interim stays on screen, said so by the overlay
      view.fallback = `${pending.assembled.name} did not compile: ${view.running} pipeline`;
      this.onError(error.message);
    }
  }

  // Fetch the shader files again and rebuild (live reload, the start).
  reload(options) {
    this.reloading = this.reloading.then(async () => {
      try {
        this.sources = await this.loader.load();
        this.rebuild(options);
      } catch (error) {
        this.onError(`could not load the shaders: ${error.message}`);
      }
    });
    return this.reloading;
  }

  // The context died, and its objects with it.
  lost() {
    this.pipeline = null;
  }

  // A new context: the first of what was queued, compiling or last built that builds.
  restored() {
    const waiting = this.pending?.assembled;
    this.pending = null;                       // its programs died with the old context
    for (const assembled of [this.queued, waiting, this.lastGood]) {
      if (!assembled) continue;
      try {
        this.install(assembled, buildPrograms(this.gl, assembled.programs));   // new targets, a new history
        if (assembled === this.queued) this.onErrorCleared();
        break;
      } catch (error) {
        this.onError(error.message);
      }
    }
    this.queued = null;
  }
}
