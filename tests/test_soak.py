"""A shortened soak (tools/soak.py): 5 simulated minutes of patrol over grid_a in one flight,
with no leak beyond the trajectory `fly` returns, no clock drift and no NaN.

Run in a fresh process: memory freed by earlier tests would otherwise hide growth."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

_SOAK = Path(__file__).resolve().parents[1] / "tools" / "soak.py"


@pytest.mark.slow
def test_five_minute_patrol_is_flat_in_memory_and_exact_in_time(tmp_path):
    out = tmp_path / "soak.json"
    args = ["--minutes", "5", "--sample-s", "5", "--warmup-min", "2", "--max-leak-mb-per-h", "25"]
    done = subprocess.run(
        [sys.executable, str(_SOAK), *args, "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    report = json.loads(out.read_text())
    assert done.returncode == 0, done.stdout + done.stderr  # every check passed
    assert report["outcome"] == "timeout"  # flew the whole patrol, nothing hit
    assert report["waypoints_reached"] >= 3  # round the corners of the circuit
    assert report["non_finite_ticks"] == 0
    assert report["ticks"] == 5 * 60 * 50
    assert report["max_clock_error_s"] < 1e-6
    assert report["pulses"] == report["expected_pulses"] == 5 * 60 * 500
    # After the warm-up RSS grows by the trajectory `fly` keeps (about 14 MB/h at 50 Hz) and
    # nothing else: a leak of one 100-byte object per pulse would add 180 MB/h.
    assert report["leak_mb_per_h"] < 25.0
