"""Whole HDR collections to one Parquet table, on a Dask cluster (docs/dataset.md).

    python -m envlight.dataset maps/ -o lights.parquet --methods variance,median --counts 16,64

or from Python:

    >>> from envlight import dataset
    >>> summary = dataset.run(["maps/"], "lights.parquet", counts=[16, 64])
    >>> print(summary)

One row per (map, method, count, refit); the columns are envlight.dataset.FIELDS (version
SCHEMA_VERSION, also in every partition's Parquet metadata). Needs the 'dataset' extra:
pip install 'envlight[dataset]' (dask[distributed], pyarrow, fsspec).
"""

from ._inputs import EXTENSIONS, find_maps
from ._run import Summary, run
from ._schema import FIELDS, SCHEMA_VERSION, schema
from ._table import TableError
from ._task import process_map

__all__ = ["EXTENSIONS", "FIELDS", "SCHEMA_VERSION", "Summary", "TableError", "find_maps", "process_map", "run",
           "schema"]
