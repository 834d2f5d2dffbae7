"""Every command's outputs: no two of one command are one file (refused before any work, in
one line naming both options, exit 2), and each is written through, never replaced
(bloom_passage/images.py writing): a regular file or a new name atomically, a symlink's
target atomically with the link left a link, a FIFO or a character device written into,
any other special file refused, `-` standard output for --json.

Every special file here is made by the test in its own tmp_path (os.mkfifo, a symlink, an
AF_UNIX socket, and as root os.mknod copies of the null and full devices); no test opens a
system device node."""

from __future__ import annotations

import argparse
import errno
import itertools
import json
import os
import socket
import stat

import numpy as np
import pytest
from PIL import Image

from bloom_passage import cli
from bloom_passage.cliutil.outputs import OUTPUT_TYPES, json_path, png_path
from bloom_passage.diagnostics.common import write_json
from bloom_passage.images import NotAnOutput, save_png, writing

IMAGE = np.arange(4 * 6 * 3, dtype=np.uint8).reshape(4, 6, 3)
NULL, FULL = os.makedev(1, 3), os.makedev(1, 7)  # the numbers of the null and full devices
as_root = pytest.mark.skipif(
    os.geteuid() != 0, reason="os.mknod makes device nodes only as root; FIFOs and links are tested without it"
)


def _leftovers(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".part"))


def _device(path, number):
    try:
        os.mknod(path, 0o666 | stat.S_IFCHR, number)
    except PermissionError:
        pytest.skip("this container refuses mknod (no CAP_MKNOD)")
    return path


# ------------------------------------------------------------------ no two outputs one file


def _output_options() -> dict[str, list[str]]:
    """Each subcommand's output options, read from the parser (their types)."""
    parser = cli.build_parser()
    [subparsers] = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return {
        name: [a.option_strings[0] for a in sub._actions if a.type in OUTPUT_TYPES and a.option_strings]
        for name, sub in subparsers.choices.items()
    }


PAIRS = [
    (command, first, second)
    for command, options in _output_options().items()
    for first, second in itertools.combinations(options, 2)
]


def test_the_commands_with_several_outputs_are_the_ones_expected():
    """What the pairs below cover (a new output option joins them by its type alone)."""
    several = {command for command, _, _ in PAIRS}
    assert several == {"budget", "check", "flicker", "temporal"}, several
    assert len(PAIRS) == 6, PAIRS  # budget 1, check 1, flicker 1, temporal 3


def _same_file(tmp_path, how: str) -> tuple[str, str]:
    """Two names of one file in tmp_path (the working folder), `how` they name it."""
    if how == "same name":
        return "same.png", "same.png"
    if how == "./x and x":
        return "./same.png", "same.png"
    (tmp_path / "same.png").write_bytes(b"kept")
    if how == "a symlink to the other":
        (tmp_path / "link.png").symlink_to("same.png")
        return "link.png", "same.png"
    os.link(tmp_path / "same.png", tmp_path / "hard.png")
    return "hard.png", "same.png"


@pytest.mark.parametrize("how", ["same name", "./x and x", "a symlink to the other", "a hard link"])
@pytest.mark.parametrize("command,first,second", PAIRS, ids=[f"{c} {a} {b}" for c, a, b in PAIRS])
def test_two_outputs_on_one_file_are_refused_first(tmp_path, monkeypatch, capsys, command, first, second, how):
    """Before: `budget --json same.png --map same.png` exited 0 with JSON text in same.png."""
    monkeypatch.chdir(tmp_path)
    a, b = _same_file(tmp_path, how)
    before = sorted(os.listdir(tmp_path))
    with pytest.raises(SystemExit) as exit_:
        cli.build_parser().parse_args([command, first, a, second, b])  # the parser refuses: no command runs
    assert exit_.value.code == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"bloom-passage {command}: error: {first} {a} and {second} {b} name "), lines[0]
    assert "give each output its own file" in lines[0]
    assert sorted(os.listdir(tmp_path)) == before


