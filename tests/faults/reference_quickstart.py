#!/usr/bin/env python3
"""Fixture faults-reference-quickstart: the uninterrupted calibration of studies/quickstart.json (the
real DEM EPT, 14 evaluations, ~70-90 s) that the quickstart fault tests compare against. They only
read WORK:

  WORK/quickstart/{runs,rep,status.json}
  WORK/quickstart.strace   the run's file-changing system calls (strace -f -y; it only watches),
                           from which the tests pick calls of the first evaluation to kill or fail:
                           a run with --max-evaluations 1 makes the same calls up to its end, so no
                           test has to trace a run of its own (~7 s each).

Usage: reference_quickstart.py CALIDEM WORK
"""
import json

import faultlib as F


def body(calidem, work, refs):
    F.need_strace()
    case = f"{work}/quickstart"
    r = F.run(F.strace("-o", f"{work}/quickstart.strace", "-e", f"trace={F.TRACE_CALLS}", "--") +
              F.calibrate(calidem, "studies/quickstart.json", case), case)
    if r.rc != 0:
        F.fail(f"the reference calibration failed (exit {r.rc}): {r.text()}")
    st_run, st = F.status(calidem, "studies/quickstart.json", f"{case}/runs")
    if st is None:
        F.fail(f"status of the reference failed: {st_run.text()}")
    if F.failed_count(st):
        F.fail("the reference has failed evaluations")
    with open(f"{case}/status.json", "w") as f:
        json.dump(st, f, indent=1)
    F.no_tmp(case, "reference")
    F.note(f"reference quickstart: {r.out.splitlines()[1]}")


F.main(body)
