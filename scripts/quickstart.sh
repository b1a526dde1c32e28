#!/usr/bin/env bash
# Installs what is missing, builds calidem (Release) and runs the main job on the default study.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF
cmake --build build
# The main job: calibrate the surface energy of KPRS at 1 % moisture on a tiny virtual EPT
# (studies/quickstart.json; a few minutes on two cores; resumable: rerun to continue).
./build/calibration/calidem calibrate studies/quickstart.json
