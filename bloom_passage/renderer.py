"""Headless frames: a frame state in, an RGB image (and the march's debug target) out."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .contract import enum_of, names_of
from .gl import finish_interruptibly, get_context
from .programs import get_program, set_uniforms
from .progress import progress
from .settings import resolve

if TYPE_CHECKING:  # FrameState's one import path is bloom_passage.state
    from .state import FrameState


# A frame larger than one tile is drawn tile by tile, one draw call each, finished before the
# next: Python handles Ctrl-C only between calls, and one draw of a 2048x2048 frame took 68 s.
# Each tile is waited for on a fence polled every FENCE_POLL_NS (finish_interruptibly), not in
# glFinish, so Ctrl-C acts within a poll even while a tile draws: a tile of the temporal march
# costs about 2.6x one of raw (4.36 s against 1.66 s median at 2048x2048, load 10), and Ctrl-C
# waited for it (1.22 / 2.20 s with glFinish). The tile left drawing does not hold up the
# exit (a 21 s tile: exit 0.28 s after the interrupt).
# Tiles are whole 64x64 blocks, the bins llvmpipe shares out to its threads, about two bins
# per thread (2 threads: 128x128), so no thread idles. On 2 cores shared with other renders
# (load 1.3 and 4.6) a 128x128 tile of a 1024x1024 frame at z 6 took 0.54 / 0.28 s median and
# 0.98 / 1.40 s at most, and 640x360 took as long tiled as in one draw (5.2 s against 5.1 and
# 5.8 s): python tools/benchmark.py --tiles --width 640 --height 360 --repeats 3.
BIN_SIDE = 64


def default_tile_side() -> int:
    text = os.environ.get("LP_NUM_THREADS", "")  # llvmpipe's own thread count, if set
    threads = int(text) if text.isdigit() and int(text) > 0 else (os.cpu_count() or 1)
    return BIN_SIDE * max(2, math.isqrt(2 * threads))


def tiles(width: int, height: int, side: int) -> list[tuple[int, int, int, int]]:
    """Scissor boxes (x, y, w, h) of at most side x side pixels covering the frame once,
    bottom row first; the whole frame when it fits in one."""
    if width <= side and height <= side:
        return [(0, 0, width, height)]
    return [
        (x, y, min(side, width - x), min(side, height - y))
        for y in range(0, height, side)
        for x in range(0, width, side)
    ]


def draw_tiled(program, fbo, width: int, height: int, side: int, show_progress: bool = False) -> None:
    """Draw the full-screen triangle with `program` into `fbo` tile by tile (tiles()),
    finishing each (finish_interruptibly), so a KeyboardInterrupt lands within FENCE_POLL_NS,
    the tile in flight left to the GL; a bar over the tiles when
    `show_progress` and there is more than one."""
    ctx = get_context()
    boxes = tiles(width, height, side)
    if show_progress and len(boxes) > 1:
        boxes = progress(boxes, len(boxes), f"render {width}x{height}", unit="tile")
    vao = ctx.vertex_array(program, [])
    try:
        for box in boxes:
            fbo.scissor = box
            vao.render(mode=ctx.TRIANGLES, vertices=3)
            finish_interruptibly(ctx)  # a KeyboardInterrupt lands here, within a poll
    finally:
        fbo.scissor = None
        vao.release()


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
    when the renderer is made); framebuffers cached per size. A frame wider or taller than
    tile_side is drawn tile by tile, bit-identical to one draw (the viewport stays the whole
    frame and a scissor box picks the tile, so gl_FragCoord is unchanged); progress=True
    shows a bar over the tiles (progress.progress: on a terminal; a line now and then off one)."""

    defines: Mapping[str, object] = field(default_factory=dict)
    tile_side: int = field(default_factory=default_tile_side)
    progress: bool = False
    _targets: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        self.defines = resolve(self.defines)
        enum_of("END")  # the manifest's contract, read before any shader is assembled (one clear line)

    def _framebuffer(self, width: int, height: int, debug: bool):
        key = (width, height, debug)
        if key not in self._targets:
            ctx = get_context()
            attachments = [ctx.texture((width, height), 4, dtype="f1")]
            if debug:
                attachments.append(ctx.texture((width, height), 4, dtype="f4"))
            self._targets[key] = (ctx.framebuffer(color_attachments=attachments), attachments)
        return self._targets[key]

    def _draw(self, state: FrameState, debug: bool, subpixel=(0.0, 0.0)):
        state.validate()
        defines = dict(self.defines)
        if debug:
            defines["BP_DEBUG_OUTPUT"] = 1
        prog = get_program("render", defines)
        set_uniforms(prog, {**state.uniforms(), "u_subpixel": tuple(float(v) for v in subpixel)})
        fbo, _ = self._framebuffer(state.width, state.height, debug)
        fbo.use()
        fbo.viewport = (0, 0, state.width, state.height)
        draw_tiled(prog, fbo, state.width, state.height, self.tile_side, self.progress)
        return fbo

    @staticmethod
    def _image(fbo, state: FrameState) -> np.ndarray:
        data = fbo.read(components=3, attachment=0, alignment=1)
        return np.ascontiguousarray(np.frombuffer(data, dtype=np.uint8).reshape(state.height, state.width, 3)[::-1])

    def render(self, state: FrameState, subpixel=(0.0, 0.0)) -> np.ndarray:
        """RGB uint8 image, shape (height, width, 3), first row at the top; `subpixel` moves
        every pixel's ray off its centre by that many pixels (x right, y up; the film's samples)."""
        return self._image(self._draw(state, debug=False, subpixel=subpixel), state)

    def render_debug(self, state: FrameState) -> tuple[np.ndarray, DebugFrame]:
        fbo = self._draw(state, debug=True)
        image = self._image(fbo, state)
        raw = fbo.read(components=4, attachment=1, dtype="f4")
        stats = np.frombuffer(raw, dtype=np.float32).reshape(state.height, state.width, 4)[::-1]
        channels = {name: stats[..., i].copy() for i, name in enumerate(names_of("DEBUG"))}
        channels["end_reason"] = np.rint(channels["end_reason"]).astype(np.int8)
        return image, DebugFrame(**channels)
