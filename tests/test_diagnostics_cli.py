"""The diagnostic commands end to end at tiny sizes: JSON keys, pictures, one-line errors."""

import json

import numpy as np
import pytest
from PIL import Image

from bloom_passage.cli import main


def test_flicker_command(tmp_path, gl_context, capsys):
    out, heat = tmp_path / "f.json", tmp_path / "f.png"
    assert (
        main(
            ["flicker", "--width", "32", "--height", "18", "--frames", "4", "--json", str(out), "--heatmap", str(heat)]
        )
        == 0
    )
    line = capsys.readouterr().out.splitlines()[0]
    assert line.startswith("flicker: popPct")
    data = json.loads(out.read_text())
    assert list(data) == ["command", "version", "inputs", "results"] and data["command"] == "flicker"
    assert {"pop_pct", "d1", "d2", "ratio", "frames"} == set(data["results"])
    inputs = data["inputs"]
    assert {"frames", "width", "height", "speed", "dt", "z", "seed", "threshold", "pipeline"} <= set(inputs)
    assert inputs["frames"] == data["results"]["frames"] == 4 and inputs["width"] == 32 and inputs["speed"] == 0.82
    assert inputs["dt"] == pytest.approx(1 / 60)
    image = np.asarray(Image.open(heat))
    assert image.shape[1] >= 32 and image.shape[2] == 3


def test_steps_command(tmp_path, gl_context):
    out = tmp_path / "s.json"
    assert main(["steps", "--samples", "400", "--factor", "0.6", "--seed", "2", "--json", str(out)]) == 0
    envelope = json.loads(out.read_text())
    assert envelope["command"] == "steps" and envelope["inputs"]["seed"] == [2] and envelope["inputs"]["factor"] == 0.6
    data = envelope["results"]
    assert {
        "violation_pct",
        "worst_ratio",
        "samples",
        "factor",
        "by_material",
        "min_step_pct",
        "min_step_by_material",
        "tunnel_pct",
        "by_stratum",
    } <= set(data)
    assert data["samples"] == 400 and data["factor"] == 0.6
    assert set(data["by_material"]) == {"wall", "petal", "core", "calyx", "stem"}
    assert set(data["min_step_by_material"]) == {"wall", "petal", "core", "calyx", "stem"}


def test_budget_command(tmp_path, gl_context):
    out, picture = tmp_path / "b.json", tmp_path / "b.png"
    assert main(["budget", "--width", "48", "--height", "27", "--json", str(out), "--map", str(picture)]) == 0
    envelope = json.loads(out.read_text())
    assert envelope["command"] == "budget" and envelope["inputs"]["z"] == [6.0]
    data = envelope["results"]
    assert {"exhausted_pct", "exhausted_pixels", "pixels", "mean_iterations", "dark_bright"} <= set(data)
    assert data["pixels"] == 48 * 27
    assert set(data["dark_bright"]) == {"dark", "bright"}
    assert Image.open(picture).size[0] >= 2 * 48


def test_budget_views_count_pixels_over_all_views(tmp_path, gl_context, capsys):
    out = tmp_path / "b.json"
    assert (
        main(
            [
                "budget",
                "--width",
                "32",
                "--height",
                "18",
                "--z",
                "0",
                "6",
                "--define",
                "BP_MAX_STEPS=16",
                "--json",
                str(out),
            ]
        )
        == 0
    )
    line = capsys.readouterr().out.splitlines()[0]
    envelope = json.loads(out.read_text())
    assert envelope["inputs"]["z"] == [0.0, 6.0]
    data = envelope["results"]
    assert data["pixels"] == 2 * 32 * 18 and data["z"] == [0.0, 6.0]
    assert data["exhausted_pixels"] == sum(v["exhausted_pixels"] for v in data["views"])
    # Four decimals and the count, so a single pixel is visible in the one-line summary.
    assert f"exhausted {data['exhausted_pct']:.4f}% ({data['exhausted_pixels']} of {data['pixels']} px" in line


