#!/usr/bin/env bash
# Scaling of the MPI evaluation pool (issue 30): a sensitivity study of the analytic stand-in
# whose every evaluation sleeps DELAY seconds (no CPU, so the figures measure the pool and not the
# cores: oversubscribing a small machine is fine), POINTS Latin-hypercube design points, all
# independent, under `mpirun --oversubscribe -np N` for N in RANKS (N - 1 workers). Prints, per N,
# the wall time of the whole command, evaluations per second, the ratio to linear scaling
# (W workers: W / DELAY evaluations per second) and the overhead per evaluation, (wall - ideal) /
# rounds with ideal = rounds x DELAY and rounds = ceil(POINTS / W); also with the start-up cost
# taken out, measured by the same command on the same study without the delay. Asserts nothing.
#
#   scripts/pool_bench.sh [WORK_DIR]
#   env: CALIDEM (default build/calibration/calidem), RANKS ("2 3 5 9 17"), POINTS (32), DELAY (2)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
work=${1:-/tmp/calidem_pool_bench}
calidem=$(realpath "${CALIDEM:-$root/build/calibration/calidem}")
ranks=${RANKS:-2 3 5 9 17}
points=${POINTS:-32}
delay=${DELAY:-2}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 CALIDEM_PYTHON=/nonexistent
rm -rf "$work" && mkdir -p "$work"
cd "$root"

study() { # NAME DELAY_S
  cat >"$work/$1.json" <<JSON
{
  "comment": "pool benchmark (scripts/pool_bench.sh): the stand-in, $points LHS points, ${2} s each",
  "name": "$1", "model": "standin", "standin": {"delay_s": $2}, "seed": 1,
  "sigma_1_kPa": [20, 60, 100], "k0_stress_kPa": 50,
  "parameters": [
    {"name": "surface_energy", "unit": "J/m^2", "lower": 4, "upper": 30},
    {"name": "k1", "unit": "N/m^1.5", "lower": 3e4, "upper": 3e5, "scale": "log"},
    {"name": "sliding_friction", "unit": "1", "lower": 0.2, "upper": 1.0}
  ],
  "lhs": {"samples": $points, "seed": 2}
}
JSON
}
study pool_bench "$delay"
study pool_bench_nodelay 0

wall() { # NP STUDY: seconds of the whole mpirun command
  local t0 t1
  t0=$(date +%s.%N)
  mpirun --oversubscribe -np "$1" "$calidem" sensitivity "$work/$2.json" --runs "$work/runs" \
    --reports "$work/reports-$2-$1" >"$work/log-$2-$1.txt" 2>&1
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l
}

echo "calidem $("$calidem" --help >/dev/null 2>&1; git -C "$root" rev-parse --short HEAD), $(nproc) cores," \
  "$(mpirun --version | head -1); $points points x $delay s; $(date -u +%FT%TZ)"
printf '%5s %7s %9s %9s %11s %9s %11s %10s %11s\n' ranks workers wall_s startup_s evals_per_s vs_linear \
  overhead_s vs_linear* overhead_s*
for np in $ranks; do
  w=$((np - 1))
  startup=$(wall "$np" pool_bench_nodelay)
  t=$(wall "$np" pool_bench)
  cmp=$(/usr/bin/python3 - "$work/reports-pool_bench-$np/sensitivity.json" \
    "$work/reports-pool_bench-2/sensitivity.json" "$root/tests/faults" <<'PY'
import json, sys
sys.path.insert(0, sys.argv[3])
from compare_reports import REPORT_IGNORED, differences
a, b = (json.load(open(f)) for f in sys.argv[1:3])
print("same" if not differences(a, b, ignored=REPORT_IGNORED | {("concurrency",)}) else "DIFFERENT")
PY
)
  /usr/bin/python3 - "$np" "$w" "$t" "$startup" "$points" "$delay" "$cmp" <<'PY'
import math, sys
np_, w, t, s, n, d, cmp = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6]), sys.argv[7]
rounds = math.ceil(n / w)
ideal = rounds * d
rate, linear = n / t, w / d
rate_ex = n / (t - s)
print(f"{np_:5d} {w:7d} {t:9.2f} {s:9.2f} {rate:11.3f} {rate / linear:9.3f} {(t - ideal) / rounds:11.3f} "
      f"{rate_ex / linear:10.3f} {(t - s - ideal) / rounds:11.3f}   report: {cmp} as -np 2's")
PY
done
echo "vs_linear: evaluations/s over W / DELAY; overhead_s: (wall - ideal) / rounds per evaluation round;"
echo "*: with the start-up (the same command without the delay) taken out of the wall time."
