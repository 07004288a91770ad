"""Shared fixtures: the test maps, the CLI binary, a temporary folder per test."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import envlight

REPO = pathlib.Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"
MAPS = ["city.exr", "forest.exr", "interior.exr", "studio.exr"]


def cli_binary():
    return pathlib.Path(os.environ.get("ENVLIGHT_CLI", REPO / "build" / "envlight"))


@pytest.fixture(scope="session")
def cli():
    """Runs `envlight ARGS...` (the C++ CLI) and returns the CompletedProcess.

    tools/test.sh builds the CLI first and sets ENVLIGHT_REQUIRE_CLI=1, so there a missing
    binary fails the comparison tests instead of skipping them.
    """
    exe = cli_binary()
    if not exe.exists():
        if os.environ.get("ENVLIGHT_REQUIRE_CLI") == "1":
            pytest.fail(f"{exe} is missing (build it with tools/build.sh)")
        pytest.skip(f"{exe} is missing: build the CLI (tools/build.sh) to compare with it")

    def run(*args, check=True):
        r = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, timeout=300)
        if check and r.returncode != 0:
            raise AssertionError(f"envlight {' '.join(map(str, args))} exited {r.returncode}: {r.stderr}")
        return r

    return run


@pytest.fixture(scope="session")
def city():
    """tests/data/city.exr (1024x512) as loaded by load_map (its repairs warn once here)."""
    with pytest.warns(envlight.EnvlightWarning):
        return envlight.load_map(DATA / "city.exr")


@pytest.fixture(scope="session")
def studio():
    """tests/data/studio.exr (its 3 repaired values warn here)."""
    with pytest.warns(envlight.EnvlightWarning):
        return envlight.load_map(DATA / "studio.exr")


def random_map(h, w, seed=1, dtype=np.float32):
    """Log-normal radiance with a few hot pixels: many distinct cut costs, no ties."""
    rng = np.random.default_rng(seed)
    im = np.exp(rng.normal(0.0, 1.0, (h, w, 3)))
    im[rng.integers(0, h, 5), rng.integers(0, w, 5)] *= 200.0
    return im.astype(dtype)