def test_distinct_outputs_pass_and_stdout_json_with_a_map(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    args = cli.build_parser().parse_args(["budget", "--json", "-", "--map", "map.png"])
    assert args.json == "-" and args.map == "map.png" and args.output_on_stdout == "--json"
    args = cli.build_parser().parse_args(["temporal", "--json", "a.json", "--chart", "b.png", "--strip", "c.png"])
    assert not hasattr(args, "output_on_stdout")


def test_sweep_refuses_a_folder_whose_files_are_linked_together(tmp_path, capsys):
    """sweep writes sweep.csv, .json, .png and -views.png into --out-dir: a link between two
    of them would make one overwrite the other."""
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "sweep.png").symlink_to("sweep.json")
    with pytest.raises(SystemExit) as exit_:
        cli.build_parser().parse_args(["sweep", "--out-dir", str(folder), "--quick"])
    assert exit_.value.code == 2
    [line] = capsys.readouterr().err.splitlines()
    assert f"{folder}/sweep.json and {folder}/sweep.png name {folder}/sweep.json" in line, line
    (folder / "sweep.png").unlink()
    assert cli.build_parser().parse_args(["sweep", "--out-dir", str(folder), "--quick"]).out_dir == str(folder)


# ------------------------------------------------------------------ written through


def test_a_new_name_and_a_regular_file_are_written_atomically(tmp_path):
    path = tmp_path / "sub" / "a.png"
    save_png(IMAGE, path)  # the folder is made
    assert np.array_equal(np.asarray(Image.open(path)), IMAGE)
    path.write_bytes(b"old")
    path.chmod(0o600)
    with pytest.raises(RuntimeError), writing(path) as handle:
        handle.write(b"half")
        raise RuntimeError("a failure midway")
    assert path.read_bytes() == b"old" and _leftovers(path.parent) == []
    save_png(IMAGE, path)
    assert np.array_equal(np.asarray(Image.open(path)), IMAGE)
    assert stat.S_IMODE(path.stat().st_mode) == 0o600  # the file it replaced kept its permissions
    assert _leftovers(path.parent) == []


def test_a_symlink_stays_a_link_and_its_target_is_written(tmp_path):
    """Before: the link was replaced by a regular file and its target left untouched."""
    (tmp_path / "real").mkdir()
    target = tmp_path / "real" / "figures.json"
    target.write_text("old\n")
    link = tmp_path / "figures.json"
    link.symlink_to(target)
    write_json(link, {"a": 1})
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert json.loads(target.read_text()) == {"a": 1}
    assert _leftovers(tmp_path) == [] and _leftovers(target.parent) == []
    dangling = tmp_path / "new.png"
    dangling.symlink_to(tmp_path / "real" / "made.png")
    save_png(IMAGE, dangling)
    assert dangling.is_symlink() and np.array_equal(np.asarray(Image.open(tmp_path / "real" / "made.png")), IMAGE)


def test_a_fifo_is_written_into_and_stays_a_fifo(tmp_path):
    """Before: the FIFO was replaced by a regular file and its reader got nothing."""
    fifo = tmp_path / "figures.json"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # a reader, so the write does not wait
    try:
        write_json(fifo, {"a": 1})
        data = os.read(reader, 65536)
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert json.loads(data) == {"a": 1}
    assert _leftovers(tmp_path) == []


@as_root
def test_a_character_device_is_written_into_and_stays_a_device(tmp_path):
    """Before: a copy of the full device (`--json` naming it) exited 0 and became a 971-byte
    regular file. Now the null device's copy takes the bytes, the full one's refuses them
    with the error naming the file, and both stay devices."""
    null = _device(tmp_path / "null.json", NULL)
    write_json(null, {"a": 1})
    save_png(IMAGE, null)
    full = _device(tmp_path / "full.json", FULL)
    with pytest.raises(OSError) as error:
        write_json(full, {"a": 1})
    assert error.value.errno == errno.ENOSPC and error.value.filename == str(full)
    for node in (null, full):
        assert stat.S_ISCHR(os.lstat(node).st_mode)
    assert _leftovers(tmp_path) == []


