"""The manifest's pipelines run headlessly, pass for pass as web/pipeline.js runs them in
the page: the same programs, targets, inputs and uniforms, so frame k of a sequence is the
frame the page draws k frames after it starts (or resets) on the same fixed clock.

A pipeline (shaders/manifest.json "pipelines") names its targets (a format; "history"
targets keep last frame's copy too, read as NAME:previous) and its passes in order. The
temporal pipeline is march -> resolve (TAA) -> blur (motion blur and dither) -> display.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np

from .contract import enum_of
from .gl import get_context
from .manifest import TARGET_FORMATS as FORMATS
from .manifest import constants, pipeline_spec
from .programs import get_program, set_uniforms
from .renderer import default_tile_side, draw_tiled
from .settings import resolve, value
from .state import FrameState

DEFAULT_SHUTTER_ANGLE = constants()["SHUTTER_ANGLE"]  # degrees: the motion blur spans the whole frame interval
STILL_FRAMES = constants()["STILL_FRAMES"]  # a held camera (the paused page) accumulates this many frames, then rests


def _taa_factor(name: str, defines: Mapping[str, object]) -> int:
    """temporal.glsl's UPSAMPLE (name BP_TAA_UPSAMPLE) or HISTORY_SCALE (BP_TAA_HISTORY_SCALE)
    for these defines: 1 without the accumulation, or for a shader folder without the setting."""
    try:
        return int(value(name, defines)) if value("BP_TAA", defines) else 1
    except KeyError:
        return 1


def march_size(width: int, height: int, step: float) -> tuple[int, int]:
    """The march's targets for an output of width x height: the output's over the march step
    (output pixels per march pixel), rounded up (web/pipeline.js targetSize, the same sums)."""
    return tuple(max(1, math.ceil(side / step - 1e-9)) for side in (width, height))


def upsamples(pipeline: str, defines: Mapping[str, object] | None = None) -> bool:
    """Whether `pipeline` scales down temporally (below a render scale of 1 it marches the
    scale's share of the pixels and resolves at the output's size): the temporal pipeline
    with its accumulation. Otherwise a smaller image is drawn and scaled up (scaled_up), as
    the page's main.js does."""
    return pipeline != "raw" and bool(value("BP_TAA", resolve(defines)))


def scaled_size(width: int, height: int, scale: float) -> tuple[int, int]:
    """A smaller image's size at a render scale (web/render-scale.js scaledSize: rounded half
    up, at least one pixel)."""
    return tuple(max(1, math.floor(side * scale + 0.5)) for side in (width, height))


