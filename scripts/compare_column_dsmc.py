"""Segregation in the column: DSMC of the Boltzmann equation against Navier-Stokes (issue 16 part 4).

Reads the point folders of the DSMC sweeps (each point ran ``scene.model = "dsmc"``, which also solves
the Navier-Stokes BVP of the same case, :mod:`granhydro.hydro.scenes.column_dsmc`) and tabulates, per
point: both verdicts (BNE/RBNE/none) and whether they agree, theta at mid-height (Navier-Stokes and
DSMC profiles), the Knudsen number Kn = max l/H of the Navier-Stokes profile, the x1 profile distance
max|dx1| (with the DSMC SE at the cell where it is reached), max|dT|/T, and the differences in the
layer fractions and T_mid in units of their SE (the noise-aware distances: |d|/SE > 3 means the two
descriptions are measurably different at that point).

The sweeps (run them first; each resumes and never loses a finished point):

    granhydro sweep cases/sweeps/column_dsmc_plane.toml        --out out/dsmc_plane        --workers 2
    granhydro sweep cases/sweeps/column_dsmc_knudsen.toml      --out out/dsmc_knudsen      --workers 2
    granhydro sweep cases/sweeps/column_dsmc_knudsen_free.toml --out out/dsmc_knudsen_free --workers 2
    granhydro sweep cases/sweeps/column_dsmc_fig8.toml         --out out/dsmc_fig8         --workers 2

then

    PYTHONPATH=src python scripts/compare_column_dsmc.py [--sweeps out] [--no-regions]

Writes benchmarks/dsmc_column_compare.json, .md (the tables) and .png (the mass-size and Fig. 8 planes:
DSMC verdict markers over the Navier-Stokes verdict regions of the same thin column; max|dx1| and
max|dT|/T against Kn with error bars).  The bundled high-precision run
benchmarks/<BUNDLED_RECORD>/summary.json (the current record of cases/column_dsmc.toml), and any single runs in out/dsmc_thick/<name>/ (e.g. the
N = 25 column: granhydro run cases/column_dsmc.toml --out out/dsmc_thick/N25 --set
scene.particles_per_area=25 dsmc.replicas=1 dsmc.threads=1 dsmc.particles_per_cell=20 dsmc.sampling=120
dsmc.blocks=12 dsmc.transient=60), are added as rows of the Knudsen table.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import warnings

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
PLANES = {  # sweep folder name -> plane label
    "dsmc_plane": "mass-size",
    "dsmc_fig8": "Fig. 8",
    "dsmc_knudsen": "Knudsen (stochastic)",
    "dsmc_knudsen_free": "Knudsen (free)",
}
BUNDLED_RECORD = "dsmc_column_bundled_s11"  # the bundled case's current record (its own row)
THETA_NEAR = 0.1  # |theta_mid(NS) - 1| below which a verdict is "near theta = 1"
SIGNIFICANT = 3.0  # |difference|/SE above which DSMC and Navier-Stokes are called measurably different


def _h5_distance(folder: pathlib.Path, mass_ratio: float) -> dict:
    """max|dx1| and max|dT|/T at the DSMC cell centres with the DSMC SE where each max is reached, and the
    measured theta = m2 T1/(m1 T2) over the two cells that meet at H/2."""
    import h5py
    with h5py.File(folder / "profiles.h5", "r") as f:
        if "navier_stokes" not in f:
            return {}
        z, x1, x1se, T, Tse = (f[k][()] for k in ("z", "x1", "x1_se", "T", "T_se"))
        T1, T1se, T2, T2se = (f[k][()] for k in ("T1", "T1_se", "T2", "T2_se"))
        g = f["navier_stokes"]
        x1n = np.interp(z, g["z"][()], g["x1"][()])
        Tn = np.interp(z, g["z"][()], g["T"][()])
    dx = np.abs(x1 - x1n)
    dT = np.abs(T - Tn) / Tn
    i, j = int(np.nanargmax(dx)), int(np.nanargmax(dT))
    h = z.size // 2
    t1, t2 = T1[h - 1:h + 1].mean(), T2[h - 1:h + 1].mean()
    s1, s2 = 0.5 * math.hypot(*T1se[h - 1:h + 1]), 0.5 * math.hypot(*T2se[h - 1:h + 1])
    th = t1 / (mass_ratio * t2)
    return {"theta_mid_measured": float(th), "theta_mid_measured_se": float(th * math.hypot(s1 / t1, s2 / t2)),
            "max_abs_dx1": float(dx[i]), "max_abs_dx1_se": float(x1se[i]), "z_max_abs_dx1": float(z[i]),
            "max_rel_dT": float(dT[j]), "max_rel_dT_se": float(Tse[j] / Tn[j]), "z_max_rel_dT": float(z[j]),
            "cells": int(z.size)}


def _row(summary: dict, case: dict, plane: str, name: str, folder: pathlib.Path | None) -> dict:
    d, ns = summary.get("dsmc"), summary.get("navier_stokes") or {}
    mix, sc = case["mixture"], case["scene"]
    row = {"name": name, "plane": plane, "dim": mix.get("dim", 3), "mass_ratio": mix.get("mass_ratio"),
           "size_ratio": mix.get("size_ratio"), "alpha": mix.get("alpha"), "x1": mix.get("x1"),
           "driving": sc.get("driving", "stochastic"), "top": sc.get("top", "fixed"),
           "particles_per_area": (summary.get("inputs") or {}).get("particles_per_area", sc.get("particles_per_area"))}
    if d is None:
        row["error"] = summary.get("message") or summary.get("status")
        return row
    seg = summary.get("segregation") or {}
    inp = summary["inputs"]
    row.update(K=inp["depth_K"], dsmc_effect=seg.get("effect"), theta_mid_dsmc=(seg.get("theta") or {}).get("mid"),
               dsmc_steady=d["steady"]["steady"], targets_reached=d["numerics"]["target_se_reached"],
               wall_time_s=d["wall_time_s"], collisions=d["collisions"], warnings=summary.get("warnings", []),
               replicas=d["numerics"]["replicas"], particles=d["numerics"]["particles"],
               control_variates=(d.get("control_variates") or {}).get("used"),
               **{k: d[k] for k in ("x1_bottom10", "x1_bottom10_se", "x1_top10", "x1_top10_se", "dz_cm", "dz_cm_se",
                                     "T_mid", "T_mid_se")})
    if "error" in ns or not ns:
        row.update(ns_effect=None, verdicts_agree=None, ns_error=ns.get("error"))
        return row
    dist = ns["distance"]
    row.update(ns_effect=ns["effect"], verdicts_agree=ns["verdicts_agree"], knudsen=ns["diagnostics"]["knudsen"],
               theta_mid_ns=ns["segregation"]["theta"]["mid"], ns_x1_bottom10=ns["x1_bottom10"],
               ns_x1_top10=ns["x1_top10"], ns_dz_cm=ns["dz_cm"], ns_T_mid=ns["T_mid"],
               max_abs_dx1=dist["max_abs_dx1"], max_rel_dT=dist["max_rel_dT"],
               max_abs_dx1_over_se=dist["max_abs_dx1_over_se"], T_mid_relative=dist["T_mid_relative"])
    for k in ("x1_bottom10", "x1_top10", "dz_cm", "T_mid"):
        diff = d[k] - ns[k]
        row[f"d_{k}"] = diff
        row[f"d_{k}_in_se"] = diff / d[k + "_se"] if d[k + "_se"] else None
    if folder is not None and (folder / "profiles.h5").exists():
        row.update(_h5_distance(folder, float(mix.get("mass_ratio", 1.0))))
    # top - bottom difference of x1 and its SE from the per-block series (plain estimates, their covariance kept)
    ser = (d.get("block_series") or {}).get("values") or {}
    if "x1_top10" in ser:
        diffs = np.concatenate([np.subtract(t, b) for t, b in zip(ser["x1_top10"], ser["x1_bottom10"])])
        reps = np.concatenate([np.full(len(t), i) for i, t in enumerate(ser["x1_top10"])])
        from granhydro.dsmc.column import _se
        row["dsmc_top_minus_bottom"] = d["x1_top10"] - d["x1_bottom10"]
        row["dsmc_top_minus_bottom_se"] = float(_se(diffs[:, None], reps)[0]) if diffs.size > 1 else None
        row["ns_top_minus_bottom"] = ns["x1_top10"] - ns["x1_bottom10"]
    # drift: second half of the sampling against the first (blocking SEs), for one-replica points too
    # (the run's own trend test needs >= 2 replicas)
    if ser:
        from granhydro.dsmc.column import _se
        worst = 0.0
        for k in ("x1_bottom10", "x1_top10", "T_mid"):
            halves = [[], []]
            for v in ser.get(k, []):
                h = len(v) // 2
                halves[0].append(v[:h])
                halves[1].append(v[h:2 * h])
            a = [np.concatenate(x) if x else np.zeros(0) for x in halves]
            ra = [np.concatenate([np.full(len(x), i) for i, x in enumerate(hh)]) if hh else np.zeros(0) for hh in halves]
            if min(a[0].size, a[1].size) >= 4:
                se = math.hypot(float(_se(a[0], ra[0])), float(_se(a[1], ra[1])))
                worst = max(worst, abs(a[1].mean() - a[0].mean()) / se if se > 0 else 0.0)
        row["drift_in_se"] = worst
        row["steady_halves"] = worst <= 4.0
    if row["verdicts_agree"]:
        row["agreement"] = "agree"
    elif row.get("dsmc_top_minus_bottom_se") and "none" in (row["dsmc_effect"], row["ns_effect"]) and abs(
            row["dsmc_top_minus_bottom"] - row["ns_top_minus_bottom"]) <= SIGNIFICANT * row["dsmc_top_minus_bottom_se"]:
        row["agreement"] = "unresolved"  # one says none, and the two x1 differences agree within the SE
    else:
        row["agreement"] = "differ"
    sig = [abs(row[f"d_{k}_in_se"]) for k in ("x1_bottom10", "x1_top10", "T_mid") if row[f"d_{k}_in_se"] is not None]
    row["max_layer_difference_in_se"] = max(sig) if sig else None
    row["measurably_different"] = bool(sig and max(sig) > SIGNIFICANT)
    return row


def _ns_routes(sweeps: pathlib.Path) -> dict:
    """(dim, driving, top, particles_per_area) -> the Navier-Stokes column's route difference and status,
    from the time-dependent sweeps column_ns_knudsen*.toml."""
    out = {}
    for sub in ("ns_knudsen", "ns_knudsen_free"):
        pts = sweeps / sub / "points"
        if not pts.is_dir():
            continue
        for folder in pts.iterdir():
            try:
                summary = json.loads((folder / "summary.json").read_text())
                case = json.loads((folder / "case.json").read_text())
            except (OSError, ValueError):
                continue
            sc = case["scene"]
            key = (case["mixture"].get("dim", 3), sc.get("driving"), sc.get("top"), float(sc["particles_per_area"]))
            status = summary.get("status")
            if "not valid here" in str(summary.get("message", "")):  # the column's knudsen stop (a sweep row 'failed')
                status = "stop (Kn > 1)"
            out[key] = {"route_difference": summary.get("route_difference_max"), "ns_status": status,
                        "ns_time_dependent_knudsen": (summary.get("knudsen") or {}).get("knudsen"),
                        "ns_warnings": summary.get("warnings")}
    return out


def collect(sweeps: pathlib.Path) -> list[dict]:
    rows = []
    routes = _ns_routes(sweeps)
    for sub, plane in PLANES.items():
        pts = sweeps / sub / "points"
        if not pts.is_dir():
            continue
        for folder in sorted(pts.iterdir()):
            try:
                summary = json.loads((folder / "summary.json").read_text())
                case = json.loads((folder / "case.json").read_text())
            except (OSError, ValueError):
                continue
            row = _row(summary, case, plane, f"{sub}/{folder.name}", folder)
            key = (row["dim"], row["driving"], row["top"], float(row["particles_per_area"] or 0))
            if plane.startswith("Knudsen") and key in routes:
                row.update(routes[key])
            rows.append(row)
    thick = sweeps / "dsmc_thick"  # single `granhydro run` folders (run.json holds the case)
    for folder in sorted(thick.iterdir()) if thick.is_dir() else []:
        try:
            summary = json.loads((folder / "summary.json").read_text())
            case = json.loads((folder / "run.json").read_text())["case"]
        except (OSError, ValueError, KeyError):
            continue
        rows.append(_row(summary, case, "Knudsen (thick column)", f"dsmc_thick/{folder.name}", folder))
    bundled = ROOT / "benchmarks" / BUNDLED_RECORD / "summary.json"
    if bundled.exists():
        import tomllib
        case = tomllib.loads((ROOT / "cases" / "column_dsmc.toml").read_text())
        rows.append(_row(json.loads(bundled.read_text()), case, "Knudsen (bundled case)",
                         f"benchmarks/{BUNDLED_RECORD}", bundled.parent))
    return rows


# ----------------------------------------------------------------------------- Navier-Stokes regions

def ns_regions(kind: str, n: int = 15) -> dict:
    """Navier-Stokes BVP verdicts (and theta_mid) of the thin sweep column on a grid of the plane."""
    import tomllib

    from granhydro.cases import apply_overrides, validate
    from granhydro.column.verdict import segregation_verdict
    from granhydro.hydro.scenes.column_dsmc import prepare
    if kind == "mass-size":
        xs, ys = np.geomspace(1.1, 2.5, n), np.geomspace(0.4, 5.0, n)
        sets = lambda x, y: [f"mixture.size_ratio={x}", f"mixture.mass_ratio={y}"]  # noqa: E731
    else:
        xs, ys = np.geomspace(1.2, 4.0, n), np.linspace(0.55, 0.95, n)
        sets = lambda x, y: [f"mixture.size_ratio={x}", f"mixture.alpha={y}", f"mixture.mass_ratio={x ** 3}",  # noqa: E731
                             f"mixture.x1={1.0 / (1.0 + x ** 3)}"]
    eff = np.zeros((n, n))
    th = np.full((n, n), np.nan)
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            data = tomllib.loads((ROOT / "cases" / "column_driven.toml").read_text())
            apply_overrides(data, ["scene.model=dsmc", "scene.particles_per_area=3.0", *sets(x, y)])
            data.pop("run", None)
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    p = prepare(validate(data))
                    sol = p["bvp"]
                    v = segregation_verdict(sol.z, sol.n1, sol.n2, sol.T, sol.p, p["mixture"], driving="stochastic",
                                            approximation="maxwellian", gravity=1.0, table=p["table"]).summary()
                eff[i, j] = {"BNE": 1, "RBNE": -1}.get(v["effect"], 0)
                th[i, j] = v["theta"]["mid"]
            except Exception:  # noqa: BLE001 - a grid node without a Navier-Stokes column stays blank
                eff[i, j] = np.nan
    return {"x": xs.tolist(), "y": ys.tolist(), "effect": eff.tolist(), "theta_mid": th.tolist(),
            "note": "Navier-Stokes BVP verdict of the particles_per_area = 3 column (+1 BNE, -1 RBNE, 0 none)"}


# ----------------------------------------------------------------------------- tables

def _f(v, p=3):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "**no**"
    if isinstance(v, float):
        return f"{v:.{p}g}"
    return str(v)


def _pm(v, e, p=4):
    return "-" if v is None else f"{v:.{p}f} ± {e:.1g}"


def markdown(rows: list[dict]) -> str:
    out = []
    head = ("| plane | d | driving | top | m1/m2 | σ1/σ2 | α | K | Kn (NS) | θ_mid NS | θ_mid DSMC (measured) | verdict DSMC | "
            "verdict NS | agree | x1 top−bottom DSMC | NS | x1_bottom10 DSMC | NS | x1_top10 DSMC | NS | Δx1_top10/SE | T_mid DSMC | NS | "
            "max abs Δx1 (SE) | max abs ΔT/T (SE) |")
    out += [head, "|" + "---|" * (head.count("|") - 1)]
    order = {p: i for i, p in enumerate(list(PLANES.values()) + ["Knudsen (bundled case)", "Knudsen (thick column)"])}
    rows = sorted(rows, key=lambda r: (order.get(r["plane"], 99), r.get("dim", 0), r.get("top", ""),
                                       r.get("size_ratio") or 0, r.get("alpha") or 0, r.get("mass_ratio") or 0,
                                       r.get("particles_per_area") or 0))
    for r in rows:
        lead = (f"| {r['plane']} | {r['dim']} | {r['driving']} | {r['top']} | {_f(r['mass_ratio'])} | "
                f"{_f(r['size_ratio'])} | {_f(r['alpha'])} | ")
        if "error" in r:
            out.append(lead + f"| | | | failed: {str(r['error'])[:60]} |" + " |" * 15)
            continue
        eff = (r["dsmc_effect"] or "-") + ("" if r["dsmc_steady"] and r.get("steady_halves", True) else " (drifts)")
        out.append(lead + f"{_f(r['K'])} | {_f(r.get('knudsen'))} | {_f(r.get('theta_mid_ns'))} | "
                   f"{_pm(r.get('theta_mid_measured'), r.get('theta_mid_measured_se') or 0, 3)} | {eff} | "
                   f"{r.get('ns_effect') or 'no solution'} | "
                   f"{ {'agree': 'yes', 'unresolved': 'unresolved', 'differ': '**no**'}.get(r.get('agreement'), '-')} | "
                   f"{_pm(r.get('dsmc_top_minus_bottom'), r.get('dsmc_top_minus_bottom_se') or 0)} | "
                   f"{_f(r.get('ns_top_minus_bottom'), 2)} | {_pm(r['x1_bottom10'], r['x1_bottom10_se'])} | "
                   f"{_f(r.get('ns_x1_bottom10'), 4)} | {_pm(r['x1_top10'], r['x1_top10_se'])} | "
                   f"{_f(r.get('ns_x1_top10'), 4)} | {_f(r.get('d_x1_top10_in_se'), 2)} | "
                   f"{_pm(r['T_mid'], r['T_mid_se'], 3)} | {_f(r.get('ns_T_mid'), 3)} | "
                   f"{_f(r.get('max_abs_dx1'), 2)} ({_f(r.get('max_abs_dx1_se'), 1)}) | "
                   f"{_f(r.get('max_rel_dT'), 2)} ({_f(r.get('max_rel_dT_se'), 1)}) |")
    return "\n".join(out) + "\n"


def markdown_knudsen(rows: list[dict]) -> str:
    """The Knudsen scans, ordered by Kn, with the Navier-Stokes column's own route difference."""
    sel = sorted((r for r in rows if r["plane"].startswith("Knudsen") and "error" not in r and r.get("knudsen")),
                 key=lambda r: r["knudsen"])
    head = ("| d | driving | top | N | K | Kn (NS) | NS route difference | NS status | DSMC steady (drift/SE) | verdicts | "
            "Δx1_bottom10/SE | Δx1_top10/SE | T_mid DSMC/NS − 1 | ΔT_mid/SE | max abs Δx1 | max abs ΔT/T |")
    out = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in sel:
        out.append(f"| {r['dim']} | {r['driving']} | {r['top']} | {_f(r['particles_per_area'])} | {_f(r['K'])} | "
                   f"{_f(r['knudsen'])} | {_f(r.get('route_difference'), 2)} | {r.get('ns_status') or '-'} | "
                   f"{'yes' if r['dsmc_steady'] and r.get('steady_halves', True) else '**drifts**'} "
                   f"({_f(r.get('drift_in_se'), 2)}) | {r.get('dsmc_effect')}/{r.get('ns_effect')} | "
                   f"{_f(r.get('d_x1_bottom10_in_se'), 2)} | {_f(r.get('d_x1_top10_in_se'), 2)} | "
                   f"{_f(r.get('T_mid_relative'), 2)} | {_f(r.get('d_T_mid_in_se'), 2)} | {_f(r.get('max_abs_dx1'), 2)} | "
                   f"{_f(r.get('max_rel_dT'), 2)} |")
    return "\n".join(out) + "\n"


