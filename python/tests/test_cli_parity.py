"""The package gives the CLI's results: its JSON byte for byte, every export format, the report."""

import json
import warnings

import pytest

import envlight
from conftest import DATA, MAPS


# The CLI on a CPU device (lavapipe, as in CI) or with --cpu runs the same core code; --cpu
# makes the comparison independent of the machine's Vulkan device.
@pytest.mark.parametrize(
    "method,split,count,centroid,weighting",
    [
        ("variance", "greedy", 64, "sphere", "exact"),
        ("median", "greedy", 37, "sphere", "exact"),
        ("variance", "dfs", 16, "thetaphi", "exact"),
        ("median", "dfs", 32, "thetaphi", "report"),
        ("variance", "greedy", 1, "sphere", "report"),
    ],
)
def test_json_equals_cli_json_byte_for_byte(cli, tmp_path, method, split, count, centroid, weighting):
    path = DATA / "city.exr"
    out = tmp_path / "cli.json"
    # The Python API gives the papers' lights: the CLI's --refit none (its default refits).
    r = cli("--cpu", "--weighting", weighting, "lights", path, "--method", method, "--split", split,
        "--count", count, "--centroid", centroid, "--refit", "none", "-o", out)
    image = _load_quiet(path)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        ls = envlight.lights(image, method, count, split, centroid, refit="none", weighting=weighting,
                             source=str(path))
    # The CLI's stderr warning (fewer lights than asked) is the Python warning.
    cli_warnings = [l.split(": ", 2)[2] for l in r.stderr.splitlines() if "requested" in l]
    assert [str(x.message) for x in w] == cli_warnings
    assert ls.to_json() == out.read_text()
    assert len(ls) == json.loads(out.read_text())["count_produced"]


