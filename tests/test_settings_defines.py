"""--define and defines=...: names checked against shaders/settings.glsl, every setting's
range enforced, integers accepted for float settings and written as floats."""

import re
import subprocess
import sys

import numpy as np
import pytest

from bloom_passage.assembly import assemble_program
from bloom_passage.cliutil import define_pair
from bloom_passage.probe import Probe
from bloom_passage.renderer import Renderer
from bloom_passage.settings import resolve, settings
from bloom_passage.state import FrameState

CLI = [sys.executable, "-m", "bloom_passage"]


def test_every_valued_setting_has_a_range_holding_its_default():
    for setting in settings().values():
        assert setting.low <= setting.default <= setting.high, setting
        assert setting.low < setting.high, setting


@pytest.mark.parametrize(
    "defines,needle",
    [
        ({"BP_STEP_FACTR": 0.6}, "unknown setting BP_STEP_FACTR"),  # a typo is not a measurement
        ({"BP_FIXED_HEAD_BOUND": 0}, "unknown setting BP_FIXED_HEAD_BOUND"),  # the old flag: BP_BLOOM_HEAD_BOUND=0
        ({"BP_MIN_STEP": 0}, "BP_MIN_STEP must be in 0.0005..0.5, got 0"),  # a zero step stalls rays
        ({"BP_MAX_STEPS": -5}, "BP_MAX_STEPS must be in 1..100000"),
        ({"BP_STEP_FACTOR": 1e39}, "BP_STEP_FACTOR must be in 0.05..2"),
        ({"BP_MAX_STEPS": 64.5}, "BP_MAX_STEPS must be an integer"),
        ({"BP_MAX_STEPS": float("inf")}, "BP_MAX_STEPS must be an integer"),
        ({"BP_STEP_FACTOR": float("nan")}, "finite"),
        ({"BP_STEP_FACTOR": "1"}, "must be a number"),
        ({"BP_STEP_FACTOR": True}, "must be a number"),
        ({"BP_FOG_CONE": 2}, "switch: 0 (off) or 1 (on)"),
    ],
)
@pytest.mark.parametrize("make", [Renderer, lambda defines: Probe(defines=defines)], ids=["Renderer", "Probe"])
def test_bad_defines_are_refused_when_the_renderer_is_made(make, defines, needle):
    with pytest.raises(ValueError, match=re.escape(needle)) as error:
        make(defines)
    assert "\n" not in str(error.value)


def test_integers_for_float_settings_compile_and_render(gl_context):
    # "BP_STEP_FACTOR=1" once broke compilation ("could not implicitly convert").
    defines = {
        "BP_STEP_FACTOR": 1,
        "BP_MAX_STEP": 1,
        "BP_MAX_DIST": 20,
        "BP_MAX_STEPS": 64.0,
        "BP_T_MIN": np.float64(0.012),
    }
    assert resolve(defines) == {
        "BP_STEP_FACTOR": 1.0,
        "BP_MAX_STEP": 1.0,
        "BP_MAX_DIST": 20.0,
        "BP_MAX_STEPS": 64,
        "BP_T_MIN": 0.012,
    }
    _, fragment = assemble_program("render", defines)
    assert "#define BP_STEP_FACTOR 1.0\n" in fragment.text and "#define BP_MAX_STEPS 64\n" in fragment.text
    image = Renderer(defines=defines).render(FrameState(width=32, height=18))
    assert image.std() > 5
    assert Probe(defines={"BP_STEP_FACTOR": 1}).scene([[0.5, 1.2, 7.0]])["claimed"].shape == (1,)
    assert define_pair("BP_STEP_FACTOR=1") == ("BP_STEP_FACTOR", 1.0)
    assert define_pair("BP_WALL_STEP_LOCAL_EDGE") == ("BP_WALL_STEP_LOCAL_EDGE", 1)


@pytest.mark.parametrize(
    "args,code,needle",
    [
        (["render", "--define", "BP_STEP_FACTR=0.6"], 2, "unknown setting 'BP_STEP_FACTR'"),
        (["render", "--define", "BP_MIN_STEP=0"], 2, "BP_MIN_STEP must be in 0.0005..0.5"),
        (["budget", "--define", "BP_MAX_STEPS=-5"], 2, "BP_MAX_STEPS must be in 1..100000"),
        (["flicker", "--define", "BP_STEP_FACTOR=1e39"], 2, "BP_STEP_FACTOR must be in 0.05..2"),
        (["steps", "--define", "BP_MAX_STEPS=12.5"], 2, "BP_MAX_STEPS must be an integer"),
        (["render", "--define", "BP_STEP_FACTOR=inf"], 2, "not a finite number"),
    ],
)
def test_bad_defines_on_the_command_line_exit_2_before_any_work(tmp_path, cli_in_process, args, code, needle):
    result = cli_in_process(*args, *["--width", "16", "--height", "9"] * (args[0] != "steps"), cwd=tmp_path)
    assert result.returncode == code
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "--define" in lines[0], result.stderr
    assert list(tmp_path.iterdir()) == []


def test_integer_float_define_on_the_command_line_renders(tmp_path):
    out = tmp_path / "f.png"
    result = subprocess.run(
        [
            *CLI,
            "render",
            "--width",
            "16",
            "--height",
            "9",
            "--define",
            "BP_STEP_FACTOR=1",
            "--define",
            "BP_MAX_STEP=1",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert out.stat().st_size > 0
