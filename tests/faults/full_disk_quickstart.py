#!/usr/bin/env python3
"""faults:full-disk-quickstart — a real full disk under the EPT runs of studies/quickstart.json (the
original report: a disk that filled during a calibration). runs/evaluations is a 700 KiB tmpfs; a
finished run folder takes ~250 KB, one being computed up to ~330 KB (two checkpoints while the
newer replaces the older), so the third evaluation does not fit. To spare the two evaluations'
simulation (~14 s), the reference's folders of the first two are copied into the tmpfs first
(read back, not simulated: faultlib.seed_evaluations).

The calibration must stop with "No space left on device" and a file under evaluations/ on stderr
(exit 1 or 2); `calidem status --json 1` must show no failed evaluation or run (no failed.json) and
only the two evaluations before it recorded; no *.tmp may be left. Then evaluations/ is copied out,
the tmpfs unmounted, the copy put back, the reference's other folders copied in, and the same
command must finish with the reference's report, moving nothing aside as damaged. Skipped (77)
where mount is not permitted.

Usage: full_disk_quickstart.py CALIDEM WORK REFERENCE_QUICKSTART
"""
import os
import shutil

import faultlib as F

STUDY = "studies/quickstart.json"


def first_folders(trace, root, n):
    """The run folders of the first n evaluations, in order (from the fixture's trace)."""
    out = []
    for c in F.file_calls(trace, root):
        if c.name == "write" and c.sig.endswith("/config.json.tmp") and c.appends < n:
            out.append(c.sig.split("/evaluations/")[1].split("/")[0])
    return out


def body(calidem, work, refs):
    ref_case = f"{refs[0]}/quickstart"
    first_two = first_folders(f"{refs[0]}/quickstart.strace", ref_case, 2)
    if len(first_two) != 2:
        F.fail(f"expected two run folders for the first two evaluations of the reference, found {first_two}")
    c = f"{work}/case"
    ev = f"{c}/runs/evaluations"
    os.makedirs(ev)
    F.mount("mount a tmpfs", "-t", "tmpfs", "-o", "size=700k", "tmpfs", ev)
    try:
        for f in first_two:
            shutil.copytree(f"{ref_case}/runs/evaluations/{f}", f"{ev}/{f}", symlinks=True)
        r = F.run(F.calibrate(calidem, STUDY, c), f"{c}.full")
        st_run, st = F.status(calidem, STUDY, f"{c}/runs")
        tmp_left = F.files_named(c, r"\.tmp$")
        failed_files = F.files_named(c, r"^failed\.json$")
        shutil.copytree(ev, f"{c}/saved", symlinks=True)
    finally:
        F.umount(ev)
    wrong = []
    if r.rc not in (1, 2):
        wrong.append(f"expected exit 1 or 2, got {r.rc}: {r.text()}")
    if "No space left on device" not in r.err or f"{ev}/" not in r.err:
        wrong.append(f"stderr does not name the cause and a file under {ev}: {r.err!r}")
    if st is None:
        wrong.append(f"calidem status fails after the full disk (exit {st_run.rc}): {st_run.text()}")
    elif F.failed_count(st) or F.recorded(st) != 2:
        wrong.append(f"expected 2 evaluations recorded and none failed, status says {F.recorded(st)} recorded, "
                     f"{F.failed_count(st)} failed")
    if failed_files:
        wrong.append(f"the full disk was recorded as a failed run: {failed_files}")
    if tmp_left:
        wrong.append(f"temporary files left behind: {tmp_left}")
    os.rmdir(ev)
    os.rename(f"{c}/saved", ev)
    F.seed_evaluations(f"{ref_case}/runs", f"{c}/runs")
    again = F.run(F.calibrate(calidem, STUDY, c), f"{c}.again")
    if again.rc != 0:
        wrong.append(f"the rerun on a disk with room failed (exit {again.rc}): {again.text()}")
    else:
        try:
            F.same_report(f"{ref_case}/rep/report.json", f"{c}/rep/report.json", "the rerun on a disk with room")
            F.no_tmp(c, "the rerun")
            F.no_damaged(c, "the rerun")
        except F.Failed as e:
            wrong.append(str(e))
    if wrong:
        F.fail(f"the calibration on a full disk (reproduce: mount -t tmpfs -o size=700k tmpfs RUNS/evaluations, "
               f"copy in {', '.join(first_two)} from a finished quickstart, then "
               f"{' '.join(F.calibrate(calidem, STUDY, 'CASE'))} with --runs RUNS):\n    " + "\n    ".join(wrong))
    F.note(f"stopped on the full disk ({r.err.strip()}); the rerun gave the reference report")


F.main(body)
