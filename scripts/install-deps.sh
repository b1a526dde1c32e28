#!/usr/bin/env bash
# Installs the Debian 12 packages calidem builds and tests with (only those missing); matplotlib
# and numpy draw the report figures (calidem plot, scripts/plot_report.py), h5py reads calibration
# histories for them; jsonschema checks the report files against their schemas (docs/schemas/; test
# cli:report-schemas); strace injects the kills and I/O errors of the fault tests; mkdocs builds the
# documentation site (docs/, mkdocs.yml; test cli:docs-site). python3-sklearn and python3-emcee are
# test-only: the references that the Gaussian process and the ensemble sampler are checked against
# (tests/search/, run with /usr/bin/python3). libopenmpi-dev and openmpi-bin: the MPI evaluation pool
# (mpirun -np N calidem calibrate; optional, calidem builds without it) and its tests (label mpi).
set -euo pipefail
packages=(build-essential cmake ninja-build git libeigen3-dev libnlopt-cxx-dev libhdf5-dev nlohmann-json3-dev
          doctest-dev libcli11-dev libssl-dev strace clang-format python3-matplotlib python3-numpy python3-h5py
          python3-jsonschema mkdocs python3-sklearn python3-emcee libopenmpi-dev openmpi-bin)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
echo "installing: ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