@pytest.mark.parametrize(
    "argv, message",
    [
        (["flicker", "--frames", "2"], "--frames must be at least 3"),
        (["flicker", "--table", "dt", "--heatmap", "x.png"], "--heatmap belongs to a single sequence"),
        (["steps", "--define", "BP_STEP_FACTOR=0.7"], "--factor"),
        (["budget", "--z", "0", "6", "--map", "x.png"], "--map draws one view"),
        (["budget", "--views", "0", "6"], "--views: the views are given as --z Z [Z ...]"),
    ],
)
def test_bad_combinations_are_one_line_errors(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "argv",
    [
        ["flicker", "--frames", "0"],
        ["budget", "--t-high", "1.5"],
        ["steps", "--define", "step_factor=1"],
        ["steps", "--samples", "3"],
        ["sweep"],
    ],
)
def test_bad_values_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


# --------------------------------------------------------------------------- refused up front


def _cli(*args, cwd=None):
    import subprocess
    import sys

    return subprocess.run(
        [sys.executable, "-m", "bloom_passage", *args], capture_output=True, text=True, cwd=cwd, timeout=300
    )


@pytest.mark.parametrize(
    "argv,needle",
    [
        # output paths are checked before the first frame (flicker once rendered 24 first)
        (["flicker", "--json", "/proc/x.json"], "argument --json: cannot write in /proc"),
        (["flicker", "--heatmap", "h.jpg"], "argument --heatmap: the image is written as PNG only"),
        (["budget", "--map", "/etc/hostname/m.png"], "argument --map: /etc/hostname is a file, not a folder"),
        (["budget", "--json", "."], "argument --json: . is a folder"),
        (["steps", "--json", ""], "argument --json: an empty path"),
        (["sweep", "--out-dir", "/etc/hostname"], "argument --out-dir: /etc/hostname is a file"),
        (["sweep", "--out-dir", "osw", "--width", "100000"], "image size must be 1..8192"),
        # steps' sample count, z and factor
        (["steps", "--samples", "100000000"], "argument --samples: must be in 4..1000000"),
        (["steps", "--z", "1e300"], "argument --z: must be in -4096..4096 m"),
        (["steps", "--z", "-1e300"], "argument --z: must be in -4096..4096 m"),
        (["steps", "--factor", "1e39"], "argument --factor: BP_STEP_FACTOR must be in 0.05..2, got 1e+39"),
        (["steps", "--factors", "0.6", "7"], "argument --factors: BP_STEP_FACTOR must be in 0.05..2, got 7"),
        # the sequence diagnostics: every frame in range (float32's z and clock), checked before the first
        (["flicker", "--fps", "5e-324"], "--fps"),
        (["flicker", "--z", "4095.9", "--frames", "60"], "ends at z 4096.7"),
        (["flicker", "--z", "4095.95", "--table", "speed"], "--z 4095.95: a flight of 24 frames"),
        (["flicker", "--time", "8192", "--table", "dt"], "--time 8192: 24 frames at 60 fps"),
        (["budget", "--z", "0", "1e9"], "argument --z: must be in -4096..4096 m"),
        (["sweep", "--out-dir", "osw", "--z", "6", "-inf"], "argument --z: not a finite number"),
        # sweep takes the shared groups: --define, --json, the frame state's options
        (["sweep", "--out-dir", "osw", "--define", "BP_NOPE=1"], "argument --define: unknown setting 'BP_NOPE'"),
        (["sweep", "--out-dir", "osw", "--json", "/proc/x.json"], "argument --json: cannot write in /proc"),
        (["sweep", "--out-dir", "osw", "--state", "seed=-1"], "--state field seed: must be in 0..2147483647"),
        # botany, and steps over several seeds and z
        (["botany", "--step-samples", "3"], "argument --step-samples: must be in 4..1000000"),
        (["botany", "--step-samples", "2000000"], "argument --step-samples: must be in 4..1000000"),
        (["botany", "--seed", "-1"], "argument --seed: seed must be in 0..2147483647"),
        (["botany", "--z", "1e300"], "argument --z: must be in -4096..4096 m"),
        (["botany", "--json", "/proc/x.json"], "argument --json: cannot write in /proc"),
        (["botany", "--define", "BP_NOPE=1"], "argument --define: unknown setting 'BP_NOPE'"),
        (["steps", "--seed", "1", "2", "--factors", "0.6"], "--factors compares factors on one set of points"),
        (["steps", "--z", "6", "nan"], "argument --z: not a finite number"),
    ],
)
def test_bad_input_is_refused_before_any_work(tmp_path, cli_in_process, argv, needle):
    result = cli_in_process(*argv, cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    # One line: a progress line ("flicker: 1/24 frame") would show that work had started.
    assert len(lines) == 1 and needle in lines[0], result.stderr
    assert "Traceback" not in result.stderr and "Warning" not in result.stderr
    assert result.stdout == ""
    assert list(tmp_path.iterdir()) == []  # no folder, no partial file


def test_steps_refuses_a_40_digit_factor_in_its_message():
    result = _cli("steps", "--factor", "1e39")
    assert "1000000000000000000000000000000000000000" not in result.stderr


@pytest.mark.slow  # 3.7 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_sweep_off_a_terminal_prints_a_line_per_stage(tmp_path, gl_context):
    """Piped, sweep once ran 3 min 18 s with no output. Off a terminal each stage is a line on
    stderr naming it (tqdm's bars on a terminal), and stdout keeps only the results."""
    result = _cli(
        "sweep",
        "--quick",
        "--width",
        "16",
        "--height",
        "9",
        "--z",
        "6",
        "--repeats",
        "1",
        "--out-dir",
        str(tmp_path / "sw"),
    )
    assert result.returncode == 0, result.stderr
    lines = result.stderr.strip().splitlines()
    # "sweep: 2/5 setting (3 s): default": the count and the name, without the time
    stages = [line.split(" (")[0] + ":" + line.split("):", 1)[1] for line in lines if " setting (" in line]
    assert stages == [
        "sweep: 1/5 setting: reference (uniform 5 mm march)",
        "sweep: 2/5 setting: default",
        "sweep: 3/5 setting: factor 0.85",
        "sweep: 4/5 setting: cap 48",
        "sweep: 5/5 setting: fixed 0.16 m",
    ]
    assert lines[0].startswith("sweep: 1/5 setting") and lines[-1].startswith("sweep timing: done, 1/1 pass in ")
    assert result.stdout.startswith("sweep: 4 settings")


def test_steps_sweep_off_a_terminal_names_each_factor(gl_context):
    result = _cli("steps", "--samples", "40", "--factors", "0.6", "0.85")
    assert result.returncode == 0, result.stderr
    stages = [line for line in result.stderr.splitlines() if line.startswith("steps: ")]
    assert [s.split(": ", 2)[-1] for s in stages[:2]] == ["0.6", "0.85"], result.stderr


def test_probe_queries_run_in_bounded_chunks(gl_context, monkeypatch):
    """Past 16384 texture rows one draw failed ("framebuffer is not complete");
    the probe splits a large query into draws of a bounded size, with the same answers."""
    import bloom_passage.probe as probe_module
    from bloom_passage.probe import Probe

    rng = np.random.default_rng(3)
    points = np.column_stack([rng.uniform(-2, 2, 2500), rng.uniform(-2, 2, 2500), rng.uniform(5, 15, 2500)])
    probe = Probe(z=6.0)
    whole = probe.scene(points)
    monkeypatch.setattr(probe_module, "_CHUNK", 1000)  # three draws: 1000, 1000, 500
    draws = []
    original = probe_module.Probe._run

    def counting(self, mode, packed, targets):
        if len(packed) <= 1000:
            draws.append(len(packed))
        return original(self, mode, packed, targets)

    monkeypatch.setattr(probe_module.Probe, "_run", counting)
    chunked = probe.scene(points)
    assert draws == [1000, 1000, 500]
    for name in whole:
        assert np.array_equal(whole[name], chunked[name]), name
