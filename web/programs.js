// programs.js: compiles and links the assembled shader programs in WebGL2. A failure throws
// ShaderError with file:line and an excerpt (shader-assembly.js explains the log). Programs
// can be started together and collected later: with KHR_parallel_shader_compile the browser
// compiles them off the page's thread and `ready` polls without blocking.

export class ShaderError extends Error {}

// Start compiling and linking one assembled program ({vertex, fragment}); nothing is checked yet.
function start(gl, assembled) {
  const shaders = [[gl.VERTEX_SHADER, assembled.vertex, "vertex"], [gl.FRAGMENT_SHADER, assembled.fragment, "fragment"]]
    .map(([type, source, stage]) => {
      const shader = gl.createShader(type);
      gl.shaderSource(shader, source.text);
      gl.compileShader(shader);
      return { shader, source, stage };
    });
  const program = gl.createProgram();
  for (const { shader } of shaders) gl.attachShader(program, shader);
  gl.linkProgram(program);
  return { program, shaders };
}

// The linked program of a started one, or ShaderError (the first failing stage, then the link).
function finish(gl, { program, shaders }) {
  try {
    for (const { shader, source, stage } of shaders) {
      if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS) && !gl.isContextLost()) {
        throw new ShaderError(source.explain(gl.getShaderInfoLog(shader) || "", stage));
      }
    }
    if (!gl.getProgramParameter(program, gl.LINK_STATUS) && !gl.isContextLost()) {
      throw new ShaderError(`link: ${(gl.getProgramInfoLog(program) || "").trim() || "failed"}`);
    }
  } catch (error) {
    gl.deleteProgram(program);
    throw error;
  } finally {
    for (const { shader } of shaders) gl.deleteShader(shader);
  }
  return program;
}

// Programs of one pipeline being built: [{pass, assembled}] in, {pass: WebGLProgram} out.
export class ProgramBuild {
  constructor(gl, programs) {
    this.gl = gl;
    this.parallel = gl.getExtension("KHR_parallel_shader_compile");
    this.started = programs.map(({ pass, assembled }) => ({ pass, ...start(gl, assembled) }));
  }

  // Whether finish() would not wait: always false without the extension (finish blocks).
  get ready() {
    if (!this.parallel) return false;
    return this.started.every(({ program }) =>
      this.gl.getProgramParameter(program, this.parallel.COMPLETION_STATUS_KHR));
  }

  // {pass: program}; on a failure every program of the build is deleted and ShaderError thrown.
  finish() {
    const built = {};
    let failure = null;
    for (const started of this.started) {
      if (failure) {
        for (const { shader } of started.shaders) this.gl.deleteShader(shader);
        this.gl.deleteProgram(started.program);
        continue;
      }
      try {
        built[started.pass] = finish(this.gl, started);
      } catch (error) {
        failure = error;
      }
    }
    if (failure) {
      for (const program of Object.values(built)) this.gl.deleteProgram(program);
      throw failure;
    }
    return built;
  }

  // Abandon the build (a newer one replaces it).
  dispose() {
    for (const started of this.started) {
      for (const { shader } of started.shaders) this.gl.deleteShader(shader);
      this.gl.deleteProgram(started.program);
    }
  }
}

// Compile and link now: {pass: program}, or ShaderError.
export function buildPrograms(gl, programs) {
  return new ProgramBuild(gl, programs).finish();
}
