#!/usr/bin/env bash
# Installs what is missing, builds calidem (Release) and runs the main job on the default study.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF
cmake --build build
# Until the virtual lab tests exist (issue 3), the main job is the kernel demonstration.
./build/calibration/calidem demo
