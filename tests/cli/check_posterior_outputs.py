#!/usr/bin/env python3
"""The Bayesian search's posterior files, checked with numpy (an independent computation) on a
stand-in calibration of studies/quickstart_standin.json (4 moisture contents, seconds):
  - posterior_samples.h5 beside report.json: its per-parameter quantiles and means are the report's
    posterior ones (the same samples), the physical columns the unit-box ones through the study's
    scale, at most about 4000 rows; calidem plot draws posterior_corner from it;
  - calidem predict --mc 3 --form linear: the surface-energy interval is the quantiles of the linear
    map (numpy.polyfit) refitted to each draw of the per-moisture surface energies;
  - with --simulate 1: a flow-function band with lower <= median <= upper at every sigma_1.

usage: check_posterior_outputs.py CALIDEM SOURCE_DIR WORK   (needs h5py, numpy, matplotlib)"""
import json
import math
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

calidem, source, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
w = lambda *p: os.path.join(work, *p)
failures = []


def check(ok, what):
    print(("ok: " if ok else "FAILED: ") + what)
    if not ok:
        failures.append(what)


def run(*args):
    p = subprocess.run([calidem, *args], cwd=source, capture_output=True, text=True,
                       env=dict(os.environ, CALIDEM_PYTHON=sys.executable), timeout=300)
    if p.returncode != 0:
        sys.exit(f"calidem {' '.join(args)} failed ({p.returncode}):\n{p.stdout}\n{p.stderr}")
    return p.stdout


with open(os.path.join(source, "studies", "quickstart_standin.json")) as f:
    study = json.load(f)
study.update(name="posterior_outputs", replicates=1,
             search={"method": "bayes", "bayes": {"max_evaluations": 24, "posterior": {"steps": 600, "walkers": 24}}})
with open(w("study.json"), "w") as f:
    json.dump(study, f)
run("calibrate", w("study.json"), "--runs", w("runs"), "--reports", w("rep"))
with open(w("rep", "report.json")) as f:
    report = json.load(f)
post = report["problems"][0]["posterior"]
check(report["ept_runs_computed"] == 0 and report["ept_runs_reused"] == 0, "the stand-in runs no EPT: 0 and 0")

with h5py.File(w("rep", "posterior_samples.h5"), "r") as f:
    check(f.attrs["format"] in ("calidem-posterior-samples", b"calidem-posterior-samples"), "samples file format")
    g = f["joint"]
    columns = g.attrs["columns"]
    columns = (columns.decode() if isinstance(columns, bytes) else columns).split(",")
    physical, unit = np.asarray(g["physical"]), np.asarray(g["unit_box"])
    mc = np.asarray(g.attrs["mc_percent"], dtype=float)
    lower, upper = np.asarray(g.attrs["prior_lower"]), np.asarray(g.attrs["prior_upper"])
    scales = g.attrs["scales"]
    scales = (scales.decode() if isinstance(scales, bytes) else scales).split(",")
rows, d = physical.shape
check(rows == post["sampler"]["samples"] and rows <= 4000 + 24, f"{rows} samples kept (thin {post['sampler']['thin']})")
check(len(columns) == d == len(post["parameters"]), f"{d} columns")
for k, q in enumerate(post["parameters"]):
    v = physical[:, k]
    ours = {"lower_95": np.quantile(v, 0.025), "median": np.quantile(v, 0.5), "upper_95": np.quantile(v, 0.975),
            "mean": np.mean(v)}
    same = all(math.isclose(ours[key], q[key], rel_tol=1e-12) for key in ours)
    check(same and columns[k] == q["parameter"],
          f"{q['parameter']}: numpy's quantiles and mean of the samples are the report's "
          f"({ours['lower_95']:.6g} / {ours['median']:.6g} / {ours['upper_95']:.6g})")
    u = unit[:, k]
    back = np.exp(np.log(lower[k]) + u * (np.log(upper[k]) - np.log(lower[k]))) if scales[k] == "log" \
        else lower[k] + u * (upper[k] - lower[k])
    check(np.allclose(back, v, rtol=1e-12, atol=0), f"{q['parameter']}: physical = unit box through its scale")

run("plot", w("rep", "report.json"))
check(all(os.path.isfile(w("rep", f"posterior_corner.{e}")) for e in ("png", "svg")), "posterior_corner.png/.svg drawn")
with open(w("rep", "summary.md")) as f:
    check("posterior_corner" in f.read(), "summary.md links the corner plot")

# The interval: numpy's least-squares line through each draw's per-moisture surface energies.
run("map", w("rep", "report.json"))
run("predict", "--map", w("rep", "map.json"), "--mc", "3", "--form", "linear", "--output", w("p.json"))
with open(w("p.json")) as f:
    pred = json.load(f)
iv = pred["surface_energy_interval"]
energy = [k for k, c in enumerate(columns) if c == "surface_energy" and not math.isnan(mc[k])]
values = np.array([np.polyval(np.polyfit(mc[energy], physical[r, energy], 1), 3.0) for r in range(rows)])
expected = np.quantile(values, [0.025, 0.5, 0.975])
got = [iv["lower_2_5_J_m2"], iv["median_J_m2"], iv["upper_97_5_J_m2"]]
check(iv["draws"] == rows and np.allclose(got, expected, rtol=1e-9, atol=0),
      f"linear map at MC 3 %: interval {got[0]:.5g} / {got[1]:.5g} / {got[2]:.5g} J/m^2 is numpy's "
      f"{expected[0]:.5g} / {expected[1]:.5g} / {expected[2]:.5g}")

run("predict", "--map", w("rep", "map.json"), "--mc", "3", "--simulate", "1", "--runs", w("predict_runs"),
    "--output", w("ps.json"))
with open(w("ps.json")) as f:
    band = json.load(f)["simulated_band"]
lo, me, hi = (np.array(band[k]) for k in ("sigma_u_lower_2_5_kPa", "sigma_u_median_kPa", "sigma_u_upper_97_5_kPa"))
check(band["runs"] + band["draws_failed"] == 200 and np.all(lo <= me) and np.all(me <= hi) and np.all(hi > lo),
      f"flow-function band at {band['runs']} draws: lower <= median <= upper at {len(lo)} stresses "
      f"(at the highest: {lo[-1]:.4g} / {me[-1]:.4g} / {hi[-1]:.4g} kPa)")

if failures:
    sys.exit(f"{len(failures)} check(s) failed")
print("posterior outputs: every check passed")
