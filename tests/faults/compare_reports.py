#!/usr/bin/env python3
"""Compares two calibration reports (report.json) and prints what differs.

  compare_reports.py REFERENCE.json OTHER.json [--status | --run-file]

Exit status 0 when they are equal, 1 when they differ (each difference printed, one a line), 2 when
a file cannot be read. Numbers are compared exactly, as parsed from the JSON text: misfits and
fitted parameters must agree to the last digit.

Ignored, because they legitimately differ between runs of the same calibration (REPORT_IGNORED):
  provenance                            the commit, host and time of the run
  wall_s_this_run, evaluation_wall_s    wall-clock times (evaluation_wall_s also per problem)
  evaluations_computed_this_run, evaluations_replayed_from_history, and per problem
    evaluations.computed_this_run / replayed_from_history: how this run got its records
  history                               the runs folder's path (each test has its own)
  command                               the command line: it names the test's folders, and a
                                        resumed run lacks the interrupted one's --max-evaluations
--status: the files are `calidem status --json 1` outputs, compared ignoring `history`, and in
  `runs` the `folder`, `mean_wall_s_finished` and per unfinished run `seconds_since_written`.
--run-file: files of an evaluation folder (summary.json, level_K.json), compared ignoring every
  key named `wall_s` or `time_utc`, wherever it is (the run's own timings and clock).

Also imported by the fault tests (faultlib.py) for `differences`.
"""
import json
import sys

# "*" stands for any list index.
REPORT_IGNORED = {
    ("provenance",),
    ("wall_s_this_run",),
    ("evaluation_wall_s",),
    ("evaluations_computed_this_run",),
    ("evaluations_replayed_from_history",),
    ("history",),
    ("command",),
    ("problems", "*", "evaluation_wall_s"),
    ("problems", "*", "evaluations", "computed_this_run"),
    ("problems", "*", "evaluations", "replayed_from_history"),
}
STATUS_IGNORED = {
    ("history",),
    ("runs", "folder"),
    ("runs", "mean_wall_s_finished"),
    ("runs", "unfinished", "*", "seconds_since_written"),
}
RUN_FILE_IGNORED_KEYS = {"wall_s", "time_utc"}


def differences(a, b, ignored=REPORT_IGNORED, ignored_keys=frozenset()):
    """Lines naming each difference between two parsed JSON documents, leaving out the paths in
    `ignored` (tuples of keys) and any key in `ignored_keys`."""
    out = []

    def skipped(path):
        if path and path[-1] in ignored_keys:
            return True
        return any(len(p) == len(path) and all(x == "*" or x == y for x, y in zip(p, path)) for p in ignored)

    def walk(x, y, path):
        where = "/".join(str(p) for p in path) or "(top)"
        if isinstance(x, dict) and isinstance(y, dict):
            for k in sorted(set(x) | set(y)):
                if skipped(path + (k,)):
                    continue
                if k not in x:
                    out.append(f"{where}/{k}: only in the second: {json.dumps(y[k])[:200]}")
                elif k not in y:
                    out.append(f"{where}/{k}: only in the first: {json.dumps(x[k])[:200]}")
                else:
                    walk(x[k], y[k], path + (k,))
        elif isinstance(x, list) and isinstance(y, list):
            if len(x) != len(y):
                out.append(f"{where}: {len(x)} entries against {len(y)}")
            for i, (u, v) in enumerate(zip(x, y)):
                if not skipped(path + (i,)):
                    walk(u, v, path + (i,))
        elif type(x) is not type(y) or x != y:
            out.append(f"{where}: {json.dumps(x)[:200]} != {json.dumps(y)[:200]}")

    walk(a, b, ())
    return out


def main(argv):
    files = [a for a in argv[1:] if not a.startswith("--")]
    flags = {a for a in argv[1:] if a.startswith("--")}
    if len(files) != 2 or not flags <= {"--status", "--run-file"}:
        print(__doc__, file=sys.stderr)
        return 2
    docs = []
    for f in files:
        try:
            with open(f, encoding="utf-8") as h:
                docs.append(json.load(h))
        except (OSError, ValueError) as e:
            print(f"compare_reports: cannot read {f}: {e}", file=sys.stderr)
            return 2
    if "--status" in flags:
        diff = differences(*docs, ignored=STATUS_IGNORED)
    elif "--run-file" in flags:
        diff = differences(*docs, ignored=set(), ignored_keys=RUN_FILE_IGNORED_KEYS)
    else:
        diff = differences(*docs)
    for line in diff:
        print(f"differs: {line}")
    if diff:
        print(f"compare_reports: {files[0]} and {files[1]} differ in {len(diff)} place(s)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
