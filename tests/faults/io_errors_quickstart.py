#!/usr/bin/env python3
"""faults:io-errors-quickstart — an I/O error while an EPT run writes its files (real DEM,
studies/quickstart.json) stops the calibration at once with a message naming the file and the
cause, records nothing (no failed evaluation, no failed run: no failed.json), leaves no *.tmp file,
and the same command rerun gives the uninterrupted report.

Cases (calls taken from the fixture's trace, reference_quickstart.py):
  ENOSPC  write of checkpoints/sigma_1_1.h5.tmp   the second level's checkpoint, first evaluation
  EIO     fsync of summary.json.tmp               every level finished, the summary being written
  ENOSPC  write of checkpoints/sigma_1_1.h5.tmp   in the fourth evaluation: the reference's folders of
                                                  the first three are copied in beforehand (read
                                                  back, not simulated), and strace -P fails the
                                                  first write of that file
Each runs the whole calibration (no --max-evaluations: the error must stop it by itself) with that
call failed (strace -e inject=CALL:error=ERRNO:when=K, checked in its own trace to be the intended
call); a case in the first evaluation and one later, since NLopt's DIRECT, told to stop in its
first evaluation, still asks for another point. It must exit 1 or 2 and name the cause ("No space
left on device", "Input/output error") and the file on stderr; `calidem status --json 1` must show
only the evaluations before it recorded and no failed evaluation or run (no failed.json); no *.tmp
may be left. Then, as in kill_quickstart.py, the reference's other evaluation folders are copied in
(faultlib.seed_evaluations) and the same command is run without strace: it computes the evaluation
that met the error from what the error left, reads the rest back, and must give the reference's
report, moving nothing aside as damaged. That evaluation's files must also equal the reference's
but for timings; what differs goes to WORK/bitwise.txt, checked by
faults:io-errors-quickstart-bitwise.

Usage: io_errors_quickstart.py CALIDEM WORK REFERENCE_QUICKSTART
"""
import os
import shutil

import faultlib as F

CAUSE = {"ENOSPC": "No space left on device", "EIO": "Input/output error"}
STUDY = "studies/quickstart.json"
CASES = [
    ("ENOSPC", "write", r"/evaluations/eval_[0-9a-f]+/checkpoints/sigma_1_1\.h5\.tmp$"),
    ("EIO", "fsync", r"/evaluations/eval_[0-9a-f]+/summary\.json\.tmp$"),
]


def body(calidem, work, refs):
    F.need_strace()
    ref_case = f"{refs[0]}/quickstart"
    calls = F.file_calls(f"{refs[0]}/quickstart.strace", ref_case)
    cases = [(e, F.find_call(calls, name, pattern), False) for e, name, pattern in CASES]
    cases.append(("ENOSPC", F.find_call(calls, "write", r"/checkpoints/sigma_1_1\.h5\.tmp$", appends=3), True))
    bitwise = []

    def check(i, case):
        errno_name, call, later = case
        c = f"{work}/case_{i}"
        os.makedirs(c)
        what = f"case {i} of {len(cases)}, {errno_name} at {call}"
        target = call.sig.split(":", 1)[1].replace("RUNS", c)
        mine = target.split("/evaluations/")[1].split("/")[0]
        if later:  # the evaluations before it read back
            os.makedirs(f"{c}/runs/evaluations")
            F.seed_evaluations(f"{ref_case}/runs", f"{c}/runs")
            shutil.rmtree(f"{c}/runs/evaluations/{mine}")
            what += f" (evaluation {call.appends})"
        repro = (f"strace -f {'-P ' + target + ' ' if later else ''}-e inject={call.name}:error={errno_name}:"
                 f"when={1 if later else call.k} {' '.join(F.calibrate(calidem, STUDY, 'CASE'))}")
        r, injected = F.inject_error(call, errno_name, c, c, F.calibrate(calidem, STUDY, c),
                                     path=target if later else None)
        if injected != call.sig:
            F.fail(f"{what}: the error was injected at {injected} instead (strace's count drifted)")
        wrong = []
        if r.rc not in (1, 2):
            wrong.append(f"expected exit 1 or 2, got {r.rc}: {r.text()}")
        path = call.sig.split(":", 1)[1].replace("RUNS", c)
        if CAUSE[errno_name] not in r.err or path.removesuffix(".tmp") not in r.err:
            wrong.append(f"stderr does not name the cause ({CAUSE[errno_name]}) and the file ({path}): {r.err!r}")
        st_run, st = F.status(calidem, STUDY, f"{c}/runs")
        if st is None:
            wrong.append(f"calidem status fails after the error (exit {st_run.rc}): {st_run.text()}")
        elif F.failed_count(st) or F.recorded(st) != call.appends:
            wrong.append(f"recorded {F.recorded(st)} evaluation(s) ({call.appends} had finished), "
                         f"{F.failed_count(st)} failed: {st}")
        failed_files = F.files_named(c, r"^failed\.json$")
        if failed_files:
            wrong.append(f"the I/O error was recorded as a failed run: {failed_files}")
        try:
            F.no_tmp(c, what)
        except F.Failed as e:
            wrong.append(str(e))
        F.seed_evaluations(f"{ref_case}/runs", f"{c}/runs")
        again = F.run(F.calibrate(calidem, STUDY, c), c + ".again")
        if again.rc != 0:
            wrong.append(f"the rerun without the error failed (exit {again.rc}): {again.text()}")
        else:
            try:
                F.same_report(f"{ref_case}/rep/report.json", f"{c}/rep/report.json", "the rerun without the error")
                F.no_tmp(c, "the rerun without the error")
                F.no_damaged(c, "the rerun without the error")
            except F.Failed as e:
                wrong.append(str(e))
            try:
                F.same_run_files(f"{ref_case}/runs/evaluations/{mine}", f"{c}/runs/evaluations/{mine}",
                                 f"{what}: the rerun's files are not bit-identical to an uninterrupted run's")
            except F.Failed as e:
                bitwise.append(str(e))
        if wrong:
            F.fail(f"{what} (reproduce: {repro}, then the same without strace):\n    " + "\n    ".join(wrong))
        print(f"ok {what}: exit {r.rc}; the rerun gave the reference report", flush=True)
        shutil.rmtree(c)

    try:
        F.for_each(cases, check)
    finally:
        with open(f"{work}/bitwise.txt", "w") as f:
            f.write("\n".join(bitwise))


F.main(body)
