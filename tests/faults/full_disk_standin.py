#!/usr/bin/env python3
"""faults:full-disk-standin — a real full disk: the stand-in calibration (the shipped study) runs in
a runs folder on a 560 KiB tmpfs. Every evaluation rewrites the whole history beside the old one
(history.h5.tmp, then a rename), and the history grows by a 64-row chunk at a time (135 KB up to 64
evaluations, 383 KB at 343), so that part-way (after 193 evaluations, on Debian 12's tmpfs) the
old history and its rewrite no longer fit together.

The calibration must stop there with "No space left on device" and the file on stderr (exit 1 or
2), `calidem status --json 1` must count no failed evaluation, and no *.tmp may be left. Then the
runs folder is copied out, the tmpfs unmounted, the copy put back in its place, and the same
command must finish with the reference's report (the fixture's), moving nothing aside as damaged.
Skipped (77) where mount is not permitted.

Usage: full_disk_standin.py CALIDEM WORK REFERENCE_STANDIN
"""
import os
import shutil

import faultlib as F

STUDY = "studies/quickstart_standin.json"


def body(calidem, work, refs):
    report = f"{refs[0]}/standin/rep/report.json"
    c = f"{work}/case"
    os.makedirs(f"{c}/runs")
    F.mount("mount a tmpfs", "-t", "tmpfs", "-o", "size=560k", "tmpfs", f"{c}/runs")
    try:
        r = F.run(F.calibrate(calidem, STUDY, c), f"{c}.full")
        st_run, st = F.status(calidem, STUDY, f"{c}/runs")
        F.no_tmp(c, "on the full disk")
        shutil.copytree(f"{c}/runs", f"{c}/saved", symlinks=True)
    finally:
        F.umount(f"{c}/runs")
    if r.rc not in (1, 2):
        F.fail(f"on the full disk: expected exit 1 or 2, got {r.rc}: {r.text()}")
    if "No space left on device" not in r.err or f"{c}/runs/history.h5" not in r.err:
        F.fail(f"on the full disk: stderr does not name the cause and the history: {r.err!r}")
    if st is None:
        F.fail(f"calidem status fails on the full disk (exit {st_run.rc}): {st_run.text()}")
    if F.failed_count(st):
        F.fail(f"the full disk was recorded as failed evaluations: {st['problems']}")
    F.note(f"stopped by the full disk after {F.recorded(st)} evaluations: {r.err.strip()}")
    if not 64 < F.recorded(st) < 343:
        F.fail(f"expected the disk to fill part-way, after {F.recorded(st)} of 343 evaluations")
    os.rmdir(f"{c}/runs")  # the mount point, empty
    os.rename(f"{c}/saved", f"{c}/runs")
    again = F.run(F.calibrate(calidem, STUDY, c), f"{c}.again")
    if again.rc != 0:
        F.fail(f"the rerun on a disk with room failed (exit {again.rc}): {again.text()}")
    F.same_report(report, f"{c}/rep/report.json", "the rerun on a disk with room")
    F.no_tmp(c, "the rerun")
    F.no_damaged(c, "the rerun")
    F.note("the rerun gave the reference report")


F.main(body)
