"""Shared by the fault tests (tests/faults/*.py; python3 standard library only).

Every test is run as `python3 TEST.py CALIDEM WORK [REFERENCE...]` from the source tree root (the
studies name their lab data relative to it). WORK is the test's own scratch folder under the build
tree, emptied first; REFERENCE folders come from the fixtures (reference_*.py) and are only read.
Exit status: 0 passed, 1 failed (the reason on stderr, starting "FAIL:"), 77 skipped (ctest's
SKIP_RETURN_CODE; the reason on stdout, starting "SKIP:").
"""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_reports import REPORT_IGNORED, RUN_FILE_IGNORED_KEYS, STATUS_IGNORED, differences  # noqa: E402,F401

SKIP_CODE = 77

# Figures need matplotlib and cost seconds a report: not what these tests are about.
os.environ["CALIDEM_PYTHON"] = "/nonexistent"

# ---- the test's frame ----


class Failed(Exception):
    pass


def fail(why):
    raise Failed(why)


def for_each(items, check):
    """check(i, item) for every item (i from 1), going on past a failed one; then fails naming every
    item that failed and why (so that one broken point does not hide the others)."""
    failures = []
    for i, item in enumerate(items, 1):
        try:
            check(i, item)
        except Failed as e:
            print(f"FAILED: {e}", file=sys.stderr, flush=True)
            failures.append(str(e))
    if failures:
        fail(f"{len(failures)} of {len(items)} failed:\n" + "\n".join(failures))


def note(what):
    print(f"-- {what}", flush=True)


def main(body):
    """Runs body(calidem, work, references) and turns its outcome into the exit status."""
    argv = sys.argv
    if len(argv) < 3:
        print(f"usage: {argv[0]} CALIDEM WORK [REFERENCE...]", file=sys.stderr)
        sys.exit(2)
    calidem, work = os.path.abspath(argv[1]), os.path.abspath(argv[2])
    t0 = time.monotonic()
    try:
        if not os.access(calidem, os.X_OK):
            fail(f"calidem not found at {calidem}")
        if not os.path.isfile("studies/quickstart_standin.json"):
            fail(f"run from the source tree root (cwd is {os.getcwd()})")
        refs = []
        for r in argv[3:]:
            if not os.path.isdir(r):
                fail(f"no reference folder {r}: run its fixture first")
            refs.append(os.path.abspath(r))
        empty(work)
        body(calidem, work, refs)
    except Failed as e:
        print(f"FAIL: {e}", file=sys.stderr, flush=True)
        sys.exit(1)
    except Skipped as e:
        print(f"SKIP: {e}", flush=True)
        sys.exit(SKIP_CODE)
    note(f"passed in {time.monotonic() - t0:.1f} s")


class Skipped(Exception):
    pass


def skip(why):
    raise Skipped(why)


def empty(work):
    """Empties WORK, first taking away mounts that a test stopped part-way left under it."""
    os.makedirs(work, exist_ok=True)
    with open("/proc/self/mounts") as f:
        mounts = [line.split()[1].replace("\\040", " ") for line in f]
    for m in sorted((m for m in mounts if m.startswith(work + "/")), reverse=True):
        subprocess.run(["umount", m], stderr=subprocess.DEVNULL)
    for e in os.listdir(work):
        p = os.path.join(work, e)
        if os.path.isdir(p) and not os.path.islink(p):
            shutil.rmtree(p)
        else:
            os.unlink(p)


def need_strace():
    if not shutil.which("strace"):
        fail("strace is needed (apt-get install strace)")


# ---- running calidem ----


class Run:
    """A finished command: its exit status and output (also kept in files next to `record`)."""

    def __init__(self, rc, out, err):
        self.rc, self.out, self.err = rc, out, err

    def text(self):
        return (self.out + self.err).strip()


def run(cmd, record=None, stdin=subprocess.DEVNULL):
    p = subprocess.run(cmd, stdin=stdin, capture_output=True, text=True, errors="replace")
    rc = p.returncode if p.returncode >= 0 else 128 - p.returncode
    if record:
        with open(record + ".out", "w") as f:
            f.write(p.stdout)
        with open(record + ".err", "w") as f:
            f.write(p.stderr)
    return Run(rc, p.stdout, p.stderr)


def calibrate(calidem, study, case, *extra):
    """calidem calibrate STUDY --runs CASE/runs --reports CASE/rep --progress 0 EXTRA: the command."""
    return [calidem, "calibrate", study, "--runs", f"{case}/runs", "--reports", f"{case}/rep", "--progress", "0",
            *extra]


