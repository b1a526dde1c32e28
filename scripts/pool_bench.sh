#!/usr/bin/env bash
# Scaling of the MPI evaluation pool (issue 30): a sensitivity study of the analytic stand-in
# whose every evaluation sleeps DELAY seconds (no CPU, so the figures measure the pool and not the
# cores: oversubscribing a small machine is fine), POINTS Latin-hypercube design points, all
# independent, under `mpirun --oversubscribe -np N` for N in RANKS (N - 1 workers). Per N it
# prints the wall time of the whole command and, from the time each progress line arrives, the
# pool's time: from the header line (the pool is up, the study parsed) to the last point's
# answer. From the pool's time: evaluations per second, the ratio to linear scaling (W workers:
# W / DELAY evaluations per second) and the overhead per evaluation, (pool time - ideal) / rounds
# with ideal = rounds x DELAY and rounds = ceil(POINTS / W); the rest of the wall time is MPI's
# start-up, the report and the finalize. Also checks that every report equals -np 2's. Asserts
# nothing.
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

cat >"$work/pool_bench.json" <<JSON
{
  "comment": "pool benchmark (scripts/pool_bench.sh): the stand-in, $points LHS points, $delay s each",
  "name": "pool_bench", "model": "standin", "standin": {"delay_s": $delay}, "seed": 1,
  "sigma_1_kPa": [20, 60, 100], "k0_stress_kPa": 50,
  "parameters": [
    {"name": "surface_energy", "unit": "J/m^2", "lower": 4, "upper": 30},
    {"name": "k1", "unit": "N/m^1.5", "lower": 3e4, "upper": 3e5, "scale": "log"},
    {"name": "sliding_friction", "unit": "1", "lower": 0.2, "upper": 1.0}
  ],
  "lhs": {"samples": $points, "seed": 2}
}
JSON

echo "calidem $(git -C "$root" rev-parse --short HEAD), $(nproc) cores, $(mpirun --version | head -1);" \
  "$points points x $delay s; $(date -u +%FT%TZ)"
printf '%5s %7s %8s %8s %11s %9s %12s\n' ranks workers wall_s pool_s evals_per_s vs_linear overhead_s
for np in $ranks; do
  /usr/bin/python3 - "$np" "$points" "$delay" "$work" "$calidem" "$root/tests/faults" <<'PY'
import json, math, subprocess, sys, time
np_, n, d, work, calidem, faults = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), *sys.argv[4:]
w = np_ - 1
out = f"{work}/reports-{np_}"
cmd = ["mpirun", "--oversubscribe", "-np", str(np_), calidem, "sensitivity", f"{work}/pool_bench.json",
       "--runs", f"{work}/runs", "--reports", out, "--progress", "1"]
t0 = time.monotonic()
start = last = None
with open(f"{work}/log-{np_}.txt", "w") as log, subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) as p:
    for line in p.stdout:
        now = time.monotonic()
        log.write(f"{now - t0:9.3f} {line}")
        if "pool of" in line and start is None:
            start = now
        if ": done, " in line:
            last = now
wall = time.monotonic() - t0
if p.returncode != 0 or start is None or last is None:
    sys.exit(f"-np {np_}: exit {p.returncode}; see {work}/log-{np_}.txt")
sys.path.insert(0, faults)
from compare_reports import REPORT_IGNORED, differences
a, b = (json.load(open(f"{work}/reports-{k}/sensitivity.json")) for k in (np_, 2))
same = "same" if not differences(a, b, ignored=REPORT_IGNORED | {("concurrency",)}) else "DIFFERENT"
pool = last - start
rounds = math.ceil(n / w)
print(f"{np_:5d} {w:7d} {wall:8.2f} {pool:8.2f} {n / pool:11.3f} {n / pool / (w / d):9.3f} "
      f"{(pool - rounds * d) / rounds:12.4f}   report: {same} as -np 2's")
PY
done
echo "pool_s: header line to the last point's answer; vs_linear: evaluations/s over W / DELAY;"
echo "overhead_s: (pool_s - ideal) / rounds, the time each round of evaluations took beyond DELAY."
