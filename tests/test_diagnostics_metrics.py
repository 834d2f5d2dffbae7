"""The diagnostics' arithmetic on synthetic arrays with known answers (no GL)."""

import numpy as np
import pytest

from bloom_passage.diagnostics.metrics import (
    FlickerAccumulator,
    breakdown,
    dark_bright_split,
    exhausted_mask,
    first_material_index,
    flicker_metrics,
    pareto_front,
    step_violations,
)

H, W = 20, 40


def test_still_image_has_no_flicker():
    rng = np.random.default_rng(3)
    frame = rng.uniform(0, 255, (H, W))
    r = flicker_metrics([frame] * 6)
    assert r.pop_pct == 0.0
    assert r.d1 == 0.0 and r.d2 == 0.0
    assert r.pop_share.shape == (H, W) and not r.pop_share.any()


@pytest.mark.parametrize("speed", [1, 2, 3])
def test_hard_edge_jumping_whole_pixels(speed):
    # A bright half-plane whose edge moves `speed` columns per frame: each frame `speed` columns
    # switch from 0 to C. For the triple centred on frame k, the columns that switched between
    # k-1 and k give d2 = -C and those between k and k+1 give +C: 2*speed columns pop, and
    # d1 = C*speed/W, d2 = 2*C*speed/W, so d2/d1 = 2 exactly.
    contrast, frames = 200.0, 8
    seq = []
    for k in range(frames):
        lum = np.zeros((H, W))
        lum[:, : 5 + speed * k] = contrast
        seq.append(lum)
    r = flicker_metrics(seq)
    assert r.pop_pct == pytest.approx(100.0 * 2 * speed / W)
    assert r.d1 == pytest.approx(contrast * speed / W)
    assert r.d2 == pytest.approx(2 * contrast * speed / W)
    assert r.ratio == pytest.approx(2.0)
    # Pops happen only in the columns the edge crossed, never ahead of it or behind it.
    crossed = np.zeros(W, bool)
    crossed[5 : 5 + speed * (frames - 1)] = True
    assert not r.pop_share[:, ~crossed].any()
    assert r.pop_share[:, crossed].all()


def test_blinking_pixel():
    # One pixel alternating 0/255: d2 = +-510 at every interior frame, d1 = 255 every pair.
    seq = []
    for k in range(7):
        lum = np.full((H, W), 80.0)
        lum[4, 9] = 255.0 if k % 2 else 0.0
        seq.append(lum)
    r = flicker_metrics(seq)
    assert r.pop_pct == pytest.approx(100.0 / (H * W))
    assert r.d1 == pytest.approx(255.0 / (H * W))
    assert r.d2 == pytest.approx(510.0 / (H * W))
    assert r.pop_share[4, 9] == 1.0 and r.pop_share.sum() == 1.0


def test_smooth_brightening_is_not_a_pop():
    # A linear ramp in time has zero second difference, however large the first one.
    seq = [np.full((H, W), 10.0 + 20.0 * k) for k in range(6)]
    r = flicker_metrics(seq)
    assert r.d1 == pytest.approx(20.0)
    assert r.d2 == pytest.approx(0.0, abs=1e-9)
    assert r.pop_pct == 0.0


def test_soft_edge_moving_subpixel_has_small_second_difference():
    # A box-filtered edge that rests, moves a quarter pixel per frame across three pixels, and
    # rests again: each of those pixels ramps over four frames in steps of C/4, so d2 appears
    # only where a ramp starts or ends (6 kinks of C/4 per row) while d1 is there all along
    # (3 ramps of C per row). The ratio is well below the hard edge's 2; with C = 200 the
    # kinks (50) pop, with C = 40 (kinks of 10) nothing does.
    frames = 18
    for contrast in (200.0, 40.0):
        seq = []
        for k in range(frames):
            edge = 8.0 + 0.25 * np.clip(k - 2, 0, 12)
            cover = np.clip(edge - np.arange(W), 0.0, 1.0)
            seq.append(np.broadcast_to(contrast * cover, (H, W)).copy())
        r = flicker_metrics(seq)
        d1 = 3 * contrast / ((frames - 1) * W)
        d2 = 6 * (contrast / 4) / ((frames - 2) * W)
        assert r.d1 == pytest.approx(d1)
        assert r.d2 == pytest.approx(d2)
        assert r.ratio == pytest.approx(d2 / d1) and r.ratio < 0.6
        expected_pops = 100.0 * 6 / ((frames - 2) * W) if contrast / 4 > 12 else 0.0
        assert r.pop_pct == pytest.approx(expected_pops)


def test_threshold_is_strict_and_configurable():
    seq = [np.zeros((H, W)), np.zeros((H, W)), np.zeros((H, W))]
    seq[1][0, 0] = 6.0  # d2 = -12: not above 12
    assert flicker_metrics(seq).pop_pct == 0.0
    assert flicker_metrics(seq, threshold=11.9).pop_pct > 0.0


