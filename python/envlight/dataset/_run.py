"""The driver: list the maps, skip what the table holds, one Dask task per map, write
partitions as results come in, print progress and a summary."""

import dataclasses
import os
import sys
import time

import envlight

from . import _table
from ._inputs import find_maps
from ._schema import key
from ._task import combos, error_rows, one_line, process_map

METHODS = ("variance", "median")
REFITS = ("irradiance", "none")
# A sweep's defaults are lights()'s (envlight.DEFAULTS, the core pipeline's).
DEFAULT_METHODS = (envlight.DEFAULTS["method"],)
DEFAULT_COUNTS = (envlight.DEFAULTS["count"],)
DEFAULT_REFITS = (envlight.DEFAULTS["refit"],)


@dataclasses.dataclass
class Summary:
    """What a run did. done + failed + skipped == maps."""

    table: str
    maps: int = 0          # maps found
    done: int = 0          # computed, every row fine
    failed: int = 0        # rows with an error (a damaged file, a crashed worker, ...)
    skipped: int = 0       # every row already in the table (or a face of a six-file set)
    rows: int = 0          # rows written by this run
    partitions: int = 0    # partition files written by this run
    seconds: float = 0.0   # from the first task submitted to the last result written
    startup_seconds: float = 0.0  # reading the table's keys, starting or joining the cluster
    workers: int = 0
    notes: list = dataclasses.field(default_factory=list)  # arguments that named no maps
    failures: list = dataclasses.field(default_factory=list)  # (map, error) of failed maps

    @property
    def maps_per_second(self):
        worked = self.done + self.failed
        return worked / self.seconds if self.seconds > 0 else 0.0

    def __str__(self):
        return (f"{self.maps} maps: {self.done} done, {self.failed} failed, {self.skipped} skipped; "
                f"{self.rows} rows in {self.partitions} new partitions of {self.table}; "
                f"{self.seconds:.1f} s on {self.workers} workers, {self.maps_per_second:.2f} maps/s")


class _Progress:
    def __init__(self, total, stream, enabled):
        self.total, self.stream, self.enabled = total, stream, enabled
        self.t0 = time.perf_counter()
        self.last = 0.0

    def update(self, s, force=False):
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self.last < 0.2:
            return
        self.last = now
        n = s.done + s.failed + s.skipped
        rate = (s.done + s.failed) / max(now - self.t0, 1e-9)
        width = 30
        filled = int(width * n / self.total) if self.total else width
        eta = (self.total - n) / rate if rate > 0 else float("inf")
        eta_s = f"{eta:.0f} s left" if eta != float("inf") else ""
        self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {n}/{self.total} maps, "
                          f"{s.failed} failed, {s.skipped} skipped, {rate:.2f} maps/s {eta_s}   ")
        self.stream.flush()

    def close(self, s):
        if self.enabled:
            self.update(s, force=True)
            self.stream.write("\n")
            self.stream.flush()


def _check(methods, counts, refits):
    methods, refits = list(methods), list(refits)
    counts = [int(c) for c in counts]
    for m in methods:
        if m not in METHODS:
            raise ValueError(f"method {m!r}: expected one of {', '.join(METHODS)}")
    for r in refits:
        if r not in REFITS:
            raise ValueError(f"refit {r!r}: expected one of {', '.join(REFITS)}")
    if not methods or not counts or not refits:
        raise ValueError("methods, counts and refits need one value each at least")
    if min(counts) < 1:
        raise ValueError("counts must be >= 1")
    return list(dict.fromkeys(methods)), list(dict.fromkeys(counts)), list(dict.fromkeys(refits))


def _start_cluster(workers, threads_per_worker, memory_limit, allowed_failures):
    import logging

    import dask
    from distributed import Client, LocalCluster

    with dask.config.set({"distributed.scheduler.allowed-failures": allowed_failures,
                          # one task per thread on a worker: a worker that dies holds only the
                          # maps it was running, and memory is one map per thread
                          "distributed.scheduler.worker-saturation": 1.0}):
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=threads_per_worker,
                               processes=True, memory_limit=memory_limit, dashboard_address=":0",
                               silence_logs=logging.CRITICAL)
        return cluster, Client(cluster)


