#!/usr/bin/env python3
"""Converts the project's shared digitised lab data (iron_ore_fines_digitised.json) into one
calidem lab-data file per material: experiments_data/kprs.json and experiments_data/kpbo.json.

Kept so that the shipped files are reproducible from their source: every number is copied, never
rounded or interpolated, and every provenance note of the source is carried over. The format is
documented in README.md ("Lab data format"); calibration/data/lab_data.cpp is its loader.

    python3 experiments_data/convert_shared.py [SOURCE.json] [--out DIR] [--check]

SOURCE defaults to shared/data/iron_ore_fines_digitised.json in the repository or next to it.
--check writes nothing and exits 1 if the files in DIR differ from what SOURCE gives.
Python 3 standard library only.
"""

import argparse
import hashlib
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
SOURCE_NAME = "iron_ore_fines_digitised.json"
SOURCE_CANDIDATES = [
    os.path.join(REPO, "shared", "data", SOURCE_NAME),
    os.path.join(os.path.dirname(REPO), "shared", "data", SOURCE_NAME),
]

SEED_PAPER = ("Thakur, Morrissey, Sun, Chen & Ooi: Experimental and discrete element modelling of "
              "cohesive iron ore fines (the project's seed paper; sections 2-3, Figures 3-8, Table 1)")
THESIS = ("J.P. Morrissey: Discrete Element Modelling of Iron Ore Fines to Include the Effects of "
          "Moisture and Fines, PhD thesis, University of Edinburgh, 2013 (presents the same experiments)")
# Where the seed states the lab material's solid density (the lab's solid fraction is a bulk
# density over it). Table 2's particle density of the DEM particles (4150 kg/m3) is another
# number: issue 28, finding 3.
SOLID_DENSITY_REFERENCE = ("seed paper section 2.1 (Test Material), for KPRS and KPBO alike: 'The material "
                           "had a quoted bulk density of 2300 kg/m3 and solid density of 3700 kg/m3' "
                           "(the method of measurement is not stated)")
DESCRIPTIONS = {
    "KPRS": ("LKAB direct-reduction pellet fines (KPRS): the < 6.3 mm fraction broken from iron ore "
             "pellets during handling or storage"),
    "KPBO": ("LKAB blast-furnace pellet fines (KPBO): the < 6.3 mm fraction broken from iron ore "
             "pellets during handling or storage"),
}
# The units the field names promise (sigma_1_kPa, density_kg_m3, mc_percent); the loader
# rejects a file whose units block says anything else.
UNITS = {"stress": "kPa", "density": "kg/m3", "moisture_content": "percent, dry basis",
         "strain": "dimensionless"}
# Table 1 prints K0 to three decimals: the reading uncertainty is half the last digit.
K0_PRINT_RESOLUTION = 0.0005
# The seed paper gives the K0 tests' coefficient of variation only as "typically much less than
# 10 %"; 5 % relative is the stated default uncertainty of each K0 value.
K0_DEFAULT_RELATIVE_UNCERTAINTY = 0.05
K0_DEFAULT_NOTE = ("k0_uncertainty is a stated default, 5 % of K0: Table 1 values are exact as printed "
                   "and the seed paper quotes the coefficient of variation only as 'typically much "
                   "less than 10 %'.")


def mc_value(text):
    """Moisture keys of the source are strings ("0.05", "1"); integers stay integers."""
    v = float(text)
    return int(v) if v == int(v) and "." not in text else v


def same(a, b):
    return float(a) == float(b)


def entry(moisture, mc):
    for m in moisture:
        if same(m["mc_percent"], mc):
            return m
    m = {"mc_percent": mc}
    moisture.append(m)
    return m


def per_point(values):
    """One value for all points when they agree (the loader accepts a scalar or one per point)."""
    return values[0] if all(v == values[0] for v in values) else list(values)


def flow_curve(sigma_1, sigma_u, reading_kPa, reference, note=None):
    c = {"source": "digitised", "reference": reference, "reading_uncertainty_kPa": reading_kPa,
         "sigma_1_kPa": list(sigma_1), "sigma_u_kPa": list(sigma_u),
         "sigma_u_uncertainty_kPa": reading_kPa, "sigma_u_uncertainty_origin": "reading"}
    if note:
        c["note"] = note
    return c


