"""The check, from trees to verdicts. Every view of the suite is a task for each tree
(ViewTask: measure its figures and frames, or only the default pipeline's frames where the
accepted file holds the figures), run by a parallel backend (bloom_passage.parallel: here, one
task after another, or spread over Ray workers with --ray); a task's kernel hands it to that
tree's worker process (session.TreeWorker, one per tree and process). The baseline's figures
come from the accepted file or the cache when they are there. The two trees' displayed frames
are then timed here, interleaved in one run, and every measure is decided (decide.py). No CLI
here: commands/check.py reads the options and writes the reports."""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .. import cache
from ..diagnostics.metrics import flip_map
from ..trees import shader_digest
from .baseline import Accepted, view_key
from .decide import Verdict, decide, timing_measure, view_measure
from .session import TreeWorker
from .store import cache_key, load, store
from .suite import MEASURES, PICTURE_CHANGE, Run, Suite, View
from .views import ViewFigures


@dataclass
class Baseline:
    """Where the baseline comes from: a tree to render (shaders), and/or the accepted file's
    figures for it."""

    label: str
    shaders: Path | None
    sha: str | None = None
    accepted: Accepted | None = None


# ---------------------------------------------------------------------------- tasks and their kernel
_WORKERS: dict[tuple[str, str], TreeWorker] = {}  # (tree, shader digest) -> this process's worker
_SCRATCH: list[Path] = []


def _close_workers() -> None:
    for worker in _WORKERS.values():
        worker.close()
    _WORKERS.clear()
    for folder in _SCRATCH:
        shutil.rmtree(folder, ignore_errors=True)
    _SCRATCH.clear()


atexit.register(_close_workers)


def folder_files(folder: Path) -> tuple[tuple[str, str], ...]:
    """A shader folder's files as text, for a worker on another machine (--ray)."""
    return tuple(
        (p.name, p.read_text(encoding="utf-8"))
        for p in sorted(Path(folder).iterdir())
        if p.is_file() and not p.name.startswith(".")
    )


def _scratch() -> Path:
    if not _SCRATCH:
        _SCRATCH.append(Path(tempfile.mkdtemp(prefix="bloom-check-")))
    return _SCRATCH[0]


def tree_worker(name: str, shaders: str, digest: str, files: tuple = ()) -> TreeWorker:
    """This process's worker for tree `name` (two trees of one digest get one each, so that
    both are timed alike) from its folder here, or (files given and the folder not here with
    that digest) from the files written to a scratch folder first."""
    if (name, digest) not in _WORKERS:
        folder = Path(shaders)
        if files and not (folder.is_dir() and shader_digest(folder) == digest):
            folder = _scratch() / f"shaders-{digest[:16]}"
            folder.mkdir(parents=True, exist_ok=True)
            for file, text in files:
                (folder / file).write_text(text, encoding="utf-8")
        _WORKERS[name, digest] = TreeWorker(name, folder)
    return _WORKERS[name, digest]


@dataclass(frozen=True)
class ViewTask:
    """One tree's work on one view: "measure" (figures and frames) or "frames" (the default
    pipeline's frames only)."""

    tree: str
    shaders: str
    digest: str
    view: tuple
    run: tuple
    op: str = "measure"
    cache: bool = True
    files: tuple = ()

    @property
    def label(self) -> str:
        return f"{self.tree}, {View(**dict(self.view)).label}"


def view_task(task: ViewTask) -> dict:
    """The kernel: the task done by its tree's worker; {"renderer", "figures" (measure only),
    "frames": {name: array}}."""
    worker = tree_worker(task.tree, task.shaders, task.digest, task.files)
    out = _scratch() / f"{task.tree}-{os.getpid()}-{hashlib.sha1(repr(task.view).encode()).hexdigest()[:12]}.npz"
    request = {"view": dict(task.view), "run": dict(task.run), "out": str(out)}
    answer = worker.ask(op=task.op, cache=task.cache, **request)
    with np.load(out) as data:
        frames = {name: data[name] for name in data.files}
    out.unlink(missing_ok=True)
    return {"renderer": worker.hello["renderer"], "figures": answer if task.op == "measure" else None, "frames": frames}


def _task(
    tree: str, shaders: Path, digest: str, view: View, run: Run, op: str, use_cache: bool, remote: bool
) -> ViewTask:
    return ViewTask(
        tree,
        str(shaders),
        digest,
        tuple(sorted(view.key().items())),
        tuple(sorted(asdict(run).items())),
        op,
        use_cache,
        folder_files(shaders) if remote else (),
    )


