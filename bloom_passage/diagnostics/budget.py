"""`bloom-passage budget`: how each ray spent its iterations (SPEC §8, §10).

From render.frag's debug target: a ray is exhausted when it reached the step cap
(BP_MAX_STEPS) with transmittance still above --t-high, so the pixel shows fog instead of
what lay further on (the article: 17.21% of the screen before the fix, 0.00% after). Also
the mean iterations and field evaluations per pixel, and the article's dark-versus-bright
comparison: mean transmittance and material samples over the darkest and the brightest
quarter of the pixels (article: T 0.010 vs 0.011, material samples 26.2 vs 24.5, which is
how it ruled out shading as the cause of the shredded flowers).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..contract import END
from ..renderer import Renderer
from .common import colour_scale
from .metrics import dark_bright_split, exhausted_mask, luminance

DEFAULT_T_HIGH = 0.5
DARK_BRIGHT_SHARE = 0.25


@dataclass
class QuarterFigures:
    """Means over one quarter of a frame's pixels, ranked by luminance (metrics.dark_bright_split)."""

    pixels: int
    luminance: float
    transmittance: float
    material_samples: float
    iterations: float


@dataclass
class DarkBright:
    """The article's comparison: the darkest quarter of the pixels against the brightest."""

    dark: QuarterFigures
    bright: QuarterFigures

    @classmethod
    def of(cls, rgb: np.ndarray, dbg) -> DarkBright:
        split = dark_bright_split(
            luminance(rgb),
            {
                "transmittance": dbg.transmittance,
                "material_samples": dbg.material_samples,
                "iterations": dbg.iterations,
            },
            DARK_BRIGHT_SHARE,
        )
        return cls(QuarterFigures(**split["dark"]), QuarterFigures(**split["bright"]))


@dataclass
class BudgetFigures:
    """The budget of one frame, or of several views counted together (views holds each)."""

    exhausted_pixels: int
    pixels: int
    exhausted_t09_pixels: int  # of those, still nearly transparent (T > 0.9)
    max_capped_transmittance: float | None
    step_cap_pct: float
    mean_iterations: float
    mean_evaluations: float
    t_high: float
    width: int
    height: int
    seed: int
    z: float | list[float]
    defines: dict
    time: float = 0.0
    end_pct: dict[str, float] = field(default_factory=dict)
    max_iterations: int = 0
    mean_material_samples: float = 0.0
    mean_transmittance: float = 0.0
    dark_bright: DarkBright | None = None  # one frame's; None for several views counted together
    views: list[BudgetFigures] = field(default_factory=list)

    @property
    def exhausted_pct(self) -> float:
        return 100.0 * self.exhausted_pixels / self.pixels

    def to_json(self) -> dict:
        out = {name: getattr(self, name) for name in self.__dataclass_fields__ if name != "views"}
        if self.dark_bright is None:
            out["dark_bright"] = {}  # several views: written as an empty object, as always
        out["exhausted_pct"] = self.exhausted_pct
        if self.views:
            out["views"] = [v.to_json() for v in self.views]
        return out


@dataclass
class BudgetFrame:
    """One frame's figures with what they were measured on."""

    figures: BudgetFigures
    rgb: np.ndarray
    exhausted: np.ndarray  # (H, W) bool
    debug: object  # renderer.DebugFrame


def measure(state, defines=None, t_high: float = DEFAULT_T_HIGH, renderer=None) -> BudgetFrame:
    renderer = renderer or Renderer(defines=dict(defines or {}))
    rgb, dbg = renderer.render_debug(state)
    exhausted = exhausted_mask(dbg.end_reason, dbg.transmittance, END.STEP_CAP, t_high)
    ends = {end.name.lower(): 100.0 * float((dbg.end_reason == end).mean()) for end in END}
    capped = dbg.end_reason == END.STEP_CAP
    figures = BudgetFigures(
        exhausted_pixels=int(exhausted.sum()),
        pixels=int(exhausted.size),
        exhausted_t09_pixels=int((capped & (dbg.transmittance > 0.9)).sum()),
        max_capped_transmittance=float(dbg.transmittance[capped].max()) if capped.any() else None,
        step_cap_pct=ends["step_cap"],
        end_pct=ends,
        mean_iterations=float(dbg.iterations.mean()),
        max_iterations=int(dbg.iterations.max()),
        mean_material_samples=float(dbg.material_samples.mean()),
        mean_evaluations=float(dbg.evaluations.mean()),
        mean_transmittance=float(dbg.transmittance.mean()),
        dark_bright=DarkBright.of(rgb, dbg),
        t_high=t_high,
        width=state.width,
        height=state.height,
        z=state.z,
        time=state.time,
        seed=state.seed,
        defines=dict(renderer.defines),
    )
    return BudgetFrame(figures, rgb, exhausted, dbg)


def budget_map(rgb: np.ndarray, exhausted: np.ndarray, iterations: np.ndarray, max_steps: int) -> np.ndarray:
    """Left: the frame dimmed, exhausted pixels in red. Right: iterations per pixel (viridis,
    yellow = the step cap)."""

    grey = (np.clip(luminance(rgb), 0, 255) * 0.5).astype(np.uint8)
    left = np.repeat(grey[..., None], 3, axis=2)
    left[exhausted] = (255, 40, 40)
    right = colour_scale(iterations, max_steps, "viridis")
    gap = np.full((rgb.shape[0], 2, 3), 255, np.uint8)
    return np.concatenate([left, gap, right], axis=1)


def measure_views(state, zs, defines=None, t_high: float = DEFAULT_T_HIGH) -> BudgetFigures:
    """The budget over several camera positions: exhausted pixels counted over all views
    together (so one pixel in 345600 shows), the other figures per view."""

    renderer = Renderer(defines=dict(defines or {}))
    views = [measure(replace(state, z=float(z)), t_high=t_high, renderer=renderer).figures for z in zs]
    pixels = sum(v.pixels for v in views)
    capped_t = [v.max_capped_transmittance for v in views if v.max_capped_transmittance is not None]

    def weighted(name):
        return sum(getattr(v, name) * v.pixels for v in views) / pixels

    return BudgetFigures(
        exhausted_pixels=sum(v.exhausted_pixels for v in views),
        pixels=pixels,
        exhausted_t09_pixels=sum(v.exhausted_t09_pixels for v in views),
        max_capped_transmittance=max(capped_t) if capped_t else None,
        step_cap_pct=weighted("step_cap_pct"),
        mean_iterations=weighted("mean_iterations"),
        mean_evaluations=weighted("mean_evaluations"),
        t_high=t_high,
        width=state.width,
        height=state.height,
        seed=state.seed,
        z=[float(z) for z in zs],
        defines=dict(renderer.defines),
        views=views,
    )
