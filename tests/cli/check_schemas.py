#!/usr/bin/env python3
"""Every report file calidem commits (reports/, tests/cli/data/) against the JSON Schema of its
format (docs/schemas/, docs/file-formats.md "Report file schemas"), and, given the program, the
files it writes now from the test data (calidem report, map and predict, which compute nothing,
and calibrate and sensitivity with the stand-in model).
A file of no known format fails, so that a new format gets a schema. Then the schemas must reject
broken copies of a valid file of each format (a required key removed, a value mistyped, an
unknown key, another version), so that a schema that accepts anything fails too.

usage: check_schemas.py SOURCE_DIR [CALIDEM WORK_DIR]   (needs python3-jsonschema)"""
import copy
import glob
import json
import os
import shutil
import subprocess
import sys

import jsonschema

source = sys.argv[1]
calidem, work = (sys.argv[2], sys.argv[3]) if len(sys.argv) > 3 else (None, None)
schema_dir = os.path.join(source, "docs", "schemas")

schemas = {}
for path in sorted(glob.glob(os.path.join(schema_dir, "*.schema.json"))):
    with open(path) as f:
        s = json.load(f)
    jsonschema.Draft202012Validator.check_schema(s)
    schemas[os.path.basename(path)[: -len(".schema.json")]] = s


def make_validator(name):
    schema = schemas[name]
    try:  # jsonschema >= 4.18
        from referencing import Registry, Resource

        registry = Registry().with_resources(
            (s["$id"], Resource.from_contents(s)) for s in schemas.values())
        return jsonschema.Draft202012Validator(schema, registry=registry)
    except ImportError:  # Debian 12: 4.10
        resolver = jsonschema.RefResolver.from_schema(schema, store={s["$id"]: s for s in schemas.values()})
        return jsonschema.Draft202012Validator(schema, resolver=resolver)


validators = {name: make_validator(name) for name in schemas if name != "calidem-common"}


def format_of(doc):
    """The schema a file's content claims, or None: by its format field, or for the files that
    have none yet (version 0) by the field that marks them."""
    if not isinstance(doc, dict):
        return None
    if "format" in doc:
        return doc["format"] if doc["format"] in validators else None
    if doc.get("report") == "lab-test study":
        return "calidem-lab-test-study-report"
    if doc.get("test") == "ept":
        return "calidem-ept-summary"
    if {"mc_percent", "surface_energy_J_m2", "form", "supported_mc_percent"} <= doc.keys():
        return "calidem-prediction"
    return None


def errors_of(name, doc):
    # A property that fails its own schema also reads as unevaluated: the cause first.
    return sorted(validators[name].iter_errors(doc),
                  key=lambda e: (e.validator == "unevaluatedProperties", [str(p) for p in e.absolute_path]))


def where(e):
    return "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in e.absolute_path) or "(top)"


# Inputs and deliberately broken files among the test data: not reports.
not_reports = {"study.json", os.path.join("plot_not_json", "report.json")}
files = sorted(glob.glob(os.path.join(source, "reports", "**", "*.json"), recursive=True))
data = os.path.join(source, "tests", "cli", "data")
files += [f for f in sorted(glob.glob(os.path.join(data, "**", "*.json"), recursive=True))
          if os.path.basename(f) not in not_reports and os.path.relpath(f, data) not in not_reports]

if calidem:  # what the program writes now, from the test data (stand-in models: under a second)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    env = dict(os.environ, CALIDEM_PYTHON="/nonexistent")  # no figures
    w = lambda *p: os.path.join(work, *p)
    with open(os.path.join(source, "studies", "sensitivity.json")) as f:
        sensitivity = json.load(f)
    sensitivity.update(name="schemas_standin", model="standin", morris={"trajectories": 2, "levels": 4, "seed": 1},
                       lhs={"samples": 5, "seed": 2})
    with open(w("sensitivity_study.json"), "w") as f:
        json.dump(sensitivity, f)
    # The same calibration with the Bayesian search: its report's bayes, warm_start and posterior.
    with open(os.path.join(data, "plot_calibration", "study.json")) as f:
        bayes = json.load(f)
    bayes.update(name="schemas_bayes", search={"method": "bayes", "bayes": {"max_evaluations": 12, "batch_size": 3,
                                                                           "posterior": {"steps": 200}}})
    with open(w("bayes_study.json"), "w") as f:
        json.dump(bayes, f)
    for args in (["report", os.path.join(data, "plot_report", "study.json"), "--runs",
                  os.path.join(data, "plot_report"), "--output", w("report")],
                 ["calibrate", os.path.join(data, "plot_calibration", "study.json"), "--runs", w("calibration_runs"),
                  "--reports", w("calibration")],
                 ["calibrate", w("bayes_study.json"), "--runs", w("bayes_runs"), "--reports", w("bayes")],
                 ["map", w("calibration", "report.json"), "--output", w("map.json")],
                 ["predict", "--map", w("map.json"), "--mc", "3", "--extrapolate", "1", "--output", w("predict.json")],
                 # With the posterior's samples: the surface-energy interval and the flow-function band.
                 ["map", w("bayes", "report.json"), "--output", w("bayes", "map.json")],
                 ["predict", "--map", w("bayes", "map.json"), "--mc", "3", "--simulate", "1", "--runs",
                  w("bayes_predict_runs"), "--output", w("predict_bayes.json")],
                 ["sensitivity", w("sensitivity_study.json"), "--runs", w("sensitivity_runs"), "--reports",
                  w("sensitivity")]):
        subprocess.run([calidem] + args, env=env, cwd=source, check=True, stdout=subprocess.DEVNULL)
    files += [w("report", "report.json"), w("report", "a", "summary.json"), w("calibration", "report.json"),
              w("bayes", "report.json"),
              w("map.json"), w("predict.json"), w("bayes", "map.json"), w("predict_bayes.json"),
              w("sensitivity", "sensitivity.json")]
    with open(w("predict_bayes.json")) as f:
        if "simulated_band" not in json.load(f):
            print("predict_bayes.json: no simulated_band from the Bayesian report's posterior samples")
            sys.exit(1)