def test_flicker_needs_three_frames_and_one_shape():
    acc = FlickerAccumulator()
    acc.add(np.zeros((H, W)))
    acc.add(np.zeros((H, W)))
    with pytest.raises(ValueError, match="must be at least 3"):
        acc.result()
    with pytest.raises(ValueError, match="shape changed"):
        acc.add(np.zeros((H, W + 1)))


def test_first_material_index_and_violations():
    material = np.zeros((4, 64), bool)
    material[1, 0] = True  # hit at the first sub-step: ratio 1/64
    material[2, 31:] = True  # hit at sub-step 32: ratio 0.5
    material[3, 63] = True  # hit only at the end point: ratio 1
    first = first_material_index(material)
    assert first.tolist() == [0, 1, 32, 64]
    v = step_violations(first, 64)
    assert v.samples == 4 and v.violations == 3
    assert v.violation_pct == pytest.approx(75.0)
    assert v.worst_ratio == pytest.approx(1 / 64)
    clean = step_violations(np.zeros(10, int), 64)
    assert clean.violations == 0 and clean.worst_ratio is None


def test_breakdown_counts_labels_under_a_mask():
    names = ("wall", "petal", "core", "calyx", "stem")
    counts = breakdown(np.array([0, 1, 4]), names, mask=[True, False, True])
    assert counts == {"wall": 1, "petal": 0, "core": 0, "calyx": 0, "stem": 1}
    assert breakdown(np.array([1, 1]), names) == {"wall": 0, "petal": 2, "core": 0, "calyx": 0, "stem": 0}


def test_exhausted_needs_step_cap_and_high_transmittance():
    end = np.array([2, 2, 0, 1])
    t = np.array([0.9, 0.2, 0.9, 0.9])
    assert exhausted_mask(end, t, step_cap_code=2, t_high=0.5).tolist() == [True, False, False, False]


def test_dark_bright_split_takes_rank_quartiles():
    lum = np.arange(8, dtype=float)
    stats = {"transmittance": np.array([1, 1, 0, 0, 0, 0, 0.5, 0.5])}
    s = dark_bright_split(lum, stats, share=0.25)
    assert s["dark"]["pixels"] == 2 and s["bright"]["pixels"] == 2
    assert s["dark"]["transmittance"] == 1.0 and s["bright"]["transmittance"] == 0.5
    assert s["dark"]["luminance"] == 0.5 and s["bright"]["luminance"] == 6.5
    with pytest.raises(ValueError):
        dark_bright_split(lum, stats, share=0.6)


def test_pareto_front():
    cost = np.array([10, 20, 15, 30, 5])
    error = np.array([5, 2, 6, 1, 9])
    # (15, 6) is beaten by (10, 5); every other point is best at its cost.
    assert pareto_front(cost, error).tolist() == [4, 0, 1, 3]


def test_flip_is_zero_for_identical_frames_and_grows_with_the_difference():
    from bloom_passage.diagnostics.metrics import flip_figures

    rng = np.random.default_rng(5)
    frame = rng.integers(0, 256, (H, W, 3), dtype=np.uint8)
    assert flip_figures(frame, frame).mean == 0.0
    errors = []
    for noise in (4, 16, 64):
        noisy = np.clip(frame.astype(int) + rng.integers(-noise, noise + 1, frame.shape), 0, 255).astype(np.uint8)
        errors.append(flip_figures(frame, noisy).mean)
    assert 0.0 < errors[0] < errors[1] < errors[2] < 1.0
    black, white = np.zeros((H, W, 3), np.uint8), np.full((H, W, 3), 255, np.uint8)
    assert flip_figures(black, white).mean > 0.9  # the largest difference there is


def test_flip_of_a_moved_edge_sits_on_the_edge_and_its_percentile_sees_it():
    # A white half-plane moved by two columns: the error is on those columns only, so the
    # mean is small and the 95th percentile (the two columns are 5% of the 40) is not.
    from bloom_passage.diagnostics.metrics import flip_figures, flip_map

    a = np.zeros((H, W, 3), np.uint8)
    a[:, :20] = 255
    b = np.zeros_like(a)
    b[:, :22] = 255
    error = flip_map(a, b)
    columns = error.mean(axis=0)
    assert columns[20:22].min() > 0.5 and columns[:15].max() < 0.05 and columns[28:].max() < 0.05
    figures = flip_figures(np.stack([a, a]), np.stack([a, b]))
    assert figures.per_frame[0] == 0.0 < figures.per_frame[1]
    assert figures.percentile > 3 * figures.mean
    with pytest.raises(ValueError, match="one shape"):
        flip_figures(a, b[:, :10])
