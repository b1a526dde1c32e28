#!/usr/bin/python3
"""calidem's EEPA with LIGGGHTS-PUBLIC's rules (eepa_rules capped_minimum = half_plastic_overlap,
reload = from_adhesive_branch) against scripts/peer/liggghts_eepa.py, an independent port of
LIGGGHTS's normal_model_edinburgh.h, on one sphere-sphere contact: a light load (the cap binds),
partial unloading and reloading past the maximum, unloading into the adhesive well, reloading
from it twice, separation; then a heavy load (uncapped), unloading into its adhesive branch,
a reload from it past the old maximum, and pull-off. Each rule alone, and the seed's rules,
must differ from LIGGGHTS on the same path, so the check tells the rules apart.
usage: check_eepa_peer.py CALIDEM SOURCE_DIR WORK_DIR"""
import csv, importlib.util, json, os, subprocess, sys

calidem, source, work = sys.argv[1:4]
spec = importlib.util.spec_from_file_location("peer", os.path.join(source, "scripts/peer/liggghts_eepa.py"))
peer = importlib.util.module_from_spec(spec)
spec.loader.exec_module(peer)

p = {"k1": 1e5, "k2": 4e6, "f0": 0.0, "n": 1.5, "x": 1.5, "surface_energy": 8.0,
     "radius_1": 0.85e-3, "radius_2": 0.85e-3}
def ramp(a, b, steps):
    return [a + (b - a) * i / steps for i in range(1, steps + 1)]
light, heavy = 2e-7, 2e-5
path = [0.0] + ramp(0, light, 20) + ramp(light, 0.8 * light, 5) + ramp(0.8 * light, 1.5 * light, 10)
path += ramp(1.5 * light, 0.8 * light, 40) + ramp(0.8 * light, 0.2 * light, 60)  # into the well
path += ramp(0.2 * light, 0.5 * light, 20) + ramp(0.5 * light, 0.3 * light, 20)   # reload, unload
path += ramp(0.3 * light, 1.6 * light, 60) + ramp(1.6 * light, -0.1 * light, 200)
path += ramp(0, heavy, 40) + ramp(heavy, 0.75 * heavy, 200) + ramp(0.75 * heavy, 0.9 * heavy, 50)
path += ramp(0.9 * heavy, 0.76 * heavy, 50) + ramp(0.76 * heavy, 1.2 * heavy, 100)
path += ramp(1.2 * heavy, -0.01 * heavy, 400)
os.makedirs(work, exist_ok=True)
with open(os.path.join(work, "overlaps.csv"), "w") as f:
    f.write("overlap\n" + "".join("%.17g\n" % d for d in path))

def calidem_curve(rules):
    params = dict(p)
    if rules:
        params["rules"] = rules
    with open(os.path.join(work, "params.json"), "w") as f:
        json.dump(params, f)
    out = subprocess.run([calidem, "contact-curve", os.path.join(work, "params.json"),
                          os.path.join(work, "overlaps.csv")], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit("calidem contact-curve failed: " + out.stderr)
    return list(csv.DictReader(out.stdout.splitlines()))

ref = peer.curve(path, p["k1"], p["k2"], p["f0"], p["n"], p["x"], p["surface_energy"], p["radius_1"], p["radius_2"])
scale = max(abs(r[1]) for r in ref)
light_scale = max(abs(r[1]) for r, d in zip(ref, path) if abs(d) <= 1.5 * light and r[1] < 0)

liggghts = {"capped_minimum": "half_plastic_overlap", "reload": "from_adhesive_branch"}
rows = calidem_curve(liggghts)
assert len(rows) == len(ref), (len(rows), len(ref))
worst = max(abs(float(r["force"]) - q[1]) for r, q in zip(rows, ref))
# On the virgin line the loading and unloading branches give the same force; LIGGGHTS tests
# k2 (d^n - dp^n) >= k1 d^n, which roundoff can fail there: its label is then "unloading".
def on_virgin_line(d, force):
    return d > 0 and abs(force - p["f0"] - p["k1"] * d ** p["n"]) <= 1e-12 * abs(force)
branches = sum(r["branch"] != q[3] and not ({r["branch"], q[3]} == {"loading", "unloading"}
                                             and on_virgin_line(d, q[1]))
               for r, q, d in zip(rows, ref, path))
reloads = sum(1 for i in range(1, len(ref)) if ref[i - 1][3] == "adhesive" and path[i] > path[i - 1])
print("path: %d overlaps, %d reloads from the adhesive branch" % (len(path), reloads))
ok = reloads >= 3
print("LIGGGHTS's rules vs LIGGGHTS port: largest |force difference| %.3g N (max |force| %.3g N), "
      "%d branch labels differ" % (worst, scale, branches))
ok = ok and worst <= 1e-9 * scale and branches == 0

for name, rules in [("seed's rules", None), ("capped_minimum alone", {"capped_minimum": "half_plastic_overlap"}),
                    ("reload alone", {"reload": "from_adhesive_branch"})]:
    other = max(abs(float(r["force"]) - q[1]) for r, q in zip(calidem_curve(rules), ref))
    print("%s vs LIGGGHTS port: largest |force difference| %.3g N (deepest light-load pull %.3g N)"
          % (name, other, light_scale))
    ok = ok and other > 0.05 * light_scale
print("PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)
