"""README's commands still parse, and the figures a short run can reproduce are the ones its
commands print (issue 9 item 18). The longer tables (the dt sweep, steps, sweep, benchmark)
were re-run by hand with the command above each; timings are this machine's only."""

import re
import shlex
from pathlib import Path

import pytest

from bloom_passage.cli import build_parser
from bloom_passage.settings import resolve

README = (Path(__file__).resolve().parent.parent / "README.md").read_text()
ARTICLE = re.search(r'`ARTICLE="([^"]+)"`', README).group(1)


def _readme_commands() -> list[str]:
    """Every `bloom-passage ...` line of README's shell blocks, and its inline commands."""
    blocks = re.findall(r"```sh\n(.*?)```", README, re.S)
    lines = [line.split("#", 1)[0].strip() for block in blocks for line in block.splitlines()]
    inline = [c for c in re.findall(r"`(bloom-passage [^`]+)`", README) if " --" in c]   # not headings
    commands = [line.split("&&")[-1].strip() for line in lines + inline if "bloom-passage " in line]
    return sorted({c for c in commands if c.startswith("bloom-passage ")})


def test_readme_has_the_commands_it_documents():
    commands = _readme_commands()
    assert len(commands) >= 12, commands
    assert any("$ARTICLE" in c for c in commands)


@pytest.mark.parametrize("command", _readme_commands())
def test_every_readme_command_parses(command, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)                           # output paths are checked where they would go
    argv = shlex.split(command.replace("$ARTICLE", ARTICLE))[1:]
    args = build_parser().parse_args(argv)
    assert callable(args.func)


def test_the_articles_march_names_real_settings():
    # README once named BP_FIXED_HEAD_BOUND, which the settings list no longer has.
    pairs = [item.split("=") for item in re.findall(r"--define (\S+)", ARTICLE)]
    defines = {name: int(value) for name, value in pairs}
    assert resolve(defines) == defines
    from bloom_passage.settings import article_march

    assert defines == article_march()


def _row(label: str) -> str:
    match = re.search(rf"^\| {re.escape(label)} \| ([^|]+) \|", README, re.M)
    assert match, f"README has no row {label!r}"
    return match.group(1).strip()


def test_flicker_rows_are_what_their_commands_print(gl_context):
    """bloom-passage flicker --pipeline raw --no-prefilter (160x90, speed 0.82, dt 1/60, 24
    frames, z 6: the article's drawing), and the same with the default pipeline."""
    from bloom_passage.diagnostics import flicker
    from bloom_passage.state import FrameState

    state = FrameState(width=160, height=90, z=6.0, speed=0.82)
    for label, kwargs in (("raw, no prefilter (speed 0.82, dt 1/60)", {"defines": {"BP_PREFILTER": 0}}),
                          ("default pipeline (temporal)", {"pipeline": "temporal", "warmup": 16})):
        run = flicker.measure(state, 24, 60.0, **kwargs)
        assert _row(label) == f"{run.result.pop_pct:.2f}%, d2/d1 {run.result.ratio:.2f}", label


def test_budget_rows_are_what_their_commands_print(gl_context):
    """bloom-passage budget --width 640 --height 360 --z 6 (and the same at 160x90, 320x180
    for the mean iterations)."""
    from bloom_passage.diagnostics import budget
    from bloom_passage.state import FrameState

    big = budget.measure(FrameState(width=640, height=360, z=6.0)).figures
    assert _row("exhausted, 640×360, z 6").startswith(f"{big.exhausted_pct:.4f}% ({big.exhausted_pixels} px")
    dark, bright = big.dark_bright["dark"], big.dark_bright["bright"]
    assert _row("dark vs bright quarter, 640×360, z 6: T, material samples") == (
        f"{dark['transmittance']:.3f} vs {bright['transmittance']:.3f}, "
        f"{dark['material_samples']:.1f} vs {bright['material_samples']:.1f}")
    means = [budget.measure(FrameState(width=w, height=h, z=6.0)).figures.mean_iterations
             for w, h in ((160, 90), (320, 180))] + [big.mean_iterations]
    assert _row("mean iterations, 160×90 / 320×180 / 640×360") == " / ".join(f"{m:.1f}" for m in means)
