"""The check, from trees to verdicts: each tree's worker measures every view of the suite (the
baseline's figures read from the accepted file or the cache when they are there), the two
trees' displayed frames are timed interleaved in one run, and every measure is decided
(decide.py). No CLI here: commands/check.py reads the options and writes the reports."""

from __future__ import annotations

import hashlib
import json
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
from .baseline import Accepted, view_key
from .decide import Verdict, decide, timing_measure, view_measure
from .session import TreeWorker
from .suite import MEASURES, PICTURE_CHANGE, Suite, View
from .views import ViewFigures

CACHE_KIND = "check"


@dataclass
class Baseline:
    """Where the baseline comes from: a tree to render (shaders), and/or the accepted file's
    figures for it."""

    label: str
    shaders: Path | None
    sha: str | None = None
    accepted: Accepted | None = None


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


def _cache_key(digest: str, suite: Suite, renderer: str, view: View, what: str) -> str:
    payload = {"digest": digest, "suite": suite.digest(), "renderer": renderer, "view": view.key(), "what": what}
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:24]


def _cache_paths(key: str) -> tuple[Path, Path]:
    folder = cache.location() / CACHE_KIND
    return folder / f"{key}.json", folder / f"{key}.npz"


def _store(key: str, figures: dict | None, npz: Path) -> None:
    """Keep a baseline view's figures and frames in the cache (renamed into place, whole)."""
    json_path, npz_path = _cache_paths(key)
    try:
        json_path.parent.mkdir(parents=True, exist_ok=True)
        part = npz_path.with_name(f".{npz_path.name}.{os.getpid()}.part")
        shutil.copyfile(npz, part)
        os.replace(part, npz_path)
        if figures is not None:
            part = json_path.with_name(f".{json_path.name}.{os.getpid()}.part")
            part.write_text(json.dumps(figures))
            os.replace(part, json_path)
    except OSError as exc:
        cache.warn(f"{json_path.parent}: check figures not stored ({exc.strerror or exc})")


def _load(key: str, want_figures: bool) -> tuple[dict | None, dict | None]:
    json_path, npz_path = _cache_paths(key)
    try:
        figures = json.loads(json_path.read_text()) if want_figures else None
        with np.load(npz_path) as data:
            frames = {name: data[name] for name in data.files}
        return figures, frames
    except (OSError, ValueError, KeyError):
        return None, None


def _frames_of(npz: Path) -> dict:
    with np.load(npz) as data:
        return {name: data[name] for name in data.files}


def picture_change(base: np.ndarray, cand: np.ndarray) -> tuple[float, list[float]]:
    """Mean FLIP between the two trees' frames, and each frame's."""
    maps = np.stack([flip_map(b, c) for b, c in zip(base, cand)])
    return float(maps.mean()), maps.mean(axis=(1, 2)).tolist()


