#!/usr/bin/env bash
# Stages (git add -f) what an unfinished long run needs to continue in another checkout: each run
# folder's config.json, finished level_K.json, summary.json and its one latest checkpoint; never
# the HDF5 records. Usage: scripts/carry_runs.sh runs/paper_table2 runs/fidelity ...
# (see runs/README.md). Commit afterwards with a message that says the runs are unfinished.
set -euo pipefail
cd "$(dirname "$0")/.."
for top in "$@"; do
  for dir in "$top" "$top"/*/; do
    dir="${dir%/}"
    [ -f "$dir/config.json" ] || continue
    files=("$dir/config.json")
    for f in "$dir"/level_*.json "$dir"/summary.json "$dir"/checkpoints/*.h5; do
      [ -f "$f" ] && files+=("$f")
    done
    # Record the deletion of an older, carried checkpoint (tracked files only: the folder is ignored).
    git ls-files -z -- "$dir" | xargs -0 -r git add -u --
    git add -f "${files[@]}"
    echo "carried $dir: ${#files[@]} files"
  done
done
