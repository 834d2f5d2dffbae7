"""The array cache (bloom_passage/cache.py): a damaged or foreign entry is
rendered again and replaced with one line saying so, writers never share a temporary file,
and an unusable location is found before any work and the run goes on without the cache.

Tiny arrays and a fake film renderer (sequence.render_film and Renderer patched), except
where the real command is checked. The tests run as root here, where chmod does not stop a
write: a read-only folder is simulated by making the cache's probe write fail (patched
tempfile.mkstemp), and a real read-only folder is tried only when not root."""

import json
import os
import threading

import numpy as np
import pytest

from bloom_passage import cache, sequence
from bloom_passage.cli import main
from bloom_passage.commands import temporal as temporal_command
from bloom_passage.diagnostics import temporal
from bloom_passage.state import FrameState

STATE = FrameState(width=6, height=4, z=6.0)
FRAMES = 3


@pytest.fixture(autouse=True)
def fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.ENV, str(tmp_path / "cache"))
    monkeypatch.setattr(cache, "_verdicts", {})
    return tmp_path / "cache"


def _film(state, frames):
    rng = np.random.default_rng(7)
    return rng.integers(0, 256, (frames, state.height, state.width, 3), dtype=np.uint8)


@pytest.fixture
def fake_film(monkeypatch):
    """sequence.render_film replaced by fixed random frames; counts the films rendered."""
    calls = []

    def film_frames(state, count, fps, film=None, **kwargs):
        calls.append(count)
        return iter(list(_film(state, count)))

    monkeypatch.setattr(sequence, "render_film", film_frames)
    monkeypatch.setattr("bloom_passage.renderer.Renderer", lambda **kwargs: None)
    return calls


def _cache_lines(err: str) -> list[str]:
    """The cache's own lines on stderr (the fake film still prints its progress line)."""
    return [line for line in err.splitlines() if line.startswith("bloom-passage: cache:")]


def _entries(root):
    return sorted(p for p in (root / "film").iterdir())


# ---------------------------------------------------------------------------- damaged entries
def _truncate(path):
    path.write_bytes(path.read_bytes()[:200])


def _empty(path):
    path.write_bytes(b"")


def _random_bytes(path):
    path.write_bytes(np.random.default_rng(1).integers(0, 256, path.stat().st_size, dtype=np.uint8).tobytes())


def _other_numbers(path):
    """The same length and the entry's own header (key, shape, dtype, checksum), other data."""
    data = bytearray(path.read_bytes())
    data[-40:] = bytes(255 - b for b in data[-40:])
    path.write_bytes(bytes(data))


def _other_numbers_plain_npy(path):
    """What the cache held before: a plain .npy of the right shape and dtype, other numbers."""
    with open(path, "wb") as out:
        np.save(out, np.zeros((FRAMES, STATE.height, STATE.width, 3), np.uint8))


def _nested_header(path):
    """A header line of 3000 nested brackets (json recursion), then the entry's data."""
    data = path.read_bytes()
    path.write_bytes(cache.MAGIC + b"[" * 3000 + b"]" * 3000 + b"\n" + data[data.index(b"\n", len(cache.MAGIC)) + 1 :])


def _huge_shape(path):
    """A header whose shape multiplies past 64 bits, the checksum of the real data kept."""
    data = path.read_bytes()
    end = data.index(b"\n", len(cache.MAGIC))
    header = json.loads(data[len(cache.MAGIC) : end])
    header["shape"] = [2**40, 2**40, 2**40]
    path.write_bytes(cache.MAGIC + json.dumps(header).encode() + b"\n" + data[end + 1 :])


DAMAGE = {
    "nested header": _nested_header,
    "huge shape": _huge_shape,
    "truncated to 200 bytes": _truncate,
    "empty": _empty,
    "random bytes": _random_bytes,
    "other numbers under its header": _other_numbers,
    "other numbers, plain npy": _other_numbers_plain_npy,
}


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_a_damaged_film_entry_is_rendered_again_and_replaced(fake_film, fresh_cache, capsys, damage):
    """Before cache.py: exit 2 "Failed to read all data" (truncated), EOFError (empty),
    pickled data (random bytes), and the wrong film returned (other numbers)."""
    expected = _film(STATE, FRAMES)
    assert np.array_equal(temporal.film_stack(STATE, FRAMES, 60.0), expected)
    assert fake_film == [FRAMES] and _cache_lines(capsys.readouterr().err) == []
    [entry] = _entries(fresh_cache)
    DAMAGE[damage](entry)
    film = temporal.film_stack(STATE, FRAMES, 60.0)
    assert np.array_equal(film, expected)
    assert fake_film == [FRAMES, FRAMES]  # rendered again
    err = _cache_lines(capsys.readouterr().err)
    assert len(err) == 1 and str(entry) in err[0] and "rendering it again" in err[0], err
    assert np.array_equal(temporal.film_stack(STATE, FRAMES, 60.0), expected)
    assert fake_film == [FRAMES, FRAMES] and capsys.readouterr().err == ""  # replaced: read, no line
    assert _entries(fresh_cache) == [entry]  # and no temporary file left


