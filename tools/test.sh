#!/usr/bin/env bash
# README command 2: set up, build, and run the whole test suite:
#   1. every test (CPU and GPU, Vulkan validation layers on) with ctest;
#   2. the CPU tests again under AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 600

cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DENVLIGHT_VULKAN=OFF -DENVLIGHT_WERROR=ON \
      -DENVLIGHT_SANITIZE=address,undefined -DCMAKE_CXX_FLAGS=-O1
cmake --build build-asan
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ASAN_OPTIONS=detect_leaks=1 \
  ctest --test-dir build-asan --output-on-failure -j "$(nproc)" --timeout 900
