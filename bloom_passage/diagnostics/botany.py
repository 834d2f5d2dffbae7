"""`bloom-passage botany`: the article's literature table, measured through the probe.

Each row is what the literature says, what the GLSL does (read through probe.frag, nothing
re-implemented here), and a verdict: Match where ours lies within the literature's range,
otherwise what it is and why. The capitulum is 17 times life size on purpose (human-sized
flowers in a 2.28 m cavern), and says so.

    floret spirals      the disc's pattern along a ring near the rim: its strongest angular
                        frequency among spirals winding each way (Vogel 1979: two opposed
                        families, consecutive Fibonacci numbers)
    ray petal count     the petal counts of many cells (Flora of North America: 13-34+)
    distal/basal        tip / hinge release through the bloom (Liang & Mahadevan 2011: about
                        2.5, held while the flower opens)
    step bound          `steps` at the default march: material inside the distance the march
                        claims empty, and whether an estimate set any claim (Hart 1996)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import settings
from ..probe import Probe
from . import steps

FIBONACCI = (1, 2, 3, 5, 8, 13, 21, 34, 55, 89, 144, 233)
# Literature (the article's table and its sources)
LAMINA_RANGE = (0.667, 0.706)  # lamina / capitulum radius, FNA Leucanthemum vulgare
RAY_PETALS = (13, 34)  # "usually 13-34+", FNA
CAPITULUM_MM = (34.0, 60.0)  # capitulum diameter, FNA
EXPANSION_RATIO = 2.5  # distal / basal margin strain, Liang & Mahadevan 2011
# Our band for it, from bud to nearly full bloom (the hinge catches up over the last 8%)
EXPANSION_BAND = (2.0, 3.0)
EXPANSION_OPENINGS = (0.05, 0.95)
ACES = (2.51, 0.03, 2.43, 0.59, 0.14)  # Narkowicz 2016
# Floret families: a ring at 0.9 of the disc radius, and one 0.01 further out for the
# winding direction; a family is a spectral peak at least this share of the strongest
# whose phase turns by at least SPIRAL_DRIFT (rad) between the rings (rings do not turn).
FLORET_RING = 0.90
FLORET_RING_STEP = 0.01
FLORET_SAMPLES = 4096
FAMILY_SHARE = 0.25
SPIRAL_DRIFT = 0.05
DEFAULT_STEP_SAMPLES = 20000
MAX_STEP_SAMPLES = 1_000_000
MATCH = "Match"


@dataclass
class Row:
    item: str
    literature: str
    ours: str
    verdict: str
    note: str = ""
    figure: dict | None = None

    @property
    def matches(self) -> bool:
        return self.verdict == MATCH


@dataclass
class BotanyTable:
    """The table as measured: its rows, in the article's order, and how many Match."""

    rows: list[Row]

    @property
    def matched(self) -> int:
        return sum(r.matches for r in self.rows)

    def to_json(self) -> dict:
        return {"matched": self.matched, "rows": self.rows}


def floret_families(probe, ring: float = FLORET_RING) -> dict:
    """The disc pattern's strongest spiral frequency winding each way along a ring.

    A family of m spirals shows as the angular frequency m along a ring; from one ring to the
    next its phase turns one way or the other with the spirals' winding. Returns the counts
    ("counterclockwise", "clockwise": outward, None where no family winds that way) with each
    peak's share of the strongest, from the disc of radius 1 (the pattern scales with it)."""
    angles = np.arange(FLORET_SAMPLES) * (2.0 * math.pi / FLORET_SAMPLES)
    spectra = []
    for radius in (ring, ring + FLORET_RING_STEP):
        points = radius * np.column_stack([np.cos(angles), np.sin(angles)])
        tone = probe.disc(points, 1.0)["tone"].astype(np.float64)
        spectra.append(np.fft.rfft(tone - tone.mean())[1:])
    amplitude = np.abs(spectra[0])
    # A(m) ~ exp(-i phase), and spirals at m theta - phase(r) = const turn by -drift / m
    drift = np.angle(spectra[1] * np.conj(spectra[0]))
    strongest = float(amplitude.max()) or 1.0
    out = {"ring": ring, "counterclockwise": None, "clockwise": None, "shares": {}}
    for m in np.argsort(amplitude)[::-1]:
        share = amplitude[m] / strongest
        if share < FAMILY_SHARE:
            break
        if abs(drift[m]) < SPIRAL_DRIFT:
            continue  # a ring pattern, not a spiral
        way = "counterclockwise" if drift[m] < 0 else "clockwise"
        if out[way] is None:
            out[way] = int(m + 1)
            out["shares"][way] = round(float(share), 3)
    return out


