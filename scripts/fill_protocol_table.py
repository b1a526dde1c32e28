#!/usr/bin/env python3
"""The fill-protocol table of issue 28 from lab-test study reports (calidem report): per
protocol variant and surface energy, the mean over its packing seeds of the flow function's
slope and intercept, rho(20 kPa), rho(100)/rho(20), the aspect ratio H/D at each sigma_1 and
K = lateral/vertical stress at each sigma_1, beside what the seed paper says of its own DEM
(H/D 1.2-1.4 at every level with a fixed mould, hence rho(100)/rho(20) <= 1.4/1.2) and the lab
(bulk densities of the case's comparison data). Every number comes from the reports named.

usage: fill_protocol_table.py REPORT.json [REPORT.json ...] > table.md
A case's variant is its name without a trailing _s<seed> or _seed<seed>; the reduced cases of
reports/fidelity (reduced_<gamma>[_seed<n>]) are the default protocol."""
import json
import re
import statistics
import sys


def variant_of(name):
    name = re.sub(r"_(s|seed)\d+$", "", name)
    name = re.sub(r"_g\d+(\.\d+)?$", "", name)
    return "default (0.5 m/s, 30 mm batches)" if re.fullmatch(r"reduced_\d+(\.\d+)?", name) else name


def level_at(case, sigma):
    for l in case["levels"]:
        if abs(l["sigma_1_kPa"] - sigma) < 1e-9:
            return l
    return None


def mean_sd(values):
    values = [v for v in values if v is not None]
    if not values:
        return "—"
    if len(values) == 1:
        return f"{values[0]:.4g}"
    return f"{statistics.mean(values):.4g} ± {statistics.stdev(values):.2g}"


def main(paths):
    groups = {}
    lab = {}
    sources = []
    for path in paths:
        with open(path) as f:
            report = json.load(f)
        sources.append(f"`{path}` ({report.get('command', '?')}, commit "
                       f"{report.get('provenance', {}).get('git_commit', '?')[:7]})")
        for c in report["cases"]:
            if not c.get("complete"):
                continue
            key = (variant_of(c["name"]), c["surface_energy_J_m2"])
            groups.setdefault(key, []).append(c)
            pts = c.get("lab", {}).get("bulk_density", {}).get("points", [])
            lab[c["surface_energy_J_m2"]] = {p["sigma_1_kPa"]: p["lab_kg_m3"] for p in pts}
    sigmas = sorted({l["sigma_1_kPa"] for cs in groups.values() for c in cs for l in c["levels"]})
    head = ["variant", "γ (J/m²)", "seeds", "slope", "intercept (kPa)", "ρ(20) (kg/m³)", "ρ(100)/ρ(20)"]
    head += [f"H/D at {s:g}" for s in sigmas] + [f"K at {s:g}" for s in sigmas]
    rows = []
    for (variant, gamma), cases in sorted(groups.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        rho20 = [level_at(c, 20)["bulk_density_kg_m3"] if level_at(c, 20) else None for c in cases]
        ratio = [level_at(c, 100)["bulk_density_kg_m3"] / level_at(c, 20)["bulk_density_kg_m3"]
                 if level_at(c, 20) and level_at(c, 100) else None for c in cases]
        row = [variant, f"{gamma:g}", str(len(cases)),
               mean_sd([c["flow_function"]["slope"] for c in cases]),
               mean_sd([c["flow_function"]["intercept_kPa"] for c in cases]), mean_sd(rho20), mean_sd(ratio)]
        row += [mean_sd([level_at(c, s)["aspect_ratio"] if level_at(c, s) else None for c in cases]) for s in sigmas]
        row += [mean_sd([level_at(c, s)["lateral_ratio"] if level_at(c, s) else None for c in cases]) for s in sigmas]
        rows.append(row)
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    out.append("")
    out.append("Seed paper, of its own DEM: H/D 1.2-1.4 at every consolidation level (fixed mould, 10,000 "
               "pairs), so ρ(100)/ρ(20) ≤ 1.4/1.2 = 1.167.")
    for gamma, pts in sorted(lab.items()):
        if 20.0 in pts and 100.0 in pts:
            out.append(f"Lab (comparison data of the γ = {gamma:g} J/m² cases): ρ(20) {pts[20.0]:g} kg/m³, "
                       f"ρ(100)/ρ(20) {pts[100.0] / pts[20.0]:.3f}.")
    out.append("")
    out.append("Mean ± sd over packing seeds. From: " + "; ".join(sources) + ".")
    print("\n".join(out))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
