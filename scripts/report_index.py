#!/usr/bin/env python3
"""Writes reports/INDEX.md (and its copy docs/results-index.md for the documentation site) from the
committed reports, so that no result table is typed by hand.

It reads every reports/*/report.json (calibration reports, "format": "calidem-calibration-report",
and lab-test study reports, "report": "lab-test study"), the map.json and prediction files beside
a calibration report, and every reports/*/sensitivity.json ("format": "calidem-sensitivity-report").
Numbers are written to 4 significant digits.

    python3 scripts/report_index.py           # rewrite both files
    python3 scripts/report_index.py --check   # exit 1 and print the diff if either is out of date

Standard library only. The test cli:report-index-up-to-date runs --check.
"""
import difflib
import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
REPORTS = ROOT / "reports"
OUTPUTS = [ROOT / "reports" / "INDEX.md", ROOT / "docs" / "results-index.md"]

PARAMETERS = [  # report key, column heading (with unit)
    ("surface_energy_J_m2", "surface energy (J/m^2)"),
    ("k1_N_m1_5", "k1 (N/m^1.5)"),
    ("k2_N_m1_5", "k2 (N/m^1.5)"),
    ("lambda_p", "lambda_p"),
    ("sliding_friction", "sliding friction"),
    ("rolling_friction", "rolling friction"),
    ("f0_N", "f0 (N)"),
]
OUTPUT_NAMES = {"sigma_u_kPa": ("sigma_u", "kPa"), "bulk_density_kg_m3": ("bulk density", "kg/m^3"),
                "k0": ("K0", "")}


