#!/usr/bin/env python3
"""faults:io-errors-standin — an I/O error (ENOSPC, EIO) stops the calibration at once with a message
naming the file and the cause, records nothing for the evaluation it met (in particular no failed
evaluation), leaves no *.tmp file, and the same command rerun without the error gives the
uninterrupted report.

The fixture's small stand-in study runs once under strace to list its calls; then each case below
runs the whole calibration with one call failed (strace -e inject=CALL:error=ERRNO:when=K, checked
in its own trace to be the intended call):

  ENOSPC  pwrite64 of calidem.lock            before the first evaluation
  ENOSPC  write of history.h5.tmp             evaluations 1, 21
  ENOSPC  fsync of history.h5.tmp             the last evaluation
  ENOSPC  write of report.json.tmp            the report, every evaluation recorded
  EIO     fsync of history.h5.tmp             evaluation 1
  EIO     write of history.h5.tmp             evaluation 10
  EIO     rename of history.h5.tmp            evaluation 30
  EIO     fsync of report.json.tmp            the report
  EIO     fsync of the runs folder            evaluation 15, after the rename of its history

Each must exit 1 or 2, say the cause ("No space left on device", "Input/output error") and the
file's path on stderr; `calidem status --json 1` must then count no failed evaluation and exactly
the evaluations finished before the one that met the error; no *.tmp may be left; and the same
command without strace must finish with the reference's report, moving nothing aside as damaged.

The last case is special: its error comes after the new history was renamed in place, so the
evaluation is in the history although the calibration stopped on it, and the message must say so.
Whether it does is recorded (not failed here) in WORK/after_rename.txt, which
faults:io-error-after-rename checks, so that this test still says whether the rest held.

Usage: io_errors_standin.py CALIDEM WORK REFERENCE_STANDIN
"""
import os
import shutil

import faultlib as F

CAUSE = {"ENOSPC": "No space left on device", "EIO": "Input/output error"}


def body(calidem, work, refs):
    F.need_strace()
    ref = refs[0]
    study, report = f"{ref}/small.json", f"{ref}/small/rep/report.json"
    t = f"{work}/trace"
    os.makedirs(t)
    r = F.run(F.strace("-o", f"{t}.strace", "-e", f"trace={F.TRACE_CALLS}", "--") + F.calibrate(calidem, study, t), t)
    if r.rc != 0:
        F.fail(f"traced run failed (exit {r.rc}): {r.text()}")
    calls = F.file_calls(f"{t}.strace", t)
    history = r"^{}:RUNS/runs/history\.h5\.tmp$"
    n = len([c for c in calls if c.name == "rename" and c.sig.endswith("/history.h5.tmp")])
    cases = [
        ("ENOSPC", F.find_call(calls, "pwrite64", r"RUNS/runs/calidem\.lock$")),
        ("ENOSPC", F.find_call(calls, "write", history.format("write"), 1)),
        ("ENOSPC", F.find_call(calls, "write", history.format("write"), 21)),
        ("ENOSPC", F.find_call(calls, "fsync", history.format("fsync"), n)),
        ("ENOSPC", F.find_call(calls, "write", r"RUNS/rep/report\.json\.tmp$")),
        ("EIO", F.find_call(calls, "fsync", history.format("fsync"), 1)),
        ("EIO", F.find_call(calls, "write", history.format("write"), 10)),
        ("EIO", F.find_call(calls, "rename", history.format("rename"), 30)),
        ("EIO", F.find_call(calls, "fsync", r"RUNS/rep/report\.json\.tmp$")),
        ("EIO", F.find_call(calls, "fsync", r"^fsync:RUNS/runs$", 15)),
    ]
    after_rename = []

    def check(i, case):
        errno_name, call = case
        c = f"{work}/case_{i}"
        os.makedirs(c)
        what = f"case {i} of {len(cases)}, {errno_name} at {call}"
        repro = (f"strace -f -e inject={call.name}:error={errno_name}:when={call.k} "
                 f"{' '.join(F.calibrate(calidem, study, 'CASE'))}")
        r, injected = F.inject_error(call, errno_name, c, c, F.calibrate(calidem, study, c))
        if injected != call.sig:
            F.fail(f"{what}: the error was injected at {injected} instead (strace's count drifted)")
        wrong = []  # every way this case breaks the guarantee, so that one does not hide another
        if r.rc not in (1, 2):
            wrong.append(f"expected exit 1 or 2, got {r.rc}: {r.text()}")
        path = call.sig.split(":", 1)[1].replace("RUNS", c)
        if CAUSE[errno_name] not in r.err or path.removesuffix(".tmp") not in r.err:
            wrong.append(f"stderr does not name the cause ({CAUSE[errno_name]}) and the file ({path}): {r.err}")
        st_run, st = F.status(calidem, study, f"{c}/runs")
        if st is None:
            wrong.append(f"calidem status fails after the error (exit {st_run.rc}): {st_run.text()}")
        elif F.failed_count(st):
            wrong.append(f"the I/O error was recorded as a failed evaluation: {st['problems']}")
        elif call.name == "fsync" and call.sig.endswith("RUNS/runs"):
            # After the rename the new history is in place and cannot be taken back: the
            # evaluation is recorded, and the message must say so (docs/reliability.md).
            if F.recorded(st) != call.appends + 1 or "is in the history" not in r.err:
                after_rename.append(f"{what}: {F.recorded(st)} evaluation(s) recorded after {call.appends} had "
                                    f"finished, and stderr must say the last one is in the history: {r.err} "
                                    f"(reproduce: {repro}; calidem status {study} --runs CASE/runs)")
        elif F.recorded(st) != call.appends:
            wrong.append(f"{F.recorded(st)} evaluation(s) recorded, but {call.appends} had finished when the error came")
        try:
            F.no_tmp(c, what)
        except F.Failed as e:
            wrong.append(str(e))
        again = F.run(F.calibrate(calidem, study, c), c + ".again")
        if again.rc != 0:
            wrong.append(f"the rerun without the error failed (exit {again.rc}): {again.text()}")
        else:
            try:
                F.same_report(report, f"{c}/rep/report.json", "the rerun without the error")
                F.no_tmp(c, "the rerun without the error")
                F.no_damaged(c, "the rerun without the error")
            except F.Failed as e:
                wrong.append(str(e))
        if wrong:
            F.fail(f"{what} (reproduce: {repro}, then the same without strace):\n    " + "\n    ".join(wrong))
        print(f"ok {what}: exit {r.rc}, {F.recorded(st)} recorded; the rerun gave the reference report", flush=True)
        shutil.rmtree(c)

    try:
        F.for_each(cases, check)
    finally:
        with open(f"{work}/after_rename.txt", "w") as f:
            f.write("\n".join(after_rename))


F.main(body)
