#!/usr/bin/env bash
# What an unfinished long study needs to continue in another checkout, staged with git add -f
# (runs/ is ignored): its history.h5, RUNS/evaluations.h5 (calidem archive: the compact results
# of its finished evaluations), and of each unfinished run its config.json, finished
# level_K.json and one latest checkpoint, gzip-compressed; of an EPT study's finished case its
# config.json and summary.json, compressed (level and summary files hold curves as JSON text). Never records or checkpoints of finished runs.
#   scripts/carry_runs.sh RUNS...          stage for carrying (commit afterwards, saying unfinished)
#   scripts/carry_runs.sh --unpack RUNS... after a checkout: restore the compressed checkpoints
#   scripts/carry_runs.sh --drop RUNS...   the study has finished: remove its files from git
# See runs/README.md.
set -euo pipefail
cd "$(dirname "$0")/.."
calidem=${CALIDEM:-./build/calibration/calidem}
mode=carry
case "${1:-}" in
--unpack | --drop) mode=${1#--}; shift ;;
esac
[ $# -gt 0 ] || { echo "usage: $0 [--unpack|--drop] RUNS..." >&2; exit 2; }

for top in "$@"; do
  top="${top%/}"
  case $mode in
  drop)
    git ls-files -z -- "$top" | xargs -0 -r git rm -q --cached --
    echo "dropped $top from git (the files stay on disk)"
    continue ;;
  unpack)
    find "$top" \( -path '*/checkpoints/*.h5.gz' -o -name '*.json.gz' \) -print0 | while IFS= read -r -d '' gz; do
      gunzip -kf "$gz" && echo "unpacked $gz"
    done
    continue ;;
  esac
  # A calibration, sensitivity or predict folder keeps its runs under evaluations/; an EPT study
  # keeps one folder per case.
  if [ -d "$top/evaluations" ]; then
    "$calidem" archive "$top"
    git add -f "$top/evaluations.h5"
    runs=("$top"/evaluations/*/)
  else
    runs=("$top" "$top"/*/)
  fi
  [ -f "$top/history.h5" ] && git add -f "$top/history.h5" && echo "carried $top/history.h5"
  for dir in "${runs[@]}"; do
    dir="${dir%/}"
    [ -f "$dir/config.json" ] || continue
    # Whatever of this run was carried before and is not carried now leaves git.
    git ls-files -z -- "$dir" | xargs -0 -r git rm -q --cached --
    if [ -f "$dir/summary.json" ] || [ -f "$dir/failed.json" ]; then
      # Final. In a study with an archive it is answered from evaluations.h5; an EPT study's case
      # is its summary (or failure record, with the levels it finished).
      [ -d "$top/evaluations" ] && continue
      files=("$dir/config.json")
      for f in "$dir"/summary.json "$dir"/failed.json "$dir"/level_*.json; do
        [ -f "$f" ] && files+=("$f")
      done
      # A finished case: its summary, compressed (its curves are JSON text; --unpack restores it).
      if [ -f "$dir/summary.json" ]; then
        gzip -kf -9 "$dir/summary.json"
        files=("$dir/config.json" "$dir/summary.json.gz")
      fi
    else
      files=("$dir/config.json")
      for f in "$dir"/level_*.json; do
        [ -f "$f" ] || continue
        gzip -kf -9 "$f"
        files+=("$f.gz")
      done
      for f in "$dir"/checkpoints/*.h5; do
        [ -f "$f" ] || continue
        gzip -kf -6 "$f"
        files+=("$f.gz")
      done
    fi
    git add -f "${files[@]}"
    echo "carried $dir: ${#files[@]} files"
  done
done