def scaled_up(image: np.ndarray, width: int, height: int) -> np.ndarray:
    """An RGB uint8 image scaled up to width x height as the page's blit does it
    (blitFramebuffer with LINEAR: bilinear between texel centres, clamped at the edges)."""
    source = np.asarray(image, np.float64)

    def axis(out: int, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        at = np.clip((np.arange(out) + 0.5) * size / out - 0.5, 0.0, size - 1)
        low = np.floor(at).astype(int)
        return low, np.minimum(low + 1, size - 1), at - low

    y0, y1, fy = axis(height, source.shape[0])
    x0, x1, fx = axis(width, source.shape[1])
    rows = source[y0] * (1 - fy)[:, None, None] + source[y1] * fy[:, None, None]
    mixed = rows[:, x0] * (1 - fx)[None, :, None] + rows[:, x1] * fx[None, :, None]
    return np.clip(np.rint(mixed), 0, 255).astype(np.uint8)


def check_scale(scale: float) -> float:
    """A render scale (the page's `scale=`), or ValueError naming its range."""
    low, high = constants()["RENDER_SCALE_MIN"], constants()["RENDER_SCALE_MAX"]
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not low <= scale <= high:
        raise ValueError(f"scale must be in {low:g}..{high:g}, got {scale!r}")
    return float(scale)


@dataclass
class _Pass:
    name: str
    program: object
    inputs: dict[str, str]
    outputs: list[str]


class Pipeline:
    """One pipeline of the manifest with one set of defines. render(state) draws the next
    frame: the previous call's state is the previous frame (its camera reprojects the
    history); reset() forgets the history, as the page does on a jump. Large frames are
    drawn tile by tile, as Renderer draws them (bit-identical, interruptible after a tile);
    progress=True shows the march pass's tiles."""

    def __init__(
        self,
        name: str = "temporal",
        defines: Mapping[str, object] | None = None,
        shutter_angle: float = DEFAULT_SHUTTER_ANGLE,
        tile_side: int | None = None,
        progress: bool = False,
        scale: float = 1.0,
    ):

        self.tile_side = tile_side or default_tile_side()
        self.progress = progress
        enum_of("END")  # the manifest's contract, read before any shader is assembled (one clear line)
        spec = pipeline_spec(name)  # ShaderFolderError naming the folder's manifest
        if not 0.0 <= shutter_angle <= 360.0:
            raise ValueError(f"shutter angle must be in 0..360 degrees, got {shutter_angle:g}")
        self.name = name
        self.defines = resolve(defines)
        self.shutter = shutter_angle / 360.0
        # Temporal upsampling: the march's targets ("size": "march") are the output's over the
        # march step, this factor over the render scale, rounded up (temporal.glsl UPSAMPLE:
        # none without the accumulation); the history's ("size": "history") the output's times
        # HISTORY_SCALE.
        self.upsample = _taa_factor("BP_TAA_UPSAMPLE", self.defines)
        self.history_scale = _taa_factor("BP_TAA_HISTORY_SCALE", self.defines)
        self.scale = check_scale(scale)
        self._previous_step: float | None = None
        self._target_specs = spec["targets"]
        self._passes = [
            _Pass(
                p["name"],
                get_program(p["program"], {**self.defines, **resolve(p.get("defines"))}),
                dict(p.get("inputs", {})),
                list(p["outputs"]),
            )
            for p in spec["passes"]
        ]
        self._size = None
        self._textures: dict[str, list] = {}
        self._framebuffers: dict[tuple, object] = {}
        self.reset()

    @property
    def march_step(self) -> float:
        """Output pixels per march pixel per side (the shaders' u_marchStep)."""
        return self.upsample / self.scale

    def set_scale(self, scale: float) -> None:
        """A new render scale (the page's adaptive one): the march's targets follow at the next
        frame, and the history is kept (its texels do not move)."""
        self.scale = check_scale(scale)

    def reset(self, frame_index: int = 0) -> None:
        """Forget the history, as the page does on a jump; the next frame is frame
        `frame_index` of the jitter sequence (a chunk of a longer flight, parallel.py, takes
        the jitter the whole flight has there)."""
        self.frame_index = frame_index
        self.previous: FrameState | None = None
        self._previous_step = None

    def _texture_for(self, name: str, width: int, height: int):
        ctx = get_context()
        spec = self._target_specs[name]
        tex = ctx.texture(self.target_size(name, width, height), 4, dtype=FORMATS[spec["format"]])
        linear = spec.get("filter") == "linear"
        tex.filter = (ctx.LINEAR, ctx.LINEAR) if linear else (ctx.NEAREST, ctx.NEAREST)
        tex.repeat_x = tex.repeat_y = False
        return tex

    def _drop_framebuffers(self) -> None:
        for fbo in self._framebuffers.values():
            fbo.release()
        self._framebuffers = {}

    def _allocate(self, width: int, height: int) -> None:
        for textures in self._textures.values():
            for tex in textures:
                tex.release()
        self._drop_framebuffers()
        self._textures = {
            name: [self._texture_for(name, width, height) for _ in range(2 if spec.get("history") else 1)]
            for name, spec in self._target_specs.items()
        }
        self._size = (width, height)
        self.reset(self.frame_index if self.previous is None else 0)  # a reset(n) before the first frame holds

    def _fit_march_targets(self) -> None:
        """After a render scale change: this frame's copy of each march target at the new size;
        a previous copy keeps the size it was drawn at (the resolve reads its own size)."""
        for name, copies in self._textures.items():
            wanted = self.target_size(name, *self._size)
            if copies[0].size != wanted:
                copies[0].release()
                copies[0] = self._texture_for(name, *self._size)
                self._drop_framebuffers()

    def target_size(self, name: str, width: int, height: int) -> tuple[int, int]:
        """A target's size for an output of width x height."""
        size = self._target_specs[name].get("size")
        if size == "march":
            return march_size(width, height, self.march_step)
        if size == "history":
            return (width * self.history_scale, height * self.history_scale)
        return (width, height)

    def _texture(self, ref: str):
        name, _, which = ref.partition(":")
        copies = self._textures[name]
        return copies[1] if which == "previous" else copies[0]

    def _framebuffer(self, outputs: list[str]):
        key = tuple(id(self._texture(o)) for o in outputs)
        if key not in self._framebuffers:
            self._framebuffers[key] = get_context().framebuffer(color_attachments=[self._texture(o) for o in outputs])
        return self._framebuffers[key]

    def frame_uniforms(self, state: FrameState) -> dict:
        previous = self.previous or state
        uniforms = state.uniforms()
        held = (previous.z, previous.time, previous.gaze) == (state.z, state.time, state.gaze)
        uniforms.update(
            {
                "u_frameIndex": self.frame_index,
                "u_marchStep": self.march_step,
                "u_prevMarchStep": self.march_step if self._previous_step is None else self._previous_step,
                "u_prevCamZ": float(previous.z),
                "u_prevGaze": tuple(float(g) for g in previous.gaze),
                "u_prevTime": float(previous.time),
                "u_historyValid": int(self.previous is not None),
                "u_held": int(held),
                "u_shutter": self.shutter,
            }
        )
        return uniforms

    def run_pass(self, index: int, uniforms: dict) -> None:
        """Pass `index` of this frame (render() runs them all; tests step through)."""

        step = self._passes[index]
        fbo = self._framebuffer(step.outputs)
        size = self.target_size(step.outputs[0].partition(":")[0], *self._size)
        fbo.use()
        fbo.viewport = (0, 0, *size)
        values = dict(uniforms)
        for unit, (uniform, ref) in enumerate(step.inputs.items()):
            self._texture(ref).use(unit)
            values[uniform] = unit
        set_uniforms(step.program, values)
        draw_tiled(step.program, fbo, *size, self.tile_side, self.progress and index == 0)

    def end_frame(self, state: FrameState) -> None:
        for copies in self._textures.values():
            if len(copies) == 2:
                copies.reverse()  # this frame's becomes the previous one
        self.previous = state
        self._previous_step = self.march_step
        self.frame_index += 1

    def render(self, state: FrameState) -> np.ndarray:
        """The next frame as RGB uint8 (height, width, 3), first row at the top."""
        state.validate()
        if self._size != (state.width, state.height):
            self._allocate(state.width, state.height)
        self._fit_march_targets()
        uniforms = self.frame_uniforms(state)
        for index in range(len(self._passes)):
            self.run_pass(index, uniforms)
        get_context().finish()
        image = self.read("display")
        self.end_frame(state)
        return image

    def read(self, target: str) -> np.ndarray:
        """A target of the frame just drawn: uint8 RGB for display, float32 RGBA otherwise.
        (After render() returns, history targets hold this frame under NAME:previous.)"""
        tex = self._texture(target)
        width, height = tex.size
        if self._target_specs[target.partition(":")[0]]["format"] == "rgba8":
            data = np.frombuffer(tex.read(alignment=1), np.uint8).reshape(height, width, 4)[..., :3]
        else:
            data = np.frombuffer(tex.read(), np.float16).reshape(height, width, 4).astype(np.float32)
        return np.ascontiguousarray(data[::-1])

    def write(self, target: str, rgba: np.ndarray) -> None:
        """Overwrite a float target (rows top to bottom); for tests that inject values."""
        data = np.ascontiguousarray(np.asarray(rgba, np.float16)[::-1])
        self._texture(target).write(data.tobytes())


def still_frames(pipeline: Pipeline, state: FrameState, count: int):
    """A held camera and clock (the page paused): the history converges frame by frame."""
    pipeline.reset()
    for _ in range(count):
        yield pipeline.render(replace(state))
