import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = ROOT / "test-artifacts"


@pytest.fixture(scope="session")
def gl_context():
    """The shared EGL context; every GL test goes through bloom_passage.gl.get_context."""
    from bloom_passage.gl import get_context

    return get_context()


@pytest.fixture
def artifact_dir(request) -> Path:
    """Where an image test writes its image, reference and difference when it fails."""
    path = ARTIFACTS / request.node.name.replace("/", "_").replace("[", "_").replace("]", "")
    path.mkdir(parents=True, exist_ok=True)
    return path


def pytest_report_header(config):
    try:
        from bloom_passage.gl import renderer_string

        return f"GL: {renderer_string()}"
    except Exception as exc:  # the header must never break collection
        return f"GL: unavailable ({exc})"


def pytest_sessionstart(session):
    """In CI nothing may be skipped for a missing tool: .ci/run installs them all."""
    if os.environ.get("CI", "").lower() not in ("1", "true", "yes"):
        return
    import shutil

    missing = [tool for tool in ("node", "glslangValidator") if shutil.which(tool) is None]
    if not Path("/usr/bin/chromium").exists():
        missing.append("/usr/bin/chromium")
    if missing:
        pytest.exit(f"CI=true but {', '.join(missing)} missing: .ci/run must install them", returncode=3)
