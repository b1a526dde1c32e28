#!/usr/bin/env python3
"""faults:readonly-replay — a finished calibration can be read where it cannot be written: with its
runs folder mounted read-only (a read-only bind mount, since root writes through chmod), `calidem
calibrate STUDY --runs RO --reports OTHER` replays the history and must exit 0 with the reference's
report, `calidem status --runs RO` must give the reference's status, and the history must be left
byte for byte as it was. Skipped (77) where mount is not permitted.

Usage: readonly_replay.py CALIDEM WORK REFERENCE_STANDIN
"""
import os
import shutil

import faultlib as F

STUDY = "studies/quickstart_standin.json"


def body(calidem, work, refs):
    ref = f"{refs[0]}/standin"
    c = f"{work}/case"
    shutil.copytree(f"{ref}/runs", f"{c}/runs")
    before = open(f"{c}/runs/history.h5", "rb").read()
    ro = f"{c}/ro"
    os.makedirs(ro)
    F.mount("bind-mount the runs folder", "--bind", f"{c}/runs", ro)
    try:
        F.mount("make the bind mount read-only", "-o", "remount,bind,ro", ro)
        try:
            open(f"{ro}/probe", "w").close()
            F.fail(f"{ro} is writable after the read-only remount")
        except OSError:
            pass
        r = F.run([calidem, "calibrate", STUDY, "--runs", ro, "--reports", f"{c}/rep", "--progress", "0"],
                  f"{c}/calibrate")
        st_run, st = F.status(calidem, STUDY, ro)
    finally:
        F.umount(ro)
    if r.rc != 0:
        F.fail(f"calibrate on the read-only runs folder failed (exit {r.rc}): {r.text()}")
    F.same_report(f"{ref}/rep/report.json", f"{c}/rep/report.json", "the replay from a read-only runs folder")
    if st is None:
        F.fail(f"status on the read-only runs folder failed (exit {st_run.rc}): {st_run.text()}")
    diff = F.differences(F.load_json(f"{ref}/status.json", "the reference status"), st, ignored=F.STATUS_IGNORED)
    if diff:
        F.fail(f"status on the read-only runs folder differs from the reference's: {diff[:5]}")
    if open(f"{c}/runs/history.h5", "rb").read() != before:
        F.fail("the history changed")
    F.note(f"replayed from a read-only folder: {r.out.splitlines()[2] if len(r.out.splitlines()) > 2 else r.out}")


F.main(body)
