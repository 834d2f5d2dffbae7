// pipeline.js: the manifest's pipelines run in WebGL2, pass for pass as
// bloom_passage/pipeline.py runs them headlessly: the same programs, targets, inputs and
// uniforms, so the page's frame k on a fixed clock is the CLI's frame k.
// A pipeline (manifest "pipelines") names its targets (format; "history": last frame's copy
// kept too, read as NAME:previous) and its passes in order. The last pass writes "display".
// The pure parts (frame uniforms, program list, when to reset) need no GL: node --test runs them.

import { CONSTANTS, DEFAULT_PIPELINE, STAGES } from "./constants.js";

export { DEFAULT_PIPELINE };   // the manifest's default_pipeline
export const DEFAULT_SHUTTER_ANGLE = CONSTANTS.SHUTTER_ANGLE;   // degrees (the manifest's constants)

export const STILL_FRAMES = CONSTANTS.STILL_FRAMES;   // a held camera accumulates this many frames, then rests
// Stages the page can switch, and the define each sets (the manifest's "stages").
export { STAGES };
// A camera that moves more than this between two drawn frames has jumped: the history goes.
export const JUMP_METRES = 1.0;

// The uniforms every pass of a frame gets (Pipeline.frame_uniforms in Python). marchStep:
// output pixels per march pixel (temporal upsampling over the render scale), this frame's and
// the previous frame's.
export function frameUniforms(state, previous, frameIndex, width, height, shutterAngle = DEFAULT_SHUTTER_ANGLE,
  marchStep = 1, prevMarchStep = marchStep) {
  const prev = previous || state;
  const held = prev.z === state.z && prev.t === state.t && prev.gx === state.gx && prev.gy === state.gy;
  return {
    u_resolution: [width, height], u_camZ: state.z, u_gaze: [state.gx, state.gy], u_time: state.t,
    u_seed: state.seed, u_near: state.near, u_far: state.far,
    u_frameIndex: frameIndex, u_prevCamZ: prev.z, u_prevGaze: [prev.gx, prev.gy], u_prevTime: prev.t,
    u_historyValid: previous ? 1 : 0, u_held: held ? 1 : 0, u_shutter: shutterAngle / 360,
    u_marchStep: marchStep, u_prevMarchStep: previous ? prevMarchStep : marchStep,
  };
}

// Does going from `previous` to `state` break the history (a new cavern, other bloom
// distances, a jump along the path)? Size and render-scale changes reallocate it anyway.
export function breaksHistory(previous, state) {
  if (!previous) return true;
  return previous.seed !== state.seed || previous.near !== state.near || previous.far !== state.far
    || Math.abs(previous.z - state.z) > JUMP_METRES;
}

// The defines the stage switches give every program of a pipeline.
export function stageDefines(stages) {
  const defines = {};
  for (const [stage, name] of Object.entries(STAGES)) defines[name] = stages[stage] ? 1 : 0;
  return defines;
}

// Temporal upsampling and the history's size: BP_TAA_UPSAMPLE (the march's targets, "size":
// "march" in the manifest, are the output's over it and the render scale, rounded up) and
// BP_TAA_HISTORY_SCALE (the history's, "size": "history", the output's times it) of
// settings.glsl or the defines; 1 without the accumulation (temporal.glsl UPSAMPLE,
// HISTORY_SCALE), as bloom_passage/pipeline.py reads them.
function taaFactor(name, settingsText, defines) {
  const taa = "BP_TAA" in defines ? Number(defines.BP_TAA) : 1;
  if (!taa) return 1;
  if (name in defines) return Number(defines[name]);
  const match = settingsText.match(new RegExp(`^#define\\s+${name}\\s+(\\d+)`, "m"));
  return match ? Number(match[1]) : 1;
}

export function upsampleFactor(settingsText = "", defines = {}) {
  return taaFactor("BP_TAA_UPSAMPLE", settingsText, defines);
}

export function historyScaleFactor(settingsText = "", defines = {}) {
  return taaFactor("BP_TAA_HISTORY_SCALE", settingsText, defines);
}

