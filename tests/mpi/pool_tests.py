#!/usr/bin/env python3
"""The MPI evaluation pool on the program itself (calibration/pool/; python3 standard library).

  pool_tests.py TEST MPIRUN CALIDEM WORK

TEST is one of calibrate, sensitivity, kill-worker, worker-error (see each function). Run from the
source tree root (the studies name their lab data relative to it); WORK is the test's scratch
folder, emptied first. Exit status 0 passed, 1 failed (the reason on stderr, starting "FAIL:").
There is no skip: a build with the pool that cannot run mpirun fails its tests.

Every pool run is `mpirun --oversubscribe -np 3` (rank 0 and two workers); as root OpenMPI needs
OMPI_ALLOW_RUN_AS_ROOT, set here. Reports are compared with tests/faults/compare_reports.py's
rules (exact numbers; wall times, provenance, paths and how the records were got left out), and
here also the report's `concurrency`, which says how the run shared its cores (and the pool).
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "faults"))
from compare_reports import REPORT_IGNORED, differences  # noqa: E402

IGNORED = REPORT_IGNORED | {("concurrency",)}
RANKS = 3
os.environ["CALIDEM_PYTHON"] = "/nonexistent"  # figures cost seconds and are not tested here
os.environ["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
os.environ["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"


class Failed(Exception):
    pass


def fail(why):
    raise Failed(why)


def note(what):
    print(f"-- {what}", flush=True)


def run(cmd, timeout=120, expect=0):
    note(" ".join(cmd))
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if expect is not None and p.returncode != expect:
        fail(f"exit {p.returncode} (expected {expect}) from {' '.join(cmd)}\nstdout:\n{p.stdout}\nstderr:\n{p.stderr}")
    return p


def pool(mpirun, calidem, *args):
    return [mpirun, "--oversubscribe", "-np", str(RANKS), calidem, *args]


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def write_study(work, name, study):
    path = os.path.join(work, name + ".json")
    with open(path, "w", encoding="utf-8") as f:
        json.dump(study, f, indent=1)
    return path


def same_report(a, b, what):
    diff = differences(load(a), load(b), ignored=IGNORED)
    if diff:
        fail(f"{what}: the reports differ in {len(diff)} place(s):\n" + "\n".join(diff[:20]))
    note(f"{what}: the reports agree in every number")


def check_pool_recorded(report, workers):
    c = load(report).get("concurrency", {})
    if c.get("pool") != {"workers": workers, "threads_per_worker": 1}:
        fail(f"{report}: concurrency.pool is {c.get('pool')}, expected {workers} workers x 1 thread")


def standin_study(name, moisture=None, budget=(60, 60), replicates=3, delay_s=0.0):
    """A copy of studies/quickstart_standin.json with a smaller search (seconds)."""
    s = load("studies/quickstart_standin.json")
    s["name"] = name
    if moisture:
        s["moisture"] = s["moisture"][:moisture]
    s["search"]["global"]["max_evaluations"], s["search"]["local"]["max_evaluations"] = budget
    s["replicates"] = replicates
    s["standin"]["delay_s"] = delay_s
    return s


def calibrate_pair(mpirun, calidem, work, study, tag):
    """Serial and pool runs of `study` in their own folders; the two report paths."""
    reports = []
    for how in ("serial", "pool"):
        args = ["calibrate", study, "--runs", f"{work}/{tag}-{how}/runs", "--reports", f"{work}/{tag}-{how}/reports"]
        p = run([calidem, *args] if how == "serial" else pool(mpirun, calidem, *args))
        if how == "pool" and f"pool of {RANKS - 1} worker(s)" not in p.stdout:
            fail(f"the pool run's header does not name the pool:\n{p.stdout}")
        reports.append(f"{work}/{tag}-{how}/reports/report.json")
    return reports


def test_calibrate(mpirun, calidem, work):
    """A stand-in calibration (four moisture contents, one joint search): the same report, number
    for number, serially and under -np 3."""
    study = write_study(work, "pool_standin", standin_study("pool_standin"))
    serial, pooled = calibrate_pair(mpirun, calidem, work, study, "calibrate")
    same_report(serial, pooled, "calibrate serial vs -np 3")
    check_pool_recorded(pooled, RANKS - 1)
    if "pool" in load(serial).get("concurrency", {}):
        fail("the serial report names a pool")


def test_sensitivity(mpirun, calidem, work):
    """studies/sensitivity.json on the stand-in (66 design points at once): the same report
    serially and under -np 3."""
    s = load("studies/sensitivity.json")
    s["name"], s["model"] = "pool_sensitivity", "standin"
    study = write_study(work, "pool_sensitivity", s)
    out = []
    for how in ("serial", "pool"):
        args = ["sensitivity", study, "--runs", f"{work}/{how}/runs", "--reports", f"{work}/{how}/reports"]
        run([calidem, *args] if how == "serial" else pool(mpirun, calidem, *args))
        out.append(f"{work}/{how}/reports/sensitivity.json")
    same_report(*out, "sensitivity serial vs -np 3")
    check_pool_recorded(out[1], RANKS - 1)


def rank_pids(mpirun_pid):
    """{rank: pid} of mpirun's children, from the rank each one's environment names."""
    ranks = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="utf-8") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            if ppid != mpirun_pid:
                continue
            with open(f"/proc/{entry}/environ", "rb") as f:
                env = dict(v.split(b"=", 1) for v in f.read().split(b"\0") if b"=" in v)
            if b"OMPI_COMM_WORLD_RANK" in env:
                ranks[int(env[b"OMPI_COMM_WORLD_RANK"])] = int(entry)
        except (OSError, ValueError, IndexError):
            continue
    return ranks


def test_kill_worker(mpirun, calidem, work):
    """kill -9 of worker rank 1 mid-run (stand-in sleeping 0.3 s an evaluation): the job ends, the
    same command then completes, its report equals the serial one, and every evaluation finished
    before the kill is replayed from the history, not recomputed."""
    s = standin_study("pool_kill", moisture=2, budget=(14, 8), replicates=2, delay_s=0.3)
    study = write_study(work, "pool_kill", s)
    run([calidem, "calibrate", study, "--runs", f"{work}/serial/runs", "--reports", f"{work}/serial/reports"])
    args = ["calibrate", study, "--runs", f"{work}/pool/runs", "--reports", f"{work}/pool/reports", "--progress", "1"]
    cmd = pool(mpirun, calidem, *args)
    note(" ".join(cmd) + "   (rank 1 killed mid-run)")
    log_path = f"{work}/killed.log"
    with open(log_path, "w", encoding="utf-8") as log:
        job = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, text=True, start_new_session=True)
        try:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and job.poll() is None:
                with open(log_path, encoding="utf-8") as f:
                    done = sum(1 for line in f if line.startswith("  ") and "misfit" in line and "#" in line)
                if done >= 4:
                    break
                time.sleep(0.05)
            if job.poll() is not None:
                fail(f"the job ended (exit {job.returncode}) before the kill:\n{open(log_path).read()}")
            if done < 4:
                fail("no evaluation finished in 60 s")
            ranks = rank_pids(job.pid)
            if 1 not in ranks:
                fail(f"no rank 1 among mpirun's children ({ranks})")
            os.kill(ranks[1], signal.SIGKILL)
            note(f"killed rank 1 (pid {ranks[1]}) after {done} evaluations finished")
            rc = job.wait(timeout=60)
        finally:
            if job.poll() is None:
                os.killpg(job.pid, signal.SIGKILL)
                job.wait()
    with open(log_path, encoding="utf-8") as f:
        finished = sum(1 for line in f if line.startswith("  ") and "misfit" in line and "#" in line)
    if rc == 0:
        fail(f"the job with a killed worker exited 0:\n{open(log_path).read()}")
    if os.path.exists(f"{work}/pool/reports/report.json"):
        fail("the killed job wrote a report")
    note(f"the job ended with exit {rc}; {finished} evaluations had finished")
    status = json.loads(run([calidem, "status", study, "--runs", f"{work}/pool/runs", "--json", "1"]).stdout)
    recorded = status["evaluations"]["recorded"]
    if recorded < finished:
        fail(f"the history holds {recorded} evaluations, but {finished} had finished before the kill")
    run(pool(mpirun, calidem, *args))
    pooled = f"{work}/pool/reports/report.json"
    same_report(f"{work}/serial/reports/report.json", pooled, "serial vs -np 3 with a killed worker, rerun")
    r = load(pooled)
    if r["evaluations_replayed_from_history"] != recorded or recorded == 0:
        fail(f"the rerun replayed {r['evaluations_replayed_from_history']} evaluations, "
             f"the history held {recorded}")
    if r["evaluations_replayed_from_history"] + r["evaluations_computed_this_run"] != r["evaluations"]:
        fail("replayed + computed != evaluations")
    note(f"rerun: {recorded} replayed from the history, {r['evaluations_computed_this_run']} computed")


def test_worker_error(mpirun, calidem, work):
    """A worker's non-simulation error (its run folder cannot be made: the runs folder's
    evaluations/ is a file): the job fails with the worker's message and a nonzero exit, and
    nothing is recorded. The serial run fails with the same message."""
    runs = f"{work}/runs"
    os.makedirs(runs)
    open(f"{runs}/evaluations", "w").close()
    args = ["calibrate", "studies/quickstart.json", "--runs", runs, "--reports", f"{work}/reports"]
    p = run(pool(mpirun, calidem, *args), expect=None)
    if p.returncode == 0:
        fail(f"exit 0 with a failing worker:\n{p.stdout}\n{p.stderr}")
    want = "calidem calibrate: error: worker rank "
    line = next((x for x in p.stderr.splitlines() if x.startswith(want)), None)
    if not line or "Not a directory" not in line or "evaluations/eval_" not in line:
        fail(f"no line '{want}N: ... Not a directory ... evaluations/eval_...' on stderr:\n{p.stderr}")
    note(f"pool: exit {p.returncode}, {line}")
    if os.path.exists(f"{runs}/history.h5") or os.path.exists(f"{work}/reports"):
        fail("a history or a report was written for a failed evaluation")
    s = run([calidem, *args], expect=1)
    serial = next((x for x in s.stderr.splitlines() if x.startswith("calidem calibrate: error: ")), "")
    if serial.replace("calidem calibrate: error: ", "") != line.split(": ", 3)[3]:
        fail(f"the serial run's message differs:\n  {serial}\n  {line}")


TESTS = {"calibrate": test_calibrate, "sensitivity": test_sensitivity, "kill-worker": test_kill_worker,
         "worker-error": test_worker_error}


def main(argv):
    if len(argv) != 5 or argv[1] not in TESTS:
        print(__doc__, file=sys.stderr)
        return 2
    name, mpirun, calidem, work = argv[1], argv[2], os.path.abspath(argv[3]), os.path.abspath(argv[4])
    t0 = time.monotonic()
    try:
        if not shutil.which(mpirun):
            fail(f"mpirun not found ({mpirun}): the pool is built (CALIDEM_HAVE_MPI) but cannot be "
                 "tested; install openmpi-bin (scripts/install-deps.sh)")
        if not os.path.isfile("studies/quickstart_standin.json"):
            fail(f"run from the source tree root (cwd is {os.getcwd()})")
        shutil.rmtree(work, ignore_errors=True)
        os.makedirs(work)
        TESTS[name](mpirun, calidem, work)
    except (Failed, subprocess.TimeoutExpired) as e:
        print(f"FAIL: {e}", file=sys.stderr, flush=True)
        return 1
    print(f"PASS ({time.monotonic() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
