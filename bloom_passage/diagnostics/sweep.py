"""`bloom-passage sweep`: what each march setting costs against what it gets wrong (SPEC §8).

For each setting (step factor, step cap, minimum step, one at a time around the defaults)
the same views are rendered and compared with a converged reference (tiny steps, a large
cap, a small optical step): error as PSNR and SSIM (scikit-image), cost as mean field
evaluations per pixel (iterations + material samples, from the debug target: independent
of the machine) and ms per frame (median of repeated renders: this machine only). A
uniform fixed-step march (BP_FIXED_STEP) on the same axes shows what the adaptive step buys.
Writes sweep.csv, sweep.json and sweep.png (the front, the default marked).
"""
# This module: the settings, their renders, timing and errors, the front and the CSV; the
# chart is sweep_chart.py, the command bloom_passage/commands/sweep.py.

from __future__ import annotations

import csv
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import settings as build_settings
from ..images import writing
from ..progress import progress, stage_line
from ..renderer import END, Renderer
from .budget import DEFAULT_T_HIGH
from .metrics import exhausted_mask, pareto_front


def fixed_march(length: float) -> dict:
    """A uniform march of `length` steps whose cap lets it reach BP_MAX_DIST, ending rays at the
    article's T < 0.012 (the coarse interior off): a reference converges to the integral, not
    to the default's earlier end (T < 0.05; 51-55 dB apart at 64x36)."""
    cap = math.ceil(build_settings.value("BP_MAX_DIST") / length) + 2
    return {"BP_FIXED_STEP": float(length), "BP_MAX_STEPS": cap, "BP_COARSE_INTERIOR": 0}


# Converged reference: a uniform 5 mm march (half the petal sheet's FWHM). Not the adaptive
# rule made finer: its pixel-cone floor keeps steps a pixel wide at any factor, so it
# converges to itself, not to the integral (see README).
REFERENCE_STEP = 0.005
# Half that step, only to show the reference has converged (its PSNR to the reference).
REFERENCE_CHECK_STEP = 0.0025
# The label of each of the march's additions switched off alone (settings.glsl's "addition"s).
ESTIMATES_LABEL = "estimated head steps"
VARIANT_LABELS = {
    "BP_EXACT_BOUNDS": "exact bounds off",
    "BP_FOG_CONE": "fog cone off",
    "BP_BLOOM_HEAD_BOUND": "fixed head bound",
    "BP_CONE_THIN_GUARD": "thin guard off",
    "BP_COARSE_INTERIOR": "article's interior steps",
}


@dataclass
class Setting:
    label: str
    family: str  # default, factor, cap, min_step, combined, variant, estimates, article, fixed
    defines: dict = field(default_factory=dict)

    def value(self, name: str):
        return build_settings.value(name, self.defines)


def fixed_step(length: float) -> Setting:
    return Setting(f"fixed {length:g} m", "fixed", fixed_march(length))


@dataclass
class ViewSet:
    """One setting rendered over the views: the images and what the march spent on them."""

    renderer: object
    images: list[np.ndarray]
    evaluations: float  # mean field evaluations per pixel
    iterations: float
    exhausted_pct: float


@dataclass
class SweepRow:
    label: str
    family: str
    step_factor: float
    max_steps: int
    min_step: float
    fixed_step: float
    evaluations: float
    iterations: float
    psnr: float
    ssim: float
    exhausted_pct: float
    defines: dict
    ms: float = float("nan")
    on_front: bool = False


@dataclass
class SweepResult:
    reference: dict
    rows: list[SweepRow]
    images: dict[str, list[np.ndarray]]
    reference_check: dict | None = None

    def to_json(self) -> dict:
        from dataclasses import asdict

        out = {"reference": self.reference, "rows": [asdict(r) for r in self.rows]}
        if self.reference_check is not None:
            out["reference_check"] = self.reference_check
        return out