# ---------------------------------------------------------------------------- results
@dataclass
class ViewPictures:
    """A view's frames for the report: each tree's default frames (None where the baseline
    was not rendered) and the candidate's raw and film middle frames."""

    candidate: np.ndarray
    baseline: np.ndarray | None
    raw_middle: np.ndarray
    film_middle: np.ndarray


@dataclass
class CheckResult:
    suite: Suite
    quick: bool
    candidate: dict
    baseline: dict
    views: list[View]
    base_figures: list[ViewFigures]
    cand_figures: list[ViewFigures]
    verdicts: list[Verdict]
    pictures: list[ViewPictures] = field(repr=False, default_factory=list)
    timing: dict = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def regressions(self) -> list[Verdict]:
        return [v for v in self.verdicts if v.regression]

    def verdict(self, name: str) -> Verdict:
        return next(v for v in self.verdicts if v.measure == name)

    def to_json(self) -> dict:
        return {
            "passed": not self.regressions,
            "regressions": [v.measure for v in self.regressions],
            "quick": self.quick,
            "suite": self.suite.path,
            "candidate": self.candidate,
            "baseline": self.baseline,
            "views": [{**v.key(), "label": v.label} for v in self.views],
            "verdicts": [asdict(v) | {"verdict": v.verdict} for v in self.verdicts],
            "figures": {
                "baseline": [f.to_json() for f in self.base_figures],
                "candidate": [f.to_json() for f in self.cand_figures],
            },
            "timing": self.timing,
            "seconds": self.seconds,
        }


# ---------------------------------------------------------------------------- the run
def picture_change(base: np.ndarray, cand: np.ndarray) -> tuple[float, list[float]]:
    """Mean FLIP between the two trees' frames, and each frame's."""
    maps = np.stack([flip_map(b, c) for b, c in zip(base, cand)])
    return float(maps.mean()), maps.mean(axis=(1, 2)).tolist()


def _timing(suite: Suite, workers: list[TreeWorker]) -> dict[str, list[float]]:
    """Each tree's default pipeline over the timing states, frame k of every tree in turn (the
    order alternating frame to frame, so neither tree always draws first); frame -1 compiles
    and is not counted."""
    states = [asdict(s) for s in suite.timing_states()]
    for worker in workers:
        worker.ask(op="timing", states=states, fps=suite.run.fps)
    seconds = {worker.name: [] for worker in workers}
    for k in range(-1, suite.timing.frames):
        for index in range(len(states)):
            order = workers if (k + index) % 2 == 0 else workers[::-1]
            for worker in order:
                spent = worker.ask(op="frame", index=index, k=k)["seconds"]
                if k >= 0:
                    seconds[worker.name].append(spent)
    return seconds