def test_an_entry_under_another_key_is_not_read(fresh_cache, capsys):
    first = np.arange(24, dtype=np.float64).reshape(2, 4, 3)
    cache.cached("still", "aaaa", lambda: first)
    (fresh_cache / "still" / f"bbbb{cache.SUFFIX}").write_bytes(
        (fresh_cache / "still" / f"aaaa{cache.SUFFIX}").read_bytes()
    )
    made = cache.cached("still", "bbbb", lambda: first + 1)
    assert np.array_equal(made, first + 1)
    err = capsys.readouterr().err
    assert "holds the entry 'aaaa'" in err and "rendering it again" in err


@pytest.mark.parametrize("expect", [dict(shape=(3, 4, 3)), dict(dtype=np.uint8)], ids=["shape", "dtype"])
def test_an_entry_of_another_shape_or_dtype_is_not_read(capsys, expect):
    stored = np.zeros((2, 4, 3), np.float64)
    cache.cached("still", "k", lambda: stored)
    made = cache.cached("still", "k", lambda: np.ones((3, 4, 3), np.uint8), **expect)
    assert made.dtype == np.uint8 and made.shape == (3, 4, 3)
    assert "rendering it again" in capsys.readouterr().err


def test_an_entry_round_trips_with_its_header(fresh_cache):
    array = np.linspace(0.0, 1.0, 60).reshape(5, 4, 3)
    calls = []
    for _ in range(2):
        got = cache.cached("still", "k", lambda: calls.append(1) or array, shape=array.shape, dtype=np.float64)
        assert np.array_equal(got, array) and got.dtype == np.float64
    assert calls == [1]
    got[0, 0, 0] = 5.0  # a writable array, as np.load gave
    data = (fresh_cache / "still" / f"k{cache.SUFFIX}").read_bytes()
    assert data.startswith(cache.MAGIC)
    header = json.loads(data[len(cache.MAGIC) : data.index(b"\n", len(cache.MAGIC))])
    assert header["key"] == "k" and header["shape"] == [5, 4, 3] and header["dtype"] == "float64"
    assert len(header["sha256"]) == 64


# ---------------------------------------------------------------------------- writers
def test_concurrent_writers_of_one_key_use_their_own_temporary_files(fresh_cache, monkeypatch):
    """Writer A is halfway through its file when writer B writes the whole entry: with one
    shared temporary name (the film's old .partial.npy) B renamed A's half-written file."""
    names = []
    real_mkstemp, real_write = cache.tempfile.mkstemp, cache._write

    def mkstemp(**kwargs):
        handle, name = real_mkstemp(**kwargs)
        names.append(name)
        return handle, name

    def write_then_interleave(handle, header, array):
        handle.write(header)
        if len(names) == 1:  # A, halfway: B writes in full
            cache.write(cache.entry_path("film", "k"), "k", array)
        handle.write(array.data)

    monkeypatch.setattr(cache.tempfile, "mkstemp", mkstemp)
    monkeypatch.setattr(cache, "_write", write_then_interleave)
    array = np.arange(4 * 6 * 3, dtype=np.uint8).reshape(4, 6, 3)
    cache.write(cache.entry_path("film", "k"), "k", array)
    monkeypatch.setattr(cache, "_write", real_write)
    assert len(names) == 2 and names[0] != names[1]
    assert all(os.path.dirname(n) == str(fresh_cache / "film") for n in names)
    got, why = cache.read(cache.entry_path("film", "k"), "k", array.shape, np.uint8)
    assert why == "" and np.array_equal(got, array)
    assert _entries(fresh_cache) == [cache.entry_path("film", "k")]


