"""envlight.dataset on a real LocalCluster (2 worker processes, 1 thread each): 40 maps with
damaged files, a folder without maps, a glob and a file:// URL; one map crashes its worker on
every try and one worker is killed mid-run; the table is read back and checked against
LightSet.to_json() (and the CLI's JSON where the CLI is built); a rerun skips everything; a
run killed mid-way leaves whole partitions, and its rerun completes the table."""

import json
import logging
import os
import pathlib
import warnings

import numpy as np
import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")
pytest.importorskip("fsspec")

import dask  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402
from distributed import Client, LocalCluster  # noqa: E402

import envlight  # noqa: E402
from envlight import dataset  # noqa: E402
from envlight.dataset.__main__ import main  # noqa: E402
from conftest import random_map  # noqa: E402

METHODS, COUNTS, REFITS = ["variance", "median"], [4, 16], ["irradiance", "none"]
PER_MAP = len(METHODS) * len(COUNTS) * len(REFITS)
CRASH = "crash_me"  # the test-only hook: a map with this in its name kills its worker


def write_pfm(path, image):
    h, w, _ = image.shape
    path.write_bytes(b"PF\n%d %d\n-1.0\n" % (w, h) + np.ascontiguousarray(image[::-1], "<f4").tobytes())


@pytest.fixture(scope="module")
def collection(tmp_path_factory):
    """40 maps: 36 good in nested folders, a glob's 2, a file:// URL's 1, of which 2 damaged
    and 1 that crashes its worker; plus a folder without maps."""
    root = tmp_path_factory.mktemp("collection")
    seed = iter(range(100, 200))
    for sub, n in [("maps/indoor", 18), ("maps/outdoor/day", 10), ("maps/outdoor/night", 6)]:
        (root / sub).mkdir(parents=True)
        for i in range(n):
            h = 32 if i % 3 else 64
            write_pfm(root / sub / f"map_{i:02d}.pfm", random_map(h, 2 * h, seed=next(seed)))
    good = random_map(32, 64, seed=7)
    write_pfm(root / "maps/outdoor" / f"{CRASH}.pfm", good)
    whole = root / "whole.pfm"
    write_pfm(whole, good)
    (root / "maps/indoor/truncated.pfm").write_bytes(whole.read_bytes()[:5000])
    (root / "maps/outdoor/garbage.exr").write_bytes(np.random.default_rng(3).bytes(3000))
    whole.unlink()
    (root / "loose").mkdir()
    for i in range(2):
        write_pfm(root / "loose" / f"loose_{i}.pfm", random_map(32, 64, seed=300 + i))
    (root / "remote").mkdir()
    write_pfm(root / "remote" / "remote.pfm", random_map(32, 64, seed=400))
    (root / "empty" / "deeper").mkdir(parents=True)
    (root / "empty" / "deeper" / "README.txt").write_text("no maps here\n")
    paths = [str(root / "maps"), str(root / "empty"), str(root / "loose" / "*.pfm"),
             (root / "remote" / "remote.pfm").as_uri()]
    return root, paths


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    marker = tmp_path_factory.mktemp("fault") / "killed-once"
    env = {"ENVLIGHT_DATASET_TEST_CRASH": CRASH, "ENVLIGHT_DATASET_TEST_KILL_ONCE": str(marker)}
    # One death is allowed per task: the killed worker's map is retried once and succeeds, the
    # crashing map dies twice and is a KilledWorker. Saturation 1: a dying worker holds one map.
    with dask.config.set({"distributed.scheduler.allowed-failures": 1,
                          "distributed.scheduler.worker-saturation": 1.0}):
        c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, env=env, dashboard_address=":0",
                         silence_logs=logging.CRITICAL)
    client = Client(c)
    yield c, client, marker
    client.close()
    c.close()


@pytest.fixture(scope="module")
def table(collection, cluster, tmp_path_factory):
    _, client, _ = cluster
    out = tmp_path_factory.mktemp("out") / "lights.parquet"
    summary = dataset.run(collection[1], out, methods=METHODS, counts=COUNTS, refits=REFITS, client=client,
                          batch=8, progress=False)
    return out, summary


def read(table_dir):
    return pq.read_table(table_dir).to_pylist()


def test_the_table_has_one_row_per_map_and_parameters_and_no_duplicates(table, cluster):
    out, s = table
    rows = read(out)
    assert (s.maps, s.done, s.failed, s.skipped) == (40, 37, 3, 0)
    assert s.rows == len(rows) == 40 * PER_MAP
    keys = [(r["map_path"], r["method"], r["count"], r["refit"]) for r in rows]
    assert len(set(keys)) == len(keys)
    assert len({r["map_path"] for r in rows}) == 40
    assert any("empty: no maps" in n for n in s.notes)
    assert s.partitions == len(list(out.glob("part-*.parquet"))) >= 5  # batch=8: written as they came
    fine = [r for r in rows if r["error"] is None]
    assert len(fine) == 37 * PER_MAP
    for r in fine:
        assert r["count_produced"] == r["count"] == len(r["directions"]) == len(r["rgb"]) == len(r["bounds"])
        assert r["width"] == 2 * r["height"] and r["projection"] == "latlong" and len(r["sha256"]) == 64
        assert 0 <= r["irradiance_rel_rms"] < 1 and r["lights_seconds"] >= 0 and r["schema_version"] == 1
    assert {r["map_name"] for r in rows if r["map_path"].startswith("file://")} == {"remote.pfm"}


