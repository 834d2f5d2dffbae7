"""Every program compiles on the headless context and validates as GLSL ES 3.00."""

import shutil
import subprocess
import sys

import pytest

from bloom_passage.assembly import assemble_program
from bloom_passage.manifest import load_manifest
from bloom_passage.programs import get_program

VARIANTS = [
    ("render", {}),
    ("render", {"BP_DEBUG_OUTPUT": 1}),
    ("render", {"BP_FIXED_STEP": 0.02}),
    ("render", {"BP_TEMPORAL_OUTPUT": 1}),
    ("resolve", {}),
    ("resolve", {"BP_TAA_NO_REPROJECTION": 1, "BP_TAA_NO_CLIP": 1, "BP_TAA_NO_REJECT": 1, "BP_TAA_NO_NAN_GUARD": 1}),
    ("blur", {}),
    ("probe", {}),
]


@pytest.mark.parametrize("program,defines", VARIANTS, ids=lambda v: str(v))
def test_program_compiles_headlessly(gl_context, program, defines):
    prog = get_program(program, defines)
    assert prog.glo > 0


@pytest.mark.skipif(shutil.which("glslangValidator") is None,
                    reason="glslangValidator missing (apt-get install glslang-tools; .ci/run installs it)")
@pytest.mark.parametrize("program,defines", VARIANTS, ids=lambda v: str(v))
def test_assembled_stages_pass_khronos_validator(tmp_path, program, defines):
    vertex, fragment = assemble_program(program, defines)
    for stage, source in (("vert", vertex), ("frag", fragment)):
        path = tmp_path / f"{program}.{stage}"
        path.write_text(source.text)
        result = subprocess.run(["glslangValidator", str(path)], capture_output=True, text=True)
        assert result.returncode == 0, f"{stage}: {result.stdout}{result.stderr}"
        assert source.text.startswith("#version 300 es\n")


def test_every_program_in_manifest_is_tested():
    assert set(load_manifest()["programs"]) == {v[0] for v in VARIANTS}


def test_validator_rejects_what_webgl2_rejects(tmp_path):
    """The validator check is only worth having if it fails on ES-invalid code."""
    if shutil.which("glslangValidator") is None:
        pytest.skip("glslangValidator missing")
    path = tmp_path / "bad.frag"
    # Implicit int-to-float conversion is legal desktop GLSL but an error in ES 3.00.
    path.write_text("#version 300 es\nprecision highp float;\nout vec4 c;\nvoid main(){ float x = 1; c = vec4(x); }\n")
    result = subprocess.run(["glslangValidator", str(path)], capture_output=True, text=True)
    assert result.returncode != 0


def _broken_copy(tmp_path, file_name, needle, replacement):
    from bloom_passage.resources import shader_dir

    target = tmp_path / "shaders"
    shutil.copytree(shader_dir(), target)
    source = (target / file_name).read_text()
    assert needle in source
    (target / file_name).write_text(source.replace(needle, replacement, 1))
    line = source[: source.index(needle)].count("\n") + 1
    return target, line


def test_compile_error_names_file_and_line(tmp_path):
    target, line = _broken_copy(tmp_path, "cavern.glsl", "float gap = cavernRadius(p.z, theta) - r;",
                                "float gap = cavernRadius(p.z, theta) - r  // missing semicolon")
    env = {"BLOOM_PASSAGE_SHADER_DIR": str(target), "PATH": "/usr/bin:/bin"}
    result = subprocess.run([sys.executable, "-m", "bloom_passage", "render", "--width", "8", "--height", "8",
                             "--out", str(tmp_path / "x.png")], capture_output=True, text=True, env=env)
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    # Mesa reports the error on the statement after the broken line, at most a line later.
    assert f"cavern.glsl:{line}" in result.stderr or f"cavern.glsl:{line + 1}" in result.stderr
    assert "| " in result.stderr  # an excerpt of the source follows
    assert not (tmp_path / "x.png").exists()


def test_angle_style_log_is_mapped_too():
    _, fragment = assemble_program("render")
    name, local = fragment.locate(120)
    text = fragment.explain("ERROR: 0:120: 'foo' : undeclared identifier\n", "fragment")
    assert text.startswith(f"fragment shader: {name}:{local}: 'foo' : undeclared identifier")
