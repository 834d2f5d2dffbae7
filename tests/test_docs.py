"""The documents hold what they claim, without pinning their prose: README stays a short
user's guide that holds the two commands, every command in README and docs/*.md still
parses, every "SPEC §n" cited in the repository resolves to a section of docs/design.md,
every relative link and image exists, and the figures a short run can reproduce are the
ones their commands print. The longer tables (the dt sweep, steps, sweep,
benchmark, temporal) were re-run by hand with the command above each; timings are one
machine's only."""

import re
import shlex
from pathlib import Path

import pytest

from bloom_passage.cli import build_parser
from bloom_passage.settings import resolve

ROOT = Path(__file__).resolve().parent.parent
README_PATH = ROOT / "README.md"
DESIGN_PATH = ROOT / "docs" / "design.md"
DOCUMENTS = [README_PATH, *sorted((ROOT / "docs").glob("*.md"))]
TEXTS = {path: path.read_text(encoding="utf-8") for path in DOCUMENTS}
README = TEXTS[README_PATH]
ARTICLE = re.search(r'ARTICLE="([^"]+)"', "\n".join(TEXTS.values())).group(1)

README_MAX_LINES = 300  # a user's guide; the topics' homes are docs/
SETUP = "python3 -m venv .venv && . .venv/bin/activate && pip install -e '.[test]'"
DEMO = "bloom-passage serve"
TESTS = "python -m pytest -q"


def _shell_lines(text: str) -> list[str]:
    """The lines of a document's ```sh blocks, continuations joined, comments dropped."""
    lines = []
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        block = re.sub(r"\\\n\s*", " ", block)
        lines += [line.split("#", 1)[0].strip() for line in block.splitlines()]
    return [line for line in lines if line]


def _commands(text: str) -> set[str]:
    """Every `bloom-passage ...` command of a document's shell blocks, and its inline ones."""
    inline = [c for c in re.findall(r"`(bloom-passage [^`]+)`", text) if " --" in c]  # not headings
    commands = [line.split("&&")[-1].strip() for line in _shell_lines(text) + inline if "bloom-passage " in line]
    return {c for c in commands if c.startswith("bloom-passage ")}


def _all_commands() -> list[str]:
    return sorted(set().union(*(_commands(text) for text in TEXTS.values())))


def test_the_documents_have_the_commands_they_document():
    commands = _all_commands()
    assert len(commands) >= 12, commands
    assert any("$ARTICLE" in c for c in commands)
    readme = _commands(README)
    for task in ("render", "video", "flicker", "steps", "budget", "sweep", "botany", "temporal"):
        assert any(c.startswith(f"bloom-passage {task} ") or c == f"bloom-passage {task}" for c in readme), task


def _documented_commands() -> list:
    """Each documented command; one with --ray needs the Ray extra to parse (marked `ray`)."""
    return [pytest.param(c, marks=pytest.mark.ray) if "--ray" in shlex.split(c) else c for c in _all_commands()]