def status(calidem, study, runs):
    """(Run, parsed JSON or None) of `calidem status STUDY --runs RUNS --json 1`."""
    r = run([calidem, "status", study, "--runs", runs, "--json", "1"])
    try:
        j = json.loads(r.out) if r.rc == 0 else None
    except ValueError:
        j = None
    return r, j


def failed_count(st):
    """Failed evaluations in a status (all problems), plus the failed EPT runs of a lab study."""
    return sum(p["failed"] for p in st["problems"]) + len(st.get("runs", {}).get("failed", []))


def recorded(st):
    return st["evaluations"]["recorded"]


def files_named(top, pattern):
    """Paths under top whose name matches the regular expression."""
    out = []
    for d, dirs, files in os.walk(top):
        for n in dirs + files:
            if re.search(pattern, n):
                out.append(os.path.join(d, n))
    return sorted(out)


def no_tmp(top, what):
    left = files_named(top, r"\.tmp$")
    if left:
        fail(f"{what}: temporary files left behind: {left}")


def no_damaged(top, what):
    left = files_named(top, r"\.damaged-\d+$")
    if left:
        fail(f"{what}: moved aside as damaged, though nothing was damaged: {left}")


def seed_evaluations(ref_runs, runs):
    """Copies into RUNS/evaluations each evaluation folder of the reference that RUNS lacks.

    Evaluation folders are named by the SHA-256 of their spec, so a resumed calibration that asks
    the same points reads these back instead of simulating them (~7 s each); one that asks other
    points (after a wrong result) does not find them, and its report differs."""
    src, dst = os.path.join(ref_runs, "evaluations"), os.path.join(runs, "evaluations")
    os.makedirs(dst, exist_ok=True)
    for e in sorted(os.listdir(src)):
        if not os.path.exists(os.path.join(dst, e)):
            shutil.copytree(os.path.join(src, e), os.path.join(dst, e), symlinks=True)


# ---- comparing reports ----

def load_json(path, what):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{what}: cannot read {path}: {e}")


def same_report(reference, other, what):
    """Fails unless the report `other` equals the `reference` (both paths)."""
    diff = differences(load_json(reference, what), load_json(other, what))
    if diff:
        fail(f"{what}: the report differs from the reference {reference} in {len(diff)} place(s):\n  " +
             "\n  ".join(diff[:20]))


def same_run_files(ref_dir, dir, what):
    """Fails unless the JSON files of two evaluation folders (summary.json, level_K.json) agree."""
    names = sorted(n for n in os.listdir(ref_dir) if n.endswith(".json") and n != "config.json")
    for n in names:
        diff = differences(load_json(os.path.join(ref_dir, n), what), load_json(os.path.join(dir, n), what),
                           ignored=set(), ignored_keys=RUN_FILE_IGNORED_KEYS)
        if diff:
            fail(f"{what}: {dir}/{n} differs from the reference's in {len(diff)} place(s):\n  " +
                 "\n  ".join(diff[:20]))


# ---- strace: listing the calls, killing at one, failing one ----

# The calls that change files: what a kill or an injected error is aimed at. A leading "?" lets
# strace skip a name that this architecture lacks.
WRITE_CALLS = ["write", "pwrite64", "fsync", "fdatasync", "rename", "renameat", "renameat2", "ftruncate", "unlink",
               "unlinkat", "mkdir", "openat"]
TRACE_CALLS = ",".join("?" + c for c in WRITE_CALLS)
LINE = re.compile(r"^(\d+)\s+(\w+)\((.*)$")


def strace(*args):
    """strace following threads and showing the paths of fds (-y), stopping the program only at the
    traced calls (--seccomp-bpf: the DEM's million futex calls would otherwise cost minutes)."""
    return ["strace", "-f", "--seccomp-bpf", "-qq", "-y", *args]


def roots_of(root):
    return sorted({root.rstrip("/"), os.path.abspath(root).rstrip("/")}, key=len, reverse=True)


def signature(name, args, roots):
    """"CALL:FILE" of a traced call, FILE with the case folder written as RUNS (a run in another
    folder can be checked against it): the path of its fd (-y prints it as fd<path>), or its path
    argument; stdout and stderr by name."""
    m = re.match(r"(-?\d+|AT_FDCWD)<([^>]*)>", args)
    q = re.search(r'"((?:[^"\\]|\\.)*)"', args)
    if m and m.group(1) in ("1", "2"):
        target = "stdout" if m.group(1) == "1" else "stderr"
    elif name in ("rename", "renameat", "renameat2", "unlink", "unlinkat", "mkdir", "openat") and q:
        target = q.group(1)
    elif m:
        target = m.group(2)
    else:
        target = q.group(1) if q else "?"
    for r in roots:
        target = target.replace(r, "RUNS")
    return f"{name}:{target}"


