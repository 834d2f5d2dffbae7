"""Headless frames: a frame state in, an RGB image (and the march's debug target) out."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np

from .gl import get_context
from .programs import get_program, set_uniforms

DEFAULT_SPEED = 0.50
DEFAULT_NEAR = 1.6
DEFAULT_FAR = 10.8

END_T_CUTOFF = 0
END_DISTANCE = 1
END_STEP_CAP = 2


@dataclass(frozen=True)
class FrameState:
    """Everything a frame depends on; the page's URL holds the same fields."""

    width: int = 320
    height: int = 180
    z: float = 6.0
    time: float = 0.0
    seed: int = 1
    speed: float = DEFAULT_SPEED
    near: float = DEFAULT_NEAR
    far: float = DEFAULT_FAR
    gaze: tuple[float, float] = (0.0, 0.0)

    def validate(self) -> "FrameState":
        if not (isinstance(self.width, int) and isinstance(self.height, int)):
            raise ValueError("width and height must be integers")
        if not (1 <= self.width <= 8192 and 1 <= self.height <= 8192):
            raise ValueError(f"image size must be 1..8192 pixels per side, got {self.width}x{self.height}")
        values = [self.z, self.time, self.speed, self.near, self.far, *self.gaze]
        if not all(math.isfinite(v) for v in values):
            raise ValueError("frame state values must be finite numbers")
        if self.near < 0:
            raise ValueError(f"near bloom distance must be >= 0, got {self.near}")
        if self.near >= self.far:
            raise ValueError(f"near bloom distance ({self.near}) must be less than far bud limit ({self.far})")
        if self.speed < 0:
            raise ValueError(f"speed must be >= 0, got {self.speed}")
        if not 0 <= self.seed < 2**31:
            raise ValueError(f"seed must be in 0..2^31-1, got {self.seed}")
        return self

    def advanced(self, frame: int, fps: float) -> "FrameState":
        """The state at frame index `frame` of a fixed-clock sequence starting here."""
        return replace(self, time=self.time + frame / fps, z=self.z + self.speed * frame / fps)

    def uniforms(self) -> dict:
        return {
            "u_resolution": (float(self.width), float(self.height)),
            "u_camZ": float(self.z),
            "u_gaze": (float(self.gaze[0]), float(self.gaze[1])),
            "u_time": float(self.time),
            "u_seed": int(self.seed),
            "u_near": float(self.near),
            "u_far": float(self.far),
        }


@dataclass
class DebugFrame:
    """Per-pixel march statistics from render.frag's second target (rows top to bottom)."""

    iterations: np.ndarray
    transmittance: np.ndarray
    end_reason: np.ndarray
    material_samples: np.ndarray


@dataclass
class Renderer:
    """Renders frame states with one set of march defines; framebuffers cached per size."""

    defines: Mapping[str, object] = field(default_factory=dict)
    _targets: dict = field(default_factory=dict, repr=False)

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
        return fbo, attachments

    def render(self, state: FrameState) -> np.ndarray:
        """RGB uint8 image, shape (height, width, 3), first row at the top."""
        fbo, _ = self._draw(state, debug=False)
        data = fbo.read(components=3, attachment=0, alignment=1)
        image = np.frombuffer(data, dtype=np.uint8).reshape(state.height, state.width, 3)
        return np.ascontiguousarray(image[::-1])

    def render_debug(self, state: FrameState) -> tuple[np.ndarray, DebugFrame]:
        fbo, _ = self._draw(state, debug=True)
        data = fbo.read(components=3, attachment=0, alignment=1)
        image = np.frombuffer(data, dtype=np.uint8).reshape(state.height, state.width, 3)[::-1]
        raw = fbo.read(components=4, attachment=1, dtype="f4")
        stats = np.frombuffer(raw, dtype=np.float32).reshape(state.height, state.width, 4)[::-1]
        debug = DebugFrame(iterations=stats[..., 0].copy(), transmittance=stats[..., 1].copy(),
                           end_reason=np.rint(stats[..., 2]).astype(np.int8),
                           material_samples=stats[..., 3].copy())
        return np.ascontiguousarray(image), debug


def luminance(image: np.ndarray) -> np.ndarray:
    """Rec. 709 luma of an 8-bit RGB image, in 0-255 (float64)."""
    rgb = image.astype(np.float64)
    return 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]