@pytest.mark.parametrize("command", _documented_commands())
def test_every_documented_command_parses(command, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # output paths are checked where they would go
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


def test_readme_is_a_short_guide():
    lines = README.count("\n") + (not README.endswith("\n"))
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines; the topics' homes are docs/*.md"


def test_readme_holds_the_two_commands():
    """One install that serves both (a venv, and the test command must not
    replace the demo's install), the demo, and the test command .ci/run runs."""
    lines = _shell_lines(README)
    for command in (SETUP, DEMO, TESTS):
        assert command in lines, command
    assert not any(line.startswith("pip install") and line != SETUP for line in lines if "pip install" in line), (
        "a second install would replace the first"
    )


def test_ci_runs_readmes_two_commands_first():
    """.ci/run runs README's set-up command and then its test command, each as README writes
    it, before any step of its own (the Ray extra, ruff, the render gate), so that CI sees
    what a newcomer who follows README sees."""
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert SETUP in ci, ".ci/run must run README's set-up command, exactly"
    assert TESTS in ci, ".ci/run must run README's test command, exactly"
    setup, tests = ci.index(SETUP), ci.index(TESTS)
    assert setup < tests
    earlier = [line for line in ci[:tests] if "pip install" in line]
    assert earlier == [SETUP], f"installs before README's test command: {earlier}"


# "SPEC §n", "SPEC §3-§5", "SPEC §1–§5, §8", "SPEC §8, §10": every number after SPEC counts.
SPEC_CITATION = re.compile(r"SPEC (§\d+(?:\.\d+)?(?:\s*(?:[-–,]|and)\s*§\d+(?:\.\d+)?)*)")
SOURCES = ("bloom_passage", "shaders", "web", "tests", "tools", "docs", ".ci")


def _cited_sections() -> dict[str, set[str]]:
    cited: dict[str, set[str]] = {}
    paths = [README_PATH] + [p for folder in SOURCES for p in (ROOT / folder).rglob("*") if p.is_file()]
    for path in paths:
        if path == Path(__file__).resolve() or path.suffix in (".png", ".gif", ".npy", ".pyc"):
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        for match in SPEC_CITATION.finditer(text):
            for number in re.findall(r"§(\d+(?:\.\d+)?)", match.group(1)):
                cited.setdefault(number, set()).add(str(path.relative_to(ROOT)))
    return cited


def _design_sections() -> set[str]:
    return set(re.findall(r"^#{2,4} (\d+(?:\.\d+)?)\. ", DESIGN_PATH.read_text(encoding="utf-8"), re.M))


def test_design_has_the_specifications_sections():
    assert _design_sections() >= {str(n) for n in range(13)}, sorted(_design_sections())


def test_every_spec_citation_resolves_in_design():
    cited = _cited_sections()
    assert len(cited) >= 10, cited  # the code cites it throughout
    missing = {n: sorted(where) for n, where in cited.items() if n not in _design_sections()}
    assert not missing, f"cited as SPEC §n but not a section of docs/design.md: {missing}"


def _slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _anchors(text: str) -> set[str]:
    seen: dict[str, int] = {}
    anchors = set()
    for heading in re.findall(r"^#{1,6} (.+)$", re.sub(r"```.*?```", "", text, flags=re.S), re.M):
        slug = _slug(heading)
        anchors.add(slug if slug not in seen else f"{slug}-{seen[slug]}")
        seen[slug] = seen.get(slug, 0) + 1
    return anchors


def _links(text: str) -> list[str]:
    prose = re.sub(r"```.*?```", "", text, flags=re.S)
    return re.findall(r"\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)", prose)


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_and_image_exists(document):
    text = TEXTS[document]
    broken = []
    for link in _links(text):
        if re.match(r"[a-z]+:", link):  # http:, https:, mailto:
            continue
        target, _, anchor = link.partition("#")
        path = (document.parent / target).resolve() if target else document
        if not path.exists():
            broken.append(link)
        elif anchor and path.suffix == ".md" and anchor not in _anchors(path.read_text(encoding="utf-8")):
            broken.append(link)
    assert not broken, f"{document.name}: {broken}"


def _row(label: str) -> str:
    """The first cell after `label` in the one table row of README or docs/ that starts so."""
    hits = [
        m.group(1).strip()
        for text in TEXTS.values()
        for m in re.finditer(rf"^\| {re.escape(label)} \| ([^|]+) \|", text, re.M)
    ]
    assert len(hits) == 1, f"{len(hits)} rows {label!r} in README.md and docs/*.md"
    return hits[0]


@pytest.mark.slow  # 22.3 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_flicker_rows_are_what_their_commands_print(gl_context):
    """bloom-passage flicker --pipeline raw --no-prefilter (160x90, speed 0.82, dt 1/60, 24
    frames, z 6: the article's drawing), and the same with the default pipeline
    (docs/diagnostics.md)."""
    from bloom_passage.diagnostics import flicker
    from bloom_passage.state import FrameState

    state = FrameState(width=160, height=90, z=6.0, speed=0.82)
    for label, kwargs in (
        ("raw, no prefilter (speed 0.82, dt 1/60)", {"defines": {"BP_PREFILTER": 0}}),
        ("default pipeline (temporal)", {"pipeline": "temporal", "warmup": 16}),
    ):
        run = flicker.measure(state, 24, 60.0, **kwargs)
        assert _row(label) == f"{run.result.pop_pct:.2f}%, d2/d1 {run.result.ratio:.2f}", label


@pytest.mark.slow  # 5.1 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_budget_rows_are_what_their_commands_print(gl_context):
    """bloom-passage budget --width 640 --height 360 --z 6 (and the same at 160x90, 320x180
    for the mean iterations; docs/diagnostics.md)."""
    from bloom_passage.diagnostics import budget
    from bloom_passage.state import FrameState

    big = budget.measure(FrameState(width=640, height=360, z=6.0)).figures
    assert _row("exhausted, 640×360, z 6").startswith(f"{big.exhausted_pct:.4f}% ({big.exhausted_pixels} px")
    dark, bright = big.dark_bright.dark, big.dark_bright.bright
    assert _row("dark vs bright quarter, 640×360, z 6: T, material samples") == (
        f"{dark.transmittance:.3f} vs {bright.transmittance:.3f}, "
        f"{dark.material_samples:.1f} vs {bright.material_samples:.1f}"
    )
    means = [
        budget.measure(FrameState(width=w, height=h, z=6.0)).figures.mean_iterations for w, h in ((160, 90), (320, 180))
    ] + [big.mean_iterations]
    assert _row("mean iterations, 160×90 / 320×180 / 640×360") == " / ".join(f"{m:.1f}" for m in means)


def test_readmes_python_runs(gl_context):
    """README's Python example, at 64x36 and two frames of flight so that it stays cheap."""
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    code = re.sub(r"width=\d+, height=\d+", "width=64, height=36", code)
    code = re.sub(r"range\(\d+\)", "range(2)", code)
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)
    assert scope["image"].shape == (36, 64, 3) and scope["image"].std() > 0
    assert scope["fields"]


# A repository path written in backticks, e.g. `shaders/march.glsl` or `tests/golden/*.png`.
REPO_PATH = re.compile(r"`((?:shaders|web|bloom_passage|tools|tests|docs|\.ci)/[\w.*/-]*)`")


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_path_named_exists(document):
    """The file tables and prose name real files: a file that moves takes its documents along."""
    named = set(REPO_PATH.findall(TEXTS[document]))
    missing = sorted(p for p in named if not (any(ROOT.glob(p)) if "*" in p else (ROOT / p).exists()))
    assert not missing, f"{document.name} names {missing}"
