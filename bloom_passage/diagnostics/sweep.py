"""`bloom-passage sweep`: what each march setting costs against what it gets wrong (SPEC §8).

For each setting (step factor, step cap, minimum step, one at a time around the defaults)
the same views are rendered and compared with a converged reference (tiny steps, a large
cap, a small optical step): error as PSNR and SSIM (scikit-image), cost as mean field
evaluations per pixel (iterations + material samples, from the debug target: independent
of the machine) and ms per frame (median of repeated renders: this machine only). A
uniform fixed-step march (BP_FIXED_STEP) on the same axes shows what the adaptive step buys.
Writes sweep.csv, sweep.json and sweep.png (the front, the default marked).
"""

from __future__ import annotations

import csv
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import settings as build_settings
from ..cliutil import (add_cluster_arguments, add_verbose_argument, backend_from_args, nonnegative_int,
                       output_folder, positive_int, seed_int, travel_coordinate)
from ..images import save_png
from ..progress import progress, stage_line
from ..renderer import END, Renderer
from ..state import FrameState
from .budget import DEFAULT_T_HIGH
from .common import upscale, write_json
from .metrics import exhausted_mask, pareto_front


def fixed_march(length: float) -> dict:
    """A uniform march of `length` steps whose cap lets it reach BP_MAX_DIST."""
    cap = int(math.ceil(build_settings.value("BP_MAX_DIST") / length)) + 2
    return {"BP_FIXED_STEP": float(length), "BP_MAX_STEPS": cap}


# Converged reference: a uniform 5 mm march (half the petal sheet's FWHM). Not the adaptive
# rule made finer: its pixel-cone floor keeps steps a pixel wide at any factor, so it
# converges to itself, not to the integral (see README).
REFERENCE_STEP = 0.005
# Half that step, only to show the reference has converged (its PSNR to the reference).
REFERENCE_CHECK_STEP = 0.0025
# The label of each of the march's additions switched off alone (settings.glsl's "addition"s).
ESTIMATES_LABEL = "estimated head steps"
VARIANT_LABELS = {"BP_EXACT_BOUNDS": "exact bounds off", "BP_FOG_CONE": "fog cone off",
                  "BP_BLOOM_HEAD_BOUND": "fixed head bound", "BP_CONE_THIN_GUARD": "thin guard off"}


@dataclass
class Setting:
    label: str
    family: str            # default, factor, cap, min_step, combined, variant, estimates, article, fixed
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
    evaluations: float       # mean field evaluations per pixel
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
        return [Setting("default", "default"),
                Setting("factor 0.85", "factor", {"BP_STEP_FACTOR": 0.85}),
                Setting("cap 48", "cap", {"BP_MAX_STEPS": 48}),
                fixed_step(0.16)]
    out = [Setting("default", "default")]
    out += [Setting(f"factor {f:g}", "factor", {"BP_STEP_FACTOR": f}) for f in (0.45, 0.75, 0.85, 1.0)]
    out += [Setting(f"cap {c}", "cap", {"BP_MAX_STEPS": c}) for c in (32, 48, 64, 96, 192)]
    out += [Setting(f"min step {m:g}", "min_step", {"BP_MIN_STEP": m}) for m in (0.0035, 0.014, 0.028)]
    out += [Setting("factor 0.85 cap 96", "combined", {"BP_STEP_FACTOR": 0.85, "BP_MAX_STEPS": 96}),
            Setting("factor 0.85 min 0.014", "combined", {"BP_STEP_FACTOR": 0.85, "BP_MIN_STEP": 0.014}),
            Setting("factor 0.3 min 0.002", "combined", {"BP_STEP_FACTOR": 0.3, "BP_MIN_STEP": 0.002,
                                                         "BP_MAX_STEPS": 512})]
    # The march's four additions to the article's (README "The march"), off one at a time,
    # then all four off: the article's march.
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
        exhausted.append(100.0 * float(exhausted_mask(dbg.end_reason, dbg.transmittance, END.STEP_CAP,
                                                      DEFAULT_T_HIGH).mean()))
        if warm:
            renderer.render(state)        # compile the plain program outside any clock
    return ViewSet(renderer, images, float(np.mean(evaluations)), float(np.mean(iterations)),
                   float(np.mean(exhausted)))


