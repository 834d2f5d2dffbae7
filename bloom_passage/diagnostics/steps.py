"""`bloom-passage steps`: is the distance the march claims empty really empty? (SPEC §8, §10)

The article's d_macro is a proximity estimate, not a signed distance bound; ours is made of
true lower bounds only (petals, core and calyx included), unless a variant brings the
estimates back. At sampled empty points (sigma_t <= BP_SIGMA_MATERIAL) the probe reads the
claimed distance, BP_STEP_FACTOR * d_macro (exact bounds enter d_macro divided by the
factor, so they are claimed in full, and estimate_claims counts the claims an estimate set);
this splits it into 64 sub-steps along one random direction and looks for material (sigma_t
above the threshold) at each: the article's test (8.06% before the wall fix, 0.29% after),
reported as violation_pct with the worst ratio (distance to the material / claimed distance).
One direction per point gives a lower bound on the violation rate, as in the article.

Apart from that, min_step_pct counts the points where the claim held but the step the march
takes (marchStep(), without the pixel cone) is the 7 mm BP_MIN_STEP floor, longer than the
claim, and lands in material. The floor is below the sheet's thickness, so this is how the
march enters material, by design: not a violation of the distance claim.

Points are stratified, a quarter each: inside flower head bounds, around stems, near the
wall, and anywhere in the passage, so the terms that own d_macro near material are all
tested, not only empty air.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import parallel, settings
from ..probe import Probe, owners, terms
from ..progress import progress
from .metrics import breakdown, first_material_index, step_violations

SUBSTEPS = 64
DEFAULT_SAMPLES = 20000
# 50x the default: 20000 samples take 2 s per factor on 2 cores, so this is about 2 minutes
# and a few hundred MB; 100 M would need tens of GB before the first draw.
MAX_SAMPLES = 1_000_000
SWEEP_FACTORS = (0.45, 0.60, 0.75, 0.85)
STRATA = ("head", "stem", "wall", "air")


@dataclass
class StepSamples:
    """Sample points and their test directions: fixed across step factors for paired runs."""

    points: np.ndarray  # (N, 3)
    directions: np.ndarray  # (N, 3) unit
    stratum: np.ndarray  # (N,) index into STRATA


def _unit_vectors(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _perpendicular_basis(axis):
    axis = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    helper = np.where(np.abs(axis[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(axis, e1)


def _candidates(probe, stratum: str, n: int, z_lo: float, z_hi: float, cells: dict, rng) -> np.ndarray:
    if stratum == "head":
        # uniform inside each head's bound as the march takes it (the probe's extent)
        pick = rng.integers(0, len(cells["center"]), n)
        radius = cells["extent"][pick] * rng.random(n) ** (1.0 / 3.0)
        return cells["center"][pick] + _unit_vectors(rng, n) * radius[:, None]
    if stratum == "stem":
        pick = rng.integers(0, len(cells["center"]), n)
        a, c = cells["anchor"][pick], cells["center"][pick]
        e1, e2 = _perpendicular_basis(c - a)
        along = rng.random(n)[:, None]
        angle = rng.random(n) * 2.0 * math.pi
        radius = 0.12 * rng.random(n)  # up to a few stem radii off the axis
        offset = (np.cos(angle)[:, None] * e1 + np.sin(angle)[:, None] * e2) * radius[:, None]
        return a + along * (c - a) + offset
    z = rng.uniform(z_lo, z_hi, n)
    centre = probe.camera(z)["origin"]  # the camera path is the cavern's centre line C(z)
    angle = rng.random(n) * 2.0 * math.pi
    if stratum == "wall":
        radius = rng.uniform(1.5, 2.9, n)  # R(z, theta) spans about 1.8..2.75, plus wallEdge
    else:
        radius = 2.3 * np.sqrt(rng.random(n))
    return np.column_stack([centre[:, 0] + radius * np.cos(angle), centre[:, 1] + radius * np.sin(angle), z])


def sample_points(probe, samples: int, z: float, rng, depth: float = 11.0) -> StepSamples:
    """`samples` empty points in the passage from z - 1 to z + depth, a quarter per stratum."""
    z_lo, z_hi = z - 1.0, z + depth
    constants = probe.constants()
    cell_lz, sectors = constants["cell_lz"], constants["sectors"]
    sigma_material = settings.value("BP_SIGMA_MATERIAL", probe.defines)
    rings = np.arange(math.floor(z_lo / cell_lz + 0.5), math.floor(z_hi / cell_lz + 0.5) + 1)
    cells = probe.cells(np.repeat(rings, sectors), np.tile(np.arange(sectors), len(rings)))
    quotas = [samples // len(STRATA) + (1 if i < samples % len(STRATA) else 0) for i in range(len(STRATA))]
    points, labels = [], []
    for index, (stratum, quota) in enumerate(zip(STRATA, quotas)):
        kept = np.zeros((0, 3))
        for _ in range(50):  # bounded: rejection keeps a healthy share each round
            if len(kept) >= quota:
                break
            cand = _candidates(probe, stratum, max(2 * (quota - len(kept)), 64), z_lo, z_hi, cells, rng)
            sigma = probe.scene(cand)["sigma"]
            kept = np.vstack([kept, cand[sigma <= sigma_material]])
        if len(kept) < quota:
            raise ValueError(f"could not find {quota} empty points in the {stratum} stratum")
        points.append(kept[:quota])
        labels.append(np.full(quota, index))
    points = np.vstack(points)
    return StepSamples(points=points, directions=_unit_vectors(rng, len(points)), stratum=np.concatenate(labels))


def _first_material(probe, points, directions, length, chunk, desc):
    """Split `length` (per point) into SUBSTEPS sub-steps along `directions`: the first
    sub-step with material (1-based, 0 if none), whether the end point is empty, and the
    material with the largest share of sigma_t at that sub-step (an index into probe.terms())."""
    sigma_material = settings.value("BP_SIGMA_MATERIAL", probe.defines)
    n = len(points)
    first = np.zeros(n, dtype=np.int64)
    term = np.zeros(n, dtype=np.int64)
    end_empty = np.ones(n, dtype=bool)
    fractions = np.arange(1, SUBSTEPS + 1) / SUBSTEPS
    starts = range(0, n, chunk)
    for start in progress(starts, len(starts), desc, unit="chunk"):
        sl = slice(start, min(start + chunk, n))
        m = sl.stop - sl.start
        sub = points[sl, None, :] + directions[sl, None, :] * (length[sl, None, None] * fractions[None, :, None])
        fields = probe.scene(sub.reshape(-1, 3))
        material = (fields["sigma"] > sigma_material).reshape(m, SUBSTEPS)
        first[sl] = first_material_index(material)
        end_empty[sl] = ~material[:, -1]
        hit = np.flatnonzero(first[sl] > 0)
        if hit.size:
            term[sl.start + hit] = fields["term"][hit * SUBSTEPS + (first[sl][hit] - 1)]
    return first, end_empty, term


@dataclass
class StepReport:
    """The step test over a set of samples (see measure)."""

    samples: int
    violations: int
    worst_ratio: float | None
    median_ratio: float | None
    tunnel_pct: float
    by_material: dict[str, int]
    by_owner: dict[str, int]
    estimate_claims: int  # samples whose claim an estimate set (not a bound)
    min_step_violations: int
    min_step_by_material: dict[str, int]
    min_step_share: float
    mean_claimed: float
    mean_step: float
    by_stratum: dict[str, dict]
    worst: dict | None
    factor: float = 0.0
    seed: int = 0
    z: float = 0.0
    time: float = 0.0
    substeps: int = SUBSTEPS
    defines: dict = field(default_factory=dict)

    @property
    def violation_pct(self) -> float:
        return 100.0 * self.violations / self.samples if self.samples else float("nan")

    @property
    def min_step_pct(self) -> float:
        return 100.0 * self.min_step_violations / self.samples if self.samples else float("nan")

    def to_json(self) -> dict:
        out = {name: getattr(self, name) for name in self.__dataclass_fields__}
        out.update(violation_pct=self.violation_pct, min_step_pct=self.min_step_pct)
        return out


def measure(probe, s: StepSamples, chunk: int = 16384, desc: str = "steps") -> StepReport:
    """The article's test at each point, plus what the march's minimum step adds.

    violation_pct (the article's definition): the claimed distance, factor * d_macro (the
    probe's "claimed"), split into 64 sub-steps along the point's direction, holds material.
    worst_ratio is the smallest (distance to that material / claimed distance).

    min_step_pct: the claim held, but the step the march takes is longer than the claim
    because of the BP_MIN_STEP floor (7 mm, below the 9.9 mm sheet) and that step lands in
    material. That is how the march enters material, by design, not a wrong distance claim,
    so it is reported apart. (A claim above BP_MAX_STEP only makes the step shorter.)
    tunnel_pct: claim violations whose end point is empty again: the claim crossed material.
    """

    owner_names, term_names = owners(), terms()
    at = probe.scene(s.points)
    # d_macro < 0 (inside the wall's edge margin, still below the material threshold) claims
    # nothing: no distance to test, and the floor step is all the march takes there.
    claimed = np.maximum(at["claimed"].astype(np.float64), 0.0)
    step = at["step"].astype(np.float64)
    owner = at["owner"]
    n = len(s.points)
    # The claim is min(factor * estimate, bound) (march.glsl); the article's march has
    # estimates only.
    factor = settings.value("BP_STEP_FACTOR", probe.defines)
    if settings.value("BP_EXACT_BOUNDS", probe.defines):
        estimated = at["estimate"].astype(np.float64) * factor < at["bound"]
    else:
        estimated = np.ones(n, dtype=bool)
    first, end_empty, term = _first_material(probe, s.points, s.directions, claimed, chunk, desc)
    summary = step_violations(first, SUBSTEPS)
    violating = first > 0
    # The floor's extra reach: only where the step the march takes is longer than the claim.
    floor = step > claimed * (1.0 + 1e-4) + 1e-9
    floor_first = np.zeros(n, dtype=np.int64)
    floor_term = np.zeros(n, dtype=np.int64)
    extra = np.flatnonzero(floor & ~violating)
    if extra.size:
        f, _, t = _first_material(probe, s.points[extra], s.directions[extra], step[extra], chunk, desc + " floor")
        floor_first[extra], floor_term[extra] = f, t
    min_step_hit = floor_first > 0
    by_stratum = {}
    for index, name in enumerate(STRATA):
        mask = s.stratum == index
        count = max(int(mask.sum()), 1)
        by_stratum[name] = {
            "samples": int(mask.sum()),
            "violations": int((violating & mask).sum()),
            "violation_pct": 100.0 * float((violating & mask).sum()) / count,
            "min_step_pct": 100.0 * float((min_step_hit & mask).sum()) / count,
        }
    worst = None
    if summary.violations:
        i = int(np.flatnonzero(violating)[np.argmin(first[violating])])
        worst = {
            "point": s.points[i],
            "direction": s.directions[i],
            "claimed": claimed[i],
            "step": step[i],
            "d_macro": float(at["d_macro"][i]),
            "owner": owner_names[owner[i]],
            "material": term_names[term[i]],
            "ratio": first[i] / SUBSTEPS,
        }
    return StepReport(
        samples=summary.samples,
        violations=summary.violations,
        worst_ratio=summary.worst_ratio,
        median_ratio=float(np.median(summary.ratios)) if summary.violations else None,
        tunnel_pct=100.0 * int((violating & end_empty).sum()) / max(n, 1),
        by_material=breakdown(term, term_names, violating),
        by_owner=breakdown(owner, owner_names, violating),
        estimate_claims=int(estimated.sum()),
        min_step_violations=int(min_step_hit.sum()),
        min_step_by_material=breakdown(floor_term, term_names, min_step_hit),
        min_step_share=float(floor.mean()),
        mean_claimed=float(claimed.mean()),
        mean_step=float(step.mean()),
        by_stratum=by_stratum,
        worst=worst,
    )


def run_factor(
    factor: float, samples: int, seed: int, z: float, time: float, defines=None, points: StepSamples | None = None
) -> tuple[StepReport, StepSamples]:
    """The step test at one factor; pass the points of an earlier run to compare factors
    on the same points and directions."""

    defines = dict(defines or {})
    defines["BP_STEP_FACTOR"] = float(factor)
    probe = Probe(seed=seed, z=z, time=time, defines=defines)
    if points is None:
        points = sample_points(probe, samples, z, np.random.default_rng(seed))
    result = measure(probe, points, desc=f"factor {factor:g}")
    result.factor, result.seed, result.z, result.time = float(factor), seed, z, time
    result.defines = dict(probe.defines)
    return result, points


@dataclass
class StepTotals:
    """The counts of several step tests summed (run_many)."""

    samples: int
    violations: int
    estimate_claims: int
    min_step_violations: int
    by_material: dict[str, int]
    worst_ratio: float | None


@dataclass
class StepRuns:
    """The step test at one factor for every (seed, z), each run with its own points."""

    factor: float
    seeds: list[int]
    z: list[float]
    time: float
    samples_per_run: int
    defines: dict
    total: StepTotals
    runs: list[StepReport]


@dataclass(frozen=True)
class StepsTask:
    """One (seed, z) run of the step test, as a task (parallel.py), labelled (as sweep's
    ViewsTask) for the errors of a run that fails."""

    label: str
    factor: float
    samples: int
    seed: int
    z: float
    time: float
    defines: tuple = ()


def steps_task(task: StepsTask) -> StepReport:
    return run_factor(task.factor, task.samples, task.seed, task.z, task.time, dict(task.defines))[0]


def run_many(factor: float, samples: int, seeds, zs, time: float, defines=None, runner=None, on_run=None) -> StepRuns:
    """The step test at one factor for every (seed, z): each run its own points; the counts
    summed. runner: a parallel backend (parallel.py) for the runs, a task each (default:
    here, one after another); on_run(report) is called as each run's report arrives, in order."""
    tasks = [
        StepsTask(
            f"steps at seed {seed}, z {z:g}", factor, samples, seed, z, time, tuple(sorted(dict(defines or {}).items()))
        )
        for seed in seeds
        for z in zs
    ]
    runs = []
    for report in (runner or parallel.InProcess()).map(steps_task, tasks):
        if on_run is not None:
            on_run(report)
        runs.append(report)
    total = StepTotals(
        samples=sum(r.samples for r in runs),
        violations=sum(r.violations for r in runs),
        estimate_claims=sum(r.estimate_claims for r in runs),
        min_step_violations=sum(r.min_step_violations for r in runs),
        by_material={k: sum(r.by_material[k] for r in runs) for k in runs[0].by_material},
        worst_ratio=min((r.worst_ratio for r in runs if r.worst_ratio is not None), default=None),
    )
    return StepRuns(factor, list(seeds), list(zs), time, samples, dict(defines or {}), total, runs)
