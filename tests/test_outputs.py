"""Writing output files: never replace a device, FIFO or link, never an input, nothing left behind."""

from __future__ import annotations

import json
import os
import signal
import stat
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import gridnav
from conftest import run_cli
from gridnav.io.atomic import Output, OutputError, atomic_write_text, clean_stale_temporaries
from gridnav.io.movingai import parse_movingai_map

MAP = "type octile\nheight 6\nwidth 8\nmap\n........\n..@@@...\n....@...\n....@...\n........\n........\n"
PLAN = ["--start", "0,0", "--goal", "5,7"]


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    (tmp_path / "m.map").write_text(MAP)
    return tmp_path


def plan(folder: Path, capsys, *extra):
    return run_cli(["plan", folder / "m.map", *PLAN, *extra], capsys)


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_dev_null_stays_a_device(folder, capsys):
    before = os.stat("/dev/null")
    code, out, err = plan(folder, capsys, "--out", "/dev/null")
    assert (code, err) == (0, "") and "FOUND" in out
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev and after.st_ino == before.st_ino


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full here")
def test_a_full_device_is_one_line_and_exit_2(folder, capsys):
    code, out, err = plan(folder, capsys, "--out", "/dev/full")
    assert code == 2 and err.count("\n") == 1 and "No space left on device" in err and "Traceback" not in err
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_a_symlink_is_written_through_and_stays_a_link(folder, capsys):
    (folder / "real.json").write_text("old\n")
    os.symlink("real.json", folder / "link.json")
    code, _, _ = plan(folder, capsys, "--out", folder / "link.json")
    assert code == 0
    assert os.path.islink(folder / "link.json") and os.readlink(folder / "link.json") == "real.json"
    assert json.loads((folder / "real.json").read_text())["status"] == "FOUND"
    os.symlink("missing.json", folder / "dangling.json")  # a dangling link: its target is created
    assert plan(folder, capsys, "--out", folder / "dangling.json")[0] == 0
    assert os.path.islink(folder / "dangling.json") and (folder / "missing.json").is_file()
    assert leftovers(folder) == []


def test_an_existing_file_keeps_its_mode(folder, capsys):
    secret = folder / "secret.json"
    secret.write_text("old\n")
    secret.chmod(0o600)
    assert plan(folder, capsys, "--out", secret)[0] == 0
    assert stat.S_IMODE(secret.stat().st_mode) == 0o600
    assert json.loads(secret.read_text())["status"] == "FOUND"
    fresh = folder / "fresh.json"
    assert plan(folder, capsys, "--out", fresh)[0] == 0
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(fresh.stat().st_mode) == 0o666 & ~umask


def test_an_output_that_is_an_input_is_refused_before_planning(folder, capsys):
    original = (folder / "m.map").read_bytes()
    for target in (folder / "m.map", "m.map"):
        cwd = os.getcwd()
        os.chdir(folder)
        try:
            code, out, err = plan(folder, capsys, "--out", target)
        finally:
            os.chdir(cwd)
        assert code == 2 and out == "" and "is the input" in err
    os.link(folder / "m.map", folder / "hard.map")
    os.symlink("m.map", folder / "soft.map")
    for target in ("hard.map", "soft.map"):
        code, out, err = plan(folder, capsys, "--plot", folder / target)
        assert code == 2 and out == "" and "is the input" in err
    assert (folder / "m.map").read_bytes() == original and leftovers(folder) == []