def _load_quiet(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", envlight.EnvlightWarning)
        return envlight.load_map(path)


@pytest.mark.parametrize("name", MAPS)
def test_every_test_map_matches_the_cli_default_run(cli, tmp_path, name):
    # The CLI's defaults (variance, greedy, sphere; count 16 there, 64 here: pass it).
    path = DATA / name
    out = tmp_path / "cli.json"
    cli("--cpu", "lights", path, "--count", 64, "-o", out)  # the CLI's default refit, as lights()'
    ls = envlight.lights(_load_quiet(path), source=str(path))
    assert ls.refit == "irradiance"
    assert ls.to_json() == out.read_text()
    papers = tmp_path / "papers.json"
    cli("--cpu", "lights", path, "--count", 64, "--refit", "none", "-o", papers)
    assert envlight.lights(_load_quiet(path), refit="none", source=str(path)).to_json() == papers.read_text()


@pytest.mark.parametrize("fmt,ext", sorted(envlight.FORMATS.items()))
def test_save_writes_the_cli_export_of_every_format(cli, tmp_path, fmt, ext):
    path = DATA / "studio.exr"
    out = tmp_path / f"cli{ext}"
    cli("--cpu", "lights", path, "--count", 24, "--format", fmt, "--lux-per-unit", 683, "--refit", "none", "-o", out)
    ls = envlight.lights(_load_quiet(path), count=24, refit="none", source=str(path))
    explicit = tmp_path / f"py_explicit.{fmt}.out"
    ls.save(explicit, format=fmt, lux_per_unit=683)
    inferred = tmp_path / f"py_inferred{ext}"
    ls.save(str(inferred), lux_per_unit=683)
    assert explicit.read_bytes() == inferred.read_bytes()
    # usda too: both measure each light's energy radius (its inputs:angle) in the one pipeline.
    assert explicit.read_bytes() == out.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([out.name, explicit.name, inferred.name])


def test_formats_are_the_clis(cli):
    # The CLI's --format help lists the same names (one core table, kExportFormats).
    assert {"json", "gltf", "pbrt", "mitsuba"} <= set(envlight.FORMATS)
    r = cli("lights", "x.exr", "--format", "nonsense", check=False)
    assert r.returncode == 2
    for name in envlight.FORMATS:
        assert name in r.stderr


def test_formats_constant_lists_what_save_accepts(tmp_path, studio):
    ls = envlight.lights(studio, count=4)
    for fmt in envlight.FORMATS:
        ls.save(tmp_path / f"x.{fmt}", format=fmt)
    assert len(list(tmp_path.iterdir())) == len(envlight.FORMATS)


def test_irradiance_error_is_the_cli_report_line(cli, tmp_path):
    path = DATA / "forest.exr"
    r = cli("--cpu", "lights", path, "--count", 32, "--method", "median", "--report", "--refit", "none",
            "--normals", 512, "-o", tmp_path / "x.json")
    report = [l for l in r.stdout.splitlines() if "irradiance rel-RMS" in l]
    assert len(report) == 1
    image = _load_quiet(path)
    ls = envlight.lights(image, "median", 32, refit="none")
    assert report[0] == f"{path}: {ls.irradiance_error(image, normals=512)}"


def test_load_map_warns_with_the_cli_repair_line(cli):
    path = DATA / "city.exr"
    r = cli("--cpu", "lights", path, "--count", 1)
    cli_line = [l for l in r.stderr.splitlines() if "repaired" in l]
    assert len(cli_line) == 1
    with pytest.warns(envlight.EnvlightWarning) as w:
        _, info = envlight.load_map(path, return_info=True)
    assert [str(x.message) for x in w] == [cli_line[0].removeprefix("envlight: ")]
    assert info["negative"] > 0 and info["nan"] == 0 and info["infinite"] == 0
    assert info["format"].startswith("OpenEXR")


def test_clamped_count_warns_with_the_core_message():
    import numpy as np

    image = np.ones((4, 8, 3), np.float32)
    with pytest.warns(envlight.EnvlightWarning, match="requested 100 lights, the map yields at most 32"):
        ls = envlight.lights(image, count=100)
    assert len(ls) == 32


@pytest.mark.parametrize("count", [10**9, 2**31, 2**62])
def test_huge_counts_are_capped_with_a_warning_as_on_the_command_line(cli, tmp_path, count):
    import numpy as np

    image = np.ones((16, 32, 3), np.float32)
    with pytest.warns(envlight.EnvlightWarning, match=f"requested {count} lights, the map yields at most 512"):
        ls = envlight.lights(image, count=count)
    assert len(ls) == 512 and ls.count_requested == count
    path = tmp_path / "flat.exr"
    cli("convert", "builtin:sky:32x16", "-o", path)
    r = cli("--cpu", "lights", path, "--count", count, "-o", tmp_path / "x.json")
    assert f"requested {count} lights, the map yields at most 512" in r.stderr


def test_a_black_map_warns_on_both_front_ends(cli, tmp_path):
    import numpy as np

    with pytest.warns(envlight.EnvlightWarning, match="the map is black"):
        ls = envlight.lights(np.zeros((16, 32, 3), np.float32), count=8)
    assert len(ls) == 8 and float(ls.rgb.sum()) == 0.0
    path = tmp_path / "black.pfm"  # PFM: a header and the floats, written here without the package
    path.write_bytes(b"PF\n32 16\n-1.0\n" + np.zeros((16, 32, 3), "<f4").tobytes())
    r = cli("--cpu", "lights", path, "--count", 8, "-o", tmp_path / "x.json")
    assert "the map is black (no positive radiance): every light has zero power" in r.stderr


def test_defaults_are_one_set_the_clis_and_what_lights_uses(cli):
    import re

    import numpy as np

    d = envlight.DEFAULTS
    assert set(d) == {"method", "count", "split", "centroid", "refit"}
    help_text = cli("lights", "--help").stdout
    for option in ("method", "split", "refit", "centroid", "count"):
        m = re.search(rf"--{option} \S*=(\S+)", help_text)
        assert m and m.group(1) == str(d[option]), (option, help_text)
    with pytest.warns(envlight.EnvlightWarning):  # 64 lights asked of a 32-pixel map
        ls = envlight.lights(np.ones((4, 8, 3), np.float32))
    assert (ls.method, ls.count_requested, ls.split, ls.centroid, ls.refit) == (
        d["method"], d["count"], d["split"], d["centroid"], d["refit"])
