"""python -m envlight.dataset PATHS... -o TABLE [options]: see --help and docs/dataset.md."""

import argparse
import sys

import envlight


def _list(kind):
    def parse(text):
        items = [t.strip() for t in text.split(",") if t.strip()]
        if not items:
            raise argparse.ArgumentTypeError(f"empty {kind} list")
        return [int(t) for t in items] if kind == "count" else items

    return parse


def parser():
    p = argparse.ArgumentParser(
        prog="python -m envlight.dataset",
        description="HDR environment maps to one Parquet table of lights, one row per (map, method, count, "
        "refit), on a Dask cluster (a LocalCluster by default). A rerun skips what the table holds.")
    p.add_argument("paths", nargs="+", metavar="PATH",
                   help="map files, folders (searched recursively for .exr .hdr .pfm), globs, fsspec URLs")
    p.add_argument("-o", "--output", required=True, metavar="TABLE", help="the table: a directory of Parquet files")
    d = envlight.DEFAULTS  # lights()'s defaults, the core pipeline's
    p.add_argument("--methods", type=_list("method"), default=[d["method"]],
                   help=f"variance,median (default {d['method']})")
    p.add_argument("--counts", type=_list("count"), default=[d["count"]],
                   help=f"light counts, e.g. 16,64 (default {d['count']})")
    p.add_argument("--refit", type=_list("refit"), default=[d["refit"]], dest="refits",
                   help=f"irradiance,none (default {d['refit']})")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="LocalCluster worker processes (default: the cores)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="join this Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--threads-per-worker", type=int, default=1, help="LocalCluster threads per worker (default 1)")
    p.add_argument("--memory-limit", default="auto", help="LocalCluster memory per worker, e.g. 4GiB (default auto)")
    p.add_argument("--allowed-failures", type=int, default=3,
                   help="LocalCluster: worker deaths a map may cause before it is an error row (default 3)")
    p.add_argument("--retries", type=int, default=1, help="Dask retries of a task that raised (default 1)")
    p.add_argument("--batch", type=int, default=64, help="maps per partition file (default 64)")
    p.add_argument("--projection", help="every map's layout, as load_map's projection= (default: detect)")
    p.add_argument("--normals", type=int, default=4096, help="irradiance error normals (default 4096)")
    p.add_argument("--no-progress", action="store_true", help="no progress line (the default off a terminal)")
    return p


def main(argv=None):
    a = parser().parse_args(argv)
    try:
        from . import TableError, run
        from ._task import one_line
    except ImportError as e:
        print(f"envlight.dataset: {e.name} is missing: pip install 'envlight[dataset]'", file=sys.stderr)
        return 2
    try:
        s = run(a.paths, a.output, methods=a.methods, counts=a.counts, refits=a.refits, scheduler=a.scheduler,
                workers=a.workers, threads_per_worker=a.threads_per_worker, memory_limit=a.memory_limit,
                retries=a.retries, allowed_failures=a.allowed_failures, batch=a.batch, projection=a.projection,
                normals=a.normals, progress=False if a.no_progress else None)
    except (ValueError, TableError, OSError) as e:  # bad options, another table, no scheduler there
        print(f"envlight.dataset: {one_line(e)}", file=sys.stderr)
        return 2
    for note in s.notes:
        print(f"envlight.dataset: {note}", file=sys.stderr)
    for path, err in s.failures:
        print(f"envlight.dataset: failed: {err}", file=sys.stderr)
    print(f"envlight.dataset: {s}", file=sys.stderr)
    if s.maps == 0:
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
