#!/usr/bin/env bash
# README command 2: set up, build, and run the whole test suite:
#   1. every test (CPU and GPU, Vulkan validation layers on) with ctest;
#   2. the CPU tests again under AddressSanitizer + UndefinedBehaviorSanitizer;
#   3. the Python package: `pip install .` into a fresh venv, then its pytest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 600

cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DENVLIGHT_VULKAN=OFF -DENVLIGHT_WERROR=ON \
      -DENVLIGHT_SANITIZE=address,undefined -DCMAKE_CXX_FLAGS=-O1
cmake --build build-asan
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ASAN_OPTIONS=detect_leaks=1 \
  ctest --test-dir build-asan --output-on-failure -j "$(nproc)" --timeout 900

# The Python package as a user installs it (README "Python"): a venv (Debian's python3 is
# externally managed, PEP 668), `pip install .` (builds envlight_core + the module only, from
# PyPI's scikit-build-core and nanobind), then pytest, which compares with build/envlight.
rm -rf build-venv build-py
python3 -m venv build-venv
build-venv/bin/python -m pip install --quiet --config-settings=build-dir=build-venv/wheel-build ".[test]"
# pytest exits 5 when it collects nothing; set -e fails the suite then, as it should.
ENVLIGHT_REQUIRE_CLI=1 build-venv/bin/python -m pytest -q -p no:cacheprovider python/tests
