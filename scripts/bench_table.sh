#!/bin/sh
# The figures of the README's Performance section: workloads A and B at 1 and 2 threads (median
# of 5 runs each) and the scaling table of workload A over bed sizes. Settled beds are poured
# once and kept in $BEDS (default runs/beds), so a rerun times the same beds and skips the pours.
# Run it on a quiet machine: every other process running makes the figures lower bounds.
#
#   scripts/bench_table.sh [BUILD_DIR]          (default build)
#   SIZES="5000 10000 20000 40000 80000 160000 320000" scripts/bench_table.sh
set -eu
build=${1:-build}
calidem="$build/calibration/calidem"
beds=${BEDS:-runs/beds}
steps=${STEPS:-5000}
sizes=${SIZES-"5000 10000 20000 40000 80000"} # SIZES="" skips the scaling table
mkdir -p "$beds"

echo "== workloads A and B, 20,000 spheres, $steps steps, median of 5"
for w in A B; do
  "$calidem" bench --workload $w --spheres 20000 --steps "$steps" --threads 1,2 --repeat 5 \
    --bed "$beds/$w-20000.h5"
done

# The cores of a virtual machine need not run at one speed (on the benchmark machine the two
# vCPUs, pinned, differed by up to 25 %), so the two-thread figure is also set against the sum
# of what each core does alone: that sum is the ideal two-thread throughput on this machine.
if command -v taskset >/dev/null && [ "${PINNED:-1}" != 0 ]; then
  echo "== workload A, 20,000 spheres, 1 thread pinned to each CPU (taskset), $steps steps, median of 3"
  for cpu in $(seq 0 $(($(nproc) - 1))); do
    echo "-- CPU $cpu"
    taskset -c "$cpu" "$calidem" bench --workload A --spheres 20000 --steps "$steps" --threads 1 --repeat 3 \
      --bed "$beds/A-20000.h5"
  done
fi

# The same number of steps at every size, so that every run sees the same schedule of list
# rebuilds (the platen's half-skin travel, about every 1,400 steps) and body re-sorts (every
# 1,000 steps): with a fixed number of sphere-steps instead, a 320,000-sphere run of 312 steps
# would see none of them and a 5,000-sphere run of 20,000 steps twenty.
scaling_steps=${SCALING_STEPS:-2000}
echo "== scaling of workload A, 1 thread: $scaling_steps steps per run, median of 3"
for n in $sizes; do
  "$calidem" bench --workload A --spheres "$n" --steps "$scaling_steps" --threads 1 --repeat 3 \
    --bed "$beds/A-$n.h5"
done
