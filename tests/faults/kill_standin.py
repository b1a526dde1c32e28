#!/usr/bin/env python3
"""faults:kill-standin — a kill at any write leaves the old or the new file, and the same command
resumes to the report of an uninterrupted calibration.

The fixture's small stand-in study (reference_standin.py: the shipped study with smaller search
budgets, so that each resume to the end costs ~1 s, not 3-9 s) is run under strace with
--max-evaluations 3 to list every call that changes a file under the case folder or writes stdout:
the mkdir of the runs folder, the open/ftruncate/pwrite64 of calidem.lock, per evaluation the
open/write/fsync/rename of history.h5.tmp and the fsync of the folder, and the lines on stdout (21
calls). Each is then the kill point of a run of its own: SIGKILL on entering that call, so that it
never happens (faultlib.kill_at, direct: strace injects the signal). strace counts `when=K` per
system call and per thread (the calls all come from one thread, which faultlib.file_calls checks),
so a point is "the K-th call of that system call"; the test checks from the killed run's own trace
that it died at the intended call (not at a neighbour, which would leave a point untested).

After each kill, `calidem status` must read the history (the old or the new file, never a damaged
one); then the same command without strace and without --max-evaluations must finish with a report
equal to the reference's (compare_reports.py), leaving no *.tmp file and moving nothing aside as
damaged (a kill that damaged the history would be "repaired" by the resume, unseen in the report).

Usage: kill_standin.py CALIDEM WORK REFERENCE_STANDIN
"""
import os
import shutil

import faultlib as F

K = 3


def body(calidem, work, refs):
    F.need_strace()
    ref = refs[0]
    study, report = f"{ref}/small.json", f"{ref}/small/rep/report.json"
    t = f"{work}/trace"
    os.makedirs(t)  # as each kill point's folder is
    r = F.run(F.strace("-o", f"{t}.strace", "-e", f"trace={F.TRACE_CALLS}", "--") +
              F.calibrate(calidem, study, t, "--max-evaluations", str(K)), t)
    if r.rc != 3:
        F.fail(f"traced run: expected exit 3 (stopped after {K} evaluations), got {r.rc}: {r.text()}")
    points = F.file_calls(f"{t}.strace", t)
    if len(points) < 4 * K:
        F.fail(f"only {len(points)} kill points in {K} evaluations: {points}")
    F.note(f"{len(points)} kill points in the first {K} evaluations")

    def check(i, p):
        c = f"{work}/kill_{i}"
        os.makedirs(c)
        what = f"kill point {i} of {len(points)}, {p}"
        killed, at = F.kill_at(p, c, c, F.calibrate(calidem, study, c, "--max-evaluations", str(K)), direct=True)
        if killed.rc != 137:
            F.fail(f"{what}: expected the run killed (137), got exit {killed.rc}: {open(c + '.err').read()}")
        if at != p.sig:
            F.fail(f"{what}: the run was killed at {at} instead (strace's count drifted)")
        st_run, st = F.status(calidem, study, f"{c}/runs")
        if st is None:
            F.fail(f"{what}: calidem status cannot read what the kill left (exit {st_run.rc}): {st_run.text()}")
        resume = F.run(F.calibrate(calidem, study, c), c + ".resume")
        if resume.rc != 0:
            F.fail(f"{what}: the resume failed (exit {resume.rc}): {resume.text()}")
        F.same_report(report, f"{c}/rep/report.json", what)
        F.no_tmp(c, what)
        F.no_damaged(c, what)
        if "damaged" in resume.err:
            F.fail(f"{what}: the resume found damage: {resume.err}")
        print(f"ok {what}: {F.recorded(st)} evaluations recorded after the kill", flush=True)
        shutil.rmtree(c)  # the disk of a CI runner is not ours to fill

    F.for_each(points, check)
    F.note(f"all {len(points)} kill points resumed to the reference report")


F.main(body)
