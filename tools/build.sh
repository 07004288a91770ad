#!/usr/bin/env bash
# Installs the dependencies (idempotent) and builds envlight into build/ (warnings as errors).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DENVLIGHT_WERROR=ON
cmake --build build
