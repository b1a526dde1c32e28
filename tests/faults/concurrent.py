#!/usr/bin/env python3
"""faults:concurrent — one writer per runs folder: while calibration A runs, a second `calidem
calibrate` B on the same study and runs folder is refused with a message naming A ("is in use by
another calidem (PID <A's pid> on <host>, since ...: calidem calibrate ...)"), `calidem status`
works beside A, and A finishes with the reference's report and exactly the reference's records (no
evaluation twice).

A is the fixture's small stand-in study under strace, which holds its 10th write for 2 s (-e
inject=write:delay_enter) so that it surely runs while B and status do. B starts once A's
calidem.lock names its PID; status is then asked every 0.1 s until A ends, and each must exit 0.

Usage: concurrent.py CALIDEM WORK REFERENCE_STANDIN
"""
import os
import re
import subprocess
import time

import faultlib as F


def body(calidem, work, refs):
    F.need_strace()
    ref = refs[0]
    study, report = f"{ref}/small.json", f"{ref}/small/rep/report.json"
    c = f"{work}/case"
    os.makedirs(c)
    a_cmd = F.strace("-o", f"{c}/a.strace", "-e", "trace=write", "-e", "inject=write:delay_enter=2000000:when=10",
                     "--") + [calidem, "calibrate", study, "--runs", f"{c}/runs", "--reports", f"{c}/rep_a",
                              "--progress", "0"]
    with open(f"{c}/a.out", "w") as out, open(f"{c}/a.err", "w") as err:
        a = subprocess.Popen(a_cmd, stdin=subprocess.DEVNULL, stdout=out, stderr=err)
    try:
        lock, holder = f"{c}/runs/calidem.lock", ""
        deadline = time.monotonic() + 20
        while not holder.startswith("PID ") and time.monotonic() < deadline and a.poll() is None:
            time.sleep(0.01)
            try:
                holder = open(lock).read()
            except OSError:
                pass
        m = re.match(r"PID (\d+) on ", holder)
        if not m:
            F.fail(f"A never wrote its PID into {lock} (A exit {a.poll()}): {holder!r}")
        pid = int(m.group(1))
        try:
            exe = os.readlink(f"/proc/{pid}/exe")
        except OSError as e:
            F.fail(f"the PID in the lock file, {pid}, is no running process: {e}")
        if os.path.realpath(exe) != os.path.realpath(calidem):
            F.fail(f"the PID in the lock file, {pid}, runs {exe}, not calidem")
        b = F.run([calidem, "calibrate", study, "--runs", f"{c}/runs", "--reports", f"{c}/rep_b", "--progress", "0"],
                  f"{c}/b")
        a_alive_after_b = a.poll() is None
        statuses = []
        while a.poll() is None:
            statuses.append(F.status(calidem, study, f"{c}/runs"))
            time.sleep(0.1)
        rc_a = a.wait()
    finally:
        if a.poll() is None:
            a.kill()
            a.wait()
    if b.rc == 0:
        F.fail(f"B ran beside A: {b.text()}")
    expected = f"is in use by another calidem (PID {pid} on "
    if expected not in b.err or "calidem calibrate" not in b.err.split(expected, 1)[1]:
        F.fail(f"B's message does not name A (expected {expected!r}...: calidem calibrate ...): {b.err!r}")
    if not a_alive_after_b:
        F.fail("A had finished before B was refused: the test proves nothing (A was meant to be held 2 s)")
    if os.path.exists(f"{c}/rep_b/report.json"):
        F.fail("B wrote a report")
    F.note(f"B refused (exit {b.rc}): {b.err.strip()}")
    if not statuses:
        F.fail("no status ran while A did")
    for st_run, st in statuses:
        if st is None:
            F.fail(f"calidem status beside A failed (exit {st_run.rc}): {st_run.text()}")
    counts = [F.recorded(st) for _, st in statuses]
    if counts != sorted(counts):
        F.fail(f"status beside A saw the records go back: {counts}")
    F.note(f"{len(statuses)} status calls beside A, all exit 0, recorded {counts[0]} to {counts[-1]}")
    if rc_a != 0:
        F.fail(f"A failed (exit {rc_a}): {open(c + '/a.err').read()}")
    F.same_report(report, f"{c}/rep_a/report.json", "A's report")
    st_run, st = F.status(calidem, study, f"{c}/runs")
    reference = F.load_json(f"{ref}/small/status.json", "the reference status")
    if st is None or F.differences(reference, st, ignored=F.STATUS_IGNORED):
        F.fail(f"the history after A differs from the reference's (records {st and F.recorded(st)}, reference "
               f"{F.recorded(reference)}): {st_run.text()[:400]}")
    F.no_tmp(c, "after A")


F.main(body)
