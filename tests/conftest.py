import importlib.util
import os
import shutil
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

pytest_plugins = ("pytester",)  # tests/test_conftest.py runs this file on small test files

ARTIFACTS_FOLDER = "test-artifacts"


@pytest.fixture(scope="session")
def gl_context():
    """The shared EGL context; every GL test goes through bloom_passage.gl.get_context."""
    from bloom_passage.gl import get_context

    return get_context()


@pytest.fixture
def cli_in_process(monkeypatch, capsys):
    """`bloom-passage ARGV` through cli.main in this process, as a CompletedProcess: a refusal
    costs microseconds here against 0.3 s of imports in a subprocess. Warnings are written to
    stderr as Python prints them. Each module also runs the real entry point in a subprocess."""
    from bloom_passage import cli

    def run(*argv, cwd=None, env=None):
        if cwd is not None:
            monkeypatch.chdir(cwd)
        for key, value in (env or {}).items():
            monkeypatch.setenv(key, value)
        capsys.readouterr()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                code = cli.main([str(arg) for arg in argv])
            except SystemExit as exc:  # argparse's refusals
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        out, err = capsys.readouterr()
        err += "".join(f"{w.filename}:{w.lineno}: {w.category.__name__}: {w.message}\n" for w in caught)
        return subprocess.CompletedProcess(list(argv), code, out, err)

    return run


@pytest.fixture(scope="session")
def sector_plane_points():
    """sector_plane_points(probe, rings, eps): the points either side of the sector planes,
    which the continuity and second-pass tests probe (test_core_continuity.py,
    test_core_second_pass.py)."""
    return _sector_plane_points


def _sector_plane_points(probe, rings, eps):
    """Points `eps` either side of each sector plane of `rings` (radii 0.3..2.4 m along the
    plane, heights -1.3..1.3 m about the ring): the two sides, in matching order."""
    info = probe.rings(rings)
    sector_angle = probe.constants()["sector_angle"]
    side_a, side_b = [], []
    radii, heights = np.meshgrid(np.linspace(0.3, 2.4, 110), np.linspace(-1.3, 1.3, 70))
    for index in range(len(rings)):
        centre, ring_z = info["center"][index], info["z"][index]
        for sector in range(6):
            angle = info["rotation"][index] + (sector + 0.5) * sector_angle
            along = np.array([np.cos(angle), np.sin(angle)])
            normal = np.array([-along[1], along[0], 0.0])
            base = np.stack(
                [centre[0] + radii * along[0], centre[1] + radii * along[1], ring_z + heights], axis=-1
            ).reshape(-1, 3)
            side_a.append(base + eps * normal)
            side_b.append(base - eps * normal)
    return np.concatenate(side_a), np.concatenate(side_b)


@pytest.fixture(scope="module")
def server():
    """The page's server for a module of browser tests (tests/chromium.py serve)."""
    from chromium import close_server, serve

    server = serve()
    yield server
    close_server(server)


@pytest.fixture(scope="module")
def browser():
    """Debian's chromium for a module of browser tests; skips where Playwright is missing."""
    sync_api = pytest.importorskip("playwright.sync_api")
    from chromium import launch

    with sync_api.sync_playwright() as playwright:
        browser = launch(playwright)
        yield browser
        browser.close()


@pytest.fixture
def open_page(browser):
    """open_page(url, **options): a PageUnderTest (tests/chromium.py), closed after the test."""
    from chromium import PageUnderTest

    pages = []

    def open_(url, **kwargs):
        page = PageUnderTest(browser, url, **kwargs)
        pages.append(page)
        return page

    yield open_
    for page in pages:
        page.close()


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    """Keep each phase's report on the test item, so artifact_dir knows whether it failed."""
    report = yield
    item.stash.setdefault(_REPORTS, {})[report.when] = report
    return report


_REPORTS = pytest.StashKey[dict]()


@pytest.fixture
def artifact_dir(request) -> Path:
    """Where an image test writes its image, reference and difference. Only a failing test
    keeps them: after a pass the folder goes (and test-artifacts/ with it when empty), so
    a green run leaves nothing behind and a red one leaves exactly what failed."""
    root = request.config.rootpath / ARTIFACTS_FOLDER
    path = root / request.node.name.replace("/", "_").replace("[", "_").replace("]", "")
    shutil.rmtree(path, ignore_errors=True)  # nothing stale from an earlier run
    path.mkdir(parents=True)
    yield path
    reports = request.node.stash.get(_REPORTS, {})
    if all(report.passed for report in reports.values()) and "call" in reports:
        shutil.rmtree(path, ignore_errors=True)
        try:
            root.rmdir()
        except OSError:
            pass  # other tests' artefacts are still there


def pytest_report_header(config):
    try:
        from bloom_passage.gl import renderer_string

        return f"GL: {renderer_string()}"
    except Exception as exc:  # noqa: BLE001 - the header must never break collection
        return f"GL: unavailable ({exc})"


RAY_EXTRA_ENV = "BLOOM_PASSAGE_TESTS_NEED_RAY"


def ray_installed() -> bool:
    return importlib.util.find_spec("ray") is not None


def pytest_sessionstart(session):
    """In CI nothing may be skipped for a missing system tool: .ci/run installs them all.
    Ray is an optional extra: README's install leaves it out and its tests skip; .ci/run's
    Ray step installs it and sets BLOOM_PASSAGE_TESTS_NEED_RAY=1, where a missing Ray stops
    the run instead."""
    missing = []
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        missing = [tool for tool in ("node", "glslangValidator") if shutil.which(tool) is None]
        if not Path("/usr/bin/chromium").exists():
            missing.append("/usr/bin/chromium")
    if os.environ.get(RAY_EXTRA_ENV) == "1" and not ray_installed():
        missing.append("ray (pip install -e '.[ray]')")
    if missing:
        pytest.exit(f"{', '.join(missing)} missing: .ci/run must install them", returncode=3)


def pytest_collection_modifyitems(config, items):
    """Every browser test is also slow (Chromium starts, compiles and draws: seconds to minutes
    a test on 2 cores), so the fast tier `-m "not slow"` leaves them out (docs/testing.md).
    A `ray` test skips, naming the extra, where Ray is not installed (README's install)."""
    no_ray = (
        None
        if ray_installed()
        else pytest.mark.skip(reason="needs Ray, the optional extra: pip install -e '.[ray]' (docs/testing.md)")
    )
    for item in items:
        if item.get_closest_marker("browser") and not item.get_closest_marker("slow"):
            item.add_marker(pytest.mark.slow)
        if no_ray is not None and item.get_closest_marker("ray"):
            item.add_marker(no_ray)
