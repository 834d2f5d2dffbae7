"""Evaluate the scene's GLSL functions at arbitrary inputs into NumPy arrays.

One query is one texel of an RGBA32F input texture; probe.frag writes five RGBA32F targets.
Each helper below names the fields of those targets, so callers never index raw channels.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from .gl import get_context
from .programs import get_program, set_uniforms

MODE_SCENE = 0
MODE_RELEASE = 1
MODE_NEAREST = 2
MODE_BLOOM = 3
MODE_CELL = 4
MODE_CAMERA = 5
MODE_WIDTH = 6
MODE_RING = 7
MODE_SHAPE = 8
MODE_ACES = 9
MODE_IGN = 10

OWNERS = ("wall", "petal", "core", "calyx", "stem", "head", "cell")
_ROW = 1024  # texels per row of the query texture


@dataclass
class Probe:
    """Scene probe for one frame state (seed, camera z, time, bloom distances) and defines."""

    seed: int = 1
    cam_z: float = 6.0
    time: float = 0.0
    near: float = 1.6
    far: float = 10.8
    gaze: tuple[float, float] = (0.0, 0.0)
    defines: Mapping[str, object] = field(default_factory=dict)
    detail_shell: float = 0.0   # evaluate heads in detail this far outside their bound

    def run(self, mode: int, queries) -> list[np.ndarray]:
        """Five (N, 4) float32 arrays for N queries of up to four floats each."""
        q = np.asarray(queries, dtype=np.float32)
        if q.ndim == 1:
            q = q[:, None]
        n = q.shape[0]
        if n == 0:
            return [np.zeros((0, 4), np.float32) for _ in range(5)]
        packed = np.zeros((n, 4), np.float32)
        packed[:, : q.shape[1]] = q
        width = min(n, _ROW)
        height = -(-n // width)
        grid = np.zeros((height * width, 4), np.float32)
        grid[:n] = packed

        ctx = get_context()
        prog = get_program("probe", self.defines)
        source = ctx.texture((width, height), 4, grid.tobytes(), dtype="f4")
        source.filter = (ctx.NEAREST, ctx.NEAREST)
        targets = [ctx.texture((width, height), 4, dtype="f4") for _ in range(5)]
        fbo = ctx.framebuffer(color_attachments=targets)
        try:
            source.use(0)
            set_uniforms(prog, {"u_input": 0, "u_mode": mode, "u_seed": int(self.seed),
                                "u_camZ": float(self.cam_z), "u_time": float(self.time),
                                "u_near": float(self.near), "u_far": float(self.far),
                                "u_gaze": tuple(float(g) for g in self.gaze),
                                "u_detailShell": float(self.detail_shell)})
            fbo.use()
            fbo.viewport = (0, 0, width, height)
            vao = ctx.vertex_array(prog, [])
            vao.render(mode=ctx.TRIANGLES, vertices=3)
            vao.release()
            out = []
            for index in range(5):
                raw = fbo.read(components=4, attachment=index, dtype="f4")
                out.append(np.frombuffer(raw, np.float32).reshape(height * width, 4)[:n].copy())
            return out
        finally:
            fbo.release()
            for tex in targets:
                tex.release()
            source.release()

    # ------------------------------------------------------------------ named queries
    def scene(self, points) -> dict[str, np.ndarray]:
        """Fields of the scene at world points (N, 3).

        step: the march step there (marchStep, no pixel cone, min/max clamps included);
        claimed: BP_STEP_FACTOR * d_macro, the distance the march claims is empty;
        thin_dist: d_macro of the thin sheets alone (petals, sepals), which bounds the cone floor.
        """
        o0, o1, o2, o3, o4 = self.run(MODE_SCENE, points)
        return {
            "d_macro": o0[:, 0], "sigma": o0[:, 1], "petal": o0[:, 2], "wall": o0[:, 3],
            "stem": o1[:, 0], "core": o1[:, 1], "calyx": o1[:, 2], "white": o1[:, 3],
            "flower_id": np.rint(o2[:, 0]).astype(np.int64), "petal_id": np.rint(o2[:, 1]).astype(np.int64),
            "owner": np.rint(o2[:, 2]).astype(np.int64), "open": o2[:, 3],
            "step": o3[:, 0], "claimed": o3[:, 1], "wall_step": o3[:, 2], "moss": o3[:, 3],
            "ridge": o4[:, 0], "margin": o4[:, 1], "thin_dist": o4[:, 2], "floor": o4[:, 3],
        }

    def releases(self, opening) -> dict[str, np.ndarray]:
        o0 = self.run(MODE_RELEASE, np.asarray(opening, np.float32).reshape(-1, 1))[0]
        return {"tip": o0[:, 0], "shoulder": o0[:, 1], "hinge": o0[:, 2], "g": o0[:, 3]}

    def nearest(self, q_xy, opening, ring: int = 0) -> dict[str, np.ndarray]:
        """Nearest point on the skeleton of cell (ring, 0) at bloom `opening` (per query)."""
        q_xy = np.asarray(q_xy, np.float32).reshape(-1, 2)
        opening = np.broadcast_to(np.asarray(opening, np.float32), (len(q_xy),))
        queries = np.column_stack([q_xy, opening, np.full(len(q_xy), ring, np.float32)])
        o0, o1, o2, o3, _ = self.run(MODE_NEAREST, queries)
        return {"u": o0[:, 0], "n": o0[:, 1], "residual": o0[:, 2], "dist": o0[:, 3],
                "controls": np.stack([o1[:, 0:2], o1[:, 2:4], o2[:, 0:2], o2[:, 2:4]], axis=1),
                "tau": o3[:, 0], "half_width": o3[:, 1]}

    def bloom(self, distance, eta, near, far) -> dict[str, np.ndarray]:
        d = np.asarray(distance, np.float32).ravel()
        queries = np.column_stack([d, np.broadcast_to(eta, d.shape), np.broadcast_to(near, d.shape),
                                   np.broadcast_to(far, d.shape)])
        o0 = self.run(MODE_BLOOM, queries)[0]
        return {"P": o0[:, 0], "O": o0[:, 2]}

    def cells(self, rings, sectors) -> dict[str, np.ndarray]:
        rings = np.asarray(rings, np.float32).ravel()
        sectors = np.broadcast_to(np.asarray(sectors, np.float32), rings.shape)
        o0, o1, o2, o3, o4 = self.run(MODE_CELL, np.column_stack([rings, sectors]))
        return {"anchor": o0[:, :3], "z_jitter": o0[:, 3], "center": o1[:, :3], "lean_z": o1[:, 3],
                "head_y": o2[:, :3], "petal_rotation": o2[:, 3], "head_z": o3[:, :3],
                "petal_count": np.rint(o3[:, 3]).astype(np.int64), "open": o4[:, 0],
                "extent": o4[:, 1], "wind_max": o4[:, 2], "sector": np.rint(o4[:, 3]).astype(np.int64)}

    def camera(self, cam_z, gaze=(0.0, 0.0)) -> dict[str, np.ndarray]:
        z = np.asarray(cam_z, np.float32).ravel()
        g = np.broadcast_to(np.asarray(gaze, np.float32), (len(z), 2))
        o0, o1, o2, o3, _ = self.run(MODE_CAMERA, np.column_stack([z, g]))
        return {"origin": o0[:, :3], "right": o1[:, :3], "up": o2[:, :3], "forward": o3[:, :3]}

    def half_width(self, u, opening, scale=1.0) -> np.ndarray:
        u = np.asarray(u, np.float32).ravel()
        q = np.column_stack([u, np.broadcast_to(opening, u.shape), np.broadcast_to(scale, u.shape)])
        return self.run(MODE_WIDTH, q)[0][:, 0]

    def rings(self, rings) -> dict[str, np.ndarray]:
        """Ring rotation phi(k_z), centre C(z_ring) and z_ring, plus the placement constants."""
        o0, o1, _, _, _ = self.run(MODE_RING, np.asarray(rings, np.float32).reshape(-1, 1))
        return {"rotation": o0[:, 0], "center": o0[:, 1:3], "z": o0[:, 3],
                "sector_angle": float(o1[0, 0]), "boundary_strip": float(o1[0, 1]),
                "head_radius": float(o1[0, 2]), "cell_lz": float(o1[0, 3])}

    def shapes(self, rings, sectors) -> dict[str, np.ndarray]:
        """Per-cell shape parameters (SPEC §3-§5) of cells (ring, sector)."""
        rings = np.asarray(rings, np.float32).ravel()
        sectors = np.broadcast_to(np.asarray(sectors, np.float32), rings.shape)
        o0, o1, o2, _, _ = self.run(MODE_SHAPE, np.column_stack([rings, sectors]))
        return {"reach": o0[:, 0], "base_radius": o0[:, 1], "core_radius": o0[:, 2],
                "width_scale": o0[:, 3], "bud_height": o1[:, 0], "inflation": o1[:, 1],
                "crown": o1[:, 2], "droop": o1[:, 3], "tau": o2[:, 0], "eta": o2[:, 1],
                "petal_count": np.rint(o2[:, 2]).astype(np.int64)}

    def aces(self, rgb) -> np.ndarray:
        """acesToneMap of linear RGB (N, 3), from common.glsl."""
        return self.run(MODE_ACES, np.asarray(rgb, np.float32).reshape(-1, 3))[0][:, :3]

    def ign(self, pixels) -> np.ndarray:
        """interleavedGradientNoise at pixel coordinates (N, 2), from common.glsl."""
        return self.run(MODE_IGN, np.asarray(pixels, np.float32).reshape(-1, 2))[0][:, 0]