def parse_trace(path):
    out = []
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            m = LINE.match(line.rstrip("\n"))
            if m:
                out.append((m.group(1), m.group(2), m.group(3), line))
    return out


class Call:
    """One traced call that changes a file: `name`, `k` (which call of that system call it is in its
    thread: strace's `when=K` counts per system call and per thread), `sig` (signature()), and the
    number of history appends that had finished before it (`appends`, by the folder fsync that ends
    each) and had renamed the new history in place (`renamed`)."""

    def __init__(self, name, k, sig, appends, renamed, line):
        self.name, self.k, self.sig, self.appends, self.renamed, self.line = name, k, sig, appends, renamed, line

    def __repr__(self):
        return f"{self.sig} (call {self.k} of {self.name})"


def file_calls(trace, root):
    """The calls in a trace (strace(-o TRACE -e trace=TRACE_CALLS)) that change files under root, or
    write stdout/stderr, in order. Fails if they come from more than one thread: the per-thread
    counts would then not say which call a `when=K` meets."""
    roots = roots_of(root)
    counts, tids, out = {}, set(), []
    appends = renamed = 0
    for tid, name, args, line in parse_trace(trace):
        counts[(tid, name)] = counts.get((tid, name), 0) + 1
        if name not in WRITE_CALLS:
            continue
        sig = signature(name, args, roots)
        target = sig.split(":", 1)[1]
        if not (target.startswith("RUNS") or target in ("stdout", "stderr")):
            continue
        if name == "openat" and "O_CREAT" not in args:
            continue
        tids.add(tid)
        out.append(Call(name, counts[(tid, name)], sig, appends, renamed, line))
        if name == "rename" and sig.endswith("/history.h5.tmp"):
            renamed += 1
        if name == "fsync" and sig.endswith("RUNS/runs") and renamed == appends + 1:
            appends += 1
    if len(tids) > 1:
        fail(f"{trace}: the calls come from {len(tids)} threads ({sorted(tids)}): a when=K count "
             "would not name one call")
    return out


def find_call(calls, name, pattern, nth=1, appends=None):
    """The nth call of `name` whose signature matches the regular expression (and, if given, that
    comes after `appends` finished evaluations)."""
    hits = [c for c in calls if c.name == name and re.search(pattern, c.sig) and appends in (None, c.appends)]
    if len(hits) < nth:
        fail(f"no call {name} matching {pattern!r} (#{nth}) in the trace: the program writes other files "
             "than this test expects")
    return hits[nth - 1]


HOLD_US = 120 * 1000 * 1000  # how long strace holds the call to kill at: far longer than needed
HELD_S = 0.5  # a thread in a tracing stop at the same call this long: the held call
FD_ARG = {"write": 0, "pwrite64": 0, "fsync": 0, "fdatasync": 0, "ftruncate": 0}
PATH_ARG = {"rename": 0, "unlink": 0, "mkdir": 0, "openat": 1, "unlinkat": 1, "renameat": 1, "renameat2": 1}


def _proc_field(path, index):
    with open(path) as f:
        return f.read().rsplit(")", 1)[1].split()[index]


def _children(pid):
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                if int(_proc_field(f"/proc/{d}/stat", 1)) == pid:
                    out.append(int(d))
            except (OSError, IndexError, ValueError):
                pass
    return out


def _held_calls(pid):
    """{tid: /proc syscall line} of the threads of pid that are in a tracing stop."""
    out = {}
    try:
        tids = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return out
    for tid in tids:
        try:
            if _proc_field(f"/proc/{pid}/task/{tid}/stat", 0) == "t":
                with open(f"/proc/{pid}/task/{tid}/syscall") as f:
                    out[tid] = f.read().strip()
        except (OSError, IndexError):
            pass
    return out


def _target_of(pid, call, line):
    """The file a held call is about, from its /proc syscall line ("NR ARG0 ... ARG5 SP PC")."""
    try:
        args = [int(a, 16) for a in line.split()[1:7]]
        if call in FD_ARG:
            fd = args[FD_ARG[call]]
            return {1: "stdout", 2: "stderr"}.get(fd) or os.readlink(f"/proc/{pid}/fd/{fd}")
        with open(f"/proc/{pid}/mem", "rb") as m:
            m.seek(args[PATH_ARG[call]])
            path = m.read(4096).split(b"\0", 1)[0].decode("utf-8", "replace")
        return path if path.startswith("/") else os.path.join(os.readlink(f"/proc/{pid}/cwd"), path)
    except (OSError, ValueError, KeyError, IndexError) as e:
        return f"? ({e})"