failed = 0
valid = {}  # format -> a file of it that validates
with_concurrency = {}  # format -> a valid file of it that says how it shared the cores
for path in files:
    rel = os.path.relpath(path, source) if path.startswith(source) else path
    with open(path) as f:
        doc = json.load(f)
    name = format_of(doc)
    if name is None:
        print(f"{rel}: of no known format (add its schema to docs/schemas/)")
        failed += 1
        continue
    errors = errors_of(name, doc)
    for e in errors[:5]:
        print(f"{rel}: {where(e)}: {e.message[:300]}")
    failed += bool(errors)
    if not errors:
        valid.setdefault(name, doc)
        if "concurrency" in doc:
            with_concurrency.setdefault(name, doc)
    print(f"{rel}: {name}: {'ok' if not errors else f'{len(errors)} error(s)'}")

missing = sorted(set(validators) - set(valid))
if missing:
    print("no valid file of " + ", ".join(missing))
    failed += 1

# Broken copies: each must be rejected, at the field changed or the object holding it.
# (format, what, path to the object, key, change: None removes the key, else its new value)
broken = [
    ("calidem-calibration-report", "required key removed", [], "misfit", None),
    ("calidem-calibration-report", "mistyped", ["moisture", 0, "parameters"], "k1_N_m1_5", "1e5"),
    ("calidem-calibration-report", "unknown key", ["moisture", 0], "surface_energy", 7.3),
    ("calidem-calibration-report", "another version", [], "format_version", 2),
    ("calidem-calibration-report", "residual with another kind's keys", ["moisture", 0, "residuals", 0],
     "kind", "k0"),
    ("calidem-sensitivity-report", "required key removed", [], "outputs", None),
    ("calidem-sensitivity-report", "mistyped", ["parameters", 0], "scale", "logarithmic"),
    ("calidem-surface-energy-map", "required key removed", ["saturating"], "b_percent", None),
    ("calidem-surface-energy-map", "mistyped", [], "supported_mc_percent", [1, "2"]),
    ("calidem-prediction", "required key removed", [], "surface_energy_J_m2", None),
    ("calidem-prediction", "mistyped", [], "extrapolated", "no"),
    ("calidem-lab-test-study-report", "required key removed", ["cases", 0], "levels", None),
    ("calidem-lab-test-study-report", "mistyped", ["cases", 0, "levels", 0], "sigma_u_kPa", "2.7"),
    ("calidem-ept-summary", "required key removed", ["levels", 0], "sigma_u_kPa", None),
    ("calidem-ept-summary", "mistyped", ["flow_function"], "r2", [0.99]),
    ("calidem-ept-summary", "unknown key", ["levels", 0], "sigma_u_Pa", 2719.3),
]
# Variants of a valid file that must validate: what only some runs write.
pool = {"workers": 2, "threads_per_worker": 1}  # the MPI evaluation pool (mpirun), when one ran
accepted = [
    ("calidem-calibration-report", "an MPI pool", ["concurrency"], "pool", pool),
    ("calidem-sensitivity-report", "an MPI pool", ["concurrency"], "pool", pool),
]
for name, what, at, key, change in accepted:
    if name not in with_concurrency:
        print(f"{name}: no valid file with a concurrency object to check {what} on")
        failed += 1
        continue
    doc = copy.deepcopy(with_concurrency[name])
    obj = doc
    for p in at:
        obj = obj[p]
    obj[key] = change
    errors = errors_of(name, doc)
    for e in errors[:5]:
        print(f"{name} with {what}: {where(e)}: {e.message[:300]}")
    failed += bool(errors)
    print(f"{name} with {what}: {'accepted' if not errors else 'rejected'}")
broken_pool = [
    ("calidem-calibration-report", "pool with an unknown key", ["concurrency"], "pool", dict(pool, ranks=3)),
    ("calidem-sensitivity-report", "pool of no workers", ["concurrency"], "pool", dict(pool, workers=0)),
]

for name, what, at, key, change in broken + broken_pool:
    source_doc = (with_concurrency if at[:1] == ["concurrency"] else valid).get(name)
    if source_doc is None:
        continue
    doc = copy.deepcopy(source_doc)
    obj = doc
    for p in at:
        obj = obj[p]
    if change is None:
        del obj[key]
    else:
        obj[key] = change
    errors = errors_of(name, doc)
    changed = at + [key]
    if not errors:
        print(f"{name}: a copy with {'.'.join(map(str, changed))} {what} passes its schema")
        failed += 1
    elif (e_path := list(errors[0].absolute_path))[: len(changed)] != changed[: len(e_path)]:
        print(f"{name}: {what} ({'.'.join(map(str, changed))}) rejected elsewhere: {where(errors[0])}")
        failed += 1
    else:
        print(f"{name}: {what} ({'.'.join(map(str, changed))}) rejected: {where(errors[0])}: "
              f"{errors[0].message[:120]}")

if failed:
    sys.exit(f"{failed} failure(s)")
print(f"{len(files)} files valid against {len(validators)} schemas; {len(accepted)} variants accepted, "
      f"{len(broken) + len(broken_pool)} broken copies rejected")
