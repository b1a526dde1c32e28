#!/usr/bin/env bash
# Stages (git add -f) what an unfinished long run needs to continue in another checkout: each run
# folder's config.json, finished level_K.json, summary.json or failed.json and, while it is
# unfinished, its one latest checkpoint; never the HDF5 records. A calibration folder (one with history.h5) carries its
# history and its evaluations' folders the same way: a finished EPT is read back from its
# summary.json by the other moisture contents' searches that ask for the same point. A sensitivity
# or predict folder (evaluations/ without a history) carries its runs' folders the same way.
# Usage: scripts/carry_runs.sh runs/paper_table2 runs/kprs_surface_energy ...
# (see runs/README.md). Commit afterwards with a message that says the runs are unfinished.
set -euo pipefail
cd "$(dirname "$0")/.."
for top in "$@"; do
  top="${top%/}"
  dirs=("$top" "$top"/*/)
  if [ -f "$top/history.h5" ]; then
    git add -f "$top/history.h5"
    echo "carried $top/history.h5"
  fi
  # A calibration, sensitivity or predict folder keeps each EPT run under evaluations/.
  [ -d "$top/evaluations" ] && dirs=("$top"/evaluations/*/)
  for dir in "${dirs[@]}"; do
    dir="${dir%/}"
    [ -f "$dir/config.json" ] || continue
    files=("$dir/config.json")
    for f in "$dir"/level_*.json "$dir"/summary.json "$dir"/failed.json; do
      [ -f "$f" ] && files+=("$f")
    done
    # Record the deletion of an older, carried checkpoint (tracked files only: the folder is ignored).
    git ls-files -z -- "$dir" | xargs -0 -r git add -u --
    if [ -f "$dir/summary.json" ] || [ -f "$dir/failed.json" ]; then
      # Finished or failed (final: not rerun): its results are all in the JSON files; a
      # checkpoint would only continue it.
      git ls-files -z -- "$dir/checkpoints" | xargs -0 -r git rm -q --cached --
    else
      for f in "$dir"/checkpoints/*.h5; do
        [ -f "$f" ] && files+=("$f")
      done
    fi
    git add -f "${files[@]}"
    echo "carried $dir: ${#files[@]} files"
  done
done