def run_check(
    suite: Suite,
    candidate: Path,
    baseline: Baseline,
    *,
    quick: bool = False,
    use_cache: bool = True,
    runner=None,
    say: Callable[[str], None] = lambda line: None,
) -> CheckResult:
    """Measure and decide. runner: a parallel backend (bloom_passage.parallel.backend: Ray
    with --ray); None runs every task here."""
    from ..parallel import InProcess

    began = time.monotonic()
    desc = (lambda what: f"check: {what}") if say is not None else (lambda what: None)
    say = say or (lambda line: None)
    runner = runner or InProcess()
    remote = not isinstance(runner, InProcess)
    views, run = list(suite.views), suite.run
    cand_digest = shader_digest(candidate)
    base_digest = (
        shader_digest(baseline.shaders)
        if baseline.shaders is not None
        else (baseline.accepted.shader_digest if baseline.accepted else "")
    )
    try:
        say(f"check: the candidate, {len(views)} views" + (f" on {runner.workers} Ray workers" if remote else ""))
        cand_results = list(
            runner.map(
                view_task,
                [_task("candidate", candidate, cand_digest, v, run, "measure", use_cache, remote) for v in views],
                desc=desc("candidate"),
                unit="view",
            )
        )
        renderer = cand_results[0]["renderer"]
        stored = baseline.accepted.figures_for(renderer, suite.digest()) if baseline.accepted else None
        if stored is not None and baseline.shaders is not None and baseline.accepted.shader_digest != base_digest:
            stored = None  # the file's figures are of other shaders than the tree found
        caching = use_cache and cache.usable()
        base_figures: list[ViewFigures | None] = [None] * len(views)
        base_frames: list[dict | None] = [None] * len(views)
        needed, sources = [], set()
        for index, view in enumerate(views):
            if stored is not None and view_key(view.key()) in stored:
                base_figures[index] = ViewFigures.from_json(stored[view_key(view.key())])
                sources.add("accepted file")
                what = "frames"
            else:
                what = "measure"
            if baseline.shaders is None:
                if base_figures[index] is None:
                    raise ValueError(
                        f"the accepted baseline has no figures for view {view.label} on this renderer "
                        f"({renderer}), and its commit {baseline.sha or '?'} is not here to measure"
                    )
                continue
            key = cache_key(base_digest, suite, renderer, view, what)
            figures, frames = load(key, what == "measure") if caching else (None, None)
            if frames is not None:
                base_frames[index] = frames
                if what == "measure":
                    base_figures[index] = ViewFigures.from_json(figures)
                    sources.add("cache")
            else:
                needed.append((index, key, what))
        if needed:
            say(f"check: the baseline, {len(needed)} views")
            tasks = [
                _task("baseline", baseline.shaders, base_digest, views[i], run, what, use_cache, remote)
                for i, _, what in needed
            ]
            for (index, key, what), result in zip(
                needed, runner.map(view_task, tasks, desc=desc("baseline"), unit="view")
            ):
                base_frames[index] = result["frames"]
                if what == "measure":
                    base_figures[index] = ViewFigures.from_json(result["figures"])
                    sources.add("measured")
                if caching:
                    store(key, result["figures"], result["frames"])
        cand_figures = [ViewFigures.from_json(r["figures"]) for r in cand_results]
        pictures = []
        for index, (result, frames) in enumerate(zip(cand_results, base_frames)):
            if frames is not None:
                change, series = picture_change(frames["default"], result["frames"]["default"])
                base_figures[index].figures[PICTURE_CHANGE] = 0.0
                base_figures[index].series[PICTURE_CHANGE] = [0.0] * len(series)
                cand_figures[index].figures[PICTURE_CHANGE] = change
                cand_figures[index].series[PICTURE_CHANGE] = series
            pictures.append(
                ViewPictures(
                    result["frames"]["default"],
                    None if frames is None else frames["default"],
                    result["frames"]["raw_middle"],
                    result["frames"]["film_middle"],
                )
            )
        timing = {}
        if baseline.shaders is not None and suite.timing.views:
            say(f"check: timing, {suite.timing.views} view(s) x {suite.timing.frames} frames, both trees interleaved")
            workers = [
                tree_worker("baseline", str(baseline.shaders), base_digest),
                tree_worker("candidate", str(candidate), cand_digest),
            ]
            timing = _timing(suite, workers)
        verdicts = _verdicts(suite, views, base_figures, cand_figures, timing)
        return CheckResult(
            suite,
            quick,
            {"shaders": str(candidate), "digest": cand_digest, "renderer": renderer},
            {
                "label": baseline.label,
                "shaders": str(baseline.shaders) if baseline.shaders else None,
                "commit": baseline.sha,
                "digest": base_digest,
                "figures": " and ".join(sorted(sources)),
            },
            views,
            base_figures,
            cand_figures,
            verdicts,
            pictures,
            {name: [1000.0 * s for s in values] for name, values in timing.items()},
            time.monotonic() - began,
        )
    finally:
        _close_workers()


def _verdicts(suite: Suite, views: list[View], base_figures, cand_figures, timing: dict) -> list[Verdict]:
    verdicts, labels = [], [v.label for v in views]
    for name, measure in MEASURES.items():
        tolerance = suite.tolerances[name]
        if measure.timing:
            verdicts.append(timing_measure(measure, tolerance, timing.get("baseline", []), timing.get("candidate", [])))
            continue
        have = [i for i in range(len(views)) if name in base_figures[i].figures and name in cand_figures[i].figures]
        if not have:
            verdicts.append(Verdict.of(measure, tolerance, note="needs the baseline's frames (its tree was not found)"))
            continue
        verdicts.append(
            view_measure(
                measure,
                tolerance,
                [labels[i] for i in have],
                [base_figures[i].figures for i in have],
                [cand_figures[i].figures for i in have],
                [base_figures[i].series for i in have],
                [cand_figures[i].series for i in have],
                suite.run.significance,
            )
        )
    return decide(verdicts, suite.run.significance)
