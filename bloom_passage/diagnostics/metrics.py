"""The diagnostics' arithmetic on plain arrays (no GL, no files), so it is tested on frames
with known answers: a still image, a moving hard edge, a blinking pixel.

SPEC §10 and the article define each figure; the commands in this package only render the
frames or probe the points and hand them here.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

# Rec. 709 luma weights of R, G and B: the luminance every figure here is taken of.
LUMA_WEIGHTS = (0.2126, 0.7152, 0.0722)


def luminance(image: np.ndarray) -> np.ndarray:
    """Rec. 709 luma of an 8-bit RGB image (or a stack of them), in 0-255 (float64)."""
    rgb = np.asarray(image).astype(np.float64)
    red, green, blue = LUMA_WEIGHTS
    return red * rgb[..., 0] + green * rgb[..., 1] + blue * rgb[..., 2]


def luminance_psnr(image: np.ndarray, reference: np.ndarray) -> float:
    """Luminance PSNR (dB, 0-255; scikit-image) of an RGB frame against its reference; inf
    when they are equal."""
    from skimage.metrics import peak_signal_noise_ratio

    test, truth = luminance(image), luminance(reference)
    return float("inf") if np.array_equal(test, truth) else float(peak_signal_noise_ratio(truth, test, data_range=255))


# SPEC §10: a pixel "pops" when |L(k+1) - 2 L(k) + L(k-1)| exceeds 12 on 0-255 luminance.
POP_THRESHOLD = 12.0
MIN_FRAMES = 3  # popPct needs a second difference: three frames at least


def check_frames(frames: int, option: str = "--frames") -> int:
    """`frames`, if a flicker measurement can be made of that many; else ValueError naming the option."""
    if frames < MIN_FRAMES:
        raise ValueError(f"{option} must be at least {MIN_FRAMES} (popPct needs a second difference), got {frames}")
    return frames


# ---------------------------------------------------------------------------- flicker
@dataclass
class FlickerResult:
    pop_pct: float  # share of (pixel, interior frame) pairs with |d2| > threshold, %
    d1: float  # mean |L(k) - L(k-1)| over all pixels and frame pairs
    d2: float  # mean |L(k+1) - 2 L(k) + L(k-1)| over all pixels and triples
    frames: int
    pop_share: np.ndarray  # (H, W): per pixel, the share of triples that popped (0..1)

    @property
    def ratio(self) -> float:
        """d2 / d1: about 2 for a hard edge jumping whole pixels, below 1 for smooth motion."""
        return self.d2 / self.d1 if self.d1 > 0 else float("nan")

    def to_json(self) -> dict:
        """The figures (the per-pixel share is the heatmap's, not the JSON's)."""
        return {"pop_pct": self.pop_pct, "d1": self.d1, "d2": self.d2, "ratio": self.ratio, "frames": self.frames}


class FlickerAccumulator:
    """Streams luminance frames (H, W) in time order and keeps only the last two."""

    def __init__(self, threshold: float = POP_THRESHOLD):
        self.threshold = float(threshold)
        self._prev2 = None
        self._prev = None
        self._frames = 0
        self._d1_sum = 0.0
        self._d1_count = 0
        self._d2_sum = 0.0
        self._pops = None

    def add(self, lum: np.ndarray) -> None:
        lum = np.asarray(lum, dtype=np.float64)
        if lum.ndim != 2:
            raise ValueError(f"a luminance frame is a 2-D array, got shape {lum.shape}")
        if self._prev is not None and lum.shape != self._prev.shape:
            raise ValueError(f"frame shape changed from {self._prev.shape} to {lum.shape}")
        if self._prev is not None:
            self._d1_sum += float(np.abs(lum - self._prev).sum())
            self._d1_count += lum.size
        if self._prev2 is not None:
            d2 = np.abs(lum - 2.0 * self._prev + self._prev2)
            self._d2_sum += float(d2.sum())
            popped = d2 > self.threshold
            self._pops = popped.astype(np.int64) if self._pops is None else self._pops + popped
        self._prev2, self._prev = self._prev, lum
        self._frames += 1

    def result(self) -> FlickerResult:
        check_frames(self._frames, "flicker's frame count")
        triples = self._frames - 2
        pixels = self._prev.size
        pops = self._pops
        return FlickerResult(
            pop_pct=100.0 * float(pops.sum()) / (triples * pixels),
            d1=self._d1_sum / self._d1_count,
            d2=self._d2_sum / (triples * pixels),
            frames=self._frames,
            pop_share=pops / triples,
        )


def flicker_metrics(frames: Iterable[np.ndarray], threshold: float = POP_THRESHOLD) -> FlickerResult:
    """popPct, mean |d1| and mean |d2| of a sequence of 0-255 luminance frames (SPEC §10)."""
    acc = FlickerAccumulator(threshold)
    for lum in frames:
        acc.add(lum)
    return acc.result()


# ---------------------------------------------------------------------------- step violations
def first_material_index(material: np.ndarray) -> np.ndarray:
    """For a (N, S) boolean array of sub-steps 1..S, the first sub-step with material (1-based),
    or 0 where the whole step was empty."""
    material = np.asarray(material, dtype=bool)
    first = np.argmax(material, axis=1) + 1
    return np.where(material.any(axis=1), first, 0)


@dataclass
class StepViolations:
    samples: int
    violations: int
    worst_ratio: float | None  # smallest (distance to material / claimed step); None if clean
    ratios: np.ndarray  # per violating sample

    @property
    def violation_pct(self) -> float:
        return 100.0 * self.violations / self.samples if self.samples else float("nan")


def step_violations(first_index: np.ndarray, substeps: int) -> StepViolations:
    """Summary of first_material_index(): a sample violates when any sub-step held material;
    its ratio is that sub-step's distance over the whole step (the article's "worst ratio")."""
    first_index = np.asarray(first_index)
    hit = first_index > 0
    ratios = first_index[hit] / float(substeps)
    worst = float(ratios.min()) if ratios.size else None
    return StepViolations(samples=int(first_index.size), violations=int(hit.sum()), worst_ratio=worst, ratios=ratios)


def breakdown(labels: np.ndarray, names: tuple[str, ...], mask: np.ndarray | None = None) -> dict[str, int]:
    """Counts of each label (an index into names), optionally only where mask is true."""
    labels = np.asarray(labels)
    if mask is not None:
        labels = labels[np.asarray(mask, dtype=bool)]
    counts = np.bincount(labels.astype(np.int64), minlength=len(names))
    return {name: int(counts[i]) for i, name in enumerate(names)}


# ---------------------------------------------------------------------------- march budget
def exhausted_mask(end_reason: np.ndarray, transmittance: np.ndarray, step_cap_code: int, t_high: float) -> np.ndarray:
    """Rays that ran out of iterations while still mostly transparent: they show background
    instead of whatever lay further on (the article's 17.21% before the fix)."""
    return (np.asarray(end_reason) == step_cap_code) & (np.asarray(transmittance) > t_high)


def dark_bright_split(lum: np.ndarray, stats: Mapping[str, np.ndarray], share: float = 0.25) -> dict:
    """Mean of each per-pixel statistic over the darkest and the brightest `share` of pixels
    (by luminance rank, so both groups exist in any frame), as in the article's comparison
    (transmittance 0.010 vs 0.011, material samples 26.2 vs 24.5)."""
    if not 0.0 < share <= 0.5:
        raise ValueError(f"share must be in (0, 0.5], got {share}")
    flat = np.asarray(lum, dtype=np.float64).ravel()
    count = max(1, round(share * flat.size))
    order = np.argsort(flat, kind="stable")
    groups = {"dark": order[:count], "bright": order[-count:]}
    out = {}
    for group, index in groups.items():
        row = {"pixels": int(index.size), "luminance": float(flat[index].mean())}
        for name, values in stats.items():
            row[name] = float(np.asarray(values, dtype=np.float64).ravel()[index].mean())
        out[group] = row
    return out


# ---------------------------------------------------------------------------- sweep
def pareto_front(cost: np.ndarray, error: np.ndarray) -> np.ndarray:
    """Indices of the points no other point beats on both cost and error (lower is better),
    ordered by cost."""
    cost = np.asarray(cost, dtype=np.float64)
    error = np.asarray(error, dtype=np.float64)
    order = np.lexsort((error, cost))
    front = []
    best = np.inf
    for i in order:
        if error[i] < best:
            front.append(int(i))
            best = error[i]
    return np.asarray(front, dtype=np.int64)


# ---------------------------------------------------------------------------- against a film
def second_differences(frames: np.ndarray) -> np.ndarray:
    """L(k+1) - 2 L(k) + L(k-1) for a (F, H, W) luminance stack: (F - 2, H, W)."""
    frames = np.asarray(frames, dtype=np.float64)
    return frames[2:] - 2.0 * frames[1:-1] + frames[:-2]


def excess_pops(sequence: np.ndarray, film: np.ndarray, threshold: float = POP_THRESHOLD) -> np.ndarray:
    """(F - 2, H, W) bool: the (triple, pixel)s where a luminance sequence pops beyond the film
    of the same flight, |d2(sequence) - d2(film)| > threshold (the excess pops' one definition)."""
    return np.abs(second_differences(sequence) - second_differences(film)) > threshold


@dataclass
class FilmComparison:
    excess_pct: float  # share of (pixel, triple) where |d2(seq) - d2(film)| > threshold, %
    excess_share: np.ndarray  # (H, W): per pixel, the share of triples with an excess pop
    psnr: np.ndarray  # per frame, luminance, dB
    ssim: np.ndarray  # per frame, luminance

    @property
    def psnr_mean(self) -> float:
        return float(np.mean(self.psnr))

    @property
    def psnr_worst(self) -> float:
        return float(np.min(self.psnr))

    @property
    def ssim_mean(self) -> float:
        return float(np.mean(self.ssim))

    @property
    def ssim_worst(self) -> float:
        return float(np.min(self.ssim))


def compare_with_film(sequence: np.ndarray, film: np.ndarray, threshold: float = POP_THRESHOLD) -> FilmComparison:
    """A sequence of 0-255 luminance frames against the film of the same flight: "excess
    pops" are the pops the film does not have (a white edge that really crosses a pixel pops
    on film too), and the error of each frame to the film's."""
    from skimage.metrics import peak_signal_noise_ratio, structural_similarity

    sequence = np.asarray(sequence, dtype=np.float64)
    film = np.asarray(film, dtype=np.float64)
    if sequence.shape != film.shape or sequence.shape[0] < 3:
        raise ValueError(f"need two stacks of the same shape with 3+ frames, got {sequence.shape} and {film.shape}")
    excess = excess_pops(sequence, film, threshold)
    psnr = np.array(
        [peak_signal_noise_ratio(f, s, data_range=255) if np.any(f != s) else np.inf for f, s in zip(film, sequence)]
    )
    ssim = np.array([structural_similarity(f, s, data_range=255) for f, s in zip(film, sequence)])
    return FilmComparison(100.0 * float(excess.mean()), excess.mean(axis=0), psnr, ssim)


# ---------------------------------------------------------------------------- perceptual error (FLIP)
# NVIDIA's FLIP (flip-evaluator): the per-pixel error a viewer would see flipping between two
# images, 0 (identical) to 1, at FLIP's default 67 pixels per degree (a 0.7 m wide 4K screen
# seen from 0.7 m). LDR: the frames are sRGB display values, as the page shows them.
FLIP_PERCENTILE = 95.0  # the high percentile reported beside the mean (wgpu gates on one)


def flip_map(reference: np.ndarray, test: np.ndarray) -> np.ndarray:
    """(H, W) float32 FLIP error of an 8-bit RGB frame against its reference (0..1)."""
    import flip_evaluator

    reference, test = np.asarray(reference), np.asarray(test)
    if reference.shape != test.shape or reference.ndim != 3 or reference.shape[2] != 3:
        raise ValueError(f"FLIP needs two RGB frames of one shape, got {reference.shape} and {test.shape}")
    error, _, _ = flip_evaluator.evaluate(
        (reference.astype(np.float32) / 255.0), (test.astype(np.float32) / 255.0), "LDR", applyMagma=False
    )
    return np.asarray(error, dtype=np.float32).reshape(reference.shape[:2])


@dataclass
class FlipFigures:
    mean: float  # mean FLIP over every pixel of every frame
    percentile: float  # FLIP_PERCENTILE-th percentile over the same pixels
    per_frame: np.ndarray  # (F,) each frame's mean


def flip_figures(reference: np.ndarray, test: np.ndarray, percentile: float = FLIP_PERCENTILE) -> FlipFigures:
    """FLIP of an (F, H, W, 3) 8-bit stack against its reference stack (or of one frame)."""
    reference, test = np.asarray(reference), np.asarray(test)
    if reference.ndim == 3:
        reference, test = reference[None], test[None]
    if reference.shape != test.shape:
        raise ValueError(f"FLIP needs two stacks of one shape, got {reference.shape} and {test.shape}")
    maps = np.stack([flip_map(r, t) for r, t in zip(reference, test)])
    return FlipFigures(float(maps.mean()), float(np.percentile(maps, percentile)), maps.mean(axis=(1, 2)))
