"""The mass-size plane of the DSMC/Navier-Stokes comparison again, on the kick rule with the common variance.

Session 8 found that the stochastic thermostat's kicks gave the heavy species less than the common
acceleration variance of Eq. (3.6) in sparse cells (granhydro.dsmc._spatial_kernel.kick_cell) and fixed
it.  The 21 points of cases/sweeps/column_dsmc_plane.toml (stochastic driving, 20 particles per cell)
were made before the fix.  This script reads a fresh run of that sweep,

    granhydro sweep cases/sweeps/column_dsmc_plane.toml --out out/dsmc_plane --workers 2

with the row builder of scripts/compare_column_dsmc.py, and sets every point beside its former row in
benchmarks/dsmc_column_compare.json: the DSMC verdict before and after, the agreement with Navier-Stokes,
and the shift of x1_top10, x1_bottom10 and T_mid in units of their combined SE.

    PYTHONPATH=src python scripts/recheck_plane_kick_fix.py [--sweeps out]

Writes benchmarks/dsmc_column_plane_kickfix.json and .md.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))


def main(argv=None) -> int:
    import compare_column_dsmc as ccd
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sweeps", default=str(ROOT / "out"))
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "dsmc_column_plane_kickfix.json"))
    a = ap.parse_args(argv)
    new = [r for r in ccd.collect(pathlib.Path(a.sweeps)) if r.get("plane") == "mass-size"]
    old = [r for r in json.loads((ROOT / "benchmarks" / "dsmc_column_compare.json").read_text())["rows"]
           if r.get("plane") == "mass-size"]
    key = lambda r: (round(float(r["mass_ratio"]), 6), round(float(r["size_ratio"]), 6))  # noqa: E731
    old_by = {key(r): r for r in old}
    rows = []
    for r in sorted(new, key=key):
        o = old_by.get(key(r))
        if o is None:
            continue
        row = {"mass_ratio": r["mass_ratio"], "size_ratio": r["size_ratio"], "theta_mid_ns": r.get("theta_mid_ns"),
               "ns_effect": r.get("ns_effect"), "dsmc_effect_before": o.get("dsmc_effect"),
               "dsmc_effect_after": r.get("dsmc_effect"), "agreement_before": o.get("agreement"),
               "agreement_after": r.get("agreement"), "knudsen": r.get("knudsen")}
        for k in ("x1_bottom10", "x1_top10", "T_mid"):
            d = r[k] - o[k]
            cs = math.hypot(r[k + "_se"], o[k + "_se"])
            row[k + "_before"], row[k + "_after"] = o[k], r[k]
            row[k + "_shift_in_se"] = d / cs if cs > 0 else None
        rows.append(row)
    count = lambda rs, k, v: sum(1 for x in rs if x[k] == v)  # noqa: E731
    near = [x for x in rows if x["theta_mid_ns"] is not None and abs(x["theta_mid_ns"] - 1.0) < 0.1]
    summary = {"points": len(rows),
               "verdict_changed": sum(1 for x in rows if x["dsmc_effect_before"] != x["dsmc_effect_after"]),
               "agree_before": count(rows, "agreement_before", "agree"), "agree_after": count(rows, "agreement_after", "agree"),
               "differ_before": count(rows, "agreement_before", "differ"), "differ_after": count(rows, "agreement_after", "differ"),
               "near_theta_1": len(near),
               "near_theta_1_agree_before": count(near, "agreement_before", "agree"),
               "near_theta_1_agree_after": count(near, "agreement_after", "agree"),
               "near_theta_1_differ_before": count(near, "agreement_before", "differ"),
               "near_theta_1_differ_after": count(near, "agreement_after", "differ"),
               "median_x1_top10_shift_in_se": sorted(x["x1_top10_shift_in_se"] for x in rows)[len(rows) // 2] if rows else None}
    doc = {"what": __doc__.split("\n")[0], "summary": summary, "rows": rows}
    out = pathlib.Path(a.out)
    out.write_text(json.dumps(doc, indent=1))
    lines = ["| m1/m2 | σ1/σ2 | θ_mid (NS) | NS | DSMC before | DSMC after | agreement before → after | x1_top10 shift (SE) |",
             "|---|---|---|---|---|---|---|---|"]
    for x in rows:
        lines.append(f"| {x['mass_ratio']:g} | {x['size_ratio']:g} | {x['theta_mid_ns']:.3f} | {x['ns_effect']} | "
                     f"{x['dsmc_effect_before']} | {x['dsmc_effect_after']} | {x['agreement_before']} → {x['agreement_after']} | "
                     f"{x['x1_top10_shift_in_se']:+.1f} |")
    out.with_suffix(".md").write_text("\n".join(lines) + "\n\n" + json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