def convert(src, source_sha256):
    ff = src["flow_function"]
    bd = src["bulk_density_confined"]
    k0 = src["k0"]
    cs = src["confined_strain"]
    peaks = src["unconfined_stress_strain_peaks"]
    mat = src["material"]
    # The source's own labels of where its numbers come from; this script maps them to the
    # format's "source" values and must be revisited if they change.
    assert ff["source"] == "digitised" and bd["source"] == "digitised"
    assert cs["source"].startswith("digitised") and peaks["source"] == "digitised (seed Figure 5)"
    assert k0["source"] == "seed Table 1 (exact)"
    assert src["units"] == {"stress": "kPa", "density": "kg/m3", "moisture_content": "percent, dry basis",
                            "strain": "dimensionless"}
    out = {}
    for name in ("KPRS", "KPBO"):
        methods = {
            "flow_function": {"test": ff["test"], "notes": [ff["experimental_scatter_note"]]},
            "bulk_density": {"test": bd["test"]},
            "k0": {"test": k0["test"], "notes": list(k0["notes"]) + [K0_DEFAULT_NOTE]},
        }
        moisture = []

        # Flow function: one curve per moisture content, sigma_1 shared by the curves of a material.
        fm = ff[name]
        fig = {"KPRS": "seed paper Figure 6", "KPBO": "seed paper Figure 7"}[name]
        for key, su in fm["sigma_u_by_mc"].items():
            m = entry(moisture, mc_value(key))
            m.setdefault("flow_function", []).append(
                flow_curve(fm["sigma_1"], su, ff["reading_uncertainty_kPa"],
                           "shared file flow_function.%s; %s" % (name, fig)))
        if "note" in fm:
            methods["flow_function"]["notes"].append(fm["note"])
        if "at_20_and_100_kPa" in fm:
            a = fm["at_20_and_100_kPa"]
            for key, su in a["sigma_u_by_mc"].items():
                m = entry(moisture, mc_value(key))
                m.setdefault("flow_function", []).append(
                    flow_curve(a["sigma_1"], su, ff["reading_uncertainty_kPa"],
                               "shared file flow_function.%s.at_20_and_100_kPa" % name,
                               "sigma_u at sigma_1 = 20 and 100 kPa only; the shared file does not say "
                               "which figure these were read from. Where a full curve exists at the same "
                               "moisture content this is a second reading, not an independent test."))

        # Bulk density: the source tabulates by sigma_1 (rows) and moisture content (columns).
        bm = bd[name]
        stresses = sorted(bm["by_sigma_1"], key=float)
        for i, mc in enumerate(bm["mc"]):
            dens = [bm["by_sigma_1"][s][i] for s in stresses]
            unc = [bd["reading_uncertainty_kg_m3"]] * len(dens)
            c = {"source": "digitised", "reference": "shared file bulk_density_confined.%s; seed paper Figure 4" % name,
                 "reading_uncertainty_kg_m3": bd["reading_uncertainty_kg_m3"],
                 "sigma_1_kPa": [mc_value(s) for s in stresses], "density_kg_m3": dens,
                 "density_uncertainty_kg_m3": per_point(unc), "density_uncertainty_origin": "reading"}
            # "First column (near-dry) values overlap in the figure: +/- 5 extra": added to the
            # reading uncertainty of the near-dry curve, since it is an extra reading error.
            if i == 0 and "note" in bm and "+/- 5 extra" in bm["note"]:
                c["density_uncertainty_kg_m3"] = per_point([u + 5 for u in unc])
                c["note"] = bm["note"] + " Density uncertainty = reading uncertainty + 5 kg/m3."
            entry(moisture, mc).setdefault("bulk_density", c)

        # K0: seed Table 1, exact as printed.
        km = k0[name]
        for i, mc in enumerate(km["mc"]):
            entry(moisture, mc)["k0"] = {
                "source": "table", "reference": "seed paper Table 1", "reading_uncertainty": K0_PRINT_RESOLUTION,
                "vertical_stress_kPa": km["vertical_stress_kPa"][i], "k0": km["k0"][i],
                "k0_uncertainty": round(km["k0"][i] * K0_DEFAULT_RELATIVE_UNCERTAINTY, 6),
                "k0_uncertainty_origin": "stated_default", "peak_strain": km["peak_strain"][i]}

        # EPT confined compression strain at the maximum vertical stress (KPRS only).
        if cs["material"] == name:
            reading = 0.005
            assert "reading uncertainty 0.005" in cs["source"], "confined_strain reading uncertainty changed"
            methods["confined_strain"] = {
                "test": "EPT confined compression: vertical strain reached at the stated vertical stress "
                        "(from the shared file's confined_strain block)",
                "notes": [cs["note"]]}
            for key, strain in cs["strain_by_mc"].items():
                entry(moisture, mc_value(key))["confined_strain"] = {
                    "source": "digitised", "reference": "shared file confined_strain; seed paper Figure 3",
                    "reading_uncertainty": reading, "vertical_stress_kPa": cs["vertical_stress_kPa"],
                    "strain": strain, "strain_uncertainty": reading, "strain_uncertainty_origin": "reading"}
        notes = [mat["dry_note"]]
        if name == "KPBO" and cs["material"] != "KPBO":
            # The source's confined_strain note quotes the seed text for both materials; keep the
            # KPBO half with KPBO, which has no confined strain data of its own.
            assert "KPBO ~41 % at 2.6 % MC" in cs["note"]
            notes.append("Seed text: KPBO maximum strain in EPT confined compression ~41 % at 2.6 % MC; the "
                         "shared file has no digitised confined strain data for KPBO.")

        # Peaks of the single unconfined stress-strain curves (seed Figure 5, KPRS at MC 4 %).
        if peaks["material"] == name:
            methods["unconfined_peaks"] = {
                "test": "EPT unconfined compression after consolidation to sigma_1: peak of one stress-strain "
                        "curve per consolidation stress, and the axial strain at that peak",
                "notes": ["The shared file gives no reading uncertainty for Figure 5; the flow-function "
                          "figures' 0.2 kPa is used as a stated default."]}
            entry(moisture, peaks["mc"])["unconfined_peaks"] = {
                "source": "digitised", "reference": "shared file unconfined_stress_strain_peaks; seed paper Figure 5",
                "reading_uncertainty_kPa": ff["reading_uncertainty_kPa"],
                "sigma_1_kPa": peaks["sigma_1"], "peak_sigma_u_kPa": peaks["peak_sigma_u"],
                "peak_sigma_u_uncertainty_kPa": ff["reading_uncertainty_kPa"],
                "peak_sigma_u_uncertainty_origin": "stated_default",
                "strain_at_peak": peaks["strain_at_peak"]}

        moisture.sort(key=lambda m: float(m["mc_percent"]))
        out[name] = {
            "format": "calidem-lab-data",
            "format_version": 1,
            "name": name,
            "description": DESCRIPTIONS[name],
            "provenance": {
                "source": "shared/data/" + SOURCE_NAME,
                "source_sha256": source_sha256,
                "source_about": src["about"],
                "seed_paper": SEED_PAPER,
                "thesis": THESIS,
                "converted_by": "experiments_data/convert_shared.py",
            },
            "units": UNITS,
            "solid_density_kg_m3": mat["solid_density"],
            "solid_density_reference": SOLID_DENSITY_REFERENCE,
            "quoted_bulk_density_kg_m3": mat["quoted_bulk_density"],
            "particle_size": {"ept": mat["size_tested_in_EPT"], "k0": mat["size_tested_in_K0"]},
            "notes": notes,
            "methods": methods,
            "moisture": moisture,
        }
    return out


