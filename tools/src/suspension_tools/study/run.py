"""Running a study: the cases not yet in the results, on dask.distributed (an embedded
LocalCluster, or an existing cluster) or in this process, appended in batches as they finish."""
from __future__ import annotations

import hashlib
import pathlib
import sys
import time

from .evaluate import LOOP_STATISTICS, run_cases
from .spec import StudyError, case_key
from .store import Store


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


class Progress:
    """A one-line progress bar on the terminal (stderr): cases done, rate, time left."""

    def __init__(self, total, enabled=True, stream=sys.stderr):
        self.total, self.done, self.failed = total, 0, 0
        self.t0 = time.perf_counter()
        self.enabled = enabled and total > 0
        self.stream = stream
        self.last = 0.0

    def update(self, rows):
        self.done += len(rows)
        self.failed += sum(1 for r in rows if r["error"])
        now = time.perf_counter()
        if self.enabled and (now - self.last > 0.2 or self.done == self.total):
            self.last = now
            el = now - self.t0
            rate = self.done / el if el > 0 else 0.0
            left = (self.total - self.done) / rate if rate > 0 else float("inf")
            bar = "#" * int(30 * self.done / self.total)
            self.stream.write(f"\r[{bar:<30}] {self.done}/{self.total} cases, {self.failed} failed, "
                              f"{rate:.2f} cases/s, {left:.0f} s left ")
            if self.done == self.total:
                self.stream.write("\n")
            self.stream.flush()


def _check_workers(client, plant, controller):
    """Every worker can import the study code and read both FMUs (a remote cluster needs this
    checkout's tools installed into its workers' Python and the FMUs at the same paths): a
    clear error if not."""
    def probe(paths):  # runs on each worker
        import importlib
        import os as _os
        try:
            importlib.import_module("suspension_tools.study.evaluate")
        except Exception as e:  # noqa: BLE001
            return (f"cannot import the study code ({e}): install it into the worker's Python "
                    "(pip install -e <checkout>/tools)")
        missing = [p for p in paths if not _os.path.isfile(p)]
        return f"cannot read {missing}" if missing else ""
    problems = {w: m for w, m in client.run(probe, [str(plant), str(controller), str(LOOP_STATISTICS)]).items()
                if m}
    if problems:
        raise StudyError("workers not ready: " + "; ".join(f"{w}: {m}" for w, m in problems.items()))


def run_study(study, plant, controller, out_dir, scheduler=None, workers=2, engine="dask",
              chunk=4, batch=None, reuse=True, progress=True, on_batch=None):
    """Computes the study's missing cases and appends them to ``out_dir``/results.parquet.

    engine "dask": tasks of ``chunk`` cases on the cluster at ``scheduler`` or on an embedded
    LocalCluster of ``workers`` single-threaded worker processes; "serial": this process.
    Finished cases are written ``batch`` at a time (default: 4 tasks' worth).
    ``on_batch(summary)`` is called after each write (tests kill workers from it).
    Returns a summary dict (cases, already done, computed, failed, seconds, cases_per_s)."""
    out_dir = pathlib.Path(out_dir)
    store = Store(out_dir)
    checksums = {"plant": sha256(plant), "controller": sha256(controller)}
    keyed = {}
    for c in study.cases():
        keyed.setdefault(case_key(c, checksums), c)
    done = store.keys()
    todo = [(k, c) for k, c in keyed.items() if k not in done]
    varied = study.varied()
    batch = batch or 4 * chunk
    bar = Progress(len(todo), progress)
    summary = {"cases": len(keyed), "already_done": len(keyed) - len(todo), "computed": 0,
               "failed": 0, "seconds": 0.0}
    t0 = time.perf_counter()
    pending = []

    def flush(force=False):
        while pending and (force or len(pending) >= batch):
            part, pending[:] = pending[:batch], pending[batch:]
            store.append(part, keyed, varied, checksums)
            summary["computed"] += len(part)
            summary["failed"] += sum(1 for r in part if r["error"])
            if on_batch is not None:
                on_batch(dict(summary))

    if not LOOP_STATISTICS.is_file():
        raise StudyError(f"missing {LOOP_STATISTICS}: build it first (bash scripts/build.sh)")
    args = (str(plant), str(controller), reuse)
    chunks = [todo[i:i + chunk] for i in range(0, len(todo), chunk)]
    if engine == "serial":
        for ch in chunks:
            rows = run_cases(ch, *args)
            bar.update(rows)
            pending.extend(rows)
            flush()
    elif engine == "dask":
        if chunks:
            _run_dask(chunks, args, scheduler, workers, bar, pending, flush)
    else:
        raise StudyError(f"unknown engine {engine!r} (dask or serial)")
    flush(force=True)
    summary["seconds"] = time.perf_counter() - t0
    summary["cases_per_s"] = summary["computed"] / summary["seconds"] if summary["seconds"] > 0 else 0.0
    return summary


def _run_dask(chunks, args, scheduler, workers, bar, pending, flush):
    from dask.distributed import Client, LocalCluster, as_completed
    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as e:
            raise StudyError(f"cannot reach the dask scheduler at {scheduler}: {e}")
    else:
        # the worker processes run this Python, which has the study code installed
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
        client = Client(cluster)
    def task(chunk, *a):
        # a nested function is pickled by value: the scheduler of an existing cluster, which
        # unpickles the graph, need not import the study code (its workers must)
        import importlib
        return importlib.import_module("suspension_tools.study.evaluate").run_cases(chunk, *a)

    try:
        _check_workers(client, args[0], args[1])
        futures = [client.submit(task, ch, *args, pure=False, retries=2) for ch in chunks]
        for fut in as_completed(futures):
            rows = fut.result()
            bar.update(rows)
            pending.extend(rows)
            flush()
            fut.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
