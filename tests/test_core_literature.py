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


def test_the_radii_are_drawn_independently(shapes):
    """Each radius has its own salt: a shared or colliding salt would correlate them (r = 1).
    Measured |r| 0.011 / 0.034 / 0.023 over 1200 cells (reach-base, reach-core, base-core);
    independent draws give a standard error of 1/sqrt(1200) = 0.029, and the bound is four
    of them (0.12). Re-measure: np.corrcoef of Probe(seed=1).shapes(...) over these cells."""
    r = np.corrcoef([shapes["reach"], shapes["base_radius"], shapes["core_radius"]])
    off_diagonal = np.abs(r[np.triu_indices(3, 1)])
    assert off_diagonal.max() < 4 / np.sqrt(len(shapes["reach"]))


def _petal_count_check(counts):
    """Ray petals over 21..34 (inside the literature's 13-34+), odd as often as even, each
    count drawn: measured over 1200 cells, 14 counts, 51.1% odd, the rarest 5.5% (1/14 = 7.1%
    expected). The article's 28 + 2 floor(4 xi) (BP_EVEN_PETAL_COUNTS) gives 28..34 even only."""
    values, frequency = np.unique(counts, return_counts=True)
    odd = float(np.mean(counts % 2 == 1))
    return (
        (list(values) == list(range(21, 35)) and 0.4 < odd < 0.6 and frequency.min() > 0.035 * len(counts)),
        values,
        odd,
    )


def test_petal_counts_span_the_literature_range_odd_and_even(shapes):
    ok, values, odd = _petal_count_check(shapes["petal_count"])
    assert ok, (values, odd)


def test_petal_count_check_catches_even_only_counts(gl_context):
    rings = np.repeat(np.arange(-50, 150), 6)
    even = Probe(seed=1, defines={"BP_EVEN_PETAL_COUNTS": 1}).shapes(rings, np.tile(np.arange(6), 200))
    ok, values, odd = _petal_count_check(even["petal_count"])
    assert not ok and list(values) == [28, 30, 32, 34] and odd == 0.0


# ------------------------------------------------------------------ Vogel (1979) floret disc
@pytest.mark.slow  # 3.1 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_nearest_floret_is_one_of_nine_lattice_candidates(gl_context):
    """discPattern finds the nearest floret from nine candidates of the local parastichy
    lattice; brute force over Vogel's florets (n x 137.508 deg, radius c sqrt(n)) agrees.
    Measured (this test, 157000 points over the disc): 3 of 156931 points pick another
    floret, all ties within 1.6e-6 m; with the 2 x 2 cell alone 239 points, up to 9.5 mm off."""
    probe = Probe()
    constants = probe.constants()
    florets, golden = constants["disc_florets"], constants["golden_angle"]
    assert golden == pytest.approx(np.radians(137.50776), abs=1e-6)
    radius = 0.126
    c = radius / np.sqrt(florets)
    n = np.arange(florets + 1)
    centres = c * np.sqrt(n)[:, None] * np.column_stack([np.cos(n * golden), np.sin(n * golden)])
    rng = np.random.default_rng(1)
    q = rng.uniform(-radius, radius, (200000, 2))
    q = q[np.linalg.norm(q, axis=1) < radius]
    found = probe.disc(q, radius)
    apart = np.linalg.norm(q[:, None, :] - centres[None], axis=2)
    nearest, distance = apart.argmin(axis=1), apart.min(axis=1)
    assert np.mean(found["floret"] != nearest) < 1e-4
    assert np.max(found["distance"] - distance) < 1e-5


def test_disc_pattern_has_two_opposed_fibonacci_families(gl_context):
    """Along a ring at 0.9 of the disc radius, the strongest spiral frequency winding each
    way (botany.floret_families): measured 21 counterclockwise and 34 clockwise, the weaker
    at 0.92 of the stronger."""
    from bloom_passage.diagnostics import botany

    families = botany.floret_families(Probe())
    assert (families["counterclockwise"], families["clockwise"]) == (21, 34)
    assert min(families["shares"].values()) > 0.5
    assert botany.floret_row(Probe()).verdict == "Match"


def test_family_count_catches_the_single_family_texture(gl_context):
    """The article's cos(76 rn - 13 angle) (BP_SINGLE_FAMILY_FLORETS): one family of 13,
    winding one way (measured: 13 counterclockwise, nothing above a quarter of it the other
    way; its rings' 5 do not turn)."""
    from bloom_passage.diagnostics import botany

    old = Probe(defines={"BP_SINGLE_FAMILY_FLORETS": 1})
    families = botany.floret_families(old)
    assert families["counterclockwise"] == 13 and families["clockwise"] is None
    assert botany.floret_row(old).verdict != "Match"


def test_floret_pattern_fades_to_its_mean_below_the_footprint(gl_context):
    """The tone's mean over the disc is the mean it fades to (FLORET_TONE_MEAN, times the
    rim-to-centre maturity): point samples over the disc average within 0.005 of the
    footprint-wide value (measured 0.0010); at a footprint of 3/2 of the floret spacing and
    more it is the mean alone, at 3/4 and less the pattern untouched (filtered()'s fade), and
    between it fades without a jump (a switch straight to the mean would pop as a disc
    recedes)."""
    probe = Probe()
    radius = 0.126
    rng = np.random.default_rng(4)
    q = rng.uniform(-radius, radius, (400000, 2))
    q = q[np.linalg.norm(q, axis=1) < 0.999 * radius]
    sharp = probe.disc(q, radius, 0.0)
    spacing = float(sharp["spacing"][0])
    wide = probe.disc(q, radius, probe.constants()["filter_fade_end"] * spacing)
    assert abs(float(sharp["tone"].mean()) - float(wide["tone"].mean())) < 0.005
    assert np.all(wide["floret"] == -1)
    angle = np.linspace(0.0, 2.0 * np.pi, 5000, endpoint=False)
    ring = 0.5 * radius * np.column_stack([np.cos(angle), np.sin(angle)])
    constants = probe.constants()
    start, end = constants["filter_fade_start"], constants["filter_fade_end"]  # 3/4, 3/2
    inside = (start + (end - start) / 3.0, start + 2.0 * (end - start) / 3.0)  # 1, 1.25
    spread = {f: float(np.ptp(probe.disc(ring, radius, f * spacing)["tone"])) for f in (0.0, *inside, end)}
    assert spread[end] < 1e-6
    assert np.array_equal(probe.disc(ring, radius, start * spacing)["tone"], probe.disc(ring, radius, 0.0)["tone"])
    assert spread[0.0] > 0.5
    assert spread[0.0] > spread[inside[0]] > spread[inside[1]] > 1e-3, spread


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
    assert abs(got.mean() - 0.5) < 0.02  # a uniform dither
