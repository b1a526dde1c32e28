#!/usr/bin/env python3
"""faults:kill-quickstart — the same on the real DEM EPT (studies/quickstart.json): a kill anywhere in
an evaluation, between the files of its run folder, resumes to the uninterrupted report.

Kill points, in the first evaluation (taken from the fixture's trace, reference_quickstart.py):
  1 write of config.json.tmp            the run folder just made, nothing in it yet
  2 rename of checkpoints/rested.h5.tmp the packing simulated, its checkpoint not in place
  3 unlink of checkpoints/rested.h5     the first level's checkpoint in place, the old one not removed
  4 fsync of level_2.json.tmp           two levels finished, the third's file being written
  5 rename of summary.json.tmp          every level finished, the summary not in place
  6 rename of history.h5.tmp            the run complete, the evaluation not in the history
Each run is killed on entering that call (faultlib.kill_at: strace holds the call, this test kills
the program while it is held; a signal injected by strace itself would need strace to stop at each
of the DEM's million futex calls, six times slower). `calidem status` must then read the runs folder.

Resuming to the end would cost a full calibration (~70 s) per kill point. Instead, before the
resume, the reference's evaluation folders that the killed run lacks are copied in
(faultlib.seed_evaluations): evaluation folders are named by the SHA-256 of their spec, so the
resumed calibration computes the first evaluation from what the kill left (a checkpoint, finished
levels, a finished run) and reads the other 13 back, but only if the first one's result was exactly
the reference's (else NLopt asks other points, which are not there, and the report differs). The
resumed run then must give the reference's report (compare_reports.py), and no *.tmp file or
folder moved aside as damaged may be left (a kill must not leave damage).

Beyond the report, the first evaluation's files (summary.json, level_K.json) are compared with the
reference's but for timings: a resumed run should be bit-identical to an uninterrupted one. What
differs goes to WORK/bitwise.txt, which faults:kill-quickstart-bitwise checks, so that this test
still says whether the report guarantee held.

Usage: kill_quickstart.py CALIDEM WORK REFERENCE_QUICKSTART
"""
import os
import shutil

import faultlib as F

POINTS = [
    ("write", r"/evaluations/eval_[0-9a-f]+/config\.json\.tmp$"),
    ("rename", r"/evaluations/eval_[0-9a-f]+/checkpoints/rested\.h5\.tmp$"),
    ("unlink", r"/evaluations/eval_[0-9a-f]+/checkpoints/rested\.h5$"),
    ("fsync", r"/evaluations/eval_[0-9a-f]+/level_2\.json\.tmp$"),
    ("rename", r"/evaluations/eval_[0-9a-f]+/summary\.json\.tmp$"),
    ("rename", r"^rename:RUNS/runs/history\.h5\.tmp$"),
]
STUDY = "studies/quickstart.json"


def body(calidem, work, refs):
    F.need_strace()
    ref = refs[0]
    ref_case = f"{ref}/quickstart"
    calls = F.file_calls(f"{ref}/quickstart.strace", ref_case)
    points = [F.find_call(calls, name, pattern) for name, pattern in POINTS]
    first = F.find_call(calls, "write", r"/evaluations/eval_[0-9a-f]+/config\.json\.tmp$").sig
    folder = first.split("/evaluations/")[1].split("/")[0]  # the first evaluation's run folder
    for p in points:
        if p.appends != 0:
            F.fail(f"{p} is not in the first evaluation")

    bitwise = []  # run files that differ from the reference's: checked by faults:kill-quickstart-bitwise

    def check(i, p):
        c = f"{work}/kill_{i}"
        os.makedirs(c)
        what = f"kill point {i} of {len(points)}, {p}"
        killed, at = F.kill_at(p, c, c, F.calibrate(calidem, STUDY, c, "--max-evaluations", "1"))
        if killed.rc != 137:
            F.fail(f"{what}: expected the run killed (137), got exit {killed.rc}: {open(c + '.err').read()}")
        if at != p.sig:
            F.fail(f"{what}: the run was killed at {at} instead (strace's count drifted)")
        st_run, st = F.status(calidem, STUDY, f"{c}/runs")
        if st is None:
            F.fail(f"{what}: calidem status cannot read what the kill left (exit {st_run.rc}): {st_run.text()}")
        if F.failed_count(st):
            F.fail(f"{what}: status counts a failed evaluation or run after the kill: {st}")
        F.seed_evaluations(f"{ref_case}/runs", f"{c}/runs")
        resume = F.run(F.calibrate(calidem, STUDY, c), c + ".resume")
        if resume.rc != 0:
            F.fail(f"{what}: the resume failed (exit {resume.rc}): {resume.text()}")
        F.same_report(f"{ref_case}/rep/report.json", f"{c}/rep/report.json", what)
        F.no_tmp(c, what)
        F.no_damaged(c, what)
        if "damaged" in resume.err:
            F.fail(f"{what}: the resume found damage: {resume.err}")
        try:
            F.same_run_files(f"{ref_case}/runs/evaluations/{folder}", f"{c}/runs/evaluations/{folder}",
                             f"{what}: the resumed run's files are not bit-identical to an uninterrupted run's")
        except F.Failed as e:
            bitwise.append(str(e))
        print(f"ok {what}: {F.recorded(st)} evaluation(s) recorded after the kill; resumed to the reference",
              flush=True)
        shutil.rmtree(c)

    try:
        F.for_each(points, check)
    finally:
        with open(f"{work}/bitwise.txt", "w") as f:
            f.write("\n".join(bitwise))
    F.note(f"all {len(points)} kill points resumed to the reference report")


F.main(body)
