#!/usr/bin/env bash
# Installs what oedo needs, builds it, and runs the main job: the default scene's compaction.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
./build/oedo run -o compaction.h5 "$@"
