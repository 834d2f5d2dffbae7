"""The diagnostic commands end to end at tiny sizes: JSON keys, pictures, one-line errors."""

import json

import numpy as np
import pytest
from PIL import Image

from bloom_passage.cli import main


def test_flicker_command(tmp_path, gl_context, capsys):
    out, heat = tmp_path / "f.json", tmp_path / "f.png"
    assert main(["flicker", "--width", "32", "--height", "18", "--frames", "4", "--json", str(out),
                 "--heatmap", str(heat)]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert line.startswith("flicker: popPct")
    data = json.loads(out.read_text())
    assert {"popPct", "d1", "d2", "frames", "width", "height", "speed", "dt"} <= set(data)
    assert data["frames"] == 4 and data["width"] == 32 and data["speed"] == 0.82
    assert data["dt"] == pytest.approx(1 / 60)
    image = np.asarray(Image.open(heat))
    assert image.shape[1] >= 32 and image.shape[2] == 3


def test_steps_command(tmp_path, gl_context):
    out = tmp_path / "s.json"
    assert main(["steps", "--samples", "400", "--factor", "0.6", "--seed", "2", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert {"violation_pct", "worst_ratio", "samples", "factor", "by_material", "min_step_pct",
            "min_step_by_material", "tunnel_pct", "by_stratum"} <= set(data)
    assert data["samples"] == 400 and data["factor"] == 0.6
    assert set(data["by_material"]) == {"wall", "petal", "core", "calyx", "stem"}
    assert set(data["min_step_by_material"]) == {"wall", "petal", "core", "calyx", "stem"}


def test_budget_command(tmp_path, gl_context):
    out, picture = tmp_path / "b.json", tmp_path / "b.png"
    assert main(["budget", "--width", "48", "--height", "27", "--json", str(out), "--map", str(picture)]) == 0
    data = json.loads(out.read_text())
    assert {"exhausted_pct", "exhausted_pixels", "pixels", "mean_iterations", "dark_bright"} <= set(data)
    assert data["pixels"] == 48 * 27
    assert set(data["dark_bright"]) == {"dark", "bright"}
    assert Image.open(picture).size[0] >= 2 * 48


def test_budget_views_count_pixels_over_all_views(tmp_path, gl_context, capsys):
    out = tmp_path / "b.json"
    assert main(["budget", "--width", "32", "--height", "18", "--views", "0", "6", "--define", "BP_MAX_STEPS=16",
                 "--json", str(out)]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    data = json.loads(out.read_text())
    assert data["pixels"] == 2 * 32 * 18 and data["z"] == [0.0, 6.0]
    assert data["exhausted_pixels"] == sum(v["exhausted_pixels"] for v in data["views"])
    # Four decimals and the count, so a single pixel is visible in the one-line summary.
    assert f"exhausted {data['exhausted_pct']:.4f}% ({data['exhausted_pixels']} of {data['pixels']} px" in line


@pytest.mark.parametrize("argv, message", [
    (["flicker", "--frames", "2"], "at least 3 frames"),
    (["flicker", "--sweep", "dt", "--heatmap", "x.png"], "--heatmap"),
    (["steps", "--define", "BP_STEP_FACTOR=0.7"], "--factor"),
    (["budget", "--views", "0", "6", "--map", "x.png"], "--map"),
])
def test_bad_combinations_are_one_line_errors(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("argv", [
    ["flicker", "--frames", "0"],
    ["budget", "--t-high", "1.5"],
    ["steps", "--define", "step_factor=1"],
    ["steps", "--samples", "3"],
    ["sweep"],
])
def test_bad_values_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
