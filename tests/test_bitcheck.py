"""tools/bitcheck.py: its comparison is exact, and it refuses bad arguments before rendering."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

TOOL = Path(__file__).resolve().parent.parent / "tools" / "bitcheck.py"


def _tool():
    spec = importlib.util.spec_from_file_location("bitcheck", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_one_ulp_a_missing_array_or_another_dtype_differs():
    differing = _tool().differing
    frame = np.arange(12, dtype=np.float32).reshape(3, 4)
    moved = frame.copy()
    moved[1, 2] = np.nextafter(moved[1, 2], np.float32(np.inf))
    nan = np.array([np.nan, 1.0], np.float32)
    reference = {"a": frame, "b": np.zeros(3, np.uint8), "n": nan}
    assert differing(reference, {"a": frame.copy(), "b": np.zeros(3, np.uint8), "n": nan.copy()}) == []
    assert differing(reference, {"a": moved, "b": np.zeros(3, np.uint8), "n": nan}) == ["a"]
    assert differing(reference, {"a": frame, "b": np.zeros(3, np.int64), "n": nan}) == ["b"]
    assert differing(reference, {"a": frame, "n": nan, "c": frame}) == ["b", "c"]


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--size", "64"], "--size must be WxH with each side 1..1024, got '64'"),
        (["--size", "0x9"], "--size must be WxH"),
        (["--reference", "/nonexistent"], "/nonexistent: no manifest.json there"),
    ],
)
def test_bad_arguments_are_refused_in_one_line(args, needle):
    result = subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], result.stderr