def settings(quick: bool = False) -> list[Setting]:
    if quick:
        return [
            Setting("default", "default"),
            Setting("factor 0.85", "factor", {"BP_STEP_FACTOR": 0.85}),
            Setting("cap 48", "cap", {"BP_MAX_STEPS": 48}),
            fixed_step(0.16),
        ]
    out = [Setting("default", "default")]
    out += [Setting(f"factor {f:g}", "factor", {"BP_STEP_FACTOR": f}) for f in (0.45, 0.75, 0.85, 1.0)]
    out += [Setting(f"cap {c}", "cap", {"BP_MAX_STEPS": c}) for c in (32, 48, 64, 96, 192)]
    out += [Setting(f"min step {m:g}", "min_step", {"BP_MIN_STEP": m}) for m in (0.0035, 0.014, 0.028)]
    out += [
        Setting("factor 0.85 cap 96", "combined", {"BP_STEP_FACTOR": 0.85, "BP_MAX_STEPS": 96}),
        Setting("factor 0.85 min 0.014", "combined", {"BP_STEP_FACTOR": 0.85, "BP_MIN_STEP": 0.014}),
        Setting("factor 0.3 min 0.002", "combined", {"BP_STEP_FACTOR": 0.3, "BP_MIN_STEP": 0.002, "BP_MAX_STEPS": 512}),
    ]
    # The march's additions to the article's (docs/march.md), off one at a time, then all
    # off: the article's march.
    out += [Setting(VARIANT_LABELS[name], "variant", {name: 0}) for name in build_settings.additions()]
    # The step terms before the petal, core and calyx bounds: the article's estimates, at 0.60.
    out += [Setting(ESTIMATES_LABEL, "estimates", {"BP_ESTIMATED_HEAD_STEPS": 1})]
    out += [Setting("article's march", "article", build_settings.article_march())]
    out += [fixed_step(s) for s in (0.32, 0.16, 0.08, 0.04, 0.02)]
    return out


def render_views(defines: dict, states, warm: bool = True) -> ViewSet:
    """One setting over the views (exhausted: the budget diagnostic's rule, T > 0.5)."""

    renderer = Renderer(defines=dict(defines))
    images, evaluations, iterations, exhausted = [], [], [], []
    for state in states:
        rgb, dbg = renderer.render_debug(state)
        images.append(rgb)
        evaluations.append(float(dbg.evaluations.mean()))
        iterations.append(float(dbg.iterations.mean()))
        exhausted.append(
            100.0 * float(exhausted_mask(dbg.end_reason, dbg.transmittance, END.STEP_CAP, DEFAULT_T_HIGH).mean())
        )
        if warm:
            renderer.render(state)  # compile the plain program outside any clock
    return ViewSet(renderer, images, float(np.mean(evaluations)), float(np.mean(iterations)), float(np.mean(exhausted)))


def time_renders(renderers, states, repeats: int, show_progress: bool = True) -> list[float]:
    """Median ms per frame for each renderer, averaged over the views. Passes go round every
    setting in turn, so a busy spell on the machine lands on all of them alike."""
    times = [[[] for _ in states] for _ in renderers]
    passes = range(repeats)
    for _ in progress(passes, repeats, "sweep timing", unit="pass", stages=True) if show_progress else passes:
        for r, renderer in enumerate(renderers):
            for v, state in enumerate(states):
                start = time.perf_counter()
                renderer.render(state)
                times[r][v].append(1000.0 * (time.perf_counter() - start))
    if not repeats:
        return [float("nan")] * len(renderers)
    return [float(np.mean([np.median(view) for view in per])) for per in times]


def image_error(images, references) -> tuple[float, float]:
    """PSNR over all views' pixels together (dB, 8-bit) and the mean SSIM of the views."""
    from skimage.metrics import peak_signal_noise_ratio, structural_similarity

    a = np.stack(images)
    b = np.stack(references)
    psnr = float(peak_signal_noise_ratio(b, a, data_range=255)) if np.any(a != b) else float("inf")
    ssim = float(
        np.mean([structural_similarity(r, i, channel_axis=2, data_range=255) for i, r in zip(images, references)])
    )
    return psnr, ssim


@dataclass(frozen=True)
class ViewsTask:
    """One setting over the views as a task (parallel.py), timed by its own worker when
    repeats > 0 (median of `repeats` renders per view)."""

    label: str
    defines: tuple
    states: tuple
    warm: bool = True
    repeats: int = 0


@dataclass
class ViewFigures:
    """What a ViewsTask returns: render_views' figures without the renderer, and its ms."""

    images: list
    evaluations: float
    iterations: float
    exhausted_pct: float
    ms: float = float("nan")


def views_task(task: ViewsTask) -> ViewFigures:
    views = render_views(dict(task.defines), task.states, warm=task.warm)
    ms = time_renders([views.renderer], task.states, task.repeats, show_progress=False)[0]
    return ViewFigures(views.images, views.evaluations, views.iterations, views.exhausted_pct, ms)


def _views_on(runner, states, rows: list[Setting], repeats: int, check_reference: bool):
    """The reference, the check (if asked) and every setting as tasks on `runner`, in order."""
    tasks = [ViewsTask("reference", tuple(sorted(fixed_march(REFERENCE_STEP).items())), tuple(states), False)]
    if check_reference:
        tasks.append(
            ViewsTask("reference check", tuple(sorted(fixed_march(REFERENCE_CHECK_STEP).items())), tuple(states), False)
        )
    tasks += [ViewsTask(s.label, tuple(sorted(s.defines.items())), tuple(states), True, repeats) for s in rows]
    return iter(runner.map(views_task, tasks, desc="sweep", unit="setting"))


