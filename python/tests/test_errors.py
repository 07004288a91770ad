"""Every bad argument raises TypeError/ValueError/InputError with a clear one-line message."""

import os

import numpy as np
import pytest

import envlight
from conftest import DATA, random_map

IMAGE = random_map(16, 32)


@pytest.mark.parametrize(
    "image,exc,match",
    [
        ([[[1.0, 1.0, 1.0]]], TypeError, "image must be an .H, W, 3. float32 or float64 array, got list"),
        ("city.exr", TypeError, "got str"),
        (None, TypeError, "got NoneType"),
        (np.ones((4, 8, 3), np.int64), TypeError, "dtype must be float32 or float64, got int64"),
        (np.ones((4, 8, 3), np.float16), TypeError, "got float16"),
        (np.ones((4, 8, 3), np.uint8), TypeError, "got uint8"),
        (np.ones((4, 8, 3), np.complex64), TypeError, "got complex64"),
        (np.ones((4, 8), np.float32), ValueError, r"shape \(H, W, 3\).*got shape \(4, 8\)"),
        (np.ones((4, 8, 4), np.float32), ValueError, r"got shape \(4, 8, 4\); drop alpha"),
        (np.ones((2, 4, 8, 3), np.float32), ValueError, "got shape"),
        (np.ones((0, 8, 3), np.float32), ValueError, "image is empty"),
        (np.ones((4, 0, 3), np.float32), ValueError, "image is empty"),
    ],
)
def test_bad_images(image, exc, match):
    with pytest.raises(exc, match=match):
        envlight.lights(image)


@pytest.mark.parametrize(
    "value,what",
    [(np.nan, "1 NaN, 0 negative and 0 \\+Inf"), (-0.5, "0 NaN, 1 negative"), (np.inf, "1 \\+Inf"), (-np.inf, "1 negative")],
)
def test_invalid_pixels_raise_by_default_and_name_the_first(value, what):
    im = IMAGE.copy()
    im[2, 5, 1] = value
    with pytest.raises(ValueError, match=what + ".*row 2, column 5, channel 1.*invalid='repair'"):
        envlight.lights(im)


def test_float64_beyond_float32_range_is_refused_or_clamped():
    im = IMAGE.astype(np.float64)
    im[1, 1, 0] = 1e300
    with pytest.raises(ValueError, match="beyond float32's range"):
        envlight.lights(im)
    with pytest.warns(envlight.EnvlightWarning, match="clamped 1 infinite value"):
        ls = envlight.lights(im, invalid="repair")
    assert np.isfinite(ls.rgb).all()


def test_repair_equals_a_manual_repair():
    im = IMAGE.copy()
    im[0, 0] = [np.nan, -3, np.inf]
    with pytest.warns(envlight.EnvlightWarning):
        repaired = envlight.lights(im, invalid="repair", count=8)
    manual = im.copy()
    manual[0, 0] = [0, 0, np.max(IMAGE[..., 2])]
    assert repaired.to_json() == envlight.lights(manual, count=8).to_json()