def test_films_written_at_once_by_threads_are_whole(fresh_cache, monkeypatch):
    """Four films of one key finish at the same moment (a barrier) and are written at once:
    every call returns, the entry verifies, no temporary file is left."""
    big = FrameState(width=480, height=270, z=6.0)  # 1.2 MB a frame, written at once
    barrier = threading.Barrier(4)

    def film_frames(state, count, fps, film=None, **kwargs):
        frames = list(_film(state, count))
        barrier.wait(timeout=30)
        return iter(frames)

    monkeypatch.setattr(sequence, "render_film", film_frames)
    monkeypatch.setattr("bloom_passage.renderer.Renderer", lambda **kwargs: None)
    # The key names the offsets, which the probe evaluates; GL is the main thread's alone.
    monkeypatch.setattr(sequence, "film_offsets", lambda instants: np.zeros((instants, 2)))
    errors = []

    def run():
        try:
            temporal.film_stack(big, 4, 60.0)
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    threads = [threading.Thread(target=run) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert errors == []
    [entry] = _entries(fresh_cache)
    key = entry.name[: -len(cache.SUFFIX)]
    got, why = cache.read(entry, key, (4, big.height, big.width, 3), np.uint8)
    assert why == "" and np.array_equal(got, _film(big, 4))


# ---------------------------------------------------------------------------- the location
def _file_as_cache(tmp_path):
    path = tmp_path / "a-file"
    path.write_text("not a folder\n")
    return path


@pytest.mark.parametrize("where", ["the path is a file", "a folder under a file"])
def test_an_unusable_location_runs_without_the_cache_with_one_warning(fake_film, tmp_path, monkeypatch, capsys, where):
    """Before cache.py the film was rendered, then mkdir raised and the film was lost."""
    path = _file_as_cache(tmp_path)
    monkeypatch.setenv(cache.ENV, str(path if where == "the path is a file" else path / "sub"))
    for _ in range(2):
        assert np.array_equal(temporal.film_stack(STATE, FRAMES, 60.0), _film(STATE, FRAMES))
    assert fake_film == [FRAMES, FRAMES]  # no cache: rendered each time
    err = _cache_lines(capsys.readouterr().err)
    assert len(err) == 1 and "running without the cache" in err[0] and str(path) in err[0], err
    assert path.read_text() == "not a folder\n"


def _refuse_writes_in(folder, monkeypatch):
    """Read-only, simulated: a temporary file in `folder` cannot be made, as for a non-root
    user in a read-only folder (root writes through chmod)."""
    real = cache.tempfile.mkstemp

    def refuse(**kwargs):
        if os.path.realpath(kwargs.get("dir", "")).startswith(os.path.realpath(folder)):
            raise PermissionError(13, "Permission denied")
        return real(**kwargs)

    monkeypatch.setattr(cache.tempfile, "mkstemp", refuse)


def test_a_folder_we_cannot_write_in_serves_its_entries_and_stores_nothing(fake_film, fresh_cache, monkeypatch, capsys):
    """Before: a read-only cache holding valid entries was not read at all (everything rendered
    again, "running without the cache"). Now its entries are served, a film it lacks is
    rendered and not stored, and one line says so."""
    assert np.array_equal(temporal.film_stack(STATE, FRAMES, 60.0), _film(STATE, FRAMES))
    [entry] = _entries(fresh_cache)
    capsys.readouterr()
    monkeypatch.setattr(cache, "_verdicts", {})  # as a new process would find it
    _refuse_writes_in(fresh_cache, monkeypatch)
    assert np.array_equal(temporal.film_stack(STATE, FRAMES, 60.0), _film(STATE, FRAMES))
    assert fake_film == [FRAMES]  # served from the entry, not rendered again
    other = FrameState(width=6, height=4, z=7.0)
    for _ in range(2):  # not stored: rendered each time, the warning said once
        assert np.array_equal(temporal.film_stack(other, FRAMES, 60.0), _film(other, FRAMES))
    assert fake_film == [FRAMES, FRAMES, FRAMES]
    assert _entries(fresh_cache) == [entry]
    err = _cache_lines(capsys.readouterr().err)
    assert len(err) == 1, err
    assert "cannot be written in (Permission denied); its entries are read, new ones are not stored" in err[0]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes in a read-only folder; the test above simulates it")
def test_a_read_only_folder_is_read(fresh_cache, capsys):
    array = np.arange(12, dtype=np.uint8).reshape(3, 4)
    cache.cached("still", "k", lambda: array)
    cache._verdicts.clear()
    fresh_cache.chmod(0o555)
    (fresh_cache / "still").chmod(0o555)
    try:
        got = cache.cached("still", "k", lambda: pytest.fail("rendered again"), shape=(3, 4), dtype=np.uint8)
        assert np.array_equal(got, array)
        assert "its entries are read, new ones are not stored" in capsys.readouterr().err
    finally:
        (fresh_cache / "still").chmod(0o755)
        fresh_cache.chmod(0o755)


def test_the_temporal_command_checks_the_location_before_any_work(tmp_path, monkeypatch, capsys):
    """The warning comes before the first render, and the run is told not to use the cache."""
    monkeypatch.setenv(cache.ENV, str(_file_as_cache(tmp_path)))
    seen = {}

    def run_methods(*args, **kwargs):
        seen["err"] = capsys.readouterr().err
        seen["cache"] = kwargs["cache"]
        raise KeyboardInterrupt

    monkeypatch.setattr(temporal_command, "run_methods", run_methods)  # where the command looks it up
    assert main(["temporal", "--width", "16", "--height", "9", "--frames", "3"]) == 130
    assert "running without the cache" in seen["err"] and seen["cache"] is False