def test_other_special_files_are_refused(tmp_path):
    sock_path = tmp_path / "s.png"
    listener = socket.socket(socket.AF_UNIX)
    try:
        listener.bind(str(sock_path))
        with pytest.raises(argparse.ArgumentTypeError, match=r"s.png is a socket: an output is a file, a FIFO"):
            png_path(str(sock_path))
        with pytest.raises(NotAnOutput):
            save_png(IMAGE, sock_path)
    finally:
        listener.close()
    if os.geteuid() == 0:  # a block device node, made here (never opened)
        try:
            os.mknod(tmp_path / "b.json", 0o600 | stat.S_IFBLK, os.makedev(7, 0))
        except PermissionError:
            return
        with pytest.raises(argparse.ArgumentTypeError, match="is a block device"):
            json_path(str(tmp_path / "b.json"))


def test_json_dash_is_stdout_alone(tmp_path, monkeypatch, capsys, gl_context):
    """`--json -`: the JSON is all of stdout (the summary goes to stderr); before, a file
    named `-` was written."""
    monkeypatch.chdir(tmp_path)
    assert cli.main(["budget", "--width", "16", "--height", "9", "--json", "-"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["results"]["pixels"] == 16 * 9
    assert err.startswith("budget: exhausted") and "wrote <stdout>" in err
    assert os.listdir(tmp_path) == []


def test_a_command_writes_its_outputs_through(tmp_path, monkeypatch, capsys, gl_context):
    """The same rules from the command line: budget's --json through a link, its --map into a FIFO."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "target.json").write_text("old\n")
    (tmp_path / "link.json").symlink_to("target.json")
    os.mkfifo(tmp_path / "map.png")
    reader = os.open(tmp_path / "map.png", os.O_RDONLY | os.O_NONBLOCK)
    try:
        assert cli.main(["budget", "--width", "16", "--height", "9", "--json", "link.json", "--map", "map.png"]) == 0
        data = os.read(reader, 1 << 16)
    finally:
        os.close(reader)
    assert (tmp_path / "link.json").is_symlink() and json.loads((tmp_path / "target.json").read_text())["results"][
        "pixels"
    ] == 144
    assert stat.S_ISFIFO(os.lstat(tmp_path / "map.png").st_mode) and data.startswith(b"\x89PNG")


VIDEO = ["video", "--width", "16", "--height", "8", "--frames", "2", "--pipeline", "raw"]


def test_video_writes_a_symlinks_target_and_refuses_an_mp4_into_a_fifo(tmp_path, capsys, gl_context):
    target = tmp_path / "target.gif"
    target.write_bytes(b"old")
    link = tmp_path / "link.gif"
    link.symlink_to(target)
    assert cli.main([*VIDEO, "--out", str(link)]) == 0
    assert link.is_symlink() and target.read_bytes().startswith(b"GIF89a")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.gif", "target.gif"]  # no temporary left
    os.mkfifo(tmp_path / "f.mp4")
    assert cli.main([*VIDEO, "--out", str(tmp_path / "f.mp4")]) == 2
    assert "is a FIFO: an .mp4 cannot stream" in capsys.readouterr().err
    assert stat.S_ISFIFO(os.lstat(tmp_path / "f.mp4").st_mode)


@as_root
def test_video_writes_into_a_character_device(tmp_path, gl_context):
    null = _device(tmp_path / "null.webm", NULL)
    assert cli.main([*VIDEO, "--out", str(null)]) == 0
    assert stat.S_ISCHR(os.lstat(null).st_mode) and os.listdir(tmp_path) == ["null.webm"]
