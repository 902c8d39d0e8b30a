"""Ctrl-C, SIGTERM and SIGHUP: `sim3d fly` closes its recording cleanly, `sim3d sweep` keeps
every finished row and takes its workers with it.

The signal goes to the whole process group, as a terminal's Ctrl-C or a service manager's stop
does (workers included).
"""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

_TIMEOUT_S = 180.0


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "CI": os.environ.get("CI", "1")}
    return subprocess.Popen(
        [sys.executable, "-m", "sim3d.cli", *args],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,  # its own process group, so the test can Ctrl-C all of it
        # Ctrl-C reaches a foreground program, whose SIGINT is never ignored; but a shell
        # starts a background job (a CI script's `&`) with SIGINT ignored, and a child
        # inherits that. Give the program the disposition it has at a terminal.
        preexec_fn=_default_sigint,
    )


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _wait_for(condition, proc: subprocess.Popen, what: str) -> None:
    deadline = time.monotonic() + _TIMEOUT_S
    while not condition():
        if proc.poll() is not None:
            pytest.fail(f"exited ({proc.returncode}) before {what}: {proc.stderr.read()}")
        if time.monotonic() > deadline:
            os.killpg(proc.pid, signal.SIGKILL)
            pytest.fail(f"timed out waiting for {what}")
        time.sleep(0.1)


def _ctrl_c(proc: subprocess.Popen, sig: int = signal.SIGINT) -> tuple[int, str, str]:
    os.killpg(proc.pid, sig)
    try:
        out, err = proc.communicate(timeout=_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        raise
    return proc.returncode, out, err


# (signal, exit code): Ctrl-C's 130, and 128 + the signal's number for the others.
SIGNALS = [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)]


def _group_gone(pgid: int, timeout_s: float = 20.0) -> bool:
    """Whether every process of the group has exited (no orphan worker left behind)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        alive = [p for p in _group_members(pgid) if not _is_zombie(p)]
        if not alive:
            return True
        time.sleep(0.1)
    return False


def _group_members(pgid: int) -> list[int]:
    members = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid:  # after the comm: state, ppid, pgrp
            members.append(int(stat.parent.name))
    return members


def _is_zombie(pid: int) -> bool:
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True


@pytest.mark.parametrize(("sig", "code"), SIGNALS, ids=lambda v: getattr(v, "name", v))
def test_a_signal_during_fly_leaves_a_valid_recording_and_no_temp_file(tmp_path, sig, code):
    proc = _start(["fly", "--city", "grid_a", "--record", "run.rrd"], tmp_path)

    # The recorder writes to a temporary file beside the target while flying: the city first
    # (~45 kB), then the flight, flushed every 2 s of it (~0.6 MB a flush). Wait on the file,
    # not on the clock: a loaded machine may take seconds to get there.
    def flying() -> bool:
        return any(p.stat().st_size > 500_000 for p in tmp_path.glob(".run.rrd.*"))

    _wait_for(flying, proc, "the flight's first recorded seconds")
    exit_code, out, err = _ctrl_c(proc, sig)
    assert exit_code == code, err
    assert "INTERRUPTED" in out and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.rrd"]  # no temporary files
    verify = subprocess.run(
        [sys.executable, "-m", "rerun", "rrd", "verify", str(tmp_path / "run.rrd")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert verify.returncode == 0, verify.stderr
    assert (tmp_path / "run.rrd").stat().st_size > 50_000  # the city and the flight so far


@pytest.mark.parametrize(("sig", "code"), SIGNALS[:2], ids=lambda v: getattr(v, "name", v))
def test_a_signal_during_sweep_keeps_every_finished_row_and_no_worker(tmp_path, sig, code):
    out_dir = tmp_path / "sw"
    # 40 runs: the signal comes after the first row, long before the last (6 runs of a few
    # seconds each could all finish between the first row and the signal).
    args = ["sweep", "--runs", "40", "--workers", "2", "--out", str(out_dir), "--quiet"]
    proc = _start([*args, "--distance-m", "300"], tmp_path)
    results = out_dir / "results.csv"

    def rows() -> list[dict]:
        if not results.exists():
            return []
        with results.open(newline="") as f:
            return list(csv.DictReader(f))

    _wait_for(lambda: len(rows()) >= 1, proc, "the first finished mission")
    exit_code, _out, err = _ctrl_c(proc, sig)
    assert exit_code == code, err
    assert "Traceback" not in err and "--resume" in err
    assert _group_gone(proc.pid), "a worker outlived the sweep"
    kept = rows()
    assert 1 <= len(kept) < 40
    text = results.read_text()
    assert text.endswith("\n")  # no torn last line
    for row in kept:  # every kept row is whole
        assert row["outcome"] in {"reached", "collision", "ground", "timeout", "diverged"}
        assert float(row["time_s"]) > 0
    assert not [p for p in out_dir.iterdir() if p.name.endswith(".tmp")]


def _rows_in(results: Path) -> list[dict]:
    with results.open(newline="") as f:
        return list(csv.DictReader(f))


def _sweep_now(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "sim3d.cli", *args],
        cwd=cwd, capture_output=True, text=True, timeout=_TIMEOUT_S,
        env={**os.environ, "CI": "1"},
    )  # fmt: skip


def test_a_second_sweep_on_a_folder_in_use_is_refused_and_a_killed_one_leaves_no_lock(tmp_path):
    """Two sweeps on one --out once replaced each other's rows (a --resume beside a running
    sweep left 9 of 12 rows). The second is refused in one line while the first runs (40
    missions: it is still running), and no row of the first is lost; a sweep killed outright
    (SIGKILL) leaves no stuck lock."""
    out_dir = tmp_path / "sw"
    args = ["sweep", "--workers", "1", "--out", str(out_dir), "--quiet", "--distance-m", "300"]
    results = out_dir / "results.csv"
    first = _start([*args, "--runs", "40"], tmp_path)
    _wait_for(lambda: results.exists() and len(_rows_in(results)) >= 1, first, "a row")
    second = _sweep_now([*args, "--runs", "40", "--resume"], tmp_path)
    assert second.returncode == 68, second.stderr
    lines = second.stderr.strip().splitlines()
    assert len(lines) == 1 and "another sweep (pid " in lines[0], second.stderr
    seen = len(_rows_in(results))
    exit_code, _out, err = _ctrl_c(first)
    assert exit_code == 130, err
    kept = _rows_in(results)
    assert len(kept) >= seen and len({r["run"] for r in kept}) == len(kept)  # none lost

    killed = _start([*args, "--runs", "40", "--resume"], tmp_path)
    _wait_for(lambda: len(_rows_in(results)) > len(kept), killed, "a resumed row")
    os.killpg(killed.pid, signal.SIGKILL)
    killed.wait(timeout=_TIMEOUT_S)
    done = len(_rows_in(results))
    again = _sweep_now([*args, "--runs", str(done), "--resume"], tmp_path)  # not refused
    assert again.returncode == 0, again.stderr
    assert len(_rows_in(results)) == done
