"""Running a sweep's tasks on an executor: a local process pool, or a Dask cluster.

One code path: both offer the `concurrent.futures.Executor` interface (Dask through
``Client.get_executor()``), so `run_sweep` submits every pending task, appends each row to the
results file as its future finishes, and never waits on the order the tasks were sent in.
"""

from __future__ import annotations

import contextlib
import json
import multiprocessing
import os
import signal
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim3d.atomic import write_text_atomic
from sim3d.errors import ConfigError, OutputError
from sim3d.sweep import ERROR, RESULT_COLUMNS, SweepPlan, SweepTask, error_text, run_task
from sim3d.sweep_table import KEY_COLUMNS, RESULTS_NAME, ResultsTable, read_results, sorted_rows

PLAN_NAME = "sweep.json"
ProgressFn = Callable[[int, int, float], None]  # (missions done, total, seconds elapsed)


WORKER_MISSIONS = 40  # missions a local worker flies before a fresh process replaces it


def _ignore_sigint() -> None:
    # Ctrl-C belongs to the parent, which cancels what is pending; a worker finishes its mission.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def open_executor(
    workers: int | None = None, dask_address: str | None = None
) -> Iterator[Executor]:
    """A process pool of `workers` (default: every core), or the executor of a Dask scheduler."""
    if dask_address:
        try:
            from distributed import Client
        except ImportError:
            raise ConfigError("--dask needs dask.distributed: pip install 'sim3d[sweep]'") from None
        try:
            client = Client(dask_address, timeout=15)
        except (OSError, TimeoutError) as e:
            raise ConfigError(f"--dask {dask_address}: cannot reach the scheduler ({e})") from None
        with client:
            yield client.get_executor(pure=False)
        return
    workers = workers or os.cpu_count() or 1
    if workers < 1:
        raise ConfigError(f"--workers {workers}: expected >= 1")
    # spawn: a fresh interpreter per worker, nothing inherited (no native library state).
    ctx = multiprocessing.get_context("spawn")
    # A worker is replaced after WORKER_MISSIONS missions: PyBullet keeps the Python lists a
    # city's meshes are passed in (about 5 MB a city), so a long-lived worker would grow.
    with ProcessPoolExecutor(
        workers,
        mp_context=ctx,
        initializer=_ignore_sigint,
        max_tasks_per_child=WORKER_MISSIONS,
    ) as pool:
        yield pool


def result_columns(plan: SweepPlan) -> tuple[str, ...]:
    return (*KEY_COLUMNS, *(f"p.{n}" for n in plan.param_columns), *RESULT_COLUMNS)


@dataclass(frozen=True)
class SweepRun:
    """What one invocation did: every row of the table (sorted), and how fast this part went."""

    rows: list[dict[str, Any]]
    new_rows: int  # missions flown by this invocation
    elapsed_s: float  # wall time of this invocation's missions

    @property
    def missions_per_minute(self) -> float | None:
        return 60.0 * self.new_rows / self.elapsed_s if self.new_rows and self.elapsed_s else None


def run_sweep(
    plan: SweepPlan,
    out_dir: Path,
    executor: Executor,
    resume: bool = False,
    force: bool = False,
    progress: ProgressFn | None = None,
) -> SweepRun:
    """Fly every task of `plan` not already in `out_dir`/results.csv; rows go to disk as they
    finish. KeyboardInterrupt: pending tasks are cancelled and it propagates (rows are kept)."""
    out_dir = Path(out_dir)
    if not out_dir.is_dir():
        raise OutputError(f"--out {out_dir}: not a folder; create it first")
    _check_plan_file(out_dir / PLAN_NAME, plan, resume)
    table = ResultsTable(out_dir / RESULTS_NAME, result_columns(plan))
    kept = table.prepare(resume, force)
    write_text_atomic(out_dir / PLAN_NAME, json.dumps(plan.identity(), indent=2) + "\n")
    done_keys = {(r["setting"], r["run"]) for r in kept}
    tasks = [t for t in plan.tasks() if (t.setting_id, t.run) not in done_keys]
    t0 = time.monotonic()
    futures: dict = {}
    written: set = set()

    def write(fut) -> None:
        table.append(_row_of(fut, futures[fut]))
        written.add(fut)

    try:
        futures = {executor.submit(run_task, t): t for t in tasks}
        for n, fut in enumerate(as_completed(futures), 1):
            write(fut)
            if progress is not None:
                progress(n, len(tasks), time.monotonic() - t0)
    except KeyboardInterrupt:
        # Cancel what has not started; the missions in flight finish anyway (a pool cannot
        # stop them), so keep their rows too. A second Ctrl-C stops waiting for them.
        in_flight = [f for f in futures if not f.cancel() and f not in written]
        with contextlib.suppress(KeyboardInterrupt):
            for fut in as_completed(in_flight):
                write(fut)
        raise
    finally:
        table.close()
    order = [s.id for s in plan.settings]
    # Read back: every row typed the same way, whether resumed or flown now.
    all_rows = sorted_rows(read_results(table.path), order)
    return SweepRun(all_rows, len(tasks), time.monotonic() - t0)


def _row_of(fut, task: SweepTask) -> dict[str, Any]:
    """The task's row; a worker that raised (it never should) gives an "error" row."""
    try:
        return fut.result()
    except BrokenProcessPool:
        # A worker process died (killed, out of memory): every pending future is lost with it.
        raise OutputError(
            "a worker process died; the finished rows are saved: rerun with --resume"
        ) from None
    except Exception as e:
        row = {"setting": task.setting_id, "run": task.run, "seed": task.seed}
        row.update(task.columns)
        row.update(dict.fromkeys(RESULT_COLUMNS, ""))
        row.update(outcome=ERROR, error=error_text(e), wall_s=0.0)
        return row


def _check_plan_file(path: Path, plan: SweepPlan, resume: bool) -> None:
    """A resumed sweep must be the same sweep: same city, seeds, draw and fixed keys."""
    if not (resume and path.exists()):
        return
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return
    new = json.loads(json.dumps(plan.identity()))
    for key, value in new.items():
        if old.get(key) != value:
            raise ConfigError(
                f"--resume: {key} differs from the sweep in {path.parent} "
                f"({old.get(key)!r} there): resume with the same options, or use another --out"
            )