def floret_row(probe) -> Row:
    fam = floret_families(probe)
    a, b = fam["counterclockwise"], fam["clockwise"]
    both = a is not None and b is not None
    consecutive = both and a in FIBONACCI and b in FIBONACCI and abs(FIBONACCI.index(a) - FIBONACCI.index(b)) == 1
    if both:
        ours = f"{min(a, b)} and {max(a, b)}, opposed (Vogel's spiral, {probe.constants()['disc_florets']} florets)"
    else:
        found = a if a is not None else b
        ours = f"one family of {found}" if found is not None else "no spiral family"
    verdict = MATCH if consecutive else ("Partial" if both or a is not None or b is not None else "None")
    return Row(
        "Floret spirals",
        "two opposed families, consecutive Fibonacci counts (Vogel 1979)",
        ours,
        verdict,
        f"strongest spiral frequency winding each way along the ring at {FLORET_RING:g} of the disc radius",
        fam,
    )


def _shape_table(probe, rings: int = 200) -> dict:
    """Shapes of `rings` rings of cells (1200 at six sectors)."""
    constants = probe.constants()
    ring = np.repeat(np.arange(-rings // 4, rings - rings // 4), constants["sectors"])
    return probe.shapes(ring, np.tile(np.arange(constants["sectors"]), rings))


def petal_count_row(probe) -> Row:
    counts = _shape_table(probe)["petal_count"]
    values = sorted(int(v) for v in np.unique(counts))
    odd = float(np.mean(counts % 2 == 1))
    low, high = values[0], values[-1]
    within = RAY_PETALS[0] <= low  # the range is open above ("34+")
    ours = f"{low}–{high}" + (
        f", odd and even ({100 * odd:.0f}% odd)" if 0 < odd < 1 else (", never odd" if odd == 0 else ", odd only")
    )
    verdict = MATCH if within and 0 < odd < 1 else "Upper end, even only" if odd == 0 else "Outside the range"
    return Row(
        "Ray petal count",
        f"{RAY_PETALS[0]}–{RAY_PETALS[1]}+ (Flora of North America)",
        ours,
        verdict,
        "the upper part of the range: fewer petals look sparse at this scale (the article's choice)",
        {"counts": values, "odd_share": odd, "cells": len(counts)},
    )


def expansion_row(probe) -> Row:
    openings = np.linspace(EXPANSION_OPENINGS[0], EXPANSION_OPENINGS[1], 181)
    rel = probe.releases(openings)
    ratio = rel["tip"].astype(np.float64) / rel["hinge"].astype(np.float64)
    end = probe.releases([1.0])
    lo, hi = float(ratio.min()), float(ratio.max())
    inside = EXPANSION_BAND[0] <= lo and hi <= EXPANSION_BAND[1]
    ours = (
        f"{lo:.2f}–{hi:.2f} for O in {EXPANSION_OPENINGS[0]:g}–{EXPANSION_OPENINGS[1]:g}; "
        f"{float(end['tip'][0] / end['hinge'][0]):.2f} at O = 1"
    )
    verdict = MATCH if inside else "Matches at the start only" if ratio[0] > EXPANSION_BAND[0] else "No"
    return Row(
        "Distal/basal expansion through bloom",
        f"≈ {EXPANSION_RATIO:g}, held while it opens (Liang & Mahadevan 2011)",
        ours,
        verdict,
        f"tip / hinge release, band {EXPANSION_BAND[0]:g}–{EXPANSION_BAND[1]:g}; the hinge catches up "
        "at the end so that the open skeleton is the article's",
        {
            "min": lo,
            "max": hi,
            "openings": list(EXPANSION_OPENINGS),
            "at_full_bloom": float(end["tip"][0] / end["hinge"][0]),
        },
    )


def lamina_row(probe) -> Row:
    shapes = _shape_table(probe)
    tip = shapes["base_radius"].astype(np.float64) + shapes["reach"]
    ratio = float(np.mean((tip - shapes["core_radius"]) / tip))
    verdict = MATCH if LAMINA_RANGE[0] <= ratio <= LAMINA_RANGE[1] else "Outside the range"
    return Row(
        "Lamina / capitulum radius",
        f"{LAMINA_RANGE[0]:g}–{LAMINA_RANGE[1]:g}",
        f"{ratio:.3f}",
        verdict,
        "(tip radius - disc radius) / tip radius, mean over the cells",
        {"ratio": ratio},
    )


def scale_row(probe) -> Row:
    shapes = _shape_table(probe)
    diameter = 2.0 * float(np.mean(shapes["base_radius"].astype(np.float64) + shapes["reach"]))
    factor = diameter * 1000.0 / (0.5 * (CAPITULUM_MM[0] + CAPITULUM_MM[1]))
    return Row(
        "Capitulum diameter",
        f"{CAPITULUM_MM[0]:g}–{CAPITULUM_MM[1]:g} mm",
        f"{diameter:.3f} m",
        f"Intentional scale ({factor:.0f}×)",
        "human-sized flowers in a 2.28 m cavern: the proportions match, the size is by design",
        {"diameter_m": diameter, "factor": factor},
    )


def aces_row(probe) -> Row:
    x = np.linspace(0.0, 8.0, 257)
    rgb = np.column_stack([x, 0.5 * x, 2.0 * x])
    a, b, c, d, e = ACES
    expected = np.clip((rgb * (a * rgb + b)) / (rgb * (c * rgb + d) + e), 0.0, 1.0)
    error = float(np.abs(probe.aces(rgb) - expected).max())
    verdict = MATCH if error < 1e-5 else "Differs"
    return Row(
        "Tone-mapping coefficients",
        "a 2.51 · b 0.03 · c 2.43 · d 0.59 · e 0.14 (Narkowicz 2016)",
        "identical" if verdict == MATCH else f"differs by {error:.2g}",
        verdict,
        "acesToneMap against the published curve",
        {"max_error": error},
    )


def step_row(seed: int, z: float, samples: int, defines: dict) -> Row:
    factor = settings.value("BP_STEP_FACTOR", defines)
    report, _ = steps.run_factor(factor, samples, seed, z, 0.0, defines)
    estimated = report.estimate_claims
    provable = report.violations == 0 and estimated == 0
    ours = f"{report.violations} violations of {report.samples} samples" + (
        f"; estimates set {estimated} of the claims" if estimated else "; every claim a bound"
    )
    verdict = MATCH if provable else "Approximation"
    return Row(
        "Sphere tracing distance lower bound",
        "|f(x)| ≤ d(x, f⁻¹(0)) (Hart 1996)",
        ours,
        verdict,
        f"bloom-passage steps at factor {factor:g}, seed {seed}, z {z:g}; "
        "docs/march.md#a-provable-step-bound has 3×10⁶ samples",
        {
            "violations": report.violations,
            "samples": report.samples,
            "estimate_claims": estimated,
            "worst_ratio": report.worst_ratio,
            "factor": factor,
        },
    )


def measure(seed: int = 1, z: float = 6.0, step_samples: int = DEFAULT_STEP_SAMPLES, defines=None) -> list[Row]:
    """The article's table, in its order, measured on this build."""

    defines = dict(defines or {})
    probe = Probe(seed=seed, z=z, defines=defines)
    return [
        lamina_row(probe),
        petal_count_row(probe),
        scale_row(probe),
        expansion_row(probe),
        floret_row(probe),
        aces_row(probe),
        step_row(seed, z, step_samples, defines),
    ]
