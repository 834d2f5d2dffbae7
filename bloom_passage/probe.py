"""Evaluate the scene's GLSL functions at arbitrary inputs into NumPy arrays.

One query is one texel of an RGBA32F input texture holding the mode's input fields;
probe.frag writes PROBE_TARGETS RGBA32F targets. Which mode reads which inputs and writes
which fields to which slots is the manifest's contract, so callers ask for fields by name.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from .contract import names_of, probe_layout
from .gl import get_context
from .programs import get_program, set_uniforms
from .settings import resolve
from .state import FrameState

_ROW = 1024  # texels per row of the query texture
# Queries per draw: 256 rows of _ROW. One draw's texture must stay within GL_MAX_TEXTURE_SIZE
# rows (16384 on llvmpipe: `steps --samples 100000000` failed with "framebuffer is not
# complete"), and a bounded draw keeps Ctrl-C prompt and the float targets at 25 MB.
_CHUNK = 256 * _ROW


class Probe:
    """Scene probe for one frame state and set of defines.

    Probe(FrameState(seed=3, z=12.0)), or the state's fields by name: Probe(seed=3, z=12.0)
    (cam_z is z's older name). detail_shell: evaluate heads in detail this far outside
    their bound (the renderer passes the pixel-cone width)."""

    def __init__(
        self,
        state: FrameState | None = None,
        *,
        defines: Mapping[str, object] | None = None,
        detail_shell: float = 0.0,
        **fields,
    ):
        if "cam_z" in fields:
            fields["z"] = fields.pop("cam_z")
        self.state = replace(state or FrameState(), **fields).validate()
        self.defines = resolve(defines)
        self.detail_shell = float(detail_shell)

    def query(self, mode: str, *columns) -> dict[str, np.ndarray]:
        """The named fields of `mode` for N queries; each column holds one input field (a
        scalar broadcasts), in the order the contract lists the mode's inputs."""
        targets, modes = probe_layout()
        spec = modes[mode]
        if len(columns) != len(spec.inputs):
            raise ValueError(f"probe mode {mode!r} takes {len(spec.inputs)} inputs {spec.inputs}, got {len(columns)}")
        arrays = [np.asarray(c, np.float32).ravel() for c in columns]
        n = max((a.size for a in arrays), default=1)
        packed = np.zeros((n, 4), np.float32)
        for i, a in enumerate(arrays):
            packed[:, i] = np.broadcast_to(a, (n,)) if a.size == 1 else a
        slots = self._run(spec.index, packed, targets)
        out = {}
        for f in spec.fields:
            values = slots[:, f.slot : f.slot + f.size]
            if f.integer:
                out[f.name] = np.rint(values[:, 0]).astype(np.int64)
            else:
                out[f.name] = values[:, 0].copy() if f.size == 1 else values.copy()
        return out

    def _run(self, mode_index: int, packed: np.ndarray, targets: int) -> np.ndarray:
        """(N, 4 * targets) float32 slots for N packed queries, _CHUNK queries per draw."""
        n = packed.shape[0]
        if n == 0:
            return np.zeros((0, 4 * targets), np.float32)
        if n > _CHUNK:
            return np.concatenate(
                [self._run(mode_index, packed[start : start + _CHUNK], targets) for start in range(0, n, _CHUNK)]
            )
        width = min(n, _ROW)
        height = -(-n // width)
        grid = np.zeros((height * width, 4), np.float32)
        grid[:n] = packed

        ctx = get_context()
        prog = get_program("probe", self.defines)
        source = ctx.texture((width, height), 4, grid.tobytes(), dtype="f4")
        source.filter = (ctx.NEAREST, ctx.NEAREST)
        outputs = [ctx.texture((width, height), 4, dtype="f4") for _ in range(targets)]
        fbo = ctx.framebuffer(color_attachments=outputs)
        try:
            source.use(0)
            uniforms = self.state.uniforms()
            uniforms.update({"u_input": 0, "u_mode": mode_index, "u_detailShell": self.detail_shell})
            set_uniforms(prog, uniforms)
            fbo.use()
            fbo.viewport = (0, 0, width, height)
            vao = ctx.vertex_array(prog, [])
            vao.render(mode=ctx.TRIANGLES, vertices=3)
            vao.release()
            parts = [
                np.frombuffer(fbo.read(components=4, attachment=i, dtype="f4"), np.float32).reshape(height * width, 4)[
                    :n
                ]
                for i in range(targets)
            ]
            return np.concatenate(parts, axis=1)
        finally:
            fbo.release()
            for tex in outputs:
                tex.release()
            source.release()

    # ------------------------------------------------------------------ named queries
    def scene(self, points) -> dict[str, np.ndarray]:
        """Fields of the scene at world points (N, 3).

        step: the march step there (marchStep, no pixel cone, min/max clamps included);
        claimed: BP_STEP_FACTOR * d_macro, the distance the march claims is empty;
        estimate, bound: the scene's proximity estimate and true lower bound (march.glsl
        makes d_macro of them); thin_dist: d_macro of the thin sheets alone (petals,
        sepals), which bounds the cone floor; term: the material with the largest share
        of sigma_t (an index into terms()); owner: the term that set d_macro (owners());
        second_pass: 1 where the point lies within the detailed heads of both its sectors'
        flowers, which the march evaluates in two passes (scene.glsl; the probe in one)."""
        p = np.asarray(points, np.float32).reshape(-1, 3)
        return self.query("scene", p[:, 0], p[:, 1], p[:, 2])

    def releases(self, opening) -> dict[str, np.ndarray]:
        return self.query("release", opening)

    def nearest(self, q_xy, opening, ring: int = 0) -> dict[str, np.ndarray]:
        """Nearest point on the skeleton of cell (ring, 0) at bloom `opening` (per query);
        controls: the four control points, (N, 4, 2)."""
        q_xy = np.asarray(q_xy, np.float32).reshape(-1, 2)
        opening = np.broadcast_to(np.asarray(opening, np.float32), (len(q_xy),))
        out = self.query("nearest", q_xy[:, 0], q_xy[:, 1], opening, ring)
        out["controls"] = out["controls"].reshape(-1, 4, 2)
        return out

    def bloom(self, distance, eta, near, far) -> dict[str, np.ndarray]:
        return self.query("bloom", distance, eta, near, far)

    def cells(self, rings, sectors) -> dict[str, np.ndarray]:
        rings = np.asarray(rings, np.float32).ravel()
        return self.query("cell", rings, np.broadcast_to(np.asarray(sectors, np.float32), rings.shape))

    def camera(self, cam_z, gaze=(0.0, 0.0)) -> dict[str, np.ndarray]:
        z = np.asarray(cam_z, np.float32).ravel()
        g = np.broadcast_to(np.asarray(gaze, np.float32), (len(z), 2))
        return self.query("camera", z, g[:, 0], g[:, 1])

    def half_width(self, u, opening, scale=1.0) -> np.ndarray:
        return self.query("width", u, opening, scale)["half_width"]

    def rings(self, rings) -> dict[str, np.ndarray]:
        """Ring rotation phi(k_z), centre C(z_ring) and z_ring."""
        return self.query("ring", rings)

    def shapes(self, rings, sectors) -> dict[str, np.ndarray]:
        """Per-cell shape parameters (SPEC §3-§5) of cells (ring, sector)."""
        rings = np.asarray(rings, np.float32).ravel()
        return self.query("shape", rings, np.broadcast_to(np.asarray(sectors, np.float32), rings.shape))

    def aces(self, rgb) -> np.ndarray:
        """acesToneMap of linear RGB (N, 3), from common.glsl."""
        rgb = np.asarray(rgb, np.float32).reshape(-1, 3)
        return self.query("aces", rgb[:, 0], rgb[:, 1], rgb[:, 2])["rgb"]

    def disc(self, points, radius, footprint=0.0) -> dict[str, np.ndarray]:
        """The floret disc's pattern (florets.glsl discPattern) at disc-plane points (N, 2), m
        from the centre, of a disc of this radius; footprint: the pixel's width (0: point
        samples). tone: what the renderer reads; floret: the nearest floret's index (-1 where
        the pattern is faded to its mean); distance: to that floret; spacing: between florets."""
        points = np.asarray(points, np.float32).reshape(-1, 2)
        return self.query("disc", points[:, 0], points[:, 1], radius, footprint)

    def ign(self, pixels) -> np.ndarray:
        """interleavedGradientNoise at pixel coordinates (N, 2), from common.glsl."""
        pixels = np.asarray(pixels, np.float32).reshape(-1, 2)
        return self.query("ign", pixels[:, 0], pixels[:, 1])["value"]

    def halton(self, indices) -> np.ndarray:
        """(N, 2) float32 points of the Halton (2, 3) sequence at whole indices below 2^12
        (radicalInverse reads 12 digits), from temporal.glsl's halton23: the TAA jitter's
        sequence and the film's offsets (sequence.film_offsets)."""
        return self.query("halton", np.asarray(indices, np.float32).ravel())["point"]

    def constants(self) -> dict[str, float | int]:
        """The scene's constants as the GLSL holds them (placement, camera, fog)."""
        return {name: values[0].item() for name, values in self.query("constants").items()}


def owners() -> tuple[str, ...]:
    """Names of the terms that can set d_macro, by the scene's OWNER_* ids."""
    return names_of("OWNER")


def terms() -> tuple[str, ...]:
    """Names of the extinction terms, by the scene's TERM_* ids."""
    return names_of("TERM")
