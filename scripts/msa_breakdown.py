"""Where the modified Sonine approximation removes a first-Sonine breakdown flag, and where not.

Samples ordinary free-cooling mixtures uniformly in alpha (one alpha for all pairs), x_1 and in
log(m1/m2), log(sigma1/sigma2) over alpha in [0.5, 0.95], m1/m2 in [0.2, 10], sigma1/sigma2 in
[0.5, 3], x1 in [0.05, 0.9] (d = 2 and 3; numpy.random.default_rng(seed)), and reports the
fraction flagged invalid by :func:`granhydro.kinetic.transport_coefficients` under maxwellian,
sonine and modified_sonine, the reasons, the sonine -> modified_sonine transitions, and the valid
composition range of the bundled free column (cases/column_free.toml) under each.

Usage:  python scripts/msa_breakdown.py --out DIR [--n 20000] [--seed 8] [--quick]
Writes DIR/msa_breakdown.json and DIR/msa_breakdown.md.  Run time ~1 min at n = 20000.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time
import tomllib

import numpy as np

from granhydro.kinetic import APPROXIMATIONS, Mixture, transport_coefficients, valid_composition_range

RANGES = {"alpha": (0.5, 0.95), "mass_ratio": (0.2, 10.0), "size_ratio": (0.5, 3.0), "x_1": (0.05, 0.9)}


def sample(dim: int, n: int, rng: np.random.Generator) -> Mixture:
    a = rng.uniform(*RANGES["alpha"], n)
    mu = np.exp(rng.uniform(*np.log(RANGES["mass_ratio"]), n))
    w = np.exp(rng.uniform(*np.log(RANGES["size_ratio"]), n))
    x = rng.uniform(*RANGES["x_1"], n)
    return Mixture(dim, mu, w, a, a, a, x)


def reasons(tc) -> dict[str, np.ndarray]:
    """Per-point breakdown categories (a point may have several)."""
    zeta = tc.state.zeta_star
    finite = np.isfinite(tc.lambda_star) & np.isfinite(tc.L_star)
    return {
        "mass flux (nu_D* <= zeta*)": tc.nu_D_star - zeta <= 0,
        "heat-flux margin <= 0": ~(tc.heat_flux_margin > 0),
        "lambda* < 0 or lambda*+L* < 0": finite & ((tc.lambda_star <= 0) | (tc.lambda_star + tc.L_star <= 0)),
        "|c_i| > 0.5": (np.abs(tc.state.c_1) > 0.5) | (np.abs(tc.state.c_2) > 0.5),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=pathlib.Path, required=True)
    ap.add_argument("--n", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=8)
    ap.add_argument("--quick", action="store_true", help="n = 500, coarse composition scan")
    a = ap.parse_args(argv)
    n = 500 if a.quick else a.n
    a.out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(a.seed)
    out: dict = {"ranges": RANGES, "n_per_dim": n, "seed": a.seed, "driving": "free",
                 "sampling": "uniform in alpha and x1, log-uniform in m1/m2 and sigma1/sigma2; alpha_ij = alpha",
                 "dims": {}}
    for dim in (2, 3):
        mix = sample(dim, n, rng)
        res, valid, t = {}, {}, {}
        for approx in APPROXIMATIONS:
            t0 = time.perf_counter()
            tc = transport_coefficients(mix, "free", approx, on_invalid="ignore")
            t[approx] = time.perf_counter() - t0
            valid[approx] = tc.valid
            r = reasons(tc)
            res[approx] = {"flagged_fraction": float(np.mean(~tc.valid)),
                           "reasons": {k: float(np.mean(v)) for k, v in r.items()},
                           "seconds_per_point": t[approx] / n}
        s, m = valid["sonine"], valid["modified_sonine"]
        removed, added = ~s & m, s & ~m

        def describe(mask):
            if not mask.any():
                return None
            return {"count": int(mask.sum()),
                    "alpha_median": float(np.median(mix.alpha_12[mask])),
                    "mass_ratio_median": float(np.median(mix.mass_ratio[mask])),
                    "size_ratio_median": float(np.median(mix.size_ratio[mask])),
                    "x1_median": float(np.median(mix.x_1[mask]))}
        out["dims"][str(dim)] = {
            "by_approximation": res,
            "sonine_flag_removed_by_msa": describe(removed),
            "msa_flag_not_in_sonine": describe(added),
            "flagged_by_both": describe(~s & ~m),
            "flagged_under_sonine": describe(~s),
        }
    # the bundled free column's mixture
    case = tomllib.loads((pathlib.Path(__file__).resolve().parents[1] / "cases/column_free.toml").read_text())
    mx = case["mixture"]
    col = Mixture.create(dim=mx["dim"], mass_ratio=mx["mass_ratio"], size_ratio=mx["size_ratio"], alpha=mx["alpha"],
                         x_1=mx["x1"])
    ranges = {}
    for approx in APPROXIMATIONS:
        lo, hi = valid_composition_range(col, "free", approx, n_points=201 if a.quick else 2001)
        ranges[approx] = [lo, hi]
    out["column_free_valid_x1"] = {"mixture": mx, "ranges": ranges}
    # the same species pair at stronger dissipation (the column's own x1 may then be invalid)
    variants = {}
    for alpha in (0.9, 0.8, 0.7, 0.6, 0.5):
        m = Mixture.create(dim=mx["dim"], mass_ratio=mx["mass_ratio"], size_ratio=mx["size_ratio"], alpha=alpha,
                           x_1=0.5)
        x = np.linspace(0.0, 1.0, 201 if a.quick else 1001)
        row = {}
        for approx in APPROXIMATIONS:
            ok = transport_coefficients(m.with_x_1(x), "free", approx, on_invalid="ignore").valid
            row[approx] = {"valid_fraction_of_x1": float(np.mean(ok)),
                           "invalid_x1": [float(x[~ok].min()), float(x[~ok].max())] if (~ok).any() else None}
        variants[str(alpha)] = row
    out["column_free_alpha_variants"] = variants
    # a heavy, small species 1 (tests/column/test_composition_range.py), where free columns break down
    heavy = {}
    for alpha in (0.73, 0.6, 0.5):
        m = Mixture(3, 9.113, 0.578, alpha, alpha, alpha, 0.9)
        row = {}
        for approx in APPROXIMATIONS:
            lo, hi = valid_composition_range(m, "free", approx, n_points=201 if a.quick else 2001)
            tc = transport_coefficients(m.with_x_1(np.asarray(max(lo - 1e-3, 0.0))), "free", approx,
                                        on_invalid="ignore")
            row[approx] = {"range": [lo, hi], "reasons_below": [k for k, v in reasons(tc).items() if bool(v)]}
        heavy[str(alpha)] = row
    out["heavy_small_species_1"] = {"mass_ratio": 9.113, "size_ratio": 0.578, "dim": 3, "by_alpha": heavy}
    (a.out / "msa_breakdown.json").write_text(json.dumps(out, indent=2))
    lines = ["# First-Sonine breakdown flags under each approximation (free cooling)", "",
             f"{n} mixtures per dimension; {out['sampling']}; ranges {RANGES}.", "",
             "| d | approximation | flagged | mass flux | heat margin | lambda<0 | \\|c\\|>0.5 | ms/point |",
             "|---|---|---|---|---|---|---|---|"]
    for dim, dd in out["dims"].items():
        for approx, r in dd["by_approximation"].items():
            rr = list(r["reasons"].values())
            lines.append(f"| {dim} | {approx} | {100 * r['flagged_fraction']:.2f} % | "
                         + " | ".join(f"{100 * v:.2f} %" for v in rr) + f" | {1e3 * r['seconds_per_point']:.3f} |")
    lines += ["", "| d | sonine flag removed by MSA | MSA flag not in sonine | flagged by both |", "|---|---|---|---|"]
    for dim, dd in out["dims"].items():
        def cell(x):
            return "0" if x is None else (f"{x['count']} (median alpha {x['alpha_median']:.2f}, m1/m2 "
                                          f"{x['mass_ratio_median']:.2f}, s1/s2 {x['size_ratio_median']:.2f}, "
                                          f"x1 {x['x1_median']:.2f})")
        lines.append(f"| {dim} | {cell(dd['sonine_flag_removed_by_msa'])} | {cell(dd['msa_flag_not_in_sonine'])} | "
                     f"{cell(dd['flagged_by_both'])} |")
    lines += ["", f"Valid x1 range of the bundled free column's mixture {mx}:", ""]
    for approx, (lo, hi) in ranges.items():
        lines.append(f"- {approx}: [{lo:.4f}, {hi:.4f}]")
    lines += ["", "The same species pair at other alpha: invalid x1 span (fraction of x1 in [0, 1] valid):", "",
              "| alpha | " + " | ".join(APPROXIMATIONS) + " |", "|---|" + "---|" * len(APPROXIMATIONS)]
    for alpha, row in variants.items():
        cells = []
        for approx in APPROXIMATIONS:
            r = row[approx]
            span = "none" if r["invalid_x1"] is None else f"[{r['invalid_x1'][0]:.3f}, {r['invalid_x1'][1]:.3f}]"
            cells.append(f"{span} ({100 * r['valid_fraction_of_x1']:.1f} % valid)")
        lines.append(f"| {alpha} | " + " | ".join(cells) + " |")
    lines += ["", "Heavy, small species 1 (d = 3, m1/m2 = 9.113, sigma1/sigma2 = 0.578), free cooling: valid x1 range "
              "[and the flags just below it]:", "", "| alpha | " + " | ".join(APPROXIMATIONS) + " |",
              "|---|" + "---|" * len(APPROXIMATIONS)]
    for alpha, row in heavy.items():
        lines.append(f"| {alpha} | " + " | ".join(
            f"[{r['range'][0]:.4f}, {r['range'][1]:.4f}] ({'; '.join(r['reasons_below']) or '-'})"
            for r in row.values()) + " |")
    (a.out / "msa_breakdown.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