def test_damaged_files_and_a_crashing_map_are_error_rows(table):
    out, s = table
    errors = {r["map_name"]: r["error"] for r in read(out) if r["error"] is not None}
    assert sorted(errors) == ["crash_me.pfm", "garbage.exr", "truncated.pfm"]
    assert all("\n" not in e and e.startswith("/") for e in errors.values())
    assert "KilledWorker" in errors["crash_me.pfm"]
    assert sorted(os.path.basename(p) for p, _ in s.failures) == sorted(errors)
    damaged = [r for r in read(out) if r["map_name"] == "garbage.exr"]
    assert len(damaged) == PER_MAP and damaged[0]["sha256"] and damaged[0]["directions"] is None


def test_a_worker_killed_mid_run_costs_only_its_map_which_is_redone(table, cluster):
    _, _, marker = cluster
    out, _ = table
    killed = marker.read_text()  # the map whose task killed its worker (the hook's first task)
    rows = [r for r in read(out) if r["map_path"] == killed]
    assert CRASH not in killed
    assert len(rows) == PER_MAP and all(r["error"] is None for r in rows)


def _rows_of(out, path, method, count, refit):
    want = (path, method, count, refit)
    rows = [r for r in read(out) if (r["map_path"], r["method"], r["count"], r["refit"]) == want]
    assert len(rows) == 1
    return rows[0]


