"""`bloom-passage check` end to end, on a suite small enough for the tests
(tests/data/check-tiny.toml: four 32x18 views): an unchanged copy passes with every change 0
and writes its reports; a step rule that skips material, and a step cap that runs rays out,
are each a regression (exit 3) naming its measure; a shader that does not compile exits 1 with
file:line; bad input exits 2 in one line before any work; --accept records the candidate, and
a check without --baseline compares against it. The edits a shader author makes at the
default suite's size are docs/check.md's ("What it catches")."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from bloom_passage.resources import shipped_shader_dir

SUITE = Path(__file__).resolve().parent / "data" / "check-tiny.toml"
CLI = [sys.executable, "-m", "bloom_passage", "check"]
# Measured: a run of the tiny suite against a cached baseline took 9-14 s on 2 shared cores.
TIMEOUT = 600


def _copy(root: Path, name: str, edit=None) -> Path:
    folder = root / name
    shutil.copytree(shipped_shader_dir(), folder)
    if edit is not None:
        file, old, new = edit
        text = (folder / file).read_text()
        assert old in text, (file, old)
        (folder / file).write_text(text.replace(old, new, 1))
    return folder


@pytest.fixture(scope="module")
def trees(tmp_path_factory):
    root = tmp_path_factory.mktemp("check")
    return {
        "root": root,
        "cache": root / "cache",
        "baseline": _copy(root, "baseline"),
        "unchanged": _copy(root, "unchanged"),
        # true bounds over-claimed by half: the march steps past material (march.glsl macroDistance)
        "skips": _copy(
            root,
            "skips",
            (
                "march.glsl",
                "min(x.estimate, x.bound / BP_STEP_FACTOR)",
                "min(x.estimate, 1.5 * x.bound / BP_STEP_FACTOR)",
            ),
        ),
        "capped": _copy(root, "capped", ("settings.glsl", "#define BP_MAX_STEPS 128 ", "#define BP_MAX_STEPS 12  ")),
        "broken": _copy(
            root,
            "broken",
            ("march.glsl", "float macroDistance(Proximity x) {", "float macroDistance(Proximity x) { undeclared_name;"),
        ),
    }


def _check(trees, candidate: str | Path, *args, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """bloom-passage check on the tiny suite, the candidate a tree of `trees` or a shader folder."""
    shaders = candidate if isinstance(candidate, Path) else trees[candidate]
    env = {**os.environ, "BLOOM_PASSAGE_SHADER_DIR": str(shaders), "BLOOM_PASSAGE_CACHE": str(trees["cache"])}
    return subprocess.run(
        [*CLI, "--suite", str(SUITE), "--quiet", *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        timeout=TIMEOUT,
    )


def _verdicts(path: Path) -> dict:
    payload = json.loads(path.read_text())
    assert payload["command"] == "check"
    return {v["measure"]: v for v in payload["results"]["verdicts"]}


def test_an_unchanged_copy_passes_and_writes_its_reports(trees, tmp_path):
    result = _check(
        trees,
        "unchanged",
        "--baseline",
        str(trees["baseline"]),
        "--json",
        str(tmp_path / "c.json"),
        "--markdown",
        str(tmp_path / "c.md"),
        "--report",
        str(tmp_path / "report"),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.strip().splitlines()[-1].startswith("check: PASS")
    verdicts = _verdicts(tmp_path / "c.json")
    for name, verdict in verdicts.items():
        if name != "ms":
            assert verdict["change"] == 0.0, (name, verdict)
        assert not verdict["regression"], (name, verdict)
    assert verdicts["violations"]["candidate"] == 0 and verdicts["ms"]["interval"] is not None
    markdown = (tmp_path / "c.md").read_text()
    assert "| measure | baseline | candidate |" in markdown and "check: PASS" in markdown
    page = (tmp_path / "report" / "index.html").read_text()
    for index in range(4):
        for kind in ("candidate", "baseline", "difference", "flip", "film"):
            assert (tmp_path / "report" / f"view{index}-{kind}.png").is_file(), (index, kind)
        assert f'data-baseline="view{index}-baseline.png"' in page
    assert (tmp_path / "report" / "chart.png").is_file() and "keydown" in page


@pytest.mark.slow  # 12-20 s: a new candidate's four views, both trees timed
def test_a_step_rule_that_skips_material_is_a_regression_of_the_violations(trees, tmp_path):
    result = _check(trees, "skips", "--baseline", str(trees["baseline"]), "--json", str(tmp_path / "c.json"))
    assert result.returncode == 3, result.stdout + result.stderr
    verdicts = _verdicts(tmp_path / "c.json")
    assert verdicts["violations"]["regression"] and verdicts["violations"]["candidate"] > 0
    assert "REGRESSION step violations" in result.stdout
    assert result.stdout.strip().splitlines()[-1].startswith("check: FAIL")


@pytest.mark.slow  # 12-20 s, as above
def test_a_step_cap_that_runs_rays_out_is_a_regression_of_the_budget(trees, tmp_path):
    result = _check(trees, "capped", "--baseline", str(trees["baseline"]), "--json", str(tmp_path / "c.json"))
    assert result.returncode == 3, result.stdout + result.stderr
    verdicts = _verdicts(tmp_path / "c.json")
    assert verdicts["exhausted"]["regression"], verdicts["exhausted"]
    assert not verdicts["violations"]["regression"]


def test_a_shader_that_does_not_compile_exits_1_with_file_and_line(trees):
    result = _check(trees, "broken", "--baseline", str(trees["baseline"]), "--quick")
    assert result.returncode == 1, result.stdout + result.stderr
    assert "march.glsl:" in result.stderr and "undeclared_name" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--baseline", "no-such-ref-or-folder"], "--baseline no-such-ref-or-folder: not a shader folder"),
        (["--baseline", "--quick"], "argument --baseline: expected one argument"),
        (["--accept", ""], "argument --accept: must be one printable line"),
        (["--accept", "reason", "--quick"], "--accept records the whole suite's figures"),
        (["--suite", "/no/such/suite.toml"], "--suite /no/such/suite.toml: cannot be read"),
        (["--json", "{file}/c.json"], "argument --json"),
    ],
)
def test_bad_input_is_one_line_and_exit_2_before_any_work(trees, args, message, tmp_path):
    env = {**os.environ, "BLOOM_PASSAGE_CACHE": str(tmp_path / "cache")}
    (tmp_path / "a-file").write_text("")
    args = [a.replace("{file}", str(tmp_path / "a-file")) for a in args]
    suite = [] if "--suite" in args else ["--suite", str(SUITE)]
    result = subprocess.run([*CLI, *suite, *args], capture_output=True, text=True, env=env, timeout=60)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines
    assert not (tmp_path / "cache").exists()  # nothing rendered


def _git(repo: Path, *args: str) -> None:
    subprocess.run(
        ["git", "-C", str(repo), *args],
        check=True,
        capture_output=True,
        env={
            **os.environ,
            "GIT_AUTHOR_NAME": "t",
            "GIT_AUTHOR_EMAIL": "t@t",
            "GIT_COMMITTER_NAME": "t",
            "GIT_COMMITTER_EMAIL": "t@t",
        },
    )


@pytest.mark.slow  # 30-45 s: the accept, the check against it, the refusals
def test_accept_records_the_candidate_and_a_check_compares_against_it(trees, tmp_path):
    repo = tmp_path / "repo"
    shutil.copytree(trees["baseline"], repo / "shaders")
    _git(repo, "init", "-q")
    _git(repo, "add", "-A")
    _git(repo, "commit", "-qm", "shaders")

    def check(*args):
        return _check(trees, repo / "shaders", *args, cwd=repo)

    missing = check()
    assert missing.returncode == 2 and "check-baseline.json does not exist" in missing.stderr
    accepted = check("--baseline", "HEAD", "--accept", "the first accepted scene")
    assert accepted.returncode == 0, accepted.stdout + accepted.stderr
    record = json.loads((repo / "check-baseline.json").read_text())
    assert record["accepted"]["reason"] == "the first accepted scene"
    views = next(iter(record["figures"].values()))
    assert len(views) == 4  # every view of the suite
    assert all("change" not in v["figures"] for v in views.values())  # a run's, not the tree's
    again = check("--json", str(tmp_path / "c.json"))
    assert again.returncode == 0, again.stdout + again.stderr
    assert "the accepted baseline" in again.stdout
    assert json.loads((tmp_path / "c.json").read_text())["results"]["baseline"]["figures"] == "accepted file"
    (repo / "shaders" / "settings.glsl").write_text((repo / "shaders" / "settings.glsl").read_text() + "\n")
    dirty = check("--accept", "an uncommitted edit")
    assert dirty.returncode == 2 and "commit the shader change first" in dirty.stderr


@pytest.mark.ray
@pytest.mark.slow  # about 20 s: a local Ray cluster's start, then the tiny suite's quick views on two workers
def test_the_views_spread_over_ray_workers_give_the_same_figures(trees, tmp_path):
    """--ray: every view a task on a Ray worker, which writes the tree's shader text to a folder
    of its own; the figures are the in-process run's (the renders are deterministic)."""
    here = _check(
        trees, "unchanged", "--baseline", str(trees["baseline"]), "--quick", "--json", str(tmp_path / "a.json")
    )
    assert here.returncode == 0, here.stdout + here.stderr
    on_ray = _check(
        trees,
        "unchanged",
        "--baseline",
        str(trees["baseline"]),
        "--quick",
        "--no-cache",
        "--ray",
        "auto",
        "--workers",
        "2",
        "--json",
        str(tmp_path / "b.json"),
    )
    assert on_ray.returncode == 0, on_ray.stdout + on_ray.stderr
    a, b = (json.loads((tmp_path / name).read_text())["results"]["figures"] for name in ("a.json", "b.json"))
    assert a == b