def run(paths, table, *, methods=DEFAULT_METHODS, counts=DEFAULT_COUNTS, refits=DEFAULT_REFITS, client=None,
        scheduler=None, workers=None, threads_per_worker=1, memory_limit="auto", retries=1,
        allowed_failures=3, batch=64, batch_seconds=60.0, projection=None, normals=4096, progress=None,
        stream=None):
    """Turns the maps PATHS name into rows of the Parquet table `table` (a directory).

    paths: files, folders (searched recursively for .exr, .hdr, .pfm), globs, fsspec URLs.
    methods, counts, refits: the sweep; one row per map and (method, count, refit).
    client: a distributed.Client to use (left open); else scheduler: an address to join;
        else a LocalCluster of `workers` processes (default: the cores) with
        `threads_per_worker` threads each, started and closed here, whose scheduler allows
        `allowed_failures` worker deaths per task before KilledWorker.
    retries: Dask's retries= for a task that raises (a remote read that failed).
    batch, batch_seconds: a partition is written every `batch` maps or `batch_seconds`.
    progress: a progress line on `stream` (default: sys.stderr, when it is a terminal).
    Returns a Summary. Rows the table holds (same map hash and parameters) are not redone.
    """
    stream = stream or sys.stderr
    methods, counts, refits = _check(methods, counts, refits)
    todo = combos(methods, counts, refits)
    t_start = time.perf_counter()
    table = os.path.abspath(os.fspath(table))
    _table.prepare(table)
    existing = _table.existing_keys(table)
    # What the table holds, per map path: {sha256: parameter sets} (the path's hash when the
    # rows were written; a task skips them when the file's hash is still that) and the
    # parameter sets of rows without a hash (skipped here, unread).
    held_by_path, done_by_path = {}, {}
    for k, path in existing.items():
        if k[0] == "sha256":
            held_by_path.setdefault(path, {}).setdefault(k[1], set()).add(k[2:])
        else:
            done_by_path.setdefault(k[1], set()).add(k[2:])
    maps, notes = find_maps(paths)
    s = Summary(table=table, maps=len(maps), notes=notes)
    submit = [m for m in maps if not set(todo) <= done_by_path.get(m, set())]
    s.skipped = len(maps) - len(submit)

    own = None
    if client is None:
        from distributed import Client

        if scheduler:
            client = own = Client(scheduler)
        else:
            cluster, client = _start_cluster(workers, threads_per_worker, memory_limit, allowed_failures)
            own = (client, cluster)
    try:
        from distributed import as_completed

        try:
            from distributed import KilledWorker
        except ImportError:  # older distributed
            from distributed.scheduler import KilledWorker

        s.workers = len(client.scheduler_info().get("workers", {}))
        run_id = _table.new_run_id()
        s.startup_seconds = time.perf_counter() - t_start
        t0 = time.perf_counter()
        futures = {}
        for i, path in enumerate(submit):
            # Each task gets only its path's held rows: nothing scattered that a worker's death
            # could lose, and small tasks however large the table.
            f = client.submit(process_map, path, methods, counts, refits, held_by_path.get(path), projection, normals,
                              key=f"envlight-map-{run_id}-{i:06d}", retries=retries, pure=False)
            futures[f] = path
        bar = _Progress(len(maps), stream, stream.isatty() if progress is None else progress)
        # Keys already written: a map moved or copied since (same hash, another path) is computed
        # again but never written twice.
        pending, pending_maps, last_write, seen = [], 0, time.perf_counter(), set(existing)

        def flush():
            nonlocal pending, pending_maps, last_write
            if pending:
                _table.write_partition(table, pending, envlight.__version__, run_id, s.partitions)
                s.partitions += 1
                s.rows += len(pending)
            pending, pending_maps, last_write = [], 0, time.perf_counter()

        try:
            for f in as_completed(list(futures)):
                path = futures.pop(f)
                # The task's own error rows carry the hash; these, of a task that never
                # returned, are keyed by the path, for the parameter sets the table lacks.
                left = [c for c in todo if not any(c in held for held in held_by_path.get(path, {}).values())]
                try:
                    res = f.result()
                except KilledWorker:
                    res = {"status": "failed", "rows": error_rows(
                        path, f"{path}: the worker processing this map died on every try (KilledWorker: "
                        "a crash, or memory over the worker's limit)", left)}
                except Exception as e:
                    res = {"status": "failed", "rows": error_rows(path, f"{path}: {one_line(e)}", left)}
                f.release()
                rows = []
                for row in res["rows"]:
                    k = key(row)
                    if k not in seen:
                        seen.add(k)
                        rows.append(row)
                if res["status"] == "skipped" or (res["status"] == "done" and not rows):  # or a copy of a held map
                    s.skipped += 1
                elif res["status"] == "failed" or any(r["error"] for r in rows):
                    s.failed += 1
                    s.failures.append((path, next((r["error"] for r in rows if r["error"]), "")))
                else:
                    s.done += 1
                pending += rows
                pending_maps += 1
                if pending_maps >= batch or time.perf_counter() - last_write >= batch_seconds:
                    flush()
                bar.update(s)
        finally:
            flush()  # what finished is kept, also on KeyboardInterrupt
            s.seconds = time.perf_counter() - t0
            bar.close(s)
    finally:
        if isinstance(own, tuple):
            own[0].close()
            own[1].close()
        elif own is not None:
            own.close()
    return s