def dump(v, indent=0):
    """JSON with arrays of numbers or strings on one line, so that a curve reads as a row. The C++
    writer (calidem::data::format_lab_json) uses the same layout, so merges give small diffs."""
    pad = "  " * (indent + 1)
    if isinstance(v, dict):
        if not v:
            return "{}"
        items = [pad + json.dumps(k, ensure_ascii=False) + ": " + dump(x, indent + 1) for k, x in v.items()]
        return "{\n" + ",\n".join(items) + "\n" + "  " * indent + "}"
    if isinstance(v, list):
        if all(not isinstance(x, (dict, list)) for x in v):
            return "[" + ", ".join(json.dumps(x, ensure_ascii=False) for x in v) + "]"
        return "[\n" + ",\n".join(pad + dump(x, indent + 1) for x in v) + "\n" + "  " * indent + "]"
    return json.dumps(v, ensure_ascii=False)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("source", nargs="?", help="the shared " + SOURCE_NAME)
    ap.add_argument("--out", default=HERE, help="output folder (default: experiments_data/)")
    ap.add_argument("--check", action="store_true", help="compare with the files in --out, write nothing")
    args = ap.parse_args()
    source = args.source or next((p for p in SOURCE_CANDIDATES if os.path.isfile(p)), None)
    if source is None:
        sys.exit("convert_shared.py: cannot find %s; give its path" % SOURCE_NAME)
    with open(source, "rb") as f:
        raw = f.read()
    datasets = convert(json.loads(raw), hashlib.sha256(raw).hexdigest())
    stale = []
    for name, data in datasets.items():
        path = os.path.join(args.out, name.lower() + ".json")
        text = dump(data) + "\n"
        if args.check:
            try:
                with open(path, encoding="utf-8") as f:
                    if f.read() != text:
                        stale.append(path)
            except FileNotFoundError:
                stale.append(path)
        else:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            print("wrote %s (%d moisture contents)" % (path, len(data["moisture"])))
    if stale:
        sys.exit("convert_shared.py: out of date: " + ", ".join(stale))


if __name__ == "__main__":
    main()