def findings(rows: list[dict]) -> dict:
    """Counts the text quotes: verdict agreement per plane, and the distances binned in Kn."""
    ok = [r for r in rows if "error" not in r and r.get("verdicts_agree") is not None]
    per_plane = {}
    for r in ok:
        p = per_plane.setdefault(r["plane"], {"points": 0, "agree": 0, "unresolved": 0, "differ": 0, "disagree": []})
        p["points"] += 1
        p[r.get("agreement", "differ")] += 1
        if not r["verdicts_agree"]:
            p["disagree"].append({k: r.get(k) for k in ("name", "agreement", "mass_ratio", "size_ratio", "alpha",
                                                        "theta_mid_ns", "theta_mid_measured", "dsmc_top_minus_bottom",
                                                        "dsmc_top_minus_bottom_se", "ns_top_minus_bottom", "dsmc_effect", "ns_effect", "x1_bottom10",
                                                        "x1_top10", "x1_top10_se", "knudsen")})
    bins = [(0.0, 0.1), (0.1, 0.3), (0.3, 1.0), (1.0, 100.0)]
    by_kn = []
    for lo, hi in bins:
        sel = [r for r in ok if lo <= r["knudsen"] < hi]
        if not sel:
            by_kn.append({"knudsen": [lo, hi], "points": 0})
            continue
        by_kn.append({"knudsen": [lo, hi], "points": len(sel),
                      "max_abs_dx1_median": float(np.median([r["max_abs_dx1"] for r in sel])),
                      "max_rel_dT_median": float(np.median([r["max_rel_dT"] for r in sel])),
                      "T_mid_relative_abs_median": float(np.median([abs(r["T_mid_relative"]) for r in sel])),
                      "measurably_different": int(sum(bool(r["measurably_different"]) for r in sel)),
                      "not_steady": int(sum(not (r["dsmc_steady"] and r.get("steady_halves", True)) for r in sel)),
                      "verdicts_agree": int(sum(bool(r["verdicts_agree"]) for r in sel))})
    # the README's table: verdicts away from and near theta = 1, and how many points differ measurably in amount
    by_theta = {}
    for name, sel in (("far", [r for r in ok if abs(r["theta_mid_ns"] - 1.0) >= THETA_NEAR]),
                      ("near", [r for r in ok if abs(r["theta_mid_ns"] - 1.0) < THETA_NEAR])):
        by_theta[name] = {"points": len(sel), **{a: int(sum(r.get("agreement") == a for r in sel))
                                                 for a in ("agree", "unresolved", "differ")},
                          "knudsen_range": [float(min(r["knudsen"] for r in sel)), float(max(r["knudsen"] for r in sel))]
                          if sel else None}
    amounts = {"points": len(ok), "measurably_different": int(sum(bool(r["measurably_different"]) for r in ok)),
               "knudsen_range": [float(min(r["knudsen"] for r in ok)), float(max(r["knudsen"] for r in ok))] if ok else None}
    lowest = min(ok, key=lambda r: r["knudsen"]) if ok else None
    return {"verdicts": per_plane, "by_knudsen": by_kn, "by_theta": by_theta, "amounts": amounts,
            "theta_near": THETA_NEAR,
            "lowest_knudsen_point": None if lowest is None else {k: lowest.get(k) for k in (
                "name", "knudsen", "max_abs_dx1", "max_rel_dT", "d_x1_top10_in_se", "d_T_mid_in_se", "T_mid_relative")},
            "significance": f"|DSMC - NS|/SE > {SIGNIFICANT:g} on x1_bottom10, x1_top10 or T_mid"}


