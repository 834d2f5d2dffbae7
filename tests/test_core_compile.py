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


@pytest.mark.skipif(
    shutil.which("glslangValidator") is None,
    reason="glslangValidator missing (apt-get install glslang-tools; .ci/run installs it)",
)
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
    target, line = _broken_copy(
        tmp_path,
        "cavern.glsl",
        "float gap = cavernRadius(p.z, theta) - r;",
        "float gap = cavernRadius(p.z, theta) - r  // missing semicolon",
    )
    env = {"BLOOM_PASSAGE_SHADER_DIR": str(target), "PATH": "/usr/bin:/bin"}
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "bloom_passage",
            "render",
            "--width",
            "8",
            "--height",
            "8",
            "--out",
            str(tmp_path / "x.png"),
        ],
        capture_output=True,
        text=True,
        env=env,
    )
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


# ---------------------------------------------------------------- the manifest's file groups
def test_render_and_probe_share_the_scene_group(tmp_path):
    """Both list "@scene", and the assembled program is exactly the text of the same manifest
    with the group written out (so the group changes nothing but where the list is kept)."""
    import json

    from bloom_passage.resources import shader_dir

    manifest = load_manifest()
    for program in ("render", "probe"):
        assert manifest["programs"][program]["fragment"][0] == "@scene"
    target = tmp_path / "shaders"
    shutil.copytree(shader_dir(), target)
    flat = json.loads((target / "manifest.json").read_text())
    for spec in flat["programs"].values():
        spec["fragment"] = [
            f for name in spec["fragment"] for f in (flat["groups"][name[1:]] if name.startswith("@") else [name])
        ]
    del flat["groups"]
    (target / "manifest.json").write_text(json.dumps(flat))
    for program in ("render", "probe"):
        grouped = assemble_program(program)[1]
        written_out = assemble_program(program, directory=target)[1]
        assert grouped.text == written_out.text
        assert grouped.line_map == written_out.line_map


# ---------------------------------------------------------------- the shader files' layout
def _shader_files():
    from bloom_passage.resources import shader_dir

    return {p.name: p.read_text() for p in sorted(shader_dir().iterdir()) if p.suffix in (".glsl", ".frag", ".vert")}


def test_every_shader_file_is_used_and_says_what_it_provides_and_uses():
    from bloom_passage.manifest import program_files

    manifest = load_manifest()
    used = set()
    for program in manifest["programs"]:
        if program != "comment":
            used |= set(program_files(manifest, program, "vertex") + program_files(manifest, program, "fragment"))
    files = _shader_files()
    assert set(files) == used
    for name, text in files.items():
        if name.endswith(".vert") or name == "settings.glsl":
            continue  # the quad, and the settings list (its own format)
        head = text.split("\n\n", 1)[0]
        assert head.startswith(f"// {name}:"), name
        assert "// provides:" in head and "// uses:" in head, name


# 400: the limit a shader file is held to; the files hold one job each, about 300 lines at most.
SHADER_FILE_MAX_LINES = 400


def test_no_shader_file_is_over_the_limit():
    long = {
        name: text.count("\n") for name, text in _shader_files().items() if text.count("\n") > SHADER_FILE_MAX_LINES
    }
    assert not long


def _last_arguments(text, function):
    """The last argument of each call of `function` in text (top-level commas split them)."""
    import re

    out = []
    for match in re.finditer(rf"\b{function}\(", text):
        depth, start, i = 1, match.end(), match.end()
        last = start
        while depth:
            depth += {"(": 1, ")": -1}.get(text[i], 0)
            if text[i] == "," and depth == 1:
                last = i + 1
            i += 1
        out.append(text[last : i - 1].strip())
    return out


def test_salts_and_seeds_have_one_home():
    """Every hash salt is named in salts.glsl (each hash call's salt is a SALT_ name, or the
    salt parameter of a wrapper), and the seed enters hashes only through seededHash; the
    output dither is written once (output.glsl)."""
    import re

    files = _shader_files()
    calls = 0
    for name, text in files.items():
        if name != "salts.glsl":
            assert not re.search(r"const int SALT_", text), name
            assert name == "frame.glsl" or "u_seed" not in text, name
        for function in ("hash3i", "hash4i", "seededHash", "cellHash"):
            for salt in _last_arguments(text, function):
                calls += 1
                assert re.fullmatch(r"SALT_[A-Z_]+|(int )?salt", salt), f"{name}: {function}(..., {salt})"
        assert name == "output.glsl" or "/ 255.0" not in text, name
    assert calls > 40  # it saw the calls: 47 today (45 in main at 47c47a7, 12 of them literal)
    assert re.search(r"float seededHash\(", files["salts.glsl"])
