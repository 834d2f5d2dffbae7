"""The build settings: one list (shaders/settings.glsl), one switch convention (0 is off),
and every define checked against the list before any work starts."""

import re

import numpy as np
import pytest

from bloom_passage import settings
from bloom_passage.renderer import Renderer
from bloom_passage.resources import shader_dir
from bloom_passage.state import FrameState

SMALL = FrameState(width=48, height=27, z=6.0)


def _shader_texts():
    return {p.name: p.read_text() for p in sorted(shader_dir().iterdir()) if p.suffix in (".glsl", ".frag", ".vert")}


def test_every_bp_name_in_the_shaders_is_a_listed_setting():
    table = settings.settings()
    used = {name for text in _shader_texts().values() for name in re.findall(r"\bBP_[A-Z0-9_]+\b", text)}
    assert used == set(table), f"unlisted: {used - set(table)}, unused: {set(table) - used}"
    # the additions (SPEC §8's march, ours on top of the article's) are switches, on by default
    assert settings.additions() and all(
        table[name].kind == "switch" and table[name].default == 1 for name in settings.additions()
    )
    assert {s.name for s in table.values() if s.role == "variant"} >= {"BP_RAW_CELL_IDS", "BP_WALL_STEP_LOCAL_EDGE"}


def test_switches_are_read_by_value_never_by_presence():
    """An #ifdef (or defined()) reads presence, so NAME=0 would switch it on: the trap that
    BP_FIXED_HEAD_BOUND=0 set."""
    for name, text in _shader_texts().items():
        body = text if name != settings.SETTINGS_FILE else ""
        assert not re.search(r"#\s*if(n?def)?\s+!?\s*defined|#\s*ifn?def\s+BP_|defined\s*\(\s*BP_", body), name
    settings_text = (shader_dir() / settings.SETTINGS_FILE).read_text()
    guarded = re.findall(r"#ifndef (BP_\w+)\n#define (BP_\w+) ", settings_text)
    assert guarded and all(a == b for a, b in guarded) and len(guarded) == len(settings.settings())


@pytest.fixture(scope="module")
def default_frame(gl_context):
    return Renderer().render(SMALL)


@pytest.mark.parametrize(
    "name", [s.name for s in settings.settings().values() if s.kind == "switch" and s.name != "BP_DEBUG_OUTPUT"]
)
def test_a_switch_at_its_default_is_the_default_build(default_frame, name):
    setting = settings.settings()[name]
    assert np.array_equal(Renderer(defines={name: setting.default}).render(SMALL), default_frame)
    if setting.role == "addition":
        # each addition at 0 changes the frame: the article's march differs from ours
        assert not np.array_equal(Renderer(defines={name: 0}).render(SMALL), default_frame)


def test_the_article_march_builds_and_differs_from_ours(default_frame):
    article = Renderer(defines=settings.article_march()).render(SMALL)
    assert article.shape == default_frame.shape
    assert not np.array_equal(article, default_frame)


# Bad defines and integer float settings: tests/test_settings_defines.py (one home).