def time_renders(renderers, states, repeats: int, show_progress: bool = True) -> list[float]:
    """Median ms per frame for each renderer, averaged over the views. Passes go round every
    setting in turn, so a busy spell on the machine lands on all of them alike."""
    times = [[[] for _ in states] for _ in renderers]
    passes = range(repeats)
    for _ in (progress(passes, repeats, "sweep timing", unit="pass", stages=True) if show_progress else passes):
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
    ssim = float(np.mean([structural_similarity(r, i, channel_axis=2, data_range=255)
                          for i, r in zip(images, references)]))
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
        tasks.append(ViewsTask("reference check", tuple(sorted(fixed_march(REFERENCE_CHECK_STEP).items())),
                               tuple(states), False))
    tasks += [ViewsTask(s.label, tuple(sorted(s.defines.items())), tuple(states), True, repeats) for s in rows]
    return iter(runner.map(views_task, tasks, desc="sweep", unit="setting"))


def run_sweep(states, rows: list[Setting], repeats: int = 5, check_reference: bool = False,
              runner=None) -> SweepResult:
    """Every setting over the views against the reference. runner: a parallel backend
    (parallel.py) renders each setting as a task, timed on its worker (the figures other than
    ms are the serial run's); without it, the renders run here and the timing passes go
    round every setting in turn."""
    if runner is not None:
        return _run_sweep_tasks(states, rows, repeats, check_reference, runner)
    stage_line(f"sweep: the reference (uniform {REFERENCE_STEP * 1000:g} mm march), {len(states)} views")
    reference = render_views(fixed_march(REFERENCE_STEP), states, warm=False)
    result = SweepResult(reference={"defines": fixed_march(REFERENCE_STEP), "evaluations": reference.evaluations},
                         rows=[], images={"reference": reference.images})
    if check_reference:
        stage_line(f"sweep: the reference check (uniform {REFERENCE_CHECK_STEP * 1000:g} mm march)")
        check = render_views(fixed_march(REFERENCE_CHECK_STEP), states, warm=False)
        psnr, ssim = image_error(reference.images, check.images)
        result.reference_check = {"defines": fixed_march(REFERENCE_CHECK_STEP), "evaluations": check.evaluations,
                                  "psnr": psnr, "ssim": ssim}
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
        label=setting.label, family=setting.family, step_factor=setting.value("BP_STEP_FACTOR"),
        max_steps=setting.value("BP_MAX_STEPS"), min_step=setting.value("BP_MIN_STEP"),
        fixed_step=setting.value("BP_FIXED_STEP"), evaluations=views.evaluations,
        iterations=views.iterations, psnr=psnr, ssim=ssim, exhausted_pct=views.exhausted_pct,
        defines=build_settings.resolve(setting.defines))


def _run_sweep_tasks(states, rows: list[Setting], repeats: int, check_reference: bool, runner) -> SweepResult:
    figures = _views_on(runner, states, rows, repeats, check_reference)
    reference = next(figures)
    result = SweepResult(reference={"defines": fixed_march(REFERENCE_STEP), "evaluations": reference.evaluations},
                         rows=[], images={"reference": reference.images})
    if check_reference:
        check = next(figures)
        psnr, ssim = image_error(reference.images, check.images)
        result.reference_check = {"defines": fixed_march(REFERENCE_CHECK_STEP), "evaluations": check.evaluations,
                                  "psnr": psnr, "ssim": ssim}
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
    front = pareto_front(np.array([result.rows[i].evaluations for i in adaptive]),
                         np.array([-result.rows[i].psnr for i in adaptive]))
    on_front = {adaptive[i] for i in front}
    for i, row in enumerate(result.rows):
        row.on_front = i in on_front
    return result


