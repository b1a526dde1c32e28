#!/usr/bin/env bash
# Side-by-side speed of calidem and LIGGGHTS-PUBLIC on workload A (issue 29): one dense bed per
# code with identical physics (20,000 spheres R 0.85 mm, 4150 kg/m^3, Hertz-Mindlin with history,
# E 6.13 MPa, nu 0.225, e 0.5, mu 0.5 with the base and the platen, frictionless 40 mm cylinder,
# dt 2.5e-6 s, a top platen moving down at 25 mm/s), the beds checked to match (contacts per
# sphere within 5 %, bed height within 2 %), then the codes alternated on the same machine in
# this one script, one thread/rank pinned to one core, then two, PAIRS times, every run printed
# and the median ratio of each thread count. A ratio counts only from one run of this script.
#
#   scripts/peer_bench.sh LIGGGHTS_SOURCE_DIR [WORK_DIR]
#   env: CALIDEM (default build/calibration/calidem), PAIRS (3), STEPS (20000), SPHERES (20000),
#        LMP (a LIGGGHTS binary built as below, instead of building one)
#
# LIGGGHTS_SOURCE_DIR is a checkout of the public LIGGGHTS-PUBLIC repository (only its src/ is
# used); it is built once into WORK_DIR (needs libopenmpi-dev openmpi-bin; about 30 min on two
# cores). LIGGGHTS is a reference to measure against, never a build or test dependency.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
src=${1:?usage: $0 LIGGGHTS_SOURCE_DIR [WORK_DIR]}
work=${2:-$root/runs/peer_bench}
calidem=$(realpath "${CALIDEM:-$root/build/calibration/calidem}")
pairs=${PAIRS:-3}
steps=${STEPS:-20000}
spheres=${SPHERES:-20000}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$work"
cd "$work"

lmp=${LMP:-$work/liggghts/src/lmp_peermpi}
if [ ! -x "$lmp" ]; then
  echo "building LIGGGHTS-PUBLIC from $src (once) ..."
  rm -rf liggghts && mkdir -p liggghts && cp -r "$src/src" liggghts/
  (
    cd liggghts/src
    sed -e 's/^LMP_INC =.*/LMP_INC =\t-DLAMMPS_GZIP/' -e 's/^VTK_INC =.*/VTK_INC =/' \
      -e 's/^VTK_LIB =.*/VTK_LIB =/' -e 's/^VTK_PATH =.*/VTK_PATH =/' MAKE/Makefile.mpi >MAKE/Makefile.peermpi
    echo 'GRAN_MODEL(EDINBURGH, TANGENTIAL_HISTORY, COHESION_OFF, ROLLING_OFF, SURFACE_DEFAULT)' \
      >style_contact_model_user.whitelist
    make -j"$(nproc)" peermpi >../build.log 2>&1
  ) || { echo "LIGGGHTS build failed: see $work/liggghts/build.log" >&2; exit 1; }
fi
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "calidem: $calidem ($(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?'))"
echo "LIGGGHTS: $lmp ($(git -C "$src" rev-parse --short HEAD 2>/dev/null || echo 'source not a git checkout'))"

# --- the beds (untimed) ---
cp "$here"/peer/{gen_lattice.py,in.liggghts.settle-0.2R,in.liggghts.dense-platen,plate.stl} .
if [ ! -f settled.restart ]; then
  python3 gen_lattice.py "$spheres" >/dev/null
  rm -f "$work/calidem-A-$spheres.h5"
  mpirun -np 1 "$lmp" -in in.liggghts.settle-0.2R -log settle.log >settle.screen
fi
# The last thermo line of the settle: contacts per sphere (c_cnr) and the highest centre (v_zmax).
read -r l_cn l_zmax < <(awk '/^ *Step/ {h=1; next} h && NF>=8 && $1 ~ /^[0-9]+$/ {cn=$6; z=$7} END {print cn, z}' settle.log)
# Both codes settle from the same jittered lattice, at rest (lattice.xyz is lattice.data's centres).
c_out=$("$calidem" bench --workload A --spheres "$spheres" --steps 1 --threads "$(nproc)" --positions lattice.xyz \
  --bed "$work/calidem-A-$spheres.h5")
c_cn=$(sed -n 's/.*settled bed: .*contacts\/sphere \([0-9.]*\).*/\1/p' <<<"$c_out")
c_zmax=$(sed -n 's/.*settled bed: .*highest centre \([0-9.e+-]*\) m.*/\1/p' <<<"$c_out")
echo "beds: LIGGGHTS contacts/sphere $l_cn, highest centre $l_zmax m; calidem $c_cn, $c_zmax m"
python3 - "$l_cn" "$c_cn" "$l_zmax" "$c_zmax" <<'PY' || exit 1
import sys
lc, cc, lz, cz = map(float, sys.argv[1:])
dc, dz = abs(cc / lc - 1), abs(cz / lz - 1)
print(f"beds differ by {100*dc:.1f} % in contacts per sphere (at most 5 %), {100*dz:.1f} % in height (at most 2 %)")
sys.exit(0 if dc <= 0.05 and dz <= 0.02 else 1)
PY

# --- timed, alternating ---
liggghts_run() { # ranks cores -> sphere-steps/s
  taskset -c "$2" mpirun --bind-to none -np "$1" "$lmp" -in in.liggghts.dense-platen -var px "$1" \
    -var nsteps "$steps" -log "dense-$1.log" >"dense-$1.screen"
  awk '/^Loop time of/ {print $9 * $12 / $4}' "dense-$1.log" | tail -1
}
calidem_run() { # threads cores -> sphere-steps/s
  OMP_PROC_BIND=true taskset -c "$2" "$calidem" bench --workload A --spheres "$spheres" --steps "$steps" \
    --threads "$1" --positions lattice.xyz --bed "$work/calidem-A-$spheres.h5" | awk '/sphere-steps per second/ {print $4 * 1e6}'
}
declare -A ratios
for n in 1 2; do
  cores=0
  [ "$n" = 2 ] && cores=0,1
  for p in $(seq "$pairs"); do
    l=$(liggghts_run "$n" "$cores")
    c=$(calidem_run "$n" "$cores")
    r=$(python3 -c "print(f'{$c / $l:.3f}')")
    ratios[$n]+="$r "
    printf 'pair %d, %d thread(s)/rank(s): LIGGGHTS %.3f M sphere-steps/s, calidem %.3f M, ratio %s\n' \
      "$p" "$n" "$(python3 -c "print($l/1e6)")" "$(python3 -c "print($c/1e6)")" "$r"
  done
done
for n in 1 2; do
  python3 -c "import statistics,sys; r=[float(x) for x in sys.argv[2:]]; print(f'median ratio calidem / LIGGGHTS, {sys.argv[1]} thread(s)/rank(s): {statistics.median(r):.3f} over {len(r)} pairs')" "$n" ${ratios[$n]}
done
