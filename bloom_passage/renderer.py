"""Headless frames: a frame state in, an RGB image (and the march's debug target) out."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from .contract import enum_of, names_of
from .gl import get_context
from .programs import get_program, set_uniforms
from .settings import resolve
from .state import DEFAULT_FAR, DEFAULT_NEAR, DEFAULT_SPEED, FrameState  # noqa: F401 (re-exported)

END = enum_of("END")                 # how a ray ended: END.T_CUTOFF, END.DISTANCE, END.STEP_CAP
END_T_CUTOFF, END_DISTANCE, END_STEP_CAP = END.T_CUTOFF, END.DISTANCE, END.STEP_CAP


@dataclass
class DebugFrame:
    """Per-pixel march statistics from render.frag's second target (rows top to bottom),
    one array per DEBUG_* channel of the manifest's contract."""

    iterations: np.ndarray
    transmittance: np.ndarray
    end_reason: np.ndarray
    material_samples: np.ndarray

    @property
    def evaluations(self) -> np.ndarray:
        """Field evaluations per pixel: one per iteration plus the sun probe of each material sample."""
        return self.iterations + self.material_samples


@dataclass
class Renderer:
    """Renders frame states with one set of march defines (checked against settings.glsl
    when the renderer is made); framebuffers cached per size."""

    defines: Mapping[str, object] = field(default_factory=dict)
    _targets: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        self.defines = resolve(self.defines)

    def _framebuffer(self, width: int, height: int, debug: bool):
        key = (width, height, debug)
        if key not in self._targets:
            ctx = get_context()
            attachments = [ctx.texture((width, height), 4, dtype="f1")]
            if debug:
                attachments.append(ctx.texture((width, height), 4, dtype="f4"))
            self._targets[key] = (ctx.framebuffer(color_attachments=attachments), attachments)
        return self._targets[key]

    def _draw(self, state: FrameState, debug: bool):
        state.validate()
        ctx = get_context()
        defines = dict(self.defines)
        if debug:
            defines["BP_DEBUG_OUTPUT"] = 1
        prog = get_program("render", defines)
        set_uniforms(prog, state.uniforms())
        fbo, attachments = self._framebuffer(state.width, state.height, debug)
        fbo.use()
        fbo.viewport = (0, 0, state.width, state.height)
        vao = ctx.vertex_array(prog, [])
        vao.render(mode=ctx.TRIANGLES, vertices=3)
        ctx.finish()
        vao.release()
        return fbo

    @staticmethod
    def _image(fbo, state: FrameState) -> np.ndarray:
        data = fbo.read(components=3, attachment=0, alignment=1)
        return np.ascontiguousarray(np.frombuffer(data, dtype=np.uint8).reshape(state.height, state.width, 3)[::-1])

    def render(self, state: FrameState) -> np.ndarray:
        """RGB uint8 image, shape (height, width, 3), first row at the top."""
        return self._image(self._draw(state, debug=False), state)

    def render_debug(self, state: FrameState) -> tuple[np.ndarray, DebugFrame]:
        fbo = self._draw(state, debug=True)
        image = self._image(fbo, state)
        raw = fbo.read(components=4, attachment=1, dtype="f4")
        stats = np.frombuffer(raw, dtype=np.float32).reshape(state.height, state.width, 4)[::-1]
        channels = {name: stats[..., i].copy() for i, name in enumerate(names_of("DEBUG"))}
        channels["end_reason"] = np.rint(channels["end_reason"]).astype(np.int8)
        return image, DebugFrame(**channels)


def luminance(image: np.ndarray) -> np.ndarray:
    """Rec. 709 luma of an 8-bit RGB image, in 0-255 (float64)."""
    rgb = image.astype(np.float64)
    return 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]
