"""The table's schema: one row per (map, method, count, refit), version SCHEMA_VERSION.

docs/dataset.md documents every column; change both together and bump SCHEMA_VERSION when a
column is added, removed or changes meaning (a run refuses a table of another version).
"""

import pyarrow as pa

SCHEMA_VERSION = 1

# Parquet key-value metadata of every partition file.
META_SCHEMA_VERSION = b"envlight.dataset.schema_version"
META_ENVLIGHT_VERSION = b"envlight.version"

_vec3 = pa.list_(pa.float64(), 3)
_vec4 = pa.list_(pa.float64(), 4)
_ivec4 = pa.list_(pa.int32(), 4)

FIELDS = [
    # The map.
    ("map_path", pa.string()),         # absolute path, or the fsspec URL as listed
    ("map_name", pa.string()),         # its file name
    ("file_bytes", pa.int64()),        # the file's size
    ("sha256", pa.string()),           # hex SHA-256 of the file's bytes (null if it could not be read)
    ("format", pa.string()),           # load_map's info['format'], e.g. "OpenEXR half RGB ZIP scanline"
    ("width", pa.int32()),             # the lat-long array the lights come from
    ("height", pa.int32()),
    ("projection", pa.string()),       # info['layout']: the file's layout ...
    ("detected_by", pa.string()),      # ... and how it was told
    ("source_width", pa.int32()),      # the file's own size (differs when resampled)
    ("source_height", pa.int32()),
    ("resampled", pa.bool_()),
    ("repaired_nan", pa.int64()),      # the loader's repairs (set to 0)
    ("repaired_negative", pa.int64()),
    # The parameters (with the key, sha256, what a rerun checks).
    ("method", pa.string()),           # 'variance' or 'median'
    ("count", pa.int32()),             # lights asked for
    ("refit", pa.string()),            # 'irradiance' or 'none'
    ("split", pa.string()),            # 'greedy' (the sets are nested)
    ("centroid", pa.string()),         # 'sphere'
    ("weighting", pa.string()),        # 'exact'
    # The lights (LightSet's arrays, in its order).
    ("count_produced", pa.int32()),
    ("directions", pa.list_(_vec3)),   # unit vectors toward the lights (+Y up, map centre +Z)
    ("rgb", pa.list_(_vec3)),          # radiance x solid angle per region (map units)
    ("solid_angle", pa.list_(pa.float64())),
    ("bounds", pa.list_(_vec4)),       # theta_min, theta_max, phi_min, phi_max of each region
    ("regions", pa.list_(_ivec4)),     # half-open pixel boxes x0, y0, x1, y1
    # The irradiance error (IrradianceReference(image).error(set), the CLI's --report).
    ("irradiance_rel_rms", pa.float64()),
    ("irradiance_max_rel", pa.float64()),
    ("irradiance_bias", pa.float64()),
    ("irradiance_rel_rms_rgb", _vec3),
    ("irradiance_normals", pa.int32()),
    ("irradiance_block_size", pa.int32()),
    # Timings, seconds (load and reference once per map, repeated in its rows).
    ("read_seconds", pa.float64()),    # reading + hashing the bytes
    ("load_seconds", pa.float64()),    # load_map
    ("reference_seconds", pa.float64()),  # IrradianceReference(image)
    ("lights_seconds", pa.float64()),  # lights() for the largest count of (method, refit); at_count(n) for the others
    ("error_seconds", pa.float64()),   # reference.error(set)
    # Where and what.
    ("worker", pa.string()),           # the Dask worker's address
    ("peak_rss_bytes", pa.int64()),    # the worker process's peak resident memory so far
    ("warnings", pa.list_(pa.string())),  # EnvlightWarning lines (loader repairs, fewer lights than asked)
    ("envlight_version", pa.string()),
    ("schema_version", pa.int32()),
    ("error", pa.string()),            # null when fine; else the one-line reason (no lights then)
]

NAMES = [name for name, _ in FIELDS]


def schema(envlight_version):
    return pa.schema(
        [pa.field(n, t) for n, t in FIELDS],
        metadata={META_SCHEMA_VERSION: str(SCHEMA_VERSION).encode(), META_ENVLIGHT_VERSION: envlight_version.encode()},
    )


def key(row):
    """A row's resume key: the map's hash (its path where it has none) and the parameters."""
    ident = ("sha256", row["sha256"]) if row["sha256"] is not None else ("path", row["map_path"])
    return ident + (row["method"], int(row["count"]), row["refit"])
