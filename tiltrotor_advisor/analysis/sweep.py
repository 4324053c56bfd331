"""Many independent cases in parallel (local processes or a Dask cluster), each saved as it finishes.

Each finished case is written at once to ``DIR/cases/<key>.json``, so an
interrupted sweep resumes without redoing them: a case whose file reads back
is not run again, unless the code that computes cases has changed since
(``DIR/cases/source.txt`` holds its digest, ``computed_by``): a changed model
makes every saved case stale.  Workers are separate processes (``spawn``), each with its
own solvers (built once per process) and compiled-function cache hits.  A
sweep may give each worker a context (``worker_context``, e.g. a
DecisionAnalysis whose warm starts carry from one case to the next), made
once in each worker and passed to every case it runs there.
"""

from __future__ import annotations

import json
import multiprocessing
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from functools import partial
from pathlib import Path
from typing import Callable, Iterable

from ..model.compiled import digest_of, source_files
from ..output import to_json, write_atomically

# the subpackages whose code computes a case (the model, procedure, optimiser, advisory, simulation and
# campaign), with the package data: a saved case computed by other code is run again
COMPUTED_BY = ("model", "takeoff", "optimal", "advisory", "simulation", "campaign")
SOURCE_FILE = "source.txt"


def computed_by() -> str:
    return digest_of(source_files(COMPUTED_BY))


def _saved(path: Path):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None  # missing or cut short: run it again


def _saved_source(path: Path) -> str | None:
    try:
        return path.read_text().strip()
    except OSError:
        return None


def run_sweep(items: list, function: Callable, out_dir: Path, jobs: int = 1, scheduler: str | None = None,
              describe: Callable[[dict], str] = lambda record: record.get("key", ""),
              stream=None, cost: Callable | None = None, worker_context: Callable | None = None) -> list[dict]:
    """``function(item) -> record`` for every item (each with a unique ``key``); records in item order.

    Progress (cases done, failures, time left) goes to ``stream`` (default stderr).  With ``cost``
    (item -> a number), the costliest items are started first, so no long one is left for the end.
    With ``worker_context`` (a picklable callable making a context manager) each worker makes one and
    ``function(item, context)`` is called instead; on a Dask cluster each case gets its own.
    """
    stream = stream or sys.stderr
    folder = Path(out_dir) / "cases"
    folder.mkdir(parents=True, exist_ok=True)
    source, source_path = computed_by(), folder / SOURCE_FILE
    fresh = _saved_source(source_path) == source
    if not fresh and any(folder.glob("*.json")):
        print(f"the saved cases in {folder} were computed by other code: every case runs again", file=stream,
              flush=True)
    write_atomically(source_path, source + "\n")
    records = {item.key: _saved(folder / f"{item.key}.json") if fresh else None for item in items}
    pending = [item for item in items if records[item.key] is None]
    if cost is not None:
        pending.sort(key=cost, reverse=True)
    resumed = len(items) - len(pending)
    if resumed:
        print(f"resuming: {resumed} of {len(items)} cases already done in {folder}", file=stream, flush=True)
    started, done, failed = time.perf_counter(), 0, 0
    for record in _results(pending, function, jobs, scheduler, worker_context):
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


_WORKER_CONTEXT = None  # in a worker process of run_sweep only: the context its cases share


def _start_worker(make_context: Callable) -> None:
    global _WORKER_CONTEXT
    _WORKER_CONTEXT = make_context()


def _in_worker(function: Callable, item):
    return function(item, _WORKER_CONTEXT)


def _with_own_context(function: Callable, make_context: Callable, item):
    with make_context() as context:
        return function(item, context)


def _results(pending: list, function: Callable, jobs: int, scheduler: str | None,
             make_context: Callable | None) -> Iterable[dict]:
    if not pending:
        return
    if scheduler:
        from dask.distributed import Client, as_completed as dask_completed
        task = function if make_context is None else partial(_with_own_context, function, make_context)
        with Client(scheduler) as client:
            futures = client.map(task, pending, pure=False)
            for future in dask_completed(futures):
                yield future.result()
        return
    if jobs <= 1:
        if make_context is None:
            yield from (function(item) for item in pending)
            return
        with make_context() as context:
            yield from (function(item, context) for item in pending)
        return
    spawn = multiprocessing.get_context("spawn")
    if make_context is None:
        pool = ProcessPoolExecutor(max_workers=jobs, mp_context=spawn)
        task = function
    else:  # the worker's context ends with the worker process
        pool = ProcessPoolExecutor(max_workers=jobs, mp_context=spawn, initializer=_start_worker,
                                   initargs=(make_context,))
        task = partial(_in_worker, function)
    with pool:
        futures = [pool.submit(task, item) for item in pending]
        for future in as_completed(futures):
            yield future.result()