// A target's size for an output of width x height; marchStep: output pixels per march pixel
// (pipeline.py march_size: the same sums, so both draw the same grid).
export function targetSize(target, width, height, marchStep = 1, historyScale = 1) {
  if (target.size === "march") {
    return [Math.max(1, Math.ceil(width / marchStep - 1e-9)), Math.max(1, Math.ceil(height / marchStep - 1e-9))];
  }
  if (target.size === "history") return [width * historyScale, height * historyScale];
  return [width, height];
}

export function passPrograms(manifest, name, defines = {}) {
  const spec = (manifest.pipelines || {})[name];
  if (!spec || !Array.isArray(spec.passes)) throw new Error(`no pipeline '${name}' in manifest.json`);
  return spec.passes.map((p) => ({ pass: p.name, program: p.program, defines: { ...defines, ...(p.defines || {}) } }));
}

const FORMATS = {
  rgba8: (gl) => ({ internal: gl.RGBA8, format: gl.RGBA, type: gl.UNSIGNED_BYTE }),
  rgba16f: (gl) => ({ internal: gl.RGBA16F, format: gl.RGBA, type: gl.HALF_FLOAT }),
};

// Whether the GPU can run a pipeline: float targets need EXT_color_buffer_float.
export function supported(gl, manifest, name) {
  const spec = manifest.pipelines[name];
  const needsFloat = Object.values(spec.targets).some((t) => t.format !== "rgba8");
  return !needsFloat || gl.getExtension("EXT_color_buffer_float") !== null;
}

function uniformSetters(gl, program) {
  const setters = {};
  const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < count; i++) {
    const info = gl.getActiveUniform(program, i);
    const location = gl.getUniformLocation(program, info.name);
    if (info.type === gl.FLOAT) setters[info.name] = (v) => gl.uniform1f(location, v);
    else if (info.type === gl.FLOAT_VEC2) setters[info.name] = (v) => gl.uniform2f(location, v[0], v[1]);
    else setters[info.name] = (v) => gl.uniform1i(location, v);   // int, bool, sampler
  }
  return setters;
}

export class GpuPipeline {
  // programs: {passName: WebGLProgram}, compiled from passPrograms(manifest, name, defines).
  constructor(gl, manifest, name, programs, upsample = 1, historyScale = 1) {
    // getExtension enables float targets on this context (a restored context starts without).
    if (!supported(gl, manifest, name)) {
      throw new Error(`the ${name} pipeline needs float render targets (EXT_color_buffer_float)`);
    }
    this.gl = gl;
    this.name = name;
    this.spec = manifest.pipelines[name];
    this.upsample = upsample;
    this.historyScale = historyScale;
    this.scale = 1;                    // the render scale: the march's grid over the output's
    this.sizes = new Map();            // texture -> [width, height]
    this.passes = this.spec.passes.map((p) => ({
      name: p.name, program: programs[p.name], setters: uniformSetters(gl, programs[p.name]),
      inputs: Object.entries(p.inputs || {}), outputs: p.outputs,
    }));
    this.vao = gl.createVertexArray();
    this.size = [0, 0];
    this.textures = {};
    this.framebuffers = new Map();
    this.reset();
  }

  reset() {
    this.frameIndex = 0;
    this.previous = null;
    this.previousStep = null;
  }

  // Output pixels per march pixel (the shaders' u_marchStep).
  get marchStep() {
    return this.upsample / this.scale;
  }

  // The march's size for this output and render scale.
  marchSize() {
    return targetSize({ size: "march" }, this.size[0], this.size[1], this.marchStep);
  }

  // A new render scale: the march's targets follow at the next frame; the history is kept.
  setScale(scale) {
    this.scale = scale;
  }