@pytest.mark.parametrize(
    "kwargs,exc,match",
    [
        ({"method": "mediancut"}, ValueError, "method must be 'median' or 'variance', got 'mediancut'"),
        ({"method": 1}, TypeError, "method must be a str, got int"),
        ({"count": 0}, ValueError, r"count must be >= 1 \(got 0\)"),
        ({"count": -5}, ValueError, r"count must be >= 1 \(got -5\)"),
        ({"count": 2**63}, ValueError, r"count must be <= 9223372036854775807 \(got 9223372036854775808\)"),
        ({"count": 2**80}, ValueError, r"count must be <= 9223372036854775807 \(got 1208925819614629174706176\)"),
        ({"count": 2.0}, TypeError, "count must be an int, got float"),
        ({"count": "8"}, TypeError, "count must be an int, got str"),
        ({"count": True}, TypeError, "count must be an int, got bool"),
        ({"count": None}, TypeError, "count must be an int, got NoneType"),
        ({"split": "bfs"}, ValueError, "split must be 'greedy' or 'dfs'"),
        ({"split": "dfs", "count": 6}, ValueError, "the dfs split gives 2\\^k lights; 6 is not a power of two"),
        ({"centroid": "mean"}, ValueError, "centroid must be 'sphere' or 'thetaphi'"),
        ({"weighting": "sin"}, ValueError, "weighting must be 'exact' or 'report'"),
        ({"refit": "nnls"}, ValueError, "refit must be 'irradiance' or 'none', got 'nnls'"),
        ({"refit": False}, TypeError, "refit must be a str"),
        ({"invalid": "ignore"}, ValueError, "invalid must be 'raise' or 'repair'"),
        ({"invalid": None}, TypeError, "invalid must be a str"),
        ({"source": 3}, TypeError, "source must be a str"),
    ],
)
def test_bad_options(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        envlight.lights(IMAGE, **kwargs)


def test_numpy_integers_are_counts():
    assert len(envlight.lights(IMAGE, count=np.int64(5))) == 5


def test_unknown_keyword_is_a_type_error():
    with pytest.raises(TypeError):
        envlight.lights(IMAGE, colour="red")


@pytest.mark.parametrize("n,exc", [(0, ValueError), (9, ValueError), (-1, ValueError), (1.5, TypeError), ("2", TypeError)])
def test_bad_at_count(n, exc):
    with pytest.raises(exc, match="n must be|at_count"):
        envlight.lights(IMAGE, count=8).at_count(n)


def test_at_count_of_a_dfs_set_is_refused():
    with pytest.raises(ValueError, match="at_count needs a greedy set"):
        envlight.lights(IMAGE, split="dfs", count=8).at_count(4)


def test_set_methods_refuse_another_maps_size():
    ls = envlight.lights(IMAGE, count=4)
    other = random_map(16, 33)
    with pytest.raises(ValueError, match="image is 33x16 .* from a 32x16 map"):
        ls.irradiance_error(other)
    with pytest.raises(ValueError, match="image is 33x16"):
        ls.preview(other)


@pytest.mark.parametrize(
    "kwargs,exc,match",
    [
        ({"normals": 8}, ValueError, r"normals must be in \[16, 1048576\]"),
        ({"normals": 4096.0}, TypeError, "normals must be an int"),
        ({"invalid": "x"}, ValueError, "invalid must be"),
    ],
)
def test_bad_irradiance_options(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        envlight.lights(IMAGE, count=4).irradiance_error(IMAGE, **kwargs)


@pytest.mark.parametrize(
    "kwargs,exc,match",
    [
        ({"exposure": 0}, ValueError, "exposure must be a finite number > 0"),
        ({"exposure": float("nan")}, ValueError, "exposure must be"),
        ({"exposure": "bright"}, TypeError, "exposure must be a number"),
        ({"max_width": -1}, ValueError, "max_width must be >= 0"),
    ],
)
def test_bad_preview_options(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        envlight.lights(IMAGE, count=4).preview(IMAGE, **kwargs)


def test_module_irradiance_error_checks_its_lights():
    with pytest.raises(ValueError, match="directions has 2 rows but rgb has 1"):
        envlight.irradiance_error(IMAGE, [[0, 1, 0], [1, 0, 0]], [[1, 1, 1]])
    with pytest.raises(ValueError, match=r"directions\[0\] is zero"):
        envlight.irradiance_error(IMAGE, [[0, 0, 0]], [[1, 1, 1]])
    with pytest.raises(ValueError, match=r"rgb\[0\] is not finite"):
        envlight.irradiance_error(IMAGE, [[0, 1, 0]], [[1, np.nan, 1]])
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        envlight.irradiance_error(IMAGE, [0, 1, 0], [1, 1, 1])
    with pytest.raises(TypeError, match=r"directions must be an \(N, 3\) array of numbers"):
        envlight.irradiance_error(IMAGE, [["a", "b", "c"]], [[1, 1, 1]])


def test_save_errors_leave_no_file(tmp_path):
    ls = envlight.lights(IMAGE, count=4)
    with pytest.raises(ValueError, match="cannot tell the format from .*x.txt.*'json', 'gltf', 'pbrt', 'mitsuba'"):
        ls.save(tmp_path / "x.txt")
    with pytest.raises(ValueError, match="format must be one of"):
        ls.save(tmp_path / "x.json", format="obj")
    with pytest.raises(TypeError, match="format must be a str"):
        ls.save(tmp_path / "x.json", format=1)
    with pytest.raises(TypeError, match="path must be a str or os.PathLike, got int"):
        ls.save(3)
    with pytest.raises(ValueError, match="lux_per_unit must be a finite number > 0"):
        ls.save(tmp_path / "x.gltf", lux_per_unit=0)
    with pytest.raises(envlight.InputError, match="nowhere/x.json"):
        ls.save(tmp_path / "nowhere" / "x.json")
    assert list(tmp_path.iterdir()) == []


def test_save_replaces_an_existing_file_whole(tmp_path):
    target = tmp_path / "lights.json"
    target.write_text("old")
    envlight.lights(IMAGE, count=4).save(target)
    assert target.read_text().startswith("{") and sorted(os.listdir(tmp_path)) == ["lights.json"]


def test_load_map_errors_are_input_errors_with_the_cli_line(tmp_path):
    with pytest.raises(envlight.InputError, match="no such file") as e:
        envlight.load_map(tmp_path / "missing.exr")
    assert isinstance(e.value, OSError) and isinstance(e.value, ValueError)
    junk = tmp_path / "junk.exr"
    junk.write_bytes(b"not a map at all" * 10)
    with pytest.raises(envlight.InputError, match="junk.exr"):
        envlight.load_map(junk)
    truncated = tmp_path / "truncated.exr"
    truncated.write_bytes((DATA / "studio.exr").read_bytes()[:5000])
    with pytest.raises(envlight.InputError, match="truncated.exr"):
        envlight.load_map(truncated)
    with pytest.raises(envlight.InputError):
        envlight.load_map(tmp_path)  # a folder
    with pytest.raises(TypeError, match="path must be a str or os.PathLike"):
        envlight.load_map(None)
    with pytest.raises(TypeError, match="clamp_inf must be a bool"):
        envlight.load_map(DATA / "studio.exr", clamp_inf=1)


def test_radiance_hdr_with_a_bad_header_is_an_input_error(tmp_path):
    bad = tmp_path / "bad.hdr"
    bad.write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 99999999 +X 99999999\n")
    with pytest.raises(envlight.InputError, match="bad.hdr"):
        envlight.load_map(bad)


def test_truncated_files_never_crash(tmp_path):
    data = (DATA / "studio.exr").read_bytes()
    for n in range(0, len(data), max(1, len(data) // 97)):
        p = tmp_path / f"t{n}.exr"
        p.write_bytes(data[:n])
        with pytest.raises(envlight.InputError):
            envlight.load_map(p)


def test_irradiance_reference_refuses_mismatched_sets():
    ref = envlight.IrradianceReference(IMAGE, normals=64)
    with pytest.raises(ValueError, match="another size"):
        ref.error(envlight.lights(random_map(16, 34), count=2, projection="latlong"))
    with pytest.raises(ValueError, match="weighting differs"):
        ref.error(envlight.lights(IMAGE, count=2, weighting="report"))
    with pytest.raises(TypeError, match="takes no rgb"):
        ref.error(envlight.lights(IMAGE, count=2), [[1, 1, 1]])
    with pytest.raises(TypeError, match="takes a LightSet, or directions and rgb"):
        ref.error([[0, 1, 0]])
    with pytest.raises(ValueError, match="normals must be in"):
        envlight.IrradianceReference(IMAGE, normals=0)
    with pytest.raises(TypeError, match="image must be"):
        envlight.IrradianceReference([1, 2, 3])


def test_stubs_and_docstrings_describe_the_runtime_api():
    import ast
    import pathlib

    stub = ast.parse((pathlib.Path(envlight.__file__).parent / "_envlight.pyi").read_text())
    declared = {n.name: n for n in stub.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    public = {n for n in envlight.__all__ if n not in ("FORMATS", "DEFAULTS")}  # constants, not defs
    assert public == set(declared)
    for name, node in declared.items():
        obj = getattr(envlight, name)
        if isinstance(node, ast.FunctionDef):
            stub_args = [a.arg for a in node.args.args + node.args.kwonlyargs]
            # nanobind's docstrings open with the signature the module reports.
            runtime_sig = ast.parse("def " + obj.__doc__.splitlines()[0] + ": ...").body[0].args
            assert stub_args == [a.arg for a in runtime_sig.args + runtime_sig.kwonlyargs], name
        elif not issubclass(obj, BaseException):
            members = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
            runtime = {m for m in dir(obj) if not m.startswith("_")}
            assert members - {"__init__", "__len__", "__getitem__", "__iter__", "__str__", "__repr__"} == runtime, name
    doc = envlight.lights.__doc__
    for word in ("method", "count", "split", "centroid", "weighting", "invalid", "LightSet", "Raises"):
        assert word in doc
    assert "nested" in envlight.LightSet.at_count.__doc__