def test_the_image_of_a_ros_map_is_an_input_too(tmp_path, capsys):
    from PIL import Image

    Image.fromarray(np.full((6, 8), 254, dtype=np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    original = (tmp_path / "m.pgm").read_bytes()
    code, out, err = run_cli(["plan", tmp_path / "m.yaml", *PLAN, "--plot", tmp_path / "m.pgm"], capsys)
    assert code == 2 and out == "" and "is the input" in err
    assert (tmp_path / "m.pgm").read_bytes() == original


def test_dash_is_standard_output(folder, capsys):
    code, out, err = plan(folder, capsys, "--out", "-")
    assert code == 0 and err == ""
    assert json.loads(out)["status"] == "FOUND"  # the file, not the summary
    code, _, err = plan(folder, capsys, "--out", "-", "--plot", "-")
    assert code == 2 and "name the same file" in err


def test_a_fifo_without_a_reader_is_refused_and_one_with_a_reader_is_written(folder, capsys):
    fifo = folder / "pipe.json"
    os.mkfifo(fifo)
    code, out, err = plan(folder, capsys, "--out", fifo)  # must not wait for a reader
    assert code == 2 and out == "" and "no process is reading" in err
    received = []

    def read():
        with open(fifo, "rb") as f:  # blocks until a writer opens it
            received.append(f.read())

    reader = threading.Thread(target=read)
    reader.start()
    for _ in range(1000):  # until the reader thread has reached its open()
        code, _, err = plan(folder, capsys, "--out", fifo)
        if code == 0:
            break
        assert "no process is reading" in err
    reader.join(timeout=60)
    assert json.loads(received[0])["status"] == "FOUND"
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_missing_or_unwritable_folder_fails_before_planning(folder, capsys):
    code, out, err = plan(folder, capsys, "--out", folder / "absent" / "x.json")
    assert code == 2 and out == "" and "does not exist" in err
    if sys.platform.startswith("linux") and os.path.isdir("/sys"):  # not writable even for root
        code, out, err = plan(folder, capsys, "--out", "/sys/gridnav-test.json")
        assert code == 2 and out == "" and "is not writable" in err
    code, out, err = plan(folder, capsys, "--out", folder)
    assert code == 2 and out == ""


def test_an_interrupted_command_leaves_the_old_file_and_no_temporary(folder, capsys, monkeypatch):
    target = folder / "plan.json"
    target.write_text("old\n")

    def interrupted(self, *args, **kwargs):
        assert leftovers(folder)  # the output is reserved while the plan runs
        raise KeyboardInterrupt

    monkeypatch.setattr(gridnav.Planner, "plan", interrupted)
    code, _, err = plan(folder, capsys, "--out", target, "--plot", folder / "plan.png")
    assert code == 130 and "interrupted" in err
    assert target.read_text() == "old\n" and not (folder / "plan.png").exists() and leftovers(folder) == []


@pytest.mark.skipif(not hasattr(signal, "SIGTERM") or sys.platform == "win32", reason="POSIX signals")
def test_sigterm_during_planning_leaves_no_temporary(folder, capsys, monkeypatch):
    target = folder / "plan.json"

    def terminated(self, *args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)  # the CLI's handler turns it into SystemExit here
        raise AssertionError("SIGTERM did not stop the command")

    monkeypatch.setattr(gridnav.Planner, "plan", terminated)
    previous = signal.getsignal(signal.SIGTERM)
    code, _, _ = plan(folder, capsys, "--out", target)
    assert code == 128 + signal.SIGTERM
    assert not target.exists() and leftovers(folder) == []
    assert signal.getsignal(signal.SIGTERM) == previous  # the handler is the CLI's only while it runs


def test_stale_temporaries_of_dead_processes_are_removed(tmp_path):
    target = tmp_path / "out.json"
    dead = 2**22 + 12345  # above the usual pid_max
    while True:
        try:
            os.kill(dead, 0)
            dead += 1
        except ProcessLookupError:
            break
        except PermissionError:
            dead += 1
    stale = tmp_path / f".out.json.{dead}.0123456789abcdef.tmp"
    mine = tmp_path / f".out.json.{os.getpid()}.0123456789abcdef.tmp"
    other = tmp_path / ".other.json.1.0123456789abcdef.tmp"
    unlike = tmp_path / ".out.json.tmp"
    for p in (stale, mine, other, unlike):
        p.write_text("")
    atomic_write_text(target, "new\n")
    assert not stale.exists() and mine.exists() and other.exists() and unlike.exists()
    assert target.read_text() == "new\n"
    assert clean_stale_temporaries(target) == []


def test_output_refuses_what_it_must_not_replace(tmp_path):
    with pytest.raises(OutputError, match="is a directory"):
        Output(tmp_path, "--out")
    with pytest.raises(OutputError, match="null byte"):
        Output(str(tmp_path / "a\0b"), "--out")
    (tmp_path / "ro.json").write_text("x")
    (tmp_path / "ro.json").chmod(0o444)
    if os.geteuid() != 0:  # root may write read-only files, as open() lets it
        with pytest.raises(OutputError, match="read-only"):
            Output(tmp_path / "ro.json", "--out")
    import socket

    sock_path = tmp_path / "s.sock"
    server = socket.socket(socket.AF_UNIX)
    try:
        server.bind(str(sock_path))
        with pytest.raises(OutputError, match="is a socket"):
            Output(sock_path, "--out")
    finally:
        server.close()


def test_a_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "keep.json"
    target.write_text("old\n")
    with pytest.raises(ZeroDivisionError):
        with Output(target, "--out"):
            1 / 0
    assert target.read_text() == "old\n" and leftovers(tmp_path) == []
    parse_movingai_map(MAP.encode())  # the map fixture is a valid map


def test_the_field_command_follows_the_same_output_rules(folder, capsys):
    from PIL import Image

    Image.fromarray(np.full((4, 5), 255, dtype=np.uint8)).save(folder / "m.png")
    before = (folder / "m.png").read_bytes()
    code, out, err = run_cli(["field", folder / "m.png", "--source", "0,0", "--out", folder / "m.png"], capsys)
    assert code == 2 and err.count("\n") == 1 and "input" in err and "Traceback" not in err  # refused up front
    assert (folder / "m.png").read_bytes() == before
    field = ["field", folder / "m.map", "--source", "0,0", "--out"]
    (folder / "f.npy").write_bytes(b"old")
    os.chmod(folder / "f.npy", 0o600)
    os.symlink("f.npy", folder / "link.npy")
    code, out, err = run_cli([*field, folder / "link.npy"], capsys)
    assert (code, err) == (0, "")
    assert os.path.islink(folder / "link.npy") and stat.S_IMODE(os.stat(folder / "f.npy").st_mode) == 0o600
    assert np.load(folder / "f.npy")[0, 0] == 0.0
    assert leftovers(folder) == []
