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

// The uniforms every pass of a frame gets (Pipeline.frame_uniforms in Python).
export function frameUniforms(state, previous, frameIndex, width, height, shutterAngle = DEFAULT_SHUTTER_ANGLE) {
  const prev = previous || state;
  const held = prev.z === state.z && prev.t === state.t && prev.gx === state.gx && prev.gy === state.gy;
  return {
    u_resolution: [width, height], u_camZ: state.z, u_gaze: [state.gx, state.gy], u_time: state.t,
    u_seed: state.seed, u_near: state.near, u_far: state.far,
    u_frameIndex: frameIndex, u_prevCamZ: prev.z, u_prevGaze: [prev.gx, prev.gy], u_prevTime: prev.t,
    u_historyValid: previous ? 1 : 0, u_held: held ? 1 : 0, u_shutter: shutterAngle / 360,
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

// The programs a pipeline needs, each with its defines: [{pass, program, defines}].
// Temporal upsampling: the march's targets ("size": "march" in the manifest) are the output's
// over this factor, rounded up: BP_TAA_UPSAMPLE of settings.glsl or the defines, and 1 without
// the accumulation (temporal.glsl UPSAMPLE), as bloom_passage/pipeline.py reads it.
export function upsampleFactor(settingsText = "", defines = {}) {
  const taa = "BP_TAA" in defines ? Number(defines.BP_TAA) : 1;
  if (!taa) return 1;
  if ("BP_TAA_UPSAMPLE" in defines) return Number(defines.BP_TAA_UPSAMPLE);
  const match = settingsText.match(/^#define\s+BP_TAA_UPSAMPLE\s+(\d+)/m);
  return match ? Number(match[1]) : 1;
}

// A target's size for an output of width x height.
export function targetSize(target, width, height, upsample = 1) {
  if (target.size === "march") return [Math.ceil(width / upsample), Math.ceil(height / upsample)];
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
  constructor(gl, manifest, name, programs, upsample = 1) {
    // getExtension enables float targets on this context (a restored context starts without).
    if (!supported(gl, manifest, name)) {
      throw new Error(`the ${name} pipeline needs float render targets (EXT_color_buffer_float)`);
    }
    this.gl = gl;
    this.name = name;
    this.spec = manifest.pipelines[name];
    this.upsample = upsample;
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
  }

  release() {
    const gl = this.gl;
    for (const copies of Object.values(this.textures)) for (const t of copies) gl.deleteTexture(t);
    for (const fbo of this.framebuffers.keys()) gl.deleteFramebuffer(fbo);
    this.textures = {};
    this.framebuffers = new Map();
  }

  dispose() {
    this.release();
    this.gl.deleteVertexArray(this.vao);
    for (const p of this.passes) this.gl.deleteProgram(p.program);
  }

  resize(width, height) {
    if (this.size[0] === width && this.size[1] === height) return;
    const gl = this.gl;
    this.release();
    for (const [name, target] of Object.entries(this.spec.targets)) {
      const { internal, format, type } = FORMATS[target.format](gl);
      const filter = target.filter === "linear" ? gl.LINEAR : gl.NEAREST;
      const copies = [];
      for (let i = 0; i < (target.history ? 2 : 1); i++) {
        const texture = gl.createTexture();
        gl.bindTexture(gl.TEXTURE_2D, texture);
        const [w, h] = targetSize(target, width, height, this.upsample);
        gl.texImage2D(gl.TEXTURE_2D, 0, internal, w, h, 0, format, type, null);
        gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, filter);
        gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, filter);
        gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
        gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
        copies.push(texture);
      }
      this.textures[name] = copies;
    }
    gl.bindTexture(gl.TEXTURE_2D, null);
    this.size = [width, height];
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
    const uniforms = frameUniforms(state, this.previous, this.frameIndex, width, height, shutterAngle);
    gl.bindVertexArray(this.vao);
    for (const pass of this.passes) {
      const target = this.spec.targets[pass.outputs[0].split(":")[0]];
      gl.viewport(0, 0, ...targetSize(target, width, height, this.upsample));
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
    this.frameIndex += 1;
    return display;
  }
}