def _timing(suite: Suite, workers: list[TreeWorker]) -> dict[str, list[float]]:
    """Each tree's default pipeline over the timing states, frame k of every tree in turn (the
    order alternating frame to frame, so neither tree always draws first); frame 0 compiles."""
    states = [asdict(s) for s in suite.timing_states()]
    if not states:
        return {}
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
    say: Callable[[str], None] = lambda line: None,
) -> CheckResult:
    began = time.monotonic()
    scratch = Path(tempfile.mkdtemp(prefix="bloom-check-"))
    workers: list[TreeWorker] = []
    try:
        cand = TreeWorker("candidate", candidate)
        workers.append(cand)
        renderer = cand.hello["renderer"]
        base = TreeWorker("baseline", baseline.shaders) if baseline.shaders is not None else None
        if base is not None:
            workers.append(base)
        base_digest = base.hello["digest"] if base else (baseline.accepted.shader_digest if baseline.accepted else "")
        stored = baseline.accepted.figures_for(renderer, suite.digest()) if baseline.accepted else None
        if stored is not None and baseline.accepted.shader_digest != base_digest and base is not None:
            stored = None  # the file's figures are of other shaders than the tree found
        caching = use_cache and cache.usable()
        source = "accepted file" if stored else "measured"
        views = list(suite.views)
        base_figures, cand_figures, pictures = [], [], []
        for index, view in enumerate(views):
            say(f"check: view {index + 1}/{len(views)} ({view.label}): candidate")
            out = scratch / f"candidate-{index}.npz"
            cand_figures.append(
                ViewFigures.from_json(
                    cand.ask(op="measure", view=view.key(), run=asdict(suite.run), out=str(out), cache=use_cache)
                )
            )
            cand_frames = _frames_of(out)
            base_frames = None
            if stored is not None and view_key(view.key()) in stored:
                figures = ViewFigures.from_json(stored[view_key(view.key())])
                if base is not None:
                    key = _cache_key(base_digest, suite, renderer, view, "frames")
                    _, base_frames = _load(key, False) if caching else (None, None)
                    if base_frames is None:
                        say(f"check: view {index + 1}/{len(views)}: the accepted baseline's frames")
                        out = scratch / f"baseline-{index}.npz"
                        base.ask(op="frames", view=view.key(), run=asdict(suite.run), out=str(out))
                        base_frames = _frames_of(out)
                        if caching:
                            _store(key, None, out)
            elif base is not None:
                key = _cache_key(base_digest, suite, renderer, view, "measure")
                loaded, base_frames = _load(key, True) if caching else (None, None)
                if loaded is None:
                    say(f"check: view {index + 1}/{len(views)}: baseline")
                    out = scratch / f"baseline-{index}.npz"
                    loaded = base.ask(
                        op="measure", view=view.key(), run=asdict(suite.run), out=str(out), cache=use_cache
                    )
                    base_frames = _frames_of(out)
                    if caching:
                        _store(key, loaded, out)
                elif source == "measured":
                    source = "cache"
                figures = ViewFigures.from_json(loaded)
            else:
                raise ValueError(
                    f"the accepted baseline has no figures for view {view.label} on this renderer "
                    f"({renderer}), and its commit {baseline.sha or '?'} could not be found to measure"
                )
            base_figures.append(figures)
            if base_frames is not None:
                change, series = picture_change(base_frames["default"], cand_frames["default"])
                figures.figures[PICTURE_CHANGE], figures.series[PICTURE_CHANGE] = 0.0, [0.0] * len(series)
                cand_figures[-1].figures[PICTURE_CHANGE] = change
                cand_figures[-1].series[PICTURE_CHANGE] = series
            pictures.append(
                ViewPictures(
                    cand_frames["default"],
                    None if base_frames is None else base_frames["default"],
                    cand_frames["raw_middle"],
                    cand_frames["film_middle"],
                )
            )
        timing = {}
        if base is not None and suite.timing.views:
            say(
                f"check: timing {len(suite.timing_states())} views x {suite.timing.frames} frames, both trees "
                "interleaved"
            )
            timing = _timing(suite, [base, cand])
        verdicts = []
        labels = [v.label for v in views]
        for name, measure in MEASURES.items():
            tolerance = suite.tolerances[name]
            if measure.timing:
                verdicts.append(
                    timing_measure(measure, tolerance, timing.get("baseline", []), timing.get("candidate", []))
                )
                continue
            have = [i for i in range(len(views)) if name in base_figures[i].figures and name in cand_figures[i].figures]
            if not have:
                verdicts.append(
                    Verdict(
                        name,
                        measure.label,
                        measure.unit,
                        measure.unit,
                        tolerance.tolerance,
                        tolerance.gate,
                        None,
                        None,
                        None,
                        None,
                        note="needs the baseline's frames (render it with --baseline REF)",
                    )
                )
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
        decide(verdicts, suite.run.significance)
        return CheckResult(
            suite,
            quick,
            {"shaders": str(candidate), "digest": cand.hello["digest"], "renderer": renderer},
            {
                "label": baseline.label,
                "shaders": str(baseline.shaders) if baseline.shaders else None,
                "commit": baseline.sha,
                "digest": base_digest,
                "figures": source,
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
        for worker in workers:
            worker.close()
        shutil.rmtree(scratch, ignore_errors=True)