def kill_at(call, root, record, cmd, direct=False):
    """Runs cmd under strace and kills it (SIGKILL) on entering `call` (a Call), so that the call
    never happens: what a crash or a `kill -9` at that moment leaves behind. Returns (Run, where):
    where is the signature of the call it was killed at, or None if it was not killed.

    direct: strace injects the signal (`-e inject=CALL:signal=SIGKILL:when=K`). strace 6.1 cannot
    inject a signal under --seccomp-bpf, so this stops the program at every one of its system
    calls: fine for the stand-in model, six times slower for the DEM (a million futex calls per
    evaluation).

    Otherwise strace (--seccomp-bpf) holds the K-th call on entry (`delay_enter`), and this kills the
    program while it is held: once a thread of it has been in a tracing stop ("t") at the same call
    for half a second (an ordinary stop lasts microseconds), it reads which file the held call is
    about (an fd argument's /proc/PID/fd link, or a path argument from /proc/PID/mem), kills the
    program, then strace, which would otherwise keep the killed program (in its exit stop, its
    files and the runs lock still open) until the hold ends. A process killed in a tracing stop at
    a call's entry never makes the call, exactly as with direct."""
    roots = roots_of(root)
    base = ["strace", "-f", "-qq", "-y", "-o", record + ".strace", "-e", f"trace={call.name}"]
    out, err = open(record + ".out", "w"), open(record + ".err", "w")
    try:
        if direct:
            p = subprocess.run(base + ["-e", f"inject={call.name}:signal=SIGKILL:when={call.k}", "--"] + cmd,
                               stdin=subprocess.DEVNULL, stdout=out, stderr=err)
            rc = p.returncode if p.returncode >= 0 else 128 - p.returncode
            calls = parse_trace(record + ".strace")
            where = None
            if rc == 137 and calls:
                _, name, args, _ = calls[-1]
                where = signature(name, args, roots)
            return Run(rc, "", ""), where
        exe = os.path.realpath(shutil.which(cmd[0]) or cmd[0])
        p = subprocess.Popen(base + ["--seccomp-bpf", "-e", f"inject={call.name}:delay_enter={HOLD_US}:when={call.k}",
                                     "--"] + cmd, stdin=subprocess.DEVNULL, stdout=out, stderr=err)
        program, since, where = None, {}, None
        while p.poll() is None:
            time.sleep(0.02)
            if program is None:
                # strace's child that runs the program (strace forks others, such as the one that
                # tries --seccomp-bpf; and the program's own is strace until it execs).
                for kid in _children(p.pid):
                    try:
                        if os.readlink(f"/proc/{kid}/exe") == exe:
                            program = kid
                    except OSError:
                        pass
                continue
            now = time.monotonic()
            held = _held_calls(program)
            since = {t: since[t] if t in since and since[t][0] == s else (s, now) for t, s in held.items()}
            long_held = [s for s, t0 in since.values() if now - t0 >= HELD_S]
            if long_held:
                target = _target_of(program, call.name, long_held[0])
                for r in roots:
                    target = target.replace(r, "RUNS")
                where = f"{call.name}:{target}"
                os.kill(program, signal.SIGKILL)
                p.kill()
                p.wait()
                for _ in range(500):  # gone, or a zombie (its files closed)
                    try:
                        if _proc_field(f"/proc/{program}/stat", 0) in "ZX":
                            break
                    except (OSError, IndexError):
                        break
                    time.sleep(0.01)
                return Run(137, "", ""), where
        rc = p.wait()
        return Run(rc if rc >= 0 else 128 - rc, "", ""), None
    finally:
        out.close()
        err.close()


def inject_error(call, errno_name, root, record, cmd, path=None):
    """Runs cmd under strace, failing `call` (a Call) with errno_name (ENOSPC, EIO...): its K-th call,
    or with `path`, the first call of that system call on that file (strace -P). Returns (Run, the
    signature of the call that was failed, or None if none was)."""
    where = ["-P", path, "-e", f"inject={call.name}:error={errno_name}:when=1"] if path else \
        ["-e", f"inject={call.name}:error={errno_name}:when={call.k}"]
    r = run(strace("-o", record + ".strace", "-e", f"trace={call.name}", *where, "--") + cmd, record)
    injected = [c for c in parse_trace(record + ".strace") if "(INJECTED)" in c[3]]
    return r, (signature(injected[0][1], injected[0][2], roots_of(root)) if injected else None)


# ---- mounts ----


def mount(what, *args):
    """Runs mount ARGS; skips the test (with mount's own reason) where that is not permitted."""
    r = run(["mount", *args])
    if r.rc != 0:
        skip(f"cannot {what} (mount {' '.join(args)}: {r.text() or 'exit ' + str(r.rc)}); this test needs root "
             "and permission to mount")


def umount(path):
    r = run(["umount", path])
    if r.rc != 0:
        fail(f"cannot unmount {path}: {r.text()}")
