#!/bin/sh
# Twin test of issue 30 (section 4) on the analytic stand-in: 20 synthetic data sets from known
# parameters (surface energy 9 J/m^2, sliding friction 0.45, k1 1.5e5 N/m^1.5) plus Gaussian noise
# of each lab point's stated uncertainty, each calibrated with the Bayesian search (60 evaluations)
# and its posterior; writes how often the 95 % intervals cover the truth, per parameter, to
# reports/twin/coverage.json. It is the unit test "twin test: ..." of tests/calib/
# test_bayes_search.cpp with 20 sets instead of 5 (the data sets, studies and checks are its).
#
#   scripts/twin_test.sh [BUILD_DIR]          (default build)
set -eu
build=${1:-build}
mkdir -p reports/twin
CALIDEM_TWIN_SETS=${SETS:-20} CALIDEM_TWIN_OUT=reports/twin/coverage.json \
  "$build/tests/calidem_calib_tests" --test-case="twin test*" --success=false
echo "coverage -> reports/twin/coverage.json"
