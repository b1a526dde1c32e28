#!/usr/bin/env python3
"""A report's case folder against the run folder it was made from: summary.json is the run's
summary with each curve replaced by a reference into curves.h5, and every curve value in
curves.h5 is the run's value rounded to float32 (numpy's rounding, to nearest).

usage: check_curves_file.py RUN_CASE_FOLDER REPORT_CASE_FOLDER"""
import json
import os
import sys

import h5py
import numpy as np

run_dir, report_dir = sys.argv[1:3]
with open(os.path.join(run_dir, "summary.json")) as f:
    run = json.load(f)
with open(os.path.join(report_dir, "summary.json")) as f:
    kept = json.load(f)
curves = h5py.File(os.path.join(report_dir, "curves.h5"), "r")
pairs = [(run["fill_and_loading"]["loading"], kept["fill_and_loading"].pop("loading"))]
for a, b in zip(run["levels"], kept["levels"]):
    for phase in ("unloading", "crushing"):
        pairs.append((a.pop(phase), b.pop(phase)))
run["fill_and_loading"].pop("loading")
if run != kept:
    sys.exit("summary.json differs from the run's beyond its curves")
checked = 0
for inline, ref in pairs:
    table = curves[ref["dataset"]][()]
    assert table.dtype == np.float32, table.dtype
    columns = ref["columns"].split(",")
    for k, v in inline.items():
        if isinstance(v, list):
            want = np.asarray(v, dtype=np.float64).astype(np.float32)
            got = table[:, columns.index(k)]
            if not np.array_equal(want, got, equal_nan=True):
                sys.exit(f"{ref['dataset']}/{k}: values differ from the run's rounded to float32")
            checked += got.size
        elif ref[k] != v:
            sys.exit(f"{ref['dataset']}: {k} {ref[k]} against {v}")
if checked == 0:
    sys.exit("no curve values checked")
print(f"{report_dir}: {checked} curve values are the run's in float32; the rest of the summary is the run's")
