#!/usr/bin/env bash
# The README's second command: set up, build, and run the whole test suite:
#   1. every test (CPU and GPU, Vulkan validation layers on) with ctest;
#   2. the CPU tests again under AddressSanitizer + UndefinedBehaviorSanitizer;
#   3. the Python package: `pip install .[test,dataset]` into a fresh venv, then its pytest suite;
#   4. the two libFuzzer targets (map loaders, scene loaders) for ENVLIGHT_FUZZ_SECONDS (60)
#      each from their seed corpora: a crash, sanitizer report, hang or leak fails the suite.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 600

cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DENVLIGHT_VULKAN=OFF -DENVLIGHT_WERROR=ON \
      -DENVLIGHT_SANITIZE=address,undefined -DCMAKE_CXX_FLAGS=-O1
cmake --build build-asan
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ASAN_OPTIONS=detect_leaks=1 \
  ctest --test-dir build-asan --output-on-failure -j "$(nproc)" --timeout 900

# The Python package as a user installs it (docs/python.md): a venv (Debian's python3 is
# externally managed, PEP 668), `pip install .` (builds envlight_core + the module only, from
# PyPI's scikit-build-core and nanobind) with the dataset extra (dask[distributed], pyarrow,
# fsspec: test_dataset.py runs a LocalCluster, docs/dataset.md), then pytest, which compares
# with build/envlight.
rm -rf build-venv build-py
python3 -m venv build-venv
build-venv/bin/python -m pip install --quiet --config-settings=build-dir=build-venv/wheel-build ".[test,dataset]"
# pytest exits 5 when it collects nothing; set -e fails the suite then, as it should.
ENVLIGHT_REQUIRE_CLI=1 build-venv/bin/python -m pytest -q -p no:cacheprovider python/tests

# The fuzz targets briefly, so that regressions show (docs/security.md; the long runs are
# done by hand). Their inputs and the scene target's files go to a temporary folder.
fuzz_seconds="${ENVLIGHT_FUZZ_SECONDS:-60}"
if [ "$fuzz_seconds" -gt 0 ]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DENVLIGHT_VULKAN=OFF -DENVLIGHT_FUZZ=ON
  cmake --build build-fuzz --target fuzz_loader fuzz_scene fuzz_pfm
  fuzz_work=$(mktemp -d)
  trap 'rm -rf "$fuzz_work"' EXIT
  mkdir -p "$fuzz_work/map" "$fuzz_work/scene" "$fuzz_work/pfm" "$fuzz_work/tmp"
  TMPDIR="$fuzz_work/tmp" build-fuzz/fuzz_loader "$fuzz_work/map" tools/fuzz/corpus -dict=tools/fuzz/loader.dict \
    -max_total_time="$fuzz_seconds" -rss_limit_mb=2048 -timeout=10 -artifact_prefix="$fuzz_work/" -print_final_stats=1
  TMPDIR="$fuzz_work/tmp" build-fuzz/fuzz_pfm "$fuzz_work/pfm" tools/fuzz/pfm_corpus -dict=tools/fuzz/pfm.dict \
    -max_total_time="$fuzz_seconds" -rss_limit_mb=2048 -malloc_limit_mb=512 -timeout=10 \
    -artifact_prefix="$fuzz_work/" -print_final_stats=1
  TMPDIR="$fuzz_work/tmp" build-fuzz/fuzz_scene "$fuzz_work/scene" tools/fuzz/scene_corpus -dict=tools/fuzz/scene.dict \
    -max_total_time="$fuzz_seconds" -rss_limit_mb=2048 -malloc_limit_mb=512 -timeout=10 \
    -artifact_prefix="$fuzz_work/" -print_final_stats=1
fi
