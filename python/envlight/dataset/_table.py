"""The table on disk: a directory of Parquet partition files, each written atomically.

A partition is written to a hidden temporary name in the table's directory, flushed, fsynced,
then renamed into place (and the directory fsynced): a reader or a rerun sees whole files or
nothing. Parquet readers (pyarrow, pandas, polars, Dask) skip names that start with '.' or
'_', so a temporary file a killed run left behind is never read; the next run removes it.
"""

import glob
import os
import uuid

import pyarrow as pa
import pyarrow.parquet as pq

from ._schema import META_SCHEMA_VERSION, SCHEMA_VERSION, key, schema

PATTERN = "part-*.parquet"


class TableError(Exception):
    """The output is not a table this version can extend (one line)."""


def partitions(table):
    return sorted(glob.glob(os.path.join(glob.escape(str(table)), PATTERN)))


def prepare(table):
    """Creates the directory if needed, removes temporaries of killed runs."""
    table = str(table)
    if os.path.exists(table) and not os.path.isdir(table):
        raise TableError(f"{table}: exists and is not a directory (the table is a directory of Parquet files)")
    os.makedirs(table, exist_ok=True)
    for tmp in glob.glob(os.path.join(glob.escape(table), ".part-*.tmp")):
        os.unlink(tmp)


def existing_keys(table):
    """{key: map_path} for every row of the table (see _schema.key)."""
    out = {}
    for part in partitions(table):
        meta = pq.read_schema(part).metadata or {}
        version = meta.get(META_SCHEMA_VERSION, b"?").decode()
        if version != str(SCHEMA_VERSION):
            raise TableError(f"{part}: schema version {version}, this envlight writes {SCHEMA_VERSION}: "
                             "write to a new table")
        t = pq.read_table(part, columns=["map_path", "sha256", "method", "count", "refit", "error"])
        for row in t.to_pylist():
            out[key(row)] = row["map_path"]
    return out


def write_partition(table, rows, envlight_version, run_id, seq):
    """Writes rows as one new partition file, atomically; returns its path."""
    s = schema(envlight_version)
    t = pa.Table.from_pylist(rows, schema=s)
    name = f"part-{run_id}-{seq:05d}.parquet"
    final = os.path.join(str(table), name)
    tmp = os.path.join(str(table), f".{name}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(tmp, "wb") as f:
            pq.write_table(t, f, compression="zstd")
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, final)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    fd = os.open(str(table), os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
    return final


def new_run_id():
    return uuid.uuid4().hex[:12]
