"""Max relative gap (over tau windows) in peak n between the cfl-0.5 and cfl-0.25 runs (dt convergence), stored
under benchmarks/cluster_sensitivity.json spectral_damping.cfl_gap
(run from the worktree, after scripts/cluster_early.py --key spectral_damping; run directories
of the seed-13 256² runs from tau = 44 below, docs/guide/spectral-box.md)."""
import json, pathlib
import numpy as np
B = pathlib.Path("benchmarks/cluster_sensitivity.json")
pairs = {"exp16": ("/tmp/sf/sp256_44_exp16", "/tmp/sf/sp256_44_exp16_c025"),
         "hyper16": ("/tmp/sf/sp256_44_hyper16_c0.5", "/tmp/sf/sp256_44_hyper16_c0.25"),
         "none": ("/tmp/cs/sp256_44_c0.5", "/tmp/cs/sp256_44_c0.25"),
         "hyper16_cfl025_vs_cfl0125": ("/tmp/sf/sp256_44_hyper16_c0.25", "/tmp/sf/sp256_44_hyper16_c0.125")}
def h(d):
    x = json.load(open(f"{d}/history.json")); return np.array(x["tau"]), np.array(x["n_max"])
out = {}
for k, (a, b) in pairs.items():
    if not all(pathlib.Path(f"{x}/history.json").exists() for x in (a, b)):
        continue
    ta, na = h(a); tb, nb = h(b)
    row = {"dirs": [a, b]}
    for lo, hi in ((48, 50.5), (48, 51), (48, 52)):
        top = min(hi, ta[-1], tb[-1])
        t = np.linspace(lo, top, 601)
        row[f"{lo:g}-{hi:g}_tau_covered"] = [lo, float(top)]
        A, Bv = np.interp(t, ta, na), np.interp(t, tb, nb)
        row[f"{lo:g}-{hi:g}"] = float(np.max(np.abs(A - Bv) / Bv))
    out[k] = row
d = json.loads(B.read_text())
d["spectral_damping"]["cfl_gap"] = {"note": "max over tau of |n_max(cfl 0.5) - n_max(cfl 0.25)| / n_max(cfl 0.25), scripts/spectral_damping_cfl_gap.py", **out}
B.write_text(json.dumps(d, indent=1) + "\n")
print(json.dumps(out, indent=1))
