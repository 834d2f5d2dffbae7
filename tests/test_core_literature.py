"""SPEC §12 literature checks and the published constants, read through the probe."""

import numpy as np
import pytest

from bloom_passage.probe import Probe


@pytest.fixture(scope="module")
def shapes(gl_context):
    rings = np.repeat(np.arange(-50, 150), 6)
    sectors = np.tile(np.arange(6), 200)
    return Probe(seed=1).shapes(rings, sectors)


def test_lamina_to_capitulum_radius_matches_the_article(shapes):
    """Article 0.687 from the means (base radius 0.0261, reach 0.3763, core 0.126); the
    literature range for Leucanthemum is 0.667-0.706. Measured here: 0.686 over 1200 cells."""
    tip = shapes["base_radius"] + shapes["reach"]
    ratio = (tip - shapes["core_radius"]) / tip
    assert ratio.mean() == pytest.approx(0.687, abs=0.005)
    assert 0.667 <= np.median(ratio) <= 0.706
    assert shapes["reach"].mean() == pytest.approx(0.3763, rel=0.01)
    assert shapes["base_radius"].mean() == pytest.approx(0.0261, rel=0.01)
    assert shapes["core_radius"].mean() == pytest.approx(0.126, rel=0.01)


def test_petal_counts_are_the_articles_four(shapes):
    counts, frequency = np.unique(shapes["petal_count"], return_counts=True)
    assert list(counts) == [28, 30, 32, 34]
    assert frequency.min() > 0.2 * len(shapes["petal_count"])   # 28 + 2 floor(4 xi): uniform


def test_sheet_thickness_and_bloom_phase_ranges(shapes):
    """tau in [0.0088, 0.0102]; the sheet exp(-2.2 (n/tau)^2) then has a FWHM of
    2 tau sqrt(ln 2 / 2.2): 0.0107 m at the measured mean tau 0.0095. The article quotes
    0.0099 m for the same formula and range, 8% less; we keep the formula. eta in
    [-0.09, 0.09]."""
    tau = shapes["tau"]
    assert tau.min() >= 0.0088 - 1e-7 and tau.max() <= 0.0102 + 1e-7
    fwhm = 2.0 * tau.mean() * np.sqrt(np.log(2.0) / 2.2)
    assert fwhm == pytest.approx(0.0107, abs=0.0005)
    assert shapes["eta"].min() >= -0.09 - 1e-7 and shapes["eta"].max() <= 0.09 + 1e-7
    assert shapes["eta"].min() < -0.08 and shapes["eta"].max() > 0.08


def test_aces_is_narkowicz(gl_context):
    x = np.linspace(0.0, 8.0, 257)
    rgb = np.column_stack([x, x * 0.5, x * 2.0])
    a, b, c, d, e = 2.51, 0.03, 2.43, 0.59, 0.14
    expected = np.clip((rgb * (a * rgb + b)) / (rgb * (c * rgb + d) + e), 0.0, 1.0)
    assert np.allclose(Probe().aces(rgb), expected, atol=2e-6)


def test_interleaved_gradient_noise_is_jimenez(gl_context):
    ys, xs = np.mgrid[0:64, 0:64]
    pixels = np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5])
    inner = np.mod(pixels[:, 0] * 0.06711056 + pixels[:, 1] * 0.00583715, 1.0)
    expected = np.mod(52.9829189 * inner, 1.0)
    got = Probe().ign(pixels)
    # float32 fract(52.98 * fract(...)) carries ~1e-5 of rounding; wrap-around near 1 is equal
    err = np.abs(got - expected)
    assert np.all(np.minimum(err, 1.0 - err) < 1e-4)
    assert abs(got.mean() - 0.5) < 0.02      # a uniform dither