CSV_FIELDS = ("label", "family", "step_factor", "max_steps", "min_step", "fixed_step", "evaluations",
              "iterations", "ms", "psnr", "ssim", "exhausted_pct", "on_front")


def write_csv(path: Path, rows: list[SweepRow]) -> Path:
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=CSV_FIELDS)
        writer.writeheader()
        for row in rows:
            values = {k: getattr(row, k) for k in CSV_FIELDS}
            writer.writerow({k: (f"{v:.4f}" if isinstance(v, float) else v) for k, v in values.items()})
    return path


FAMILY_STYLE = {  # family: (colour, legend name)
    "factor": ("tab:blue", "step factor (0.60 default; it scales estimates only)"),
    "cap": ("tab:orange", "step cap (128 default)"),
    "min_step": ("tab:green", "minimum step (7 mm default)"),
    "combined": ("tab:purple", "combinations"),
    "variant": ("tab:brown", "one addition switched off"),
    "estimates": ("tab:olive", "petal, core, calyx estimates (before the bounds)"),
    "article": ("tab:pink", "article's march (all four off)"),
    "fixed": ("tab:red", "uniform fixed step"),
}
VARIANT_MARKERS = {"BP_EXACT_BOUNDS": "v", "BP_FOG_CONE": "^", "BP_BLOOM_HEAD_BOUND": "D",
                   "BP_CONE_THIN_GUARD": "X"}


def _short_label(row: SweepRow) -> str:
    words = row.label.split()
    if row.family == "fixed":
        return words[1]
    if row.family in ("variant", "estimates", "article", "combined"):
        return row.label
    return row.label.replace("min step ", "min ")


def _place_labels(ax, points, texts, colours, fontsize=7.0):
    """Greedy label placement in display space: each label takes the first of a ring of
    offsets around its point that overlaps no point and no label placed before it."""
    fig = ax.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    xy = ax.transData.transform(np.asarray(points, dtype=np.float64))
    taken = [(x - 4, y - 4, x + 4, y + 4) for x, y in xy]
    offsets = [(r * math.cos(a), r * math.sin(a)) for r in (9, 16, 24, 34, 46)
               for a in np.radians([30, -30, 150, -150, 90, -90, 0, 180, 60, -60, 120, -120])]
    for (x, y), text, colour in zip(xy, texts, colours):
        probe = fig.text(0.5, 0.5, text, fontsize=fontsize)    # measured in figure space
        bb = probe.get_window_extent(renderer)
        probe.remove()
        w, h = bb.width, bb.height
        choice = offsets[-1]
        for dx, dy in offsets:
            left = x + dx if dx >= 0 else x + dx - w
            bottom = y + dy - h / 2
            box = (left, bottom, left + w, bottom + h)
            if all(box[2] < t[0] or box[0] > t[2] or box[3] < t[1] or box[1] > t[3] for t in taken):
                choice = (dx, dy)
                taken.append(box)
                break
        dx, dy = choice
        ax.annotate(text, ax.transData.inverted().transform((x, y)), xytext=(dx * 72 / fig.dpi, dy * 72 / fig.dpi),
                    textcoords="offset points", fontsize=fontsize, color=colour,
                    ha="left" if dx >= 0 else "right", va="center",
                    arrowprops=dict(arrowstyle="-", color=colour, lw=0.5, alpha=0.6,
                                    shrinkA=0, shrinkB=2) if math.hypot(dx, dy) > 12 else None)


