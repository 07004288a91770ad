"""One task per map, run on a Dask worker: read and hash the file once, load it once, then
every (method, count, refit) the table does not hold yet. CPU only (no Vulkan).

Returns a dict: 'status' ('done', 'failed', 'skipped') and 'rows' (dicts in the schema's
columns). A map that cannot be read or loaded is rows with 'error' set, never an exception;
only a read error of a remote (fsspec) URL raises, so that Dask's retries= retries it.

Test-only fault hooks (python/tests/test_dataset.py; never set them otherwise):
  ENVLIGHT_DATASET_TEST_CRASH=TEXT      a map whose file name contains TEXT kills its worker
                                         process (SIGKILL) on every attempt, after loading;
  ENVLIGHT_DATASET_TEST_KILL_ONCE=FILE  the first task that creates FILE (writing its map's
                                         path there) kills its worker the same way, after
                                         loading; every later task goes on normally.
"""

import hashlib
import os
import resource
import shutil
import signal
import sys
import tempfile
import time
import warnings

import envlight

CHUNK = 8 << 20


def one_line(exc):
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def peak_rss():
    """This process's peak resident memory, bytes: Linux's VmHWM (of this process image;
    ru_maxrss would carry a forking parent's over exec), else ru_maxrss."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r if sys.platform == "darwin" else r * 1024


def _worker_address():
    try:
        from distributed import get_worker

        return get_worker().address
    except Exception:  # not on a worker (a direct call)
        return None


def _fault_hooks(path, name):
    crash = os.environ.get("ENVLIGHT_DATASET_TEST_CRASH")
    if crash and crash in name:
        os.kill(os.getpid(), signal.SIGKILL)
    once = os.environ.get("ENVLIGHT_DATASET_TEST_KILL_ONCE")
    if once:
        try:
            fd = os.open(once, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return
        os.write(fd, path.encode())
        os.close(fd)
        os.kill(os.getpid(), signal.SIGKILL)


def _read_local(path, digest):
    with open(path, "rb") as f:
        size = 0
        while True:
            block = f.read(CHUNK)
            if not block:
                return size
            digest.update(block)
            size += len(block)


def _read_url(url, digest, suffix, tmpdir):
    """Streams a remote map into a local temporary file (load_map reads paths), hashing it."""
    import fsspec

    fd, tmp = tempfile.mkstemp(suffix=suffix, prefix="envlight-map-", dir=tmpdir)
    try:
        size = 0
        with fsspec.open(url, "rb") as src, os.fdopen(fd, "wb") as dst:
            while True:
                block = src.read(CHUNK)
                if not block:
                    break
                digest.update(block)
                dst.write(block)
                size += len(block)
        return size, tmp
    except BaseException:
        os.unlink(tmp)
        raise


def base_row(path, sha256=None, file_bytes=None):
    from ._schema import NAMES, SCHEMA_VERSION

    row = dict.fromkeys(NAMES)
    row.update(map_path=path, map_name=os.path.basename(path.rstrip("/")), sha256=sha256, file_bytes=file_bytes,
               envlight_version=envlight.__version__, schema_version=SCHEMA_VERSION, warnings=[])
    return row


def combos(methods, counts, refits):
    return [(m, int(n), r) for m in methods for r in refits for n in counts]


def error_rows(path, message, todo, sha256=None, file_bytes=None, extra=None):
    rows = []
    for method, count, refit in todo:
        row = base_row(path, sha256, file_bytes)
        row.update(extra or {})
        row.update(method=method, count=count, refit=refit, error=message)
        rows.append(row)
    return rows


def process_map(path, methods, counts, refits, done=None, projection=None, normals=4096):
    """The task. `done`: {sha256: set of (method, count, refit)} the table holds for this path."""
    todo = combos(methods, counts, refits)
    is_url = "://" in path
    name = os.path.basename(path.rstrip("/"))
    digest = hashlib.sha256()
    t0 = time.perf_counter()
    tmpdir = tmp = None
    try:
        if is_url:
            tmpdir = tempfile.mkdtemp(prefix="envlight-dataset-")
            size, tmp = _read_url(path, digest, os.path.splitext(name)[1], tmpdir)
            local = tmp
        else:
            try:
                size = _read_local(path, digest)
            except OSError as e:
                return {"status": "failed", "rows": error_rows(path, f"{path}: {e.strerror or one_line(e)}", todo)}
            local = path
        sha = digest.hexdigest()
        read_s = time.perf_counter() - t0
        held = (done or {}).get(sha, set())
        todo = [c for c in todo if c not in held]
        if not todo:
            return {"status": "skipped", "rows": []}
        return _lights_rows(path, local, name, sha, size, read_s, todo, projection, normals)
    finally:
        if tmpdir:
            shutil.rmtree(tmpdir, ignore_errors=True)


def _lights_rows(path, local, name, sha, size, read_s, todo, projection, normals):
    worker = _worker_address()
    caught = []
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always", envlight.EnvlightWarning)
        try:
            image, info = envlight.load_map(local, projection=projection, return_info=True)
        except (envlight.InputError, ValueError) as e:
            msg = one_line(e)
            if local != path:
                msg = msg.replace(local, path)
            return {"status": "failed", "rows": error_rows(path, msg, todo, sha, size, {"worker": worker})}
        caught += [str(x.message).replace(local, path) for x in w]
    load_s = time.perf_counter() - t0
    _fault_hooks(path, name)
    layout = info["layout"]
    files = layout.get("files") or []
    if len(files) > 1 and os.path.abspath(files[0]) != os.path.abspath(local):
        # One face of a six-file set: the set's first file carries its rows.
        return {"status": "skipped", "rows": [], "face_of": files[0]}
    src_w, src_h = layout.get("source_size") or (image.shape[1], image.shape[0])
    common = dict(format=info.get("format"), width=image.shape[1], height=image.shape[0],
                  projection=layout.get("projection"), detected_by=layout.get("detected_by"),
                  source_width=src_w, source_height=src_h, resampled=bool(layout.get("resampled")),
                  repaired_nan=info.get("nan"), repaired_negative=info.get("negative"),
                  worker=worker,
                  read_seconds=read_s, load_seconds=load_s)
    t0 = time.perf_counter()
    ref = envlight.IrradianceReference(image, normals=normals)
    common["reference_seconds"] = time.perf_counter() - t0

    rows = []
    sets = {}
    for method, refit in dict.fromkeys((m, r) for m, _, r in todo):
        wanted = sorted({n for m, n, r in todo if (m, r) == (method, refit)}, reverse=True)
        for count in wanted:
            row = base_row(path, sha, size)
            row.update(common, method=method, count=count, refit=refit)
            try:
                with warnings.catch_warnings(record=True) as w:
                    warnings.simplefilter("always", envlight.EnvlightWarning)
                    t0 = time.perf_counter()
                    big = sets.get((method, refit))
                    if big is not None and count <= len(big):
                        ls = big.at_count(count)
                    else:
                        ls = envlight.lights(image, method, count, refit=refit, source=path)
                        sets.setdefault((method, refit), ls)
                    row["lights_seconds"] = time.perf_counter() - t0
                row["warnings"] = caught + [str(x.message) for x in w]
                t0 = time.perf_counter()
                rep = ref.error(ls)
                row["error_seconds"] = time.perf_counter() - t0
            except Exception as e:  # one parameter set failing is its row's error, not the map's
                row.update(warnings=caught, error=f"{path}: {one_line(e)}")
                rows.append(row)
                continue
            # The set's own options: lights()'s defaults, as the set reports them.
            row.update(split=ls.split, centroid=ls.centroid, weighting=ls.weighting)
            row.update(count_produced=len(ls), directions=ls.directions.tolist(), rgb=ls.rgb.tolist(),
                       solid_angle=ls.solid_angle.tolist(), bounds=ls.bounds.tolist(), regions=ls.regions.tolist(),
                       irradiance_rel_rms=rep.rel_rms, irradiance_max_rel=rep.max_rel, irradiance_bias=rep.bias,
                       irradiance_rel_rms_rgb=list(rep.rel_rms_rgb), irradiance_normals=rep.normals,
                       irradiance_block_size=rep.block_size)
            rows.append(row)
    peak = peak_rss()
    for row in rows:
        row["peak_rss_bytes"] = peak
    order = {c: i for i, c in enumerate(todo)}
    rows.sort(key=lambda r: order[(r["method"], r["count"], r["refit"])])
    return {"status": "done", "rows": rows}