def _load(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", envlight.EnvlightWarning)
        return envlight.load_map(path)


def _check_against_json(row, doc):
    # The JSON's numbers are printed to round-trip (17 digits): the same doubles.
    lights = doc["lights"]
    assert len(lights) == row["count_produced"] == doc["count_produced"]
    assert row["directions"] == [l["direction"] for l in lights]
    assert row["rgb"] == [l["rgb"] for l in lights]
    assert row["solid_angle"] == [l["solid_angle"] for l in lights]
    b = [l["bounds"] for l in lights]
    assert row["bounds"] == [[x["theta_min"], x["theta_max"], x["phi_min"], x["phi_max"]] for x in b]
    r = [l["region"] for l in lights]
    assert row["regions"] == [[x["x0"], x["y0"], x["x1"], x["y1"]] for x in r]
    assert (row["method"], row["refit"], row["width"], row["height"]) == (doc["method"], doc["refit"], doc["width"],
                                                                          doc["height"])


SAMPLE = [("maps/indoor/map_00.pfm", "variance", 16, "irradiance"),
          ("maps/outdoor/day/map_04.pfm", "median", 4, "none"),
          ("loose/loose_1.pfm", "median", 16, "irradiance")]


@pytest.mark.parametrize("name,method,count,refit", SAMPLE)
def test_rows_are_the_lightsets_of_the_python_api(table, collection, name, method, count, refit):
    out, _ = table
    path = str(collection[0] / name)
    row = _rows_of(out, path, method, count, refit)
    image = _load(path)
    ls = envlight.lights(image, method, count, refit=refit, source=path)
    np.testing.assert_array_equal(row["directions"], ls.directions)
    np.testing.assert_array_equal(row["rgb"], ls.rgb)
    np.testing.assert_array_equal(row["bounds"], ls.bounds)
    np.testing.assert_array_equal(row["regions"], ls.regions)
    assert row["irradiance_rel_rms"] == ls.irradiance_error(image).rel_rms
    _check_against_json(row, json.loads(ls.to_json()))


@pytest.mark.parametrize("name,method,count,refit", SAMPLE)
def test_rows_match_the_cli_json(table, collection, cli, tmp_path, name, method, count, refit):
    out, _ = table
    path = str(collection[0] / name)
    row = _rows_of(out, path, method, count, refit)
    cli("--cpu", "lights", path, "--method", method, "--count", count, "--refit", refit, "-o", tmp_path / "cli.json")
    _check_against_json(row, json.loads((tmp_path / "cli.json").read_text()))


def test_a_rerun_skips_everything_and_drops_a_killed_runs_temporary(table, collection, cluster, capsys):
    out, _ = table
    c, _, _ = cluster
    before = sorted(p.name for p in out.glob("part-*.parquet"))
    stale = out / ".part-dead-00000.parquet.1234abcd.tmp"
    stale.write_bytes(b"PAR1 half a partition")  # what a run killed while writing leaves
    assert len(read(out)) == 40 * PER_MAP  # readers skip it
    rc = main([*collection[1], "-o", str(out), "--scheduler", c.scheduler_address, "--methods", ",".join(METHODS),
               "--counts", ",".join(map(str, COUNTS)), "--refit", ",".join(REFITS), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert "40 maps: 0 done, 0 failed, 40 skipped; 0 rows in 0 new partitions" in err
    assert sorted(p.name for p in out.glob("part-*.parquet")) == before and not stale.exists()


def test_a_rerun_with_a_new_count_adds_only_its_rows(collection, cluster, tmp_path):
    _, client, _ = cluster
    maps = [str(collection[0] / "loose")]
    first = dataset.run(maps, tmp_path / "t", counts=[4], client=client, progress=False)
    second = dataset.run(maps, tmp_path / "t", counts=[4, 8], client=client, progress=False)
    assert (first.done, first.rows, second.done, second.rows) == (2, 2, 2, 2)
    rows = read(tmp_path / "t")
    assert sorted((r["map_name"], r["count"]) for r in rows) == [("loose_0.pfm", 4), ("loose_0.pfm", 8),
                                                                   ("loose_1.pfm", 4), ("loose_1.pfm", 8)]
    # A copy of a held map (same bytes, another path) is computed but not written twice.
    copy = tmp_path / "copy.pfm"
    copy.write_bytes((collection[0] / "loose" / "loose_0.pfm").read_bytes())
    third = dataset.run([*maps, str(copy)], tmp_path / "t", counts=[4, 8], client=client, progress=False)
    assert (third.maps, third.skipped, third.rows) == (3, 3, 0)


def test_every_partition_carries_the_schema_version(table):
    out, _ = table
    for part in out.glob("part-*.parquet"):
        meta = pq.read_schema(part).metadata
        assert meta[b"envlight.dataset.schema_version"] == str(dataset.SCHEMA_VERSION).encode()
        assert pq.read_schema(part).names == [n for n, _ in dataset.FIELDS]


def test_the_documented_loaders_read_the_table(table):
    out, _ = table
    pd = pytest.importorskip("pandas")
    df = pd.read_parquet(out)
    assert len(df) == 40 * PER_MAP and df["error"].notna().sum() == 3 * PER_MAP
    ok = df[df.error.isna()]
    by_n = ok.groupby(["method", "refit", "count"]).irradiance_rel_rms.median()
    assert len(by_n) == PER_MAP and (by_n.xs(16, level="count") < by_n.xs(4, level="count")).all()
    first = ok.iloc[0]
    assert np.stack(ok.directions.iloc[0]).shape == (first["count_produced"], 3)
    try:
        import polars as pl
    except ImportError:
        return
    assert pl.read_parquet(f"{out}/*.parquet").height == len(df)


def test_inputs_expand_folders_globs_and_urls(collection):
    root, paths = collection
    maps, notes = dataset.find_maps(paths)
    assert len(maps) == 40 and len(set(maps)) == 40
    assert maps[-1] == (root / "remote" / "remote.pfm").as_uri()
    assert notes == [f"{root / 'empty'}: no maps (.exr .hdr .pfm) in this folder or below"]
    assert dataset.find_maps([(root / "loose").as_uri()])[0] == [(root / "loose" / f"loose_{i}.pfm").as_uri()
                                                                 for i in range(2)]
    assert dataset.find_maps([str(root / "nothing*.exr")])[1] == [f"{root / 'nothing*.exr'}: matches nothing"]


def test_a_driver_killed_mid_run_leaves_whole_partitions_and_the_rerun_completes(cluster, tmp_path):
    import signal
    import subprocess
    import sys
    import time

    _, client, _ = cluster
    maps = tmp_path / "maps"
    maps.mkdir()
    for i in range(16):
        write_pfm(maps / f"m{i:02d}.pfm", random_map(128, 256, seed=500 + i))
    out = tmp_path / "t"
    # The CLI with its own 1-worker LocalCluster, a partition every 2 maps, killed (SIGKILL,
    # its whole process group: the driver and its cluster) once the first partition is there.
    p = subprocess.Popen([sys.executable, "-m", "envlight.dataset", str(maps), "-o", str(out), "--workers", "1",
                          "--counts", "4,16", "--batch", "2", "--no-progress"], start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 90
        while not list(out.glob("part-*.parquet")) and p.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
    finally:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()
    written = len(read(out)) if out.exists() else 0
    assert p.returncode == -signal.SIGKILL, p.stderr.read()
    assert 0 < written < 16 * 2 and written % 2 == 0  # whole maps, whole partitions
    s = dataset.run([maps], out, counts=[4, 16], client=client, progress=False)
    rows = read(out)
    assert (s.skipped, s.done) == (written // 2, 16 - written // 2)
    assert len(rows) == 32 and len({(r["map_path"], r["count"]) for r in rows}) == 32