def plot(path: Path, result: SweepResult, title: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    rows = result.rows
    default = next(r for r in rows if r.family == "default")
    fig, axes = plt.subplots(2, 2, figsize=(15, 10.5))
    panels = ((axes[0, 0], "psnr", "PSNR to reference (dB)", "all settings", False),
              (axes[0, 1], "psnr", "PSNR to reference (dB)", "adaptive settings only (zoom), each labelled", True),
              (axes[1, 0], "ssim", "SSIM to reference", "all settings", False),
              (axes[1, 1], "ms", "ms per frame (median, this machine only)", "all settings", False))
    labels_to_place = []
    for ax, key, ylabel, subtitle, zoom in panels:
        for family, (colour, name) in FAMILY_STYLE.items():
            pts = sorted((r for r in rows if r.family == family), key=lambda r: r.evaluations)
            if not pts or (zoom and family == "fixed"):
                continue
            if family == "fixed":
                ax.plot([r.evaluations for r in pts], [getattr(r, key) for r in pts], "-s", color=colour,
                        label=name, ms=5, alpha=0.85)
            elif family == "variant":
                for r in pts:
                    ax.plot([r.evaluations], [getattr(r, key)], VARIANT_MARKERS.get(next(iter(r.defines), ""), "o"), color=colour,
                            ms=7, alpha=0.9, label=r.label)
            elif family == "article":
                ax.plot([r.evaluations for r in pts], [getattr(r, key) for r in pts], "P", color=colour, ms=10,
                        mec="black", mew=0.6, label=name)
            else:
                ax.plot([r.evaluations for r in pts], [getattr(r, key) for r in pts], "o", color=colour,
                        label=name, ms=5, alpha=0.85)
        front = sorted((r for r in rows if r.on_front), key=lambda r: r.evaluations)
        if key != "ms" and front:
            ax.plot([r.evaluations for r in front], [getattr(r, key) for r in front], "--", color="grey",
                    lw=1, label="adaptive front", zorder=1)
        ax.plot([default.evaluations], [getattr(default, key)], "*", color="gold", mec="black", mew=1.0, ms=20,
                label="default (bounds in full, 128, 7 mm, all four additions on)", zorder=5)
        labelled = [r for r in rows if r.family != "default" and (not zoom or r.family != "fixed")]
        if zoom:
            labelled = [r for r in labelled if r.family != "fixed"]
            pts = [(r.evaluations, getattr(r, key)) for r in labelled] + [(default.evaluations, getattr(default, key))]
            texts = [_short_label(r) for r in labelled] + ["DEFAULT"]
            colours = [FAMILY_STYLE[r.family][0] for r in labelled] + ["black"]
        else:
            fixed = [r for r in labelled if r.family == "fixed"]
            pts = [(r.evaluations, getattr(r, key)) for r in fixed]
            texts = [_short_label(r) + " m" for r in fixed]
            colours = [FAMILY_STYLE["fixed"][0]] * len(fixed)
        ax.set_xscale("log")
        ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 3.0, 5.0, 7.0)))
        ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("field evaluations per pixel (mean)")
        ax.set_ylabel(ylabel)
        ax.set_title(subtitle, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        if zoom:
            xs = [p[0] for p in pts]
            ys = [p[1] for p in pts]
            ax.set_xlim(min(xs) / 1.15, max(xs) * 1.3)     # room for the rightmost labels
            pad = 0.10 * (max(ys) - min(ys) or 1.0)
            ax.set_ylim(min(ys) - pad, max(ys) + pad)
        # Settings that land on the same point (a cap the rays never reach) share one label.
        merged: dict = {}
        for point, text, colour in zip(pts, texts, colours):
            key_xy = (round(point[0], 3), round(point[1], 4))
            if key_xy in merged:
                merged[key_xy][1].append(text)
            else:
                merged[key_xy] = (point, [text], colour)
        labels_to_place.append((ax, [m[0] for m in merged.values()], [" = ".join(m[1]) for m in merged.values()],
                                [m[2] for m in merged.values()]))
    handles, labels = axes[0, 0].get_legend_handles_labels()
    seen = {}
    for h, l in zip(handles, labels):
        seen.setdefault(l, h)
    fig.legend(seen.values(), seen.keys(), fontsize=9, loc="lower center", ncol=4, frameon=False)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0.0, 0.075, 1.0, 1.0))
    for ax, pts, texts, colours in labels_to_place:    # after the layout: placement is in pixels
        _place_labels(ax, pts, texts, colours)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def run(args) -> int:
    states = [FrameState(width=args.width, height=args.height, z=z, seed=args.seed).validate() for z in args.z]
    out_dir = Path(args.out_dir)          # made only once the states are known to be good
    with backend_from_args(args) as runner:
        result = run_sweep(states, settings(args.quick), repeats=args.repeats, check_reference=args.check_reference,
                           runner=runner if args.ray is not None else None)
    images = result.images
    rows = result.rows
    print(f"sweep: {len(rows)} settings, {len(states)} views {args.width}x{args.height}, seed {args.seed}; "
          f"reference {result.reference['evaluations']:.0f} evaluations/pixel"
          + (f", its PSNR to a finer one {result.reference_check['psnr']:.1f} dB"
             if result.reference_check else ""))
    print("setting                 evals/px   ms/frame   PSNR dB   SSIM    exhausted  front")
    for r in rows:
        print(f"{r.label:<22} {r.evaluations:8.1f} {r.ms:9.1f} {r.psnr:9.2f} {r.ssim:7.4f}"
              f" {r.exhausted_pct:8.2f}%  {'*' if r.on_front else ''}")
    out_dir.mkdir(parents=True, exist_ok=True)
    write_csv(out_dir / "sweep.csv", rows)
    payload = result.to_json()
    payload.update({"width": args.width, "height": args.height, "z": list(args.z), "seed": args.seed,
                    "repeats": args.repeats})
    write_json(out_dir / "sweep.json", payload)
    plot(out_dir / "sweep.png", result,
         f"March settings against a converged reference: {len(states)} views {args.width}x{args.height}, "
         f"seed {args.seed}, z {', '.join(f'{z:g}' for z in args.z)}")
    written = [out_dir / "sweep.csv", out_dir / "sweep.json", out_dir / "sweep.png"]
    if images and "default" in images:
        # Top: the default march; middle (when swept): the thin-sheet guard off, the
        # shredding it fixed; bottom: the reference both are measured against.
        strips = [np.concatenate(images[k], axis=1) for k in ("default", "thin guard off", "reference")
                  if k in images]
        gap = np.full((2, strips[0].shape[1], 3), 255, np.uint8)
        stacked = [part for strip in strips for part in (strip, gap)][:-1]
        written.append(save_png(upscale(np.concatenate(stacked, axis=0), 960), out_dir / "sweep-views.png"))
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


def register(sub) -> None:
    p = sub.add_parser("sweep", help="march settings: cost (evaluations, ms) against error to a reference",
                       description=__doc__)
    p.add_argument("--out-dir", type=output_folder, required=True,
                   help="folder for sweep.csv, sweep.json and sweep.png (made when they are written)")
    p.add_argument("--width", type=positive_int, default=128, help="pixels (default 128)")
    p.add_argument("--height", type=positive_int, default=72, help="pixels (default 72)")
    p.add_argument("--z", type=travel_coordinate, nargs="+", default=[6.0, 14.0, 23.0],
                   help="camera z of each view (default 6 14 23)")
    p.add_argument("--seed", type=seed_int, default=1, help="cavern seed (default 1)")
    p.add_argument("--repeats", type=nonnegative_int, default=5, help="timed renders per view, median kept (default 5; 0 skips)")
    p.add_argument("--quick", action="store_true", help="four settings only (a smoke run)")
    p.add_argument("--check-reference", action="store_true",
                   help="also render a reference with half the step and report its PSNR to the reference")
    add_cluster_arguments(p, "settings (a task each, timed on its worker)")
    add_verbose_argument(p)
    p.set_defaults(func=run)
