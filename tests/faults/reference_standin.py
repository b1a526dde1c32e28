#!/usr/bin/env python3
"""Fixture faults-reference-standin: uninterrupted stand-in calibrations that the stand-in fault tests
compare against (they only read WORK, never change it):

  WORK/standin/{runs,rep,status.json}  studies/quickstart_standin.json as shipped (343 evaluations)
  WORK/small.json, WORK/small/{...}    the same study with its search budgets cut (global 24, local
                                       14: 41 evaluations), for the tests that run a calibration to
                                       its end dozens of times: every evaluation rewrites the whole
                                       history with two fsyncs (~10 ms each on a loaded disk), so the
                                       full study costs 3-9 s a run, the small one ~0.7 s.

Usage: reference_standin.py CALIDEM WORK
"""
import json

import faultlib as F


def reference(calidem, work, name, study):
    case = f"{work}/{name}"
    r = F.run(F.calibrate(calidem, study, case), case)
    if r.rc != 0:
        F.fail(f"reference calibration {name} failed (exit {r.rc}): {r.text()}")
    st_run, st = F.status(calidem, study, f"{case}/runs")
    if st is None:
        F.fail(f"status of the reference {name} failed: {st_run.text()}")
    if F.failed_count(st):
        F.fail(f"the reference {name} has failed evaluations")
    with open(f"{case}/status.json", "w") as f:
        json.dump(st, f, indent=1)
    F.no_tmp(case, f"reference {name}")
    F.note(f"reference {name}: {r.out.splitlines()[1]}")


def body(calidem, work, refs):
    s = F.load_json("studies/quickstart_standin.json", "the stand-in study")
    s["name"] = "quickstart_standin_small"
    s["comment"] = "tests/faults: studies/quickstart_standin.json with its search budgets cut (global 24, local 14)"
    s["search"]["global"]["max_evaluations"] = 24
    s["search"]["local"]["max_evaluations"] = 14
    with open(f"{work}/small.json", "w") as f:
        json.dump(s, f, indent=2)
    reference(calidem, work, "standin", "studies/quickstart_standin.json")
    reference(calidem, work, "small", f"{work}/small.json")


F.main(body)
