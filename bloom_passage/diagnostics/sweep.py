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

from .. import parallel
from .. import settings as build_settings
from ..contract import END
from ..images import writing
from ..renderer import Renderer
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
# converges to itself, not to the integral.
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
class ViewFigures:
    """One setting rendered over the views: the images and what the march spent on them."""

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


def render_views(defines: dict, states) -> ViewFigures:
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
    return ViewFigures(images, float(np.mean(evaluations)), float(np.mean(iterations)), float(np.mean(exhausted)))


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
    """One setting over the views as a task (parallel: in this process or on Ray)."""

    label: str
    defines: tuple
    states: tuple


def views_task(task: ViewsTask) -> ViewFigures:
    return render_views(dict(task.defines), task.states)


@dataclass(frozen=True)
class TimingPass:
    """One timing pass as a task: every setting rendered over the views in turn, each render
    timed (a pass holds every setting, so a busy spell on a worker lands on all of them)."""

    settings: tuple  # each setting's defines, as define items
    states: tuple
    index: int = 0

    @property
    def label(self) -> str:
        return f"pass {self.index + 1}"


def timing_pass(task: TimingPass) -> list[list[float]]:
    """ms of each setting's render of each view (settings x views), the settings in turn.
    Each setting's program is compiled and its framebuffer made by one untimed render first."""
    renderers = [Renderer(defines=dict(items)) for items in task.settings]
    for renderer in renderers:
        renderer.render(task.states[0])
    times = []
    for renderer in renderers:
        row = []
        for state in task.states:
            start = time.perf_counter()
            renderer.render(state)
            row.append(1000.0 * (time.perf_counter() - start))
        times.append(row)
    return times


def run_sweep(
    states, rows: list[Setting], repeats: int = 5, check_reference: bool = False, runner=None, defines=None
) -> SweepResult:
    """Every setting over the views against the reference, each a task on `runner` (a
    parallel backend; None: this process), then `repeats` timing passes (TimingPass) on it;
    a setting's ms is the median of its passes, averaged over the views. `defines` apply to
    every setting and to the reference (a setting's own values, and the reference's march,
    win)."""
    runner = runner or parallel.InProcess()
    states, base = tuple(states), dict(defines or {})
    rows = [Setting(s.label, s.family, {**base, **s.defines}) for s in rows]
    marches = {step: {**base, **fixed_march(step)} for step in (REFERENCE_STEP, REFERENCE_CHECK_STEP)}
    references = [
        ViewsTask(f"reference (uniform {REFERENCE_STEP * 1000:g} mm march)", _items(marches[REFERENCE_STEP]), states)
    ]
    if check_reference:
        references.append(
            ViewsTask(
                f"reference check (uniform {REFERENCE_CHECK_STEP * 1000:g} mm march)",
                _items(marches[REFERENCE_CHECK_STEP]),
                states,
            )
        )
    tasks = references + [ViewsTask(s.label, _items(s.defines), states) for s in rows]
    figures = iter(runner.map(views_task, tasks, desc="sweep", unit="setting", stages=True))
    reference = next(figures)
    result = SweepResult(
        reference={"defines": marches[REFERENCE_STEP], "evaluations": reference.evaluations},
        rows=[],
        images={"reference": reference.images},
    )
    if check_reference:
        check = next(figures)
        psnr, ssim = image_error(reference.images, check.images)
        result.reference_check = {
            "defines": marches[REFERENCE_CHECK_STEP],
            "evaluations": check.evaluations,
            "psnr": psnr,
            "ssim": ssim,
        }
    for setting, views in zip(rows, figures):
        if setting.family == "default":
            result.images["default"] = views.images
        elif setting.label == VARIANT_LABELS["BP_CONE_THIN_GUARD"]:
            result.images["thin guard off"] = views.images
        result.rows.append(_row(setting, views, reference.images))
    passes = [TimingPass(tuple(_items(s.defines) for s in rows), states, i) for i in range(repeats)]
    timings = list(runner.map(timing_pass, passes, desc="sweep timing", unit="pass", stages=True))
    for r, row in enumerate(result.rows):
        row.ms = (
            float(np.mean([np.median([p[r][v] for p in timings]) for v in range(len(states))]))
            if timings
            else float("nan")
        )
    return _with_front(result)


def _items(defines: dict) -> tuple:
    return tuple(sorted(defines.items()))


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