def num(x):
    """4 significant digits; exponents written as 1.5e5, not 1.5e+05."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if x == 0:
        return "0"
    s = f"{x:.4g}"
    if "e" in s:
        mantissa, exponent = s.split("e")
        s = f"{mantissa}e{int(exponent)}"
    return s


def signed(x):
    s = num(x)
    return s if s.startswith("-") or s in ("0", "—") else "+" + s


def percent(x):
    return "—" if x is None else signed(100 * x) + " %"


def commit(provenance):
    c = (provenance or {}).get("git_commit")
    return f"`{c[:7]}`" if c else "—"


def commits(values):
    return ", ".join(f"`{c[:7]}`" for c in values) if values else "—"


def rel(path):
    return path.relative_to(ROOT).as_posix()


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return out + [""]


def provenance_line(report, path):
    p = report.get("provenance") or {}
    parts = [f"`{rel(path)}`"]
    if report.get("command"):
        parts.append(f"made by `{report['command']}`")
    if p:
        parts.append(f"calidem {p.get('calidem_version', '?')} at commit `{p.get('git_commit', '?')}`, "
                     f"{p.get('time_utc', '?')}")
    return "Source: " + "; ".join(parts) + "."


# ---- calibration reports -------------------------------------------------------------------------

def calibration_row(name, r):
    return [f"`{name}`", "calibration", f"{r.get('model', '—')}", num(r.get("evaluations")),
            num(r.get("misfit")), commit(r.get("provenance"))]


def residual_range(residuals, kind, unit):
    pts = [p for p in residuals if p.get("kind") == kind]
    if not pts:
        return "—"
    first, last = pts[0], pts[-1]
    key = f"residual_{unit}"
    return (f"{signed(first[key])} at {num(first['sigma_1_kPa'])} kPa -> "
            f"{signed(last[key])} at {num(last['sigma_1_kPa'])} kPa")


def calibration_section(name, path, r):
    out = [f"### `{name}`: calibration", "", provenance_line(r, path), ""]
    terms = r.get("misfit_terms", {})
    out.append(f"Model: {r.get('model', '—')}. Evaluations: {num(r.get('evaluations'))}; evaluation wall "
               f"time {num(r.get('evaluation_wall_s', 0))} s ({num(r.get('evaluation_wall_s', 0) / 3600)} h). Total misfit {num(r.get('misfit'))} "
               f"(flow function {num(terms.get('flow_function'))}, bulk density {num(terms.get('bulk_density'))}, "
               f"K0 {num(terms.get('k0'))}).")
    out.append("")
    header = ["MC (%)", "problem"] + [h for _, h in PARAMETERS] + [
        "misfit", "flow function / bulk density / K0", "flow-function R^2",
        "replicates: problem misfit per seed", "mean ± sd", "sigma_u sd over seeds (kPa)"]
    rows = []
    for m in r.get("moisture", []):
        p = m.get("parameters", {})
        t = m.get("misfit_terms", {})
        rep = m.get("replicates") or {}
        sd_u = rep.get("sigma_u_sd_kPa") or []
        several = len(rep.get("seeds", [])) > 1
        rows.append([num(m.get("mc_percent")), f"`{m.get('problem', '—')}`"]
                    + [num(p.get(k)) for k, _ in PARAMETERS]
                    + [num(m.get("misfit")),
                       " / ".join(num(t.get(k)) for k in ("flow_function", "bulk_density", "k0")),
                       num(m.get("flow_function_r2")),
                       (", ".join(f"{num(s)}: {num(v)}" for s, v in zip(rep.get("seeds", []),
                                                                        rep.get("misfit_of_problem", [])))
                        if rep else "—"),
                       f"{num(rep.get('misfit_mean'))} ± {num(rep.get('misfit_sd'))}" if several else "—",
                       f"{num(min(sd_u))}-{num(max(sd_u))}" if several and sd_u else "—"])
    out.append("Fitted parameters per moisture content (seed of the study; replicates evaluate the fitted "
               "point again with other packing seeds; the misfit of a joint problem is that of all its "
               "moisture contents):")
    out.append("")
    out += table(header, rows)
    if any(m.get("misfit_terms", {}).get(k) for m in r.get("moisture", []) for k in ("bulk_density", "k0")):
        rows = []
        for m in r.get("moisture", []):
            res = m.get("residuals", [])
            k0 = [x for x in res if x.get("kind") == "k0"]
            t = m.get("misfit_terms", {})
            rows.append([num(m.get("mc_percent")), num(m.get("bulk_density_from_mc_percent")),
                         residual_range(res, "bulk_density", "kg_m3"), num(t.get("bulk_density")),
                         num(m.get("k0_from_mc_percent")),
                         num(k0[0].get("lab")) if k0 else "—", num(k0[0].get("model")) if k0 else "—",
                         num(t.get("k0"))])
        out.append("Bulk density and K0 against the lab (the lab measured them at other moisture contents "
                   "than the flow functions; the columns say which):")
        out.append("")
        out += table(["MC (%)", "bulk density from lab MC (%)", "model - lab bulk density (kg/m^3)",
                      "bulk-density term", "K0 from lab MC (%)", "K0 lab", "K0 model", "K0 term"], rows)
    for problem in r.get("problems", []):
        stages = "; ".join(f"{s.get('stage', s.get('name', '?'))} {s.get('algorithm', '?')}: "
                           f"{num(s.get('evaluations'))}, {s.get('nlopt_result', s.get('result', '?'))}"
                           for s in problem.get("stages", []))
        at_bound = [f["parameter"] for f in problem.get("free_parameters", []) if f.get("at_bound")]
        ev = problem.get("evaluations", {})
        out.append(f"- problem `{problem.get('name')}`: {num(ev.get('total'))} evaluations "
                   f"({num(ev.get('failed'))} failed); stages: {stages or '—'}"
                   + (f"; at a bound: {', '.join(at_bound)}" if at_bound else ""))
    out.append("")
    return out


def map_section(path, m):
    lin, sat = m.get("linear", {}), m.get("saturating", {})
    lo, hi = (m.get("supported_mc_percent") or [None, None])[:2]
    out = [f"Moisture map `{rel(path)}` (made from `{m.get('report', '?')}`"
           + (f" by `{m['command']}` at commit {commit(m.get('provenance'))}" if m.get("command") else
              "; it records no command or commit: see the folder's README.md") + "):", ""]
    out += table(["form", "coefficients", "R^2"], [
        ["linear, gamma = slope MC + intercept",
         f"slope {num(lin.get('slope_J_m2_per_percent'))} J/m^2 per %, intercept {num(lin.get('intercept_J_m2'))} J/m^2",
         num(lin.get("r2"))],
        ["saturating, gamma = a (1 - exp(-MC / b))",
         f"a {num(sat.get('a_J_m2'))} J/m^2, b {num(sat.get('b_percent'))} %"
         + (" (b at its search bound)" if sat.get("b_at_search_bound") else ""),
         num(sat.get("r2"))]])
    out.append(f"Supported on MC {num(lo)}-{num(hi)} %; calibrated points: "
               + ", ".join(f"{num(p['mc_percent'])} %: {num(p['surface_energy_J_m2'])} J/m^2"
                           for p in m.get("points", [])) + ".")
    out.append("")
    return out


def prediction_section(path, p):
    out = [f"Prediction `{rel(path)}` (from `{p.get('report', '?')}`): MC {num(p.get('mc_percent'))} %, "
           f"{p.get('form', '?')} form, surface energy {num(p.get('surface_energy_J_m2'))} J/m^2"
           + (" (extrapolated)" if p.get("extrapolated") else "") + "."]
    s = p.get("simulated")
    if s:
        line = s.get("flow_function_line", {})
        out.append(f"Simulated ({p.get('model', '?')}, seed {num(s.get('seed'))}, the stresses of the nearest "
                   f"calibrated MC {num(s.get('nearest_calibrated_mc_percent'))} %): sigma_u = "
                   f"{num(line.get('slope'))} sigma_1 + {num(line.get('intercept_kPa'))} kPa "
                   f"(R^2 {num(line.get('r2'))}), K0 {num(s.get('k0'))} at {num(s.get('k0_stress_kPa'))} kPa.")
        out.append("")
        out += table(["sigma_1 (kPa)", "sigma_u (kPa)", "bulk density (kg/m^3)"],
                     [[num(x.get("sigma_1_kPa")), num(x.get("sigma_u_kPa")), num(x.get("bulk_density_kg_m3"))]
                      for x in s.get("flow_function", [])])
    else:
        out.append("")
    return out


# ---- lab-test study reports ----------------------------------------------------------------------

def lab_row(name, r):
    cases = r.get("cases", [])
    fidelities = sorted({c.get("fidelity", "?") for c in cases})
    done = sum(1 for c in cases if c.get("complete"))
    return [f"`{name}`", "lab-test study", "virtual EPT, " + " and ".join(fidelities) + " fidelity",
            f"{len(cases)} cases ({done} finished)", "—", commit(r.get("provenance"))]


def lab_section(name, path, r):
    out = [f"### `{name}`: lab-test study", "", provenance_line(r, path), ""]
    out.append("Each case's commits are in its `built_by_commits` (the runs were computed, resumed from "
               "checkpoints, by these); the report was written by the commit above."
               + ("" if r.get("complete") else " **The report is incomplete.**"))
    out.append("")
    rows = []
    for c in r.get("cases", []):
        ff = c.get("flow_function", {})
        cost = c.get("cost", {})
        rows.append([f"`{c.get('name')}`", c.get("fidelity", "—"), num(c.get("particles")),
                     num(c.get("surface_energy_J_m2")), "yes" if c.get("complete") else "**no**",
                     f"{num(ff.get('slope'))} sigma_1 + {num(ff.get('intercept_kPa'))} kPa",
                     num(ff.get("r2")), num((c.get("k0_from_loading") or {}).get("K")),
                     num(cost.get("steps")), num(cost.get("wall_s")), commits(c.get("built_by_commits"))])
    out.append("Cases: flow function fitted as a line over the simulated levels, K0 from the loading path, "
               "cost summed over stages:")
    out.append("")
    out += table(["case", "fidelity", "particles", "surface energy (J/m^2)", "finished", "flow function",
                  "R^2", "K0", "steps", "wall time (s)", "built by"], rows)
    lab_rows = []
    for c in r.get("cases", []):
        lab = c.get("lab")
        if not lab:
            continue
        ff = lab.get("flow_function", {})
        bd = lab.get("bulk_density", {})
        k0 = lab.get("k0", {})
        pts = ff.get("points", [])
        lab_rows.append([
            f"`{c.get('name')}`", f"{lab.get('material', '?')} MC {num(lab.get('mc_percent'))} %",
            " / ".join(num(p.get("sigma_1_kPa")) for p in pts),
            " / ".join(percent(p.get("relative_deviation")) + ("*" if p.get("extrapolated") else "")
                       for p in pts),
            num(ff.get("rms_residual_kPa")),
            " / ".join(f"{percent(p.get('relative_deviation'))} at {num(p.get('sigma_1_kPa'))}"
                       for p in bd.get("points", [])) + f" (lab MC {num(bd.get('lab_mc_percent'))} %)"
            if bd else "—",
            f"{num(k0.get('sim_k0'))} against {num(k0.get('lab_k0'))} (lab MC {num(k0.get('lab_mc_percent'))} %)"
            if k0 else "—"])
    if lab_rows:
        out.append("Against the lab data (sigma_u interpolated at the lab's sigma_1; * extrapolated from the "
                   "two lowest levels; bulk density at the nearest moisture content the lab measured it at):")
        out.append("")
        out += table(["case", "lab", "lab sigma_1 (kPa)", "sigma_u, model against lab", "rms residual (kPa)",
                      "bulk density, model against lab at sigma_1 (kPa)", "K0, model against lab"], lab_rows)
    for g in r.get("replicate_groups", []):
        k0 = g.get("k0", {})
        out.append(f"Replicates {', '.join('`' + c + '`' for c in g.get('cases', []))} against the reference "
                   f"run `{g.get('reference')}` (mean of {num(g.get('replicates'))} packings; sd: their spread). "
                   f"K0 {num(k0.get('mean'))} ± {num(k0.get('sd'))} against {num(k0.get('reference'))} "
                   f"({percent(k0.get('mean_deviation'))}).")
        out.append("")
        out += table(["sigma_1 (kPa)", "sigma_u mean (kPa)", "against reference", "in sd", "sd / mean",
                      "bulk density mean (kg/m^3)", "against reference"],
                     [[num(lv.get("sigma_1_kPa")), num(lv.get("sigma_u_mean_kPa")),
                       percent(lv.get("sigma_u_mean_deviation")), signed(lv.get("sigma_u_mean_deviation_in_sd")),
                       percent(lv.get("sigma_u_relative_sd")).lstrip("+"), num(lv.get("bulk_density_mean_kg_m3")),
                       percent(lv.get("bulk_density_mean_deviation"))] for lv in g.get("levels", [])])
    checks = [c for c in r.get("cases", []) if c.get("fidelity_check")]
    if checks:
        rows = []
        for c in checks:
            f = c["fidelity_check"]
            pts = f.get("points", [])
            rows.append([f"`{c.get('name')}`", " / ".join(percent(p.get("sigma_u_deviation")) for p in pts),
                         " / ".join(percent(p.get("bulk_density_deviation")) for p in pts),
                         percent((f.get("k0") or {}).get("deviation")),
                         num((f.get("cost") or {}).get("particle_steps_fraction")),
                         num((f.get("cost") or {}).get("fraction_of_reference"))])
        out.append("Single cases against their reference run (per level, in the order of the levels):")
        out.append("")
        out += table(["case", "sigma_u", "bulk density", "K0", "cost in particle-steps", "cost in wall time"],
                     rows)
    return out


# ---- sensitivity reports -------------------------------------------------------------------------

def output_label(key):
    name, at = key.split("@") if "@" in key else (key, "")
    label, unit = OUTPUT_NAMES.get(name, (name, ""))
    return f"{label} at {at.replace('kPa', ' kPa')}" + (f" ({unit})" if unit else "")


def sensitivity_row(name, s):
    morris = s.get("morris") or {}
    lhs = s.get("lhs") or {}
    points = (morris.get("trajectories", 0) * (len(s.get("parameters", [])) + 1) if morris else 0) + \
        lhs.get("samples", 0)
    return [f"`{name}`", "sensitivity", s.get("model", "—"),
            f"{num(points)} design points ({num(len(s.get('failures', [])))} failed)", "—",
            commit(s.get("provenance"))]


def sensitivity_section(name, path, s):
    out = [f"### `{name}`: sensitivity", "", provenance_line(s, path), ""]
    params = s.get("parameters", [])
    out.append("Parameters: " + "; ".join(f"{p['name']} {num(p['lower'])}-{num(p['upper'])} ({p['scale']})"
                                          for p in params) + ".")
    out.append("")
    morris, lhs = s.get("morris") or {}, s.get("lhs") or {}
    names = [p["name"] for p in params]
    if morris:
        out.append(f"Morris ({num(morris.get('trajectories'))} trajectories, {num(morris.get('levels'))} levels, "
                   f"seed {num(morris.get('seed'))}): mu* per whole bound range in the output's unit, signed "
                   "with mu where every elementary effect has the same sign; sigma after the slash; "
                   "(n) where failed design points left only n effects.")
        out.append("")
        rows = []
        for key in s.get("outputs", []):
            row = [output_label(key)]
            for n in names:
                e = morris.get("effects", {}).get(key, {}).get(n, {})
                mu, mus = e.get("mu"), e.get("mu_star")
                if mus is None:
                    v = "—"
                elif mu is not None and abs(abs(mu) - mus) <= 1e-9 * abs(mus):
                    v = signed(mu) if mus else "0"
                else:
                    v = f"{num(mus)} (mu {signed(mu)})"
                cell = f"{v} / {num(e.get('sigma'))}"
                if e.get("effects") is not None and e.get("effects") != morris.get("trajectories"):
                    cell += f" ({num(e.get('effects'))})"
                row.append(cell)
            rows.append(row)
        out += table(["output"] + names, rows)
    if lhs:
        out.append(f"LHS ({num(lhs.get('samples'))} samples, seed {num(lhs.get('seed'))}): Spearman rank "
                   "correlation of each output with each parameter (samples used in brackets where fewer).")
        out.append("")
        rows = []
        for key in s.get("outputs", []):
            used = (lhs.get("samples_used") or {}).get(key)
            label = output_label(key) + (f" [{num(used)}]" if used is not None and used != lhs.get("samples") else "")
            rows.append([label] + [signed((lhs.get("spearman", {}).get(key) or {}).get(n)) for n in names])
        out += table(["output"] + names, rows)
    failures = s.get("failures", [])
    if failures:
        out.append(f"Failed design points: {len(failures)} (" + "; ".join(
            f"{f.get('label')}: {', '.join(output_label(o) for o in f.get('outputs_missing', []))} missing" for f in failures) + ").")
        out.append("")
    return out


# ---- the index ---------------------------------------------------------------------------------

def build():
    rows, sections = [], []
    for folder in sorted(p for p in REPORTS.iterdir() if p.is_dir()):
        name = folder.name
        report_path = folder / "report.json"
        if report_path.exists():
            r = json.loads(report_path.read_text())
            if r.get("format") == "calidem-calibration-report":
                rows.append(calibration_row(name, r))
                sec = calibration_section(name, report_path, r)
                for extra in sorted(folder.glob("*.json")):
                    if extra.name == "report.json":
                        continue
                    d = json.loads(extra.read_text())
                    if d.get("format") == "calidem-surface-energy-map":
                        sec += map_section(extra, d)
                    elif "surface_energy_J_m2" in d and "form" in d:
                        sec += prediction_section(extra, d)
                sections.append(sec)
            elif r.get("report") == "lab-test study":
                rows.append(lab_row(name, r))
                sections.append(lab_section(name, report_path, r))
        sens_path = folder / "sensitivity.json"
        if sens_path.exists():
            s = json.loads(sens_path.read_text())
            if s.get("format") == "calidem-sensitivity-report":
                rows.append(sensitivity_row(name, s))
                sections.append(sensitivity_section(name, sens_path, s))
    out = ["# Results index", "",
           "<!-- Generated by `python3 scripts/report_index.py` from the committed reports; do not edit by "
           "hand (the test cli:report-index-up-to-date compares it with the reports). -->", "",
           "Every study whose report is committed under `reports/`, read from its `report.json` (or "
           "`sensitivity.json`) and the `map.json` and prediction files beside it. Numbers to 4 significant "
           "digits; SI units for contact parameters, stresses in kPa, densities in kg/m^3. The commit is the "
           "report's `provenance.git_commit`: the calidem that wrote the report (the runs behind it may "
           "have been computed by earlier commits, which each run folder lists; each folder's `README.md` "
           "says how every file was made). What the numbers mean: `docs/results.md`.", "",
           "## Studies", ""]
    out += table(["study", "kind", "model / fidelity", "evaluations or runs", "misfit", "commit"], rows)
    out += ["## Details", ""]
    for sec in sections:
        out += sec
    while out and out[-1] == "":
        out.pop()
    return "\n".join(out) + "\n"


def main(argv):
    text = build()
    if argv[1:] == ["--check"]:
        stale = False
        for path in OUTPUTS:
            old = path.read_text() if path.exists() else ""
            if old != text:
                stale = True
                sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), text.splitlines(True),
                                                           str(rel(path)), "regenerated"))
                print(f"{rel(path)} is out of date: run python3 scripts/report_index.py")
        return 1 if stale else 0
    if argv[1:]:
        print("usage: report_index.py [--check]", file=sys.stderr)
        return 2
    for path in OUTPUTS:
        path.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
