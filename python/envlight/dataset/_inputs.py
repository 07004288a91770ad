"""PATHS to a sorted list of maps: files, folders (recursively), globs, fsspec URLs."""

import glob
import os

EXTENSIONS = (".exr", ".hdr", ".pfm")
GLOB_CHARS = set("*?[")


def _is_map(name):
    return name.lower().endswith(EXTENSIONS)


def _local(arg, notes):
    if GLOB_CHARS & set(arg):
        hits = sorted(glob.glob(arg, recursive=True))
        if not hits:
            notes.append(f"{arg}: matches nothing")
        out = []
        for h in hits:
            if os.path.isdir(h):
                out += _walk(h, notes)
            elif _is_map(h):
                out.append(os.path.abspath(h))
        return out
    if os.path.isdir(arg):
        return _walk(arg, notes)
    # A named file is taken as given (missing or not a map: its rows say so).
    return [os.path.abspath(arg)]


def _walk(folder, notes):
    out = []
    for root, dirs, files in os.walk(folder):
        dirs.sort()
        out += [os.path.abspath(os.path.join(root, f)) for f in sorted(files) if _is_map(f)]
    if not out:
        notes.append(f"{folder}: no maps ({' '.join(EXTENSIONS)}) in this folder or below")
    return out


def _url(arg, notes):
    try:
        import fsspec
    except ImportError as e:
        raise SystemExit(f"{arg}: URLs need fsspec (pip install 'envlight[dataset]')") from e
    fs, path = fsspec.core.url_to_fs(arg)
    if GLOB_CHARS & set(path):
        hits = sorted(fs.glob(path))
        if not hits:
            notes.append(f"{arg}: matches nothing")
    elif fs.isdir(path):
        hits = sorted(fs.find(path))
        hits = [h for h in hits if _is_map(h)]
        if not hits:
            notes.append(f"{arg}: no maps ({' '.join(EXTENSIONS)}) in this folder or below")
        return [fs.unstrip_protocol(h) for h in hits]
    else:
        return [arg]
    return [fs.unstrip_protocol(h) for h in hits if _is_map(h)]


def find_maps(paths):
    """(maps, notes): every map PATHS name, in order without duplicates, and one line per
    argument that named none (a folder without maps, a glob that matches nothing)."""
    maps, notes = [], []
    for arg in paths:
        arg = os.fspath(arg)
        maps += _url(arg, notes) if "://" in arg else _local(arg, notes)
    return list(dict.fromkeys(maps)), notes
