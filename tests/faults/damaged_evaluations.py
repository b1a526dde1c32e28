#!/usr/bin/env python3
"""faults:damaged-evaluations — damaged files in EPT run folders are never scored: the folder is moved
aside (eval_X.damaged-1, said on stderr) and the evaluation computed again, with the uninterrupted
report as the outcome and no failed evaluation.

A copy of the fixture's finished quickstart calibration (reference_quickstart.py) without its
history, so that the calibration reads every evaluation back from its run folder, with:
  folder 1: summary.json overwritten with garbage
  folder 2: config.json truncated to 0 bytes
  folder 3: a run cut off after its last level (summary.json gone and its levels as level_K.json,
            as a kill before its rename leaves it) whose level_0.json is a folder: the resume
            reads the level files
and `calidem calibrate` on it must exit 0 with the reference's report, move folders 1-3 aside
saying so, leave nothing else moved aside, no *.tmp and no failed.json; `calidem status --json 1`
must then work and count no failed evaluation or run.

Folder 4 has a folder where level_0.json belongs although its run finished (summary.json intact; a
finished run's level files are removed, but an older calidem, or a kill just after the summary,
leaves them).
A finished run is read back from summary.json and config.json alone, so this damage is neither read
nor scored, and the run is not recomputed for it: the folder must stay where it is.

Usage: damaged_evaluations.py CALIDEM WORK REFERENCE_QUICKSTART
"""
import json
import os
import shutil

import faultlib as F

STUDY = "studies/quickstart.json"


def body(calidem, work, refs):
    ref = f"{refs[0]}/quickstart"
    c = f"{work}/case"
    shutil.copytree(f"{ref}/runs", f"{c}/runs")
    os.unlink(f"{c}/runs/history.h5")
    ev = f"{c}/runs/evaluations"
    folders = sorted(os.listdir(ev))
    if len(folders) < 4:
        F.fail(f"expected at least 4 run folders in the reference, found {folders}")
    garbage, truncated, cut_off, unread = folders[:4]
    with open(f"{ev}/{garbage}/summary.json", "w") as f:
        f.write("garbage\n")
    open(f"{ev}/{truncated}/config.json", "w").close()
    levels = F.load_json(f"{ev}/{cut_off}/summary.json", "the reference's summary")["levels"]
    os.unlink(f"{ev}/{cut_off}/summary.json")
    for k, level in enumerate(levels[1:], start=1):
        with open(f"{ev}/{cut_off}/level_{k}.json", "w") as f:
            json.dump(level, f)
    for folder in (cut_off, unread):
        if os.path.isfile(f"{ev}/{folder}/level_0.json"):  # a reference made by an older calidem
            os.unlink(f"{ev}/{folder}/level_0.json")
        os.mkdir(f"{ev}/{folder}/level_0.json")
    r = F.run(F.calibrate(calidem, STUDY, c), c)
    wrong = []
    if r.rc != 0:
        F.fail(f"calibrate with damaged run folders failed (exit {r.rc}): {r.text()}")
    try:
        F.same_report(f"{ref}/rep/report.json", f"{c}/rep/report.json", "with damaged run folders")
    except F.Failed as e:
        wrong.append(str(e))
    moved = sorted(os.path.basename(p) for p in F.files_named(ev, r"\.damaged-\d+$"))
    expected = sorted(f"{f}.damaged-1" for f in (garbage, truncated, cut_off))
    if [m for m in moved if not m.startswith(unread)] != expected:
        wrong.append(f"moved aside: {moved}, expected {expected}")
    for f in (garbage, truncated, cut_off):
        if f"moved the run folder to {ev}/{f}.damaged-1" not in r.err:
            wrong.append(f"stderr does not say that {f} was moved aside: {r.err!r}")
    for what, pattern in (("temporary files", r"\.tmp$"), ("failed runs", r"^failed\.json$")):
        left = F.files_named(c, pattern)
        if left:
            wrong.append(f"{what} left: {left}")
    st_run, st = F.status(calidem, STUDY, f"{c}/runs")
    if st is None:
        wrong.append(f"calidem status fails after the calibration (exit {st_run.rc}): {st_run.text()}")
    elif F.failed_count(st) or F.recorded(st) != 14:
        wrong.append(f"status: {F.recorded(st)} recorded, {F.failed_count(st)} failed (expected 14, 0)")
    # A finished run is its summary.json (it holds every level): files it no longer needs are not
    # read, so a damaged one there is neither scored nor a reason to recompute (docs/reliability.md).
    if f"{unread}.damaged-1" in moved:
        wrong.append(f"{unread}: a finished run was moved aside for a file it does not read (level_0.json)")
    if wrong:
        F.fail("with damaged run folders (reproduce: see this script's header):\n    " + "\n    ".join(wrong))
    F.note(f"moved aside and computed again: {', '.join(expected)}")


F.main(body)