  createTarget(target) {
    const gl = this.gl;
    const { internal, format, type } = FORMATS[target.format](gl);
    const filter = target.filter === "linear" ? gl.LINEAR : gl.NEAREST;
    const texture = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, texture);
    const [w, h] = targetSize(target, this.size[0], this.size[1], this.marchStep, this.historyScale);
    gl.texImage2D(gl.TEXTURE_2D, 0, internal, w, h, 0, format, type, null);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, filter);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, filter);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    gl.bindTexture(gl.TEXTURE_2D, null);
    this.sizes.set(texture, [w, h]);
    return texture;
  }

  dropFramebuffers() {
    for (const fbo of this.framebuffers.keys()) this.gl.deleteFramebuffer(fbo);
    this.framebuffers = new Map();
  }

  // After a render scale change: this frame's copy of each march target at the new size; a
  // previous copy keeps the size it was drawn at (the resolve reads its own size).
  fitMarchTargets() {
    for (const [name, target] of Object.entries(this.spec.targets)) {
      const copies = this.textures[name];
      const wanted = targetSize(target, this.size[0], this.size[1], this.marchStep, this.historyScale);
      const [w, h] = this.sizes.get(copies[0]);
      if (w === wanted[0] && h === wanted[1]) continue;
      this.gl.deleteTexture(copies[0]);
      this.sizes.delete(copies[0]);
      copies[0] = this.createTarget(target);
      this.dropFramebuffers();
    }
  }

  release() {
    const gl = this.gl;
    for (const copies of Object.values(this.textures)) for (const t of copies) gl.deleteTexture(t);
    this.dropFramebuffers();
    this.textures = {};
    this.sizes = new Map();
  }

  dispose() {
    this.release();
    this.gl.deleteVertexArray(this.vao);
    for (const p of this.passes) this.gl.deleteProgram(p.program);
  }

  // A new output size: new targets, a new history. (A new render scale keeps the history:
  // setScale.)
  resize(width, height) {
    if (this.size[0] === width && this.size[1] === height) return;
    this.release();
    this.size = [width, height];
    for (const [name, target] of Object.entries(this.spec.targets)) {
      this.textures[name] = Array.from({ length: target.history ? 2 : 1 }, () => this.createTarget(target));
    }
    this.reset();
  }

  texture(ref) {
    const [name, which] = ref.split(":");
    const copies = this.textures[name];
    return which === "previous" ? copies[1] : copies[0];
  }

  framebuffer(outputs) {
    const textures = outputs.map((o) => this.texture(o));
    for (const [fbo, attached] of this.framebuffers) {
      if (attached.length === textures.length && attached.every((t, i) => t === textures[i])) return fbo;
    }
    const gl = this.gl;
    const fbo = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    textures.forEach((t, i) => gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0 + i, gl.TEXTURE_2D, t, 0));
    gl.drawBuffers(textures.map((_, i) => gl.COLOR_ATTACHMENT0 + i));
    this.framebuffers.set(fbo, textures);
    return fbo;
  }

  // Draw the next frame of `state` (url-state fields); the previous call's state is the
  // previous frame. Leaves the display target's framebuffer to blit from.
  render(state, shutterAngle = DEFAULT_SHUTTER_ANGLE) {
    const gl = this.gl;
    const [width, height] = this.size;
    this.fitMarchTargets();
    const uniforms = frameUniforms(state, this.previous, this.frameIndex, width, height, shutterAngle,
      this.marchStep, this.previousStep ?? this.marchStep);
    gl.bindVertexArray(this.vao);
    for (const pass of this.passes) {
      gl.viewport(0, 0, ...this.sizes.get(this.texture(pass.outputs[0])));
      gl.bindFramebuffer(gl.FRAMEBUFFER, this.framebuffer(pass.outputs));
      gl.useProgram(pass.program);
      pass.inputs.forEach(([uniform, ref], unit) => {
        gl.activeTexture(gl.TEXTURE0 + unit);
        gl.bindTexture(gl.TEXTURE_2D, this.texture(ref));
        uniforms[uniform] = unit;
      });
      for (const [name, set] of Object.entries(pass.setters)) if (name in uniforms) set(uniforms[name]);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
      pass.inputs.forEach((_, unit) => {
        gl.activeTexture(gl.TEXTURE0 + unit);
        gl.bindTexture(gl.TEXTURE_2D, null);
      });
    }
    gl.bindVertexArray(null);
    const display = this.framebuffer(["display"]);
    for (const copies of Object.values(this.textures)) if (copies.length === 2) copies.reverse();
    this.previous = { ...state };
    this.previousStep = this.marchStep;
    this.frameIndex += 1;
    return display;
  }
}