def run_sweep(states, rows: list[Setting], repeats: int = 5, check_reference: bool = False, runner=None) -> SweepResult:
    """Every setting over the views against the reference. runner: a parallel backend
    (parallel.py) renders each setting as a task, timed on its worker (the figures other than
    ms are the serial run's); without it, the renders run here and the timing passes go
    round every setting in turn."""
    if runner is not None:
        return _run_sweep_tasks(states, rows, repeats, check_reference, runner)
    stage_line(f"sweep: the reference (uniform {REFERENCE_STEP * 1000:g} mm march), {len(states)} views")
    reference = render_views(fixed_march(REFERENCE_STEP), states, warm=False)
    result = SweepResult(
        reference={"defines": fixed_march(REFERENCE_STEP), "evaluations": reference.evaluations},
        rows=[],
        images={"reference": reference.images},
    )
    if check_reference:
        stage_line(f"sweep: the reference check (uniform {REFERENCE_CHECK_STEP * 1000:g} mm march)")
        check = render_views(fixed_march(REFERENCE_CHECK_STEP), states, warm=False)
        psnr, ssim = image_error(reference.images, check.images)
        result.reference_check = {
            "defines": fixed_march(REFERENCE_CHECK_STEP),
            "evaluations": check.evaluations,
            "psnr": psnr,
            "ssim": ssim,
        }
    renderers = []
    for setting in progress(rows, len(rows), "sweep", unit="setting", stages=True, label=lambda s: s.label):
        views = render_views(setting.defines, states)
        renderers.append(views.renderer)
        if setting.family == "default":
            result.images["default"] = views.images
        elif setting.label == VARIANT_LABELS["BP_CONE_THIN_GUARD"]:
            result.images["thin guard off"] = views.images
        result.rows.append(_row(setting, views, reference.images))
    for row, ms in zip(result.rows, time_renders(renderers, states, repeats)):
        row.ms = ms
    return _with_front(result)


def _row(setting: Setting, views, reference_images) -> SweepRow:
    psnr, ssim = image_error(views.images, reference_images)
    return SweepRow(
        label=setting.label,
        family=setting.family,
        step_factor=setting.value("BP_STEP_FACTOR"),
        max_steps=setting.value("BP_MAX_STEPS"),
        min_step=setting.value("BP_MIN_STEP"),
        fixed_step=setting.value("BP_FIXED_STEP"),
        evaluations=views.evaluations,
        iterations=views.iterations,
        psnr=psnr,
        ssim=ssim,
        exhausted_pct=views.exhausted_pct,
        defines=build_settings.resolve(setting.defines),
    )


def _run_sweep_tasks(states, rows: list[Setting], repeats: int, check_reference: bool, runner) -> SweepResult:
    figures = _views_on(runner, states, rows, repeats, check_reference)
    reference = next(figures)
    result = SweepResult(
        reference={"defines": fixed_march(REFERENCE_STEP), "evaluations": reference.evaluations},
        rows=[],
        images={"reference": reference.images},
    )
    if check_reference:
        check = next(figures)
        psnr, ssim = image_error(reference.images, check.images)
        result.reference_check = {
            "defines": fixed_march(REFERENCE_CHECK_STEP),
            "evaluations": check.evaluations,
            "psnr": psnr,
            "ssim": ssim,
        }
    for setting, views in zip(rows, figures):
        if setting.family == "default":
            result.images["default"] = views.images
        elif setting.label == VARIANT_LABELS["BP_CONE_THIN_GUARD"]:
            result.images["thin guard off"] = views.images
        row = _row(setting, views, reference.images)
        row.ms = views.ms
        result.rows.append(row)
    return _with_front(result)


def _with_front(result: SweepResult) -> SweepResult:
    """Marks the adaptive settings on the cost/error front."""
    adaptive = [i for i, r in enumerate(result.rows) if r.family != "fixed"]
    front = pareto_front(
        np.array([result.rows[i].evaluations for i in adaptive]), np.array([-result.rows[i].psnr for i in adaptive])
    )
    on_front = {adaptive[i] for i in front}
    for i, row in enumerate(result.rows):
        row.on_front = i in on_front
    return result


CSV_FIELDS = (
    "label",
    "family",
    "step_factor",
    "max_steps",
    "min_step",
    "fixed_step",
    "evaluations",
    "iterations",
    "ms",
    "psnr",
    "ssim",
    "exhausted_pct",
    "on_front",
)


def write_csv(path: Path, rows: list[SweepRow]) -> Path:
    with writing(path, text=True) as fh:  # written through, as every output
        writer = csv.DictWriter(fh, fieldnames=CSV_FIELDS)
        writer.writeheader()
        for row in rows:
            values = {k: getattr(row, k) for k in CSV_FIELDS}
            writer.writerow({k: (f"{v:.4f}" if isinstance(v, float) else v) for k, v in values.items()})
    return path
