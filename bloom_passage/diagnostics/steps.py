"""`bloom-passage steps`: does the march step ever jump into material? (SPEC §8, §10)

d_macro is a proximity estimate, not a signed distance bound, so the step the march takes
from an empty point, clamp(factor * d_macro, min step, max step), may reach material. At
sampled empty points (sigma_t <= BP_SIGMA_MATERIAL) this reads that step through the probe
(the same marchStep() the renderer calls, without the pixel cone), splits it into 64
sub-steps along one random direction and looks for material (sigma_t above the threshold)
at each. One direction per point gives a lower bound on the violation rate, as in the
article (8.06% before the wall fix, 0.29% after).

Points are stratified, a quarter each: inside flower head bounds, around stems, near the
wall, and anywhere in the passage, so the terms that own d_macro near material are all
tested, not only empty air.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..cliutil import finite_float, nonnegative_float, positive_float, positive_int, progress, seed_int
from .common import add_define_argument, defines_from_args, write_json
from .metrics import MATERIAL_TERMS, breakdown, dominant_term, first_material_index, step_violations

SUBSTEPS = 64
DEFAULT_SAMPLES = 20000
SWEEP_FACTORS = (0.45, 0.60, 0.75, 0.85)
STRATA = ("head", "stem", "wall", "air")
# SPEC §1 placement (only to choose which rings to sample; the scene itself comes from GLSL).
CELL_LZ = 2.65
SECTORS = 6
HEAD_BOUND = 0.58          # head bound radius around a flower's centre (flower-model.glsl)
SIGMA_MATERIAL = 0.025     # BP_SIGMA_MATERIAL default: what counts as material
ARTICLE = {"before wall fix": (8.06, 0.016), "after wall fix": (0.29, None),
           "local wallEdge": (0.47, None)}
# SPEC §7 extinction weights, to name the term with the largest share of sigma_t.
_WEIGHTS = {"wall": 44.0, "core": 72.0, "calyx": 54.0, "stem": 58.0}


@dataclass
class StepSamples:
    """Sample points and their test directions: fixed across step factors for paired runs."""

    points: np.ndarray      # (N, 3)
    directions: np.ndarray  # (N, 3) unit
    stratum: np.ndarray     # (N,) index into STRATA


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
        pick = rng.integers(0, len(cells["center"]), n)
        radius = HEAD_BOUND * rng.random(n) ** (1.0 / 3.0)
        return cells["center"][pick] + _unit_vectors(rng, n) * radius[:, None]
    if stratum == "stem":
        pick = rng.integers(0, len(cells["center"]), n)
        a, c = cells["anchor"][pick], cells["center"][pick]
        e1, e2 = _perpendicular_basis(c - a)
        along = rng.random(n)[:, None]
        angle = rng.random(n) * 2.0 * math.pi
        radius = 0.12 * rng.random(n)     # up to a few stem radii off the axis
        offset = (np.cos(angle)[:, None] * e1 + np.sin(angle)[:, None] * e2) * radius[:, None]
        return a + along * (c - a) + offset
    z = rng.uniform(z_lo, z_hi, n)
    centre = probe.camera(z)["origin"]        # the camera path is the cavern's centre line C(z)
    angle = rng.random(n) * 2.0 * math.pi
    if stratum == "wall":
        radius = rng.uniform(1.5, 2.9, n)     # R(z, theta) spans about 1.8..2.75, plus wallEdge
    else:
        radius = 2.3 * np.sqrt(rng.random(n))
    return np.column_stack([centre[:, 0] + radius * np.cos(angle), centre[:, 1] + radius * np.sin(angle), z])


def sample_points(probe, samples: int, z: float, rng, depth: float = 11.0) -> StepSamples:
    """`samples` empty points in the passage from z - 1 to z + depth, a quarter per stratum."""
    z_lo, z_hi = z - 1.0, z + depth
    rings = np.arange(math.floor(z_lo / CELL_LZ + 0.5), math.floor(z_hi / CELL_LZ + 0.5) + 1)
    cells = probe.cells(np.repeat(rings, SECTORS), np.tile(np.arange(SECTORS), len(rings)))
    quotas = [samples // len(STRATA) + (1 if i < samples % len(STRATA) else 0) for i in range(len(STRATA))]
    points, labels = [], []
    for index, (stratum, quota) in enumerate(zip(STRATA, quotas)):
        kept = np.zeros((0, 3))
        for _ in range(50):                   # bounded: rejection keeps a healthy share each round
            if len(kept) >= quota:
                break
            cand = _candidates(probe, stratum, max(2 * (quota - len(kept)), 64), z_lo, z_hi, cells, rng)
            sigma = probe.scene(cand)["sigma"]
            kept = np.vstack([kept, cand[sigma <= SIGMA_MATERIAL]])
        if len(kept) < quota:
            raise ValueError(f"could not find {quota} empty points in the {stratum} stratum")
        points.append(kept[:quota])
        labels.append(np.full(quota, index))
    points = np.vstack(points)
    return StepSamples(points=points, directions=_unit_vectors(rng, len(points)),
                       stratum=np.concatenate(labels))


def _term_shares(fields: dict) -> dict:
    shares = {name: _WEIGHTS[name] * fields[name] for name in _WEIGHTS}
    shares["petal"] = fields["petal"] * (112.0 + 14.0 * fields["ridge"] + 4.0 * fields["margin"])
    return shares


def measure(probe, s: StepSamples, chunk: int = 16384, desc: str = "steps") -> dict:
    """The step at each point, the first material sub-step along its direction, and who owns it.

    Violations are split by what set the step: the BP_MIN_STEP floor (the march lands in the
    material it samples, by design: the floor is below the sheet thickness) or the distance
    claim factor * d_macro (the claim itself was wrong: what the factor envelope is about).
    A tunnel is a violation whose end point is empty again: the step crossed material."""
    from ..probe import OWNERS

    at = probe.scene(s.points)
    step = at["step"].astype(np.float64)
    owner = at["owner"]
    n = len(s.points)
    first = np.zeros(n, dtype=np.int64)
    term = np.zeros(n, dtype=np.int64)
    end_empty = np.zeros(n, dtype=bool)
    fractions = np.arange(1, SUBSTEPS + 1) / SUBSTEPS
    starts = range(0, n, chunk)
    for start in progress(starts, len(starts), desc):
        sl = slice(start, min(start + chunk, n))
        m = sl.stop - sl.start
        sub = (s.points[sl, None, :] + s.directions[sl, None, :] * (step[sl, None, None] * fractions[None, :, None]))
        fields = probe.scene(sub.reshape(-1, 3))
        material = (fields["sigma"] > SIGMA_MATERIAL).reshape(m, SUBSTEPS)
        first[sl] = first_material_index(material)
        end_empty[sl] = ~material[:, -1]
        hit = np.flatnonzero(first[sl] > 0)
        if hit.size:
            flat = hit * SUBSTEPS + (first[sl][hit] - 1)
            shares = {k: v[flat] for k, v in _term_shares(fields).items()}
            term[sl.start + hit] = dominant_term(shares)
    summary = step_violations(first, SUBSTEPS)
    violating = first > 0
    floor = np.isclose(step, float(probe.defines.get("BP_MIN_STEP", 0.007)), rtol=1e-4)
    claim = violating & ~floor
    pct = 100.0 / max(n, 1)
    by_stratum = {}
    for index, name in enumerate(STRATA):
        mask = s.stratum == index
        count = max(int(mask.sum()), 1)
        by_stratum[name] = {"samples": int(mask.sum()), "violations": int((violating & mask).sum()),
                            "violation_pct": 100.0 * float((violating & mask).sum()) / count,
                            "claim_violation_pct": 100.0 * float((claim & mask).sum()) / count}
    worst = None
    if summary.violations:
        i = int(np.flatnonzero(violating)[np.argmin(first[violating])])
        worst = {"point": s.points[i], "direction": s.directions[i], "step": step[i],
                 "d_macro": float(at["d_macro"][i]), "owner": OWNERS[owner[i]],
                 "material": MATERIAL_TERMS[term[i]], "ratio": first[i] / SUBSTEPS}
    claim_ratios = first[claim] / SUBSTEPS
    return {
        "violation_pct": summary.violation_pct, "violations": summary.violations,
        "worst_ratio": summary.worst_ratio, "samples": summary.samples,
        "floor_violation_pct": pct * int((violating & floor).sum()),
        "claim_violation_pct": pct * int(claim.sum()),
        "claim_worst_ratio": float(claim_ratios.min()) if claim_ratios.size else None,
        "tunnel_pct": pct * int((violating & end_empty).sum()),
        "median_ratio": float(np.median(summary.ratios)) if summary.violations else None,
        "mean_step": float(step.mean()),
        "floor_share": float(floor.mean()),
        "by_material": breakdown(term, MATERIAL_TERMS, violating),
        "claim_by_material": breakdown(term, MATERIAL_TERMS, claim),
        "by_owner": breakdown(owner, OWNERS, violating),
        "by_stratum": by_stratum,
        "worst": worst,
    }


def run_factor(factor: float, samples: int, seed: int, z: float, time: float, defines=None,
               points: StepSamples | None = None) -> tuple[dict, StepSamples]:
    from ..probe import Probe

    defines = dict(defines or {})
    defines["BP_STEP_FACTOR"] = float(factor)
    probe = Probe(seed=seed, cam_z=z, time=time, defines=defines)
    if points is None:
        points = sample_points(probe, samples, z, np.random.default_rng(seed))
    result = measure(probe, points, desc=f"factor {factor:g}")
    result.update({"factor": float(factor), "seed": seed, "z": z, "time": time, "substeps": SUBSTEPS,
                   "defines": defines})
    return result, points


def _ratio_text(value) -> str:
    return "—" if value is None else f"{value:.3f}"


def _line(r: dict) -> str:
    mats = ", ".join(f"{k} {v}" for k, v in r["by_material"].items() if v)
    return (f"factor {r['factor']:.2f}: {r['violation_pct']:.2f}% of {r['samples']} samples violate "
            f"(floor step {r['floor_violation_pct']:.2f}%, distance claim {r['claim_violation_pct']:.2f}%, "
            f"tunnels {r['tunnel_pct']:.2f}%), worst ratio {_ratio_text(r['worst_ratio'])}"
            + (f"; material hit: {mats}" if mats else ""))


def run(args) -> int:
    defines = defines_from_args(args)
    if "BP_STEP_FACTOR" in defines:
        raise ValueError("set the step factor with --factor, not --define BP_STEP_FACTOR")
    if args.samples < len(STRATA):
        raise ValueError(f"--samples must be at least {len(STRATA)} (one per stratum)")
    if args.sweep is not None:
        factors = args.sweep or list(SWEEP_FACTORS)
        rows, points = [], None
        for factor in factors:
            result, points = run_factor(factor, args.samples, args.seed, args.z, args.time, defines, points)
            rows.append(result)
        print(f"step violations, {args.samples} samples (same points and directions for each factor), "
              f"seed {args.seed}, z {args.z:g}")
        print("factor |  all   floor  claim  tunnel  worst | material hit: wall petal core calyx stem | mean step")
        for r in rows:
            m = r["by_material"]
            print(f" {r['factor']:.2f}  | {r['violation_pct']:5.2f}% {r['floor_violation_pct']:5.2f}% "
                  f"{r['claim_violation_pct']:5.2f}% {r['tunnel_pct']:5.2f}%  {_ratio_text(r['worst_ratio']):>5} |"
                  f"               {m['wall']:4d} {m['petal']:5d} {m['core']:4d} {m['calyx']:5d} {m['stem']:4d} |"
                  f" {r['mean_step']:.3f} m")
        print("article: factor 0.60 0.29% after the wall fix (8.06%, worst 0.016, before it); 0.85 breaks")
        payload = {"sweep": "factor", "samples": args.samples, "seed": args.seed, "z": args.z, "rows": rows}
    else:
        payload, _ = run_factor(args.factor, args.samples, args.seed, args.z, args.time, defines)
        print("steps: " + _line(payload) + f" (seed {args.seed}, z {args.z:g}; article 0.29% at 0.60)")
    if args.json:
        print(f"wrote {write_json(args.json, payload)}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("steps", help="step violations: material inside the step the march would take",
                       description=__doc__)
    p.add_argument("--samples", type=positive_int, default=DEFAULT_SAMPLES,
                   help=f"empty sample points (default {DEFAULT_SAMPLES})")
    p.add_argument("--factor", type=positive_float, default=0.60, help="BP_STEP_FACTOR (default 0.60)")
    p.add_argument("--seed", type=seed_int, default=1, help="cavern seed, also seeds the sampling (default 1)")
    p.add_argument("--z", type=finite_float, default=6.0,
                   help="camera z, which sets every flower's bloom; points span z-1..z+11 (default 6)")
    p.add_argument("--time", type=nonnegative_float, default=0.0, help="wind clock, s (default 0)")
    p.add_argument("--sweep", type=positive_float, nargs="*", metavar="F",
                   help=f"compare factors on the same points (default {' '.join(map(str, SWEEP_FACTORS))})")
    p.add_argument("--json", help="write the figures to this JSON file")
    add_define_argument(p)
    p.set_defaults(func=run)
