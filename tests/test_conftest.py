"""The test harness itself: image artefacts are kept for failing tests only (docs/testing.md#golden-images)."""

from pathlib import Path

CONFTEST = Path(__file__).with_name("conftest.py")

IMAGE_TESTS = """
def test_passes(artifact_dir):
    (artifact_dir / "rendered.png").write_bytes(b"png")

def test_fails(artifact_dir):
    (artifact_dir / "rendered.png").write_bytes(b"png")
    assert False, "a failing image test"
"""


def test_only_failing_tests_leave_artifacts(pytester):
    pytester.makeconftest(CONFTEST.read_text())
    pytester.makepyfile(test_images=IMAGE_TESTS)
    result = pytester.runpytest_inprocess("-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, failed=1)
    artifacts = pytester.path / "test-artifacts"
    assert sorted(p.name for p in artifacts.iterdir()) == ["test_fails"]
    assert (artifacts / "test_fails" / "rendered.png").read_bytes() == b"png"


def test_a_green_run_leaves_no_artifact_folder(pytester):
    pytester.makeconftest(CONFTEST.read_text())
    pytester.makepyfile(test_images=IMAGE_TESTS.split("def test_fails")[0])
    stale = pytester.path / "test-artifacts" / "test_passes"
    stale.mkdir(parents=True)
    (stale / "old.png").write_bytes(b"from an earlier failing run")
    pytester.runpytest_inprocess("-p", "no:cacheprovider").assert_outcomes(passed=1)
    assert not (pytester.path / "test-artifacts").exists()