# ----------------------------------------------------------------------------- figure

MARK = {"BNE": "^", "RBNE": "v", "none": "o"}


def figure(rows: list[dict], regions: dict, path: pathlib.Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    fig, axs = plt.subplots(2, 2, figsize=(12, 9.5))
    cmap = ListedColormap(["#f4c7c3", "#eeeeee", "#c6dbef"])  # RBNE, none, BNE
    for ax, plane, xkey, ykey, ylabel in ((axs[0, 0], "mass-size", "size_ratio", "mass_ratio", "m1/m2"),
                                          (axs[0, 1], "Fig. 8", "size_ratio", "alpha", "α (common)")):
        reg = regions.get(plane)
        if reg:
            X, Y = np.meshgrid(reg["x"], reg["y"])
            ax.pcolormesh(X, Y, np.array(reg["effect"], float), cmap=cmap, vmin=-1.5, vmax=1.5, shading="nearest")
            th = np.array(reg["theta_mid"], float)
            if np.nanmin(th) < 1 < np.nanmax(th):
                cs = ax.contour(X, Y, th, levels=[1.0], colors="k", linewidths=1.0, linestyles="--")
                ax.clabel(cs, fmt={1.0: "θ_mid = 1 (NS)"}, fontsize=7)
        for r in rows:
            if r["plane"] != plane or "error" in r:
                continue
            e = r.get("dsmc_effect") or "none"
            ax.scatter(r[xkey], r[ykey], marker=MARK.get(e, "x"), s=60, c="k" if r["dsmc_steady"] else "gray",
                       zorder=3)
            if r.get("agreement") == "differ":
                ax.scatter(r[xkey], r[ykey], marker="o", s=220, facecolors="none", edgecolors="r", lw=1.5, zorder=4)
        if plane == "mass-size":
            ax.set_yscale("log")
        else:
            ax.set_xscale("log")
        ax.set_xlabel("σ1/σ2")
        ax.set_ylabel(ylabel)
        title = ("mass-size plane, α = 0.7, x1 = 0.3" if plane == "mass-size"
                 else "Fig. 8 plane: m1/m2 = (σ1/σ2)^3, x2/x1 = (σ1/σ2)^3")
        ax.set_title(f"{title}\n3D, stochastic, N = 3 (K ≈ 4.7); shading: NS verdict (blue BNE, red RBNE)",
                     fontsize=9)
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], marker=MARK[k], ls="", c="k", label=f"DSMC {k}") for k in MARK]
    handles.append(Line2D([], [], marker="o", ls="", mfc="none", mec="r", ms=11, label="verdicts differ beyond 3 SE"))
    axs[0, 0].legend(handles=handles, fontsize=7, loc="lower right")
    style = {(2, "stochastic"): ("C0", "o"), (3, "stochastic"): ("C1", "s"), (2, "free"): ("C2", "D"),
             (3, "free"): ("C3", "^")}
    for ax, key, sek, label in ((axs[1, 0], "max_abs_dx1", "max_abs_dx1_se", "max over z of |x1 DSMC − x1 NS|"),
                                (axs[1, 1], "max_rel_dT", "max_rel_dT_se", "max over z of |T DSMC − T NS| / T NS")):
        seen = set()
        for r in rows:
            if "error" in r or r.get("knudsen") is None or r.get(key) is None:
                continue
            c, m = style.get((r["dim"], r["driving"]), ("k", "x"))
            lab = f"d = {r['dim']}, {r['driving']}, {r['top']} top"
            ax.errorbar(r["knudsen"], r[key], yerr=r.get(sek) or 0.0, fmt=m, color=c, ms=5,
                        mfc=c if r["top"] == "fixed" else "none", label=None if lab in seen else lab, alpha=0.85)
            seen.add(lab)
            if key == "max_rel_dT" and r.get("T_mid_relative") is not None:
                ax.errorbar(r["knudsen"], abs(r["T_mid_relative"]), yerr=r["T_mid_se"] / r["ns_T_mid"], fmt=m,
                            color="k", ms=3, alpha=0.5, label=None if "tmid" in seen else "|T_mid DSMC/NS - 1| (bulk)")
                seen.add("tmid")
        for x in (0.1, 1.0):
            ax.axvline(x, color="gray", ls=":", lw=1)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("Kn = max l/H of the Navier-Stokes profile [-]")
        ax.set_ylabel(label + " [-]")
        ax.set_title("all points (bars: DSMC SE at that cell); dotted: NS warn/stop thresholds", fontsize=9)
    h0, l0 = axs[1, 0].get_legend_handles_labels()
    h1, l1 = axs[1, 1].get_legend_handles_labels()
    extra = [(h, lab) for h, lab in zip(h1, l1) if lab not in l0]
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.legend(h0 + [h for h, _ in extra], l0 + [lab for _, lab in extra], loc="lower center", ncol=5, fontsize=7,
               frameon=False)  # below the panels: hides no data
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweeps", default=str(ROOT / "out"), help="folder holding the sweep folders (dsmc_plane, ...)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "dsmc_column_compare.json"),
                    help="JSON file (the markdown table and the figure go beside it, .md and .png)")
    ap.add_argument("--no-regions", action="store_true", help="reuse the Navier-Stokes regions of the old JSON")
    a = ap.parse_args()
    path = pathlib.Path(a.out)
    rows = collect(pathlib.Path(a.sweeps))
    old = json.loads(path.read_text()) if path.exists() else {}
    regions = old.get("ns_regions", {}) if a.no_regions else {}
    for kind in ("mass-size", "Fig. 8"):
        if kind not in regions:
            regions[kind] = ns_regions(kind)
    res = {"rows": rows, "findings": findings(rows), "ns_regions": regions,
           "note": "scripts/compare_column_dsmc.py from the sweeps in cases/sweeps/column_dsmc_*.toml; rows: one per "
                   "point; d_* = DSMC - NS; *_in_se in units of the DSMC SE"}
    if "sweep_wall_s" in old:  # the hand-kept record of the sweeps' wall times survives a re-run of the tables
        res["sweep_wall_s"] = old["sweep_wall_s"]
    path.write_text(json.dumps(res, indent=1, default=lambda x: x.item() if hasattr(x, "item") else str(x)))
    path.with_suffix(".md").write_text("# Column segregation: DSMC against Navier-Stokes (scripts/compare_column_dsmc.py)\n\n"
                                       "## All points\n\n" + markdown(rows) + "\n## Knudsen scans, by Kn\n\n"
                                       + markdown_knudsen(rows))
    figure(rows, regions, path.with_suffix(".png"))
    print(json.dumps(res["findings"], indent=1))


if __name__ == "__main__":
    main()
