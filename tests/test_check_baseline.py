"""The accepted baseline (check-baseline.json) is the shipped shaders', and holds what the check
measures: a shader change needs one `bloom-passage check --accept REASON` (docs/check.md),
which re-records every figure, instead of thresholds re-measured by hand; and CI's
`bloom-passage check` compares the candidate with these figures."""

from __future__ import annotations

import pytest

from bloom_passage.check.baseline import BASELINE_FILE, load_accepted, view_key
from bloom_passage.check.suite import MEASURES, default_suite_path, load_suite
from bloom_passage.resources import shipped_shader_dir
from bloom_passage.trees import repository_root, shader_digest

ROOT = repository_root(shipped_shader_dir())


def _accepted():
    if ROOT is None:
        pytest.skip("not a checkout: the accepted baseline is a file of the repository")
    accepted = load_accepted(ROOT / BASELINE_FILE)
    assert accepted is not None, f"{BASELINE_FILE} is missing: record it with bloom-passage check --accept REASON"
    return accepted


def test_the_accepted_baseline_is_the_shipped_shaders():
    accepted = _accepted()
    assert accepted.shader_digest == shader_digest(shipped_shader_dir()), (
        "the shaders changed since the accepted baseline: run `bloom-passage check` to see how, then commit them "
        "and record them with `bloom-passage check --accept REASON` (docs/check.md)"
    )
    assert accepted.reason and len(accepted.commit) == 40


def test_the_accepted_figures_cover_the_suite():
    accepted = _accepted()
    suite = load_suite(default_suite_path(ROOT))
    assert accepted.suite_digest == suite.digest(), "check.toml's run settings changed since the accept"
    assert accepted.figures, "no renderer's figures"
    wanted = set(MEASURES) - {"ms", "change"}
    for renderer, views in accepted.figures.items():
        assert set(views) == {view_key(v.key()) for v in suite.views}, renderer
        for figures in views.values():
            assert set(figures["figures"]) == wanted, renderer


@pytest.mark.slow  # 15-40 s: one view's film, raw, default, budget and step test
def test_the_accepted_figures_are_what_the_check_measures_here(gl_context):
    """One quick view measured now, on this renderer, equals its accepted figures: the renders
    are deterministic on one driver, so anything else is a change nobody accepted."""
    from bloom_passage.check.views import measure_view
    from bloom_passage.gl import renderer_string

    accepted = _accepted()
    suite = load_suite(default_suite_path(ROOT))
    stored = accepted.figures_for(renderer_string(), suite.digest())
    if stored is None:
        pytest.skip(f"no accepted figures for this renderer ({renderer_string()}); --accept records them")
    view = suite.quick().views[0]
    figures, _ = measure_view(view, suite.run)
    expected = stored[view_key(view.key())]
    for name, value in expected["figures"].items():
        assert figures.figures[name] == pytest.approx(value, rel=1e-9, abs=1e-12), name
