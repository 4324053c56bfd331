"""Many independent cases in parallel (local processes or a Dask cluster), each saved as it finishes.

Each finished case is written at once to ``DIR/cases/<key>.json``, so an
interrupted sweep resumes without redoing them: a case whose file reads back
is not run again.  Workers are separate processes (``spawn``), each with its
own solvers (built once per process) and compiled-function cache hits.
"""

from __future__ import annotations

import json
import multiprocessing
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Callable, Iterable

from .cli import to_json, write_atomically


def _saved(path: Path):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None  # missing or cut short: run it again


def run_sweep(items: list, function: Callable, out_dir: Path, jobs: int = 1, scheduler: str | None = None,
              describe: Callable[[dict], str] = lambda record: record.get("key", ""),
              stream=None, cost: Callable | None = None) -> list[dict]:
    """``function(item) -> record`` for every item (each with a unique ``key``); records in item order.

    Progress (cases done, failures, time left) goes to ``stream`` (default stderr).  With ``cost``
    (item -> a number), the costliest items are started first, so no long one is left for the end.
    """
    stream = stream or sys.stderr
    folder = Path(out_dir) / "cases"
    folder.mkdir(parents=True, exist_ok=True)
    records = {item.key: _saved(folder / f"{item.key}.json") for item in items}
    pending = [item for item in items if records[item.key] is None]
    if cost is not None:
        pending.sort(key=cost, reverse=True)
    resumed = len(items) - len(pending)
    if resumed:
        print(f"resuming: {resumed} of {len(items)} cases already done in {folder}", file=stream, flush=True)
    started, done, failed = time.perf_counter(), 0, 0
    for record in _results(pending, function, jobs, scheduler):
        write_atomically(folder / f"{record['key']}.json", to_json(record))
        records[record["key"]] = record
        done += 1
        failed += sum(1 for part in record.values() if isinstance(part, dict) and part.get("status") not in
                      (None, "optimal"))
        elapsed = time.perf_counter() - started
        left = elapsed / done * (len(pending) - done)
        print(f"[{resumed + done}/{len(items)}] {describe(record)} | {failed} failed | about {left:.0f} s left",
              file=stream, flush=True)
    return [records[item.key] for item in items]


def _results(pending: list, function: Callable, jobs: int, scheduler: str | None) -> Iterable[dict]:
    if not pending:
        return
    if scheduler:
        from dask.distributed import Client, as_completed as dask_completed
        with Client(scheduler) as client:
            futures = client.map(function, pending, pure=False)
            for future in dask_completed(futures):
                yield future.result()
        return
    if jobs <= 1:
        for item in pending:
            yield function(item)
        return
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
        futures = [pool.submit(function, item) for item in pending]
        for future in as_completed(futures):
            yield future.result()
