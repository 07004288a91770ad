#!/usr/bin/env bash
# README command 1: set up, build, and run the main job on the embedded default map.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh
./build/envlight "$@"
