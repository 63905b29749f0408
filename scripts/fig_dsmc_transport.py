"""DSMC against kinetic theory: tracer diffusion, Einstein ratios, uniform shear flow, shear viscosity.

One command for the comparison of issue 9 part 2 and issue 8 part 4:

    python scripts/fig_dsmc_transport.py --out DIR [--quick] [--jobs 2] [--only tracer,einstein,usf,eta]

writes, in DIR,

* ``fig_dsmc_elastic_D.png``: elastic tracer D*/D*_1 against m_1/m_2 (d = 2, 3), D*_1 the
  Chapman-Enskog first approximation dGamma(d/2)/(8 pi^((d-1)/2)); second Sonine order where
  ``granhydro.kinetic.tracer_diffusion`` is importable;
* ``fig_dsmc_einstein.png``: epsilon (Eq. 6.3) versus alpha_12 for the review's Fig. 5 (Gaussian)
  and Fig. 6 (stochastic) case (a): sigma_1 = sigma_2, alpha_22 = alpha_12, m_1/m_2 = 5, d = 3;
* ``fig_dsmc_D_alpha.png``: tracer D*(alpha) (review Fig. 2 setting: d = 2, sigma_1/sigma_2 =
  m_1/m_2 = 1/4, 1, 4; common alpha), DSMC against order 1, order 2 and the modified Sonine
  approximation, whichever the kinetic core provides; HCS D* is measured in scaled variables;
* ``fig_dsmc_usf_T.png``, ``fig_dsmc_usf_p_eta.png``: steady USF against Grad (review Figs. 11-13);
* ``fig_dsmc_eta_alpha.png``: HCS shear viscosity eta*(alpha) from weak shear (a* -> 0) for an
  equimolar mixture (d = 3, m_1/m_2 = 4, sigma_1 = sigma_2) and the one-component gas;
* ``dsmc_transport.json`` and ``dsmc_transport.md``: every measured number with its error and
  the theory values beside it.

Nondimensionalisation: that of granhydro.kinetic (D* = nu0 D/(n v0^2), chi* = nu0 T chi_11/
(m_1 x_1 n v0^2), eta* = nu0 eta/(rho v0^2); USF p*, eta* of Eqs. 10.12-10.13).
Run time: --quick about 2-4 min on one core (smoke test, large errors); the default about
1-2 h of one core (use --jobs 2 on an idle 2-core machine).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import pathlib
import sys
import time
import zlib
from concurrent.futures import ProcessPoolExecutor

import numpy as np

try:
    import granhydro  # noqa: F401
except ImportError:  # running from a checkout without installing
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "src"))

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402,F401

from granhydro import kinetic  # noqa: E402
from granhydro.kinetic import Mixture  # noqa: E402

logger = logging.getLogger("fig_dsmc_transport")

SECTIONS = ("tracer", "einstein", "D_alpha", "usf", "eta")


# ------------------------------------------------------------------------------ run specs
def _specs(quick: bool) -> dict[str, list[dict]]:
    """Every DSMC run of the comparison, as picklable keyword dicts."""
    q = quick
    tr = dict(n_tracers=600 if q else 2000, n_gas=300 if q else 1000, blocks=4 if q else 10,
              block_relaxations=15 if q else 60)
    specs: dict[str, list[dict]] = {s: [] for s in SECTIONS}
    for d in (2, 3):
        for mu in ((0.25, 1.0, 5.0) if not q else (1.0,)):
            specs["tracer"].append(dict(kind="tracer", mix=dict(dim=d, mass_ratio=mu, size_ratio=1.0, alpha=1.0),
                                        driving="gaussian", kw=dict(tr, measure_mobility=(d == 3 and mu == 1.0))))
    alphas = (0.5, 0.6, 0.7) if not q else (0.6,)
    ein = dict(tr, n_tracers=600 if q else 3000, n_gas=300 if q else 600, blocks=4 if q else 10,
               block_relaxations=15 if q else 50, forces=(0.25, 0.5) if q else (0.4, 0.7, 1.0))
    for driving in ("gaussian", "stochastic"):
        for a in alphas:
            specs["einstein"].append(dict(kind="tracer", mix=dict(dim=3, mass_ratio=5.0, size_ratio=1.0,
                                                                   alpha_11=a, alpha_22=a, alpha_12=a),
                                          driving=driving, kw=ein))
    for mu in ((0.25, 1.0, 4.0) if not q else (1.0,)):
        for a in ((0.5, 0.7, 0.9) if not q else (0.7,)):
            specs["D_alpha"].append(dict(kind="tracer", mix=dict(dim=2, mass_ratio=mu, size_ratio=mu, alpha=a),
                                         driving="free", kw=dict(tr, measure_mobility=False)))
    usf = dict(n_particles=1000 if q else 4000, blocks=4 if q else 10, block_collisions=20 if q else 100)
    for a in ((0.9, 0.8) if not q else (0.9,)):
        for w in ((1.0, 2.0, 3.0) if not q else (2.0,)):
            specs["usf"].append(dict(kind="usf", mix=dict(dim=2, mass_ratio=w**2, size_ratio=w, alpha=a, x_1=0.5),
                                     kw=usf))
    for mu in ((2.0, 5.0, 10.0) if not q else ()):
        specs["usf"].append(dict(kind="usf", mix=dict(dim=2, mass_ratio=mu, size_ratio=1.0, alpha=0.9, x_1=0.5),
                                 kw=usf))
    eta = dict(n_particles=1000 if q else 4000, blocks=4 if q else 8, block_collisions=30 if q else 150,
               shear_rates_star=(0.05, 0.1))
    for a in ((0.6, 0.7, 0.8, 0.9, 1.0) if not q else (0.8,)):
        specs["eta"].append(dict(kind="eta", mix=dict(dim=3, mass_ratio=4.0, size_ratio=1.0, alpha=a, x_1=0.5),
                                 driving="free", kw=eta))
        if not q:
            specs["eta"].append(dict(kind="eta", mix=dict(dim=3, mass_ratio=1.0, size_ratio=1.0, alpha=a, x_1=0.5),
                                     driving="free", kw=eta))
    return specs


def _mixture(spec_mix: dict) -> Mixture:
    m = dict(spec_mix)
    m.setdefault("x_1", 0.0)
    return Mixture.create(**m)


def _run(spec: dict) -> dict:
    """Run one spec (in a worker process) and return a JSON-able dict."""
    from granhydro.dsmc import transport as tr

    mix = _mixture(spec["mix"])
    seed = zlib.crc32(json.dumps(spec, sort_keys=True, default=str).encode())  # reproducible per spec
    t0 = time.perf_counter()
    if spec["kind"] == "tracer":
        res = tr.tracer_transport(mix, spec["driving"], seed=seed, progress=False, **spec["kw"]).as_dict()
    elif spec["kind"] == "usf":
        res = tr.shear_flow(mix, seed=seed, progress=False, **spec["kw"]).as_dict()
    else:
        res = tr.shear_viscosity(mix, spec["driving"], seed=seed, progress=False, **spec["kw"]).as_dict()
    res["spec"] = spec
    logger.info("%s %s done in %.1f s", spec["kind"], spec["mix"], time.perf_counter() - t0)
    return res


# ------------------------------------------------------------------------------ theory curves
def _approximations() -> list[str]:
    return [a for a in ("maxwellian", "sonine", "modified_sonine") if a in kinetic.APPROXIMATIONS]


def _tracer_curve(mix: Mixture, driving: str, what: str) -> dict[str, np.ndarray]:
    """Theory curves (arrays over the mixture's broadcast shape) for 'D' or 'eps'."""
    out: dict[str, np.ndarray] = {}
    tracer = mix.with_x_1(1e-9)
    for approx in _approximations():
        try:
            if what == "D":
                out[f"order 1 ({approx})"] = np.asarray(
                    kinetic.transport_coefficients(tracer, driving, approx, on_invalid="ignore").D_star)
            else:
                out[f"order 1 ({approx})"] = np.asarray(kinetic.einstein_ratios(mix, driving, approx).epsilon)
        except Exception as exc:  # noqa: BLE001 - a sibling approximation must not break the figure
            logger.warning("%s theory %s failed: %r", what, approx, exc)
    fn = getattr(kinetic, "tracer_diffusion", None)
    if fn is not None:
        try:
            r = fn(mix, driving, order=2)
            out["order 2"] = np.asarray(r.D if what == "D" else r.eps)
        except Exception as exc:  # noqa: BLE001
            logger.warning("order-2 tracer theory failed: %r", exc)
    return out


# ------------------------------------------------------------------------------ figures
def _save(fig, path: pathlib.Path) -> pathlib.Path:
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    logger.info("wrote %s", path)
    return path


def fig_elastic(results: list[dict], out: pathlib.Path) -> None:
    fig, ax = plt.subplots(figsize=(5, 4))
    mus = np.geomspace(0.2, 6.0, 60)
    for d, color in ((2, "C0"), (3, "C3")):
        pts = [r for r in results if r["mixture"]["dim"] == d]
        d1 = d * math.gamma(d / 2) / (8 * math.pi ** ((d - 1) / 2))
        if pts:
            x = [r["mixture"]["mass_ratio"] for r in pts]
            ax.errorbar(x, [r["D_star"] / d1 for r in pts], [r["D_star_error"] / d1 for r in pts], fmt="o",
                        color=color, label=f"DSMC, d={d}")
        fn = getattr(kinetic, "tracer_diffusion", None)
        if fn is not None:
            try:
                mix = Mixture.create(dim=d, mass_ratio=mus, size_ratio=1.0, alpha=1.0, x_1=0.0)
                ax.plot(mus, np.asarray(fn(mix, "gaussian", order=2).D) / d1, "-", color=color,
                        label=f"second Sonine, d={d}")
            except Exception as exc:  # noqa: BLE001
                logger.warning("order-2 elastic curve failed: %r", exc)
    ax.axhline(1.0, color="k", lw=0.8, label="first approximation")
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xticks([0.25, 0.5, 1, 2, 5], ["1/4", "1/2", "1", "2", "5"])
    ax.set(xlabel="$m_1/m_2$", ylabel=r"$D^*/D^*_{[1]}$", title=r"elastic tracer diffusion, $\sigma_1=\sigma_2$")
    ax.legend(fontsize=8)
    _save(fig, out / "fig_dsmc_elastic_D.png")


def fig_einstein(results: list[dict], out: pathlib.Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(9, 4), sharey=True)
    a = np.linspace(0.45, 1.0, 56)
    mix = Mixture.create(dim=3, mass_ratio=5.0, size_ratio=1.0, alpha_11=a, alpha_22=a, alpha_12=a, x_1=0.0)
    for ax, driving, number in zip(axes, ("gaussian", "stochastic"), (5, 6)):
        for (label, curve), style in zip(_tracer_curve(mix, driving, "eps").items(), ("-", "--", ":", "-.")):
            ax.plot(a, curve, style, label=label)
        pts = [r for r in results if r["driving"] == driving]
        if pts:
            ax.errorbar([r["mixture"]["alpha_12"] for r in pts], [r["eps"] for r in pts],
                        [r["eps_error"] for r in pts], fmt="o", color="k", label="DSMC")
        ax.set(xlabel=r"$\alpha_{12}=\alpha_{22}$", title=f"{driving} thermostat (review Fig. {number}, case a)")
        ax.legend(fontsize=8)
    axes[0].set_ylabel(r"$\epsilon = m_1 x_1 D/(T_1\chi_{11})$")
    _save(fig, out / "fig_dsmc_einstein.png")


def fig_d_alpha(results: list[dict], out: pathlib.Path) -> None:
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    a = np.linspace(0.45, 1.0, 56)
    for mu, color in ((0.25, "C0"), (1.0, "C1"), (4.0, "C3")):
        mix = Mixture.create(dim=2, mass_ratio=mu, size_ratio=mu, alpha=a, x_1=0.0)
        for (label, curve), style in zip(_tracer_curve(mix, "free", "D").items(), ("-", "--", ":", "-.")):
            ax.plot(a, curve, style, color=color, lw=1.0, label=f"{label}, $\\mu={mu:g}$")
        pts = [r for r in results if r["mixture"]["mass_ratio"] == mu]
        if pts:
            ax.errorbar([r["mixture"]["alpha_12"] for r in pts], [r["D_star"] for r in pts],
                        [r["D_star_error"] for r in pts], fmt="o", color=color, label=f"DSMC, $\\mu={mu:g}$")
    ax.set_yscale("log")
    ax.set(xlabel=r"$\alpha$", ylabel=r"$D^*$", title=r"HCS tracer diffusion, $d=2$, $\omega=\mu$ (review Fig. 2)")
    ax.legend(fontsize=6, ncol=2)
    _save(fig, out / "fig_dsmc_D_alpha.png")


def fig_usf(results: list[dict], out: pathlib.Path) -> None:
    from granhydro.kinetic.shear_flow import shear_flow_state

    fig, ax = plt.subplots(figsize=(5, 4))
    w = np.linspace(1.0, 3.2, 45)
    for alpha, color in ((0.9, "C0"), (0.8, "C3")):
        mix = Mixture.create(dim=2, mass_ratio=w**2, size_ratio=w, alpha=alpha, x_1=0.5)
        ax.plot(w, shear_flow_state(mix).temperature_ratio, "-", color=color, label=rf"Grad, $\alpha={alpha}$")
        pts = [r for r in results if r["mixture"]["alpha_12"] == alpha and r["mixture"]["dim"] == 2
               and abs(r["mixture"]["mass_ratio"] - r["mixture"]["size_ratio"] ** 2) < 1e-12]
        if pts:
            ax.errorbar([r["mixture"]["size_ratio"] for r in pts], [r["temperature_ratio"] for r in pts],
                        [r["temperature_ratio_error"] for r in pts], fmt="o", color=color,
                        label=rf"DSMC, $\alpha={alpha}$")
    ax.set(xlabel=r"$\sigma_1/\sigma_2=(m_1/m_2)^{1/2}$", ylabel=r"$T_1/T_2$",
           title=r"steady USF, $d=2$, $x_1=1/2$ (review Fig. 11)")
    ax.legend(fontsize=8)
    _save(fig, out / "fig_dsmc_usf_T.png")

    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    mu = np.geomspace(1.0, 25.0, 60)
    mix = Mixture.create(dim=2, mass_ratio=mu, size_ratio=1.0, alpha=0.9, x_1=0.5)
    state = shear_flow_state(mix)
    pts = [r for r in results if r["mixture"]["size_ratio"] == 1.0 and r["mixture"]["alpha_12"] == 0.9
           and r["mixture"]["dim"] == 2]
    for ax, field, label, number in zip(axes, ("pressure_star", "viscosity_star"), ("p^*", r"\eta^*"), (12, 13)):
        ax.plot(mu, getattr(state, field), "-", label="Grad")
        if pts:
            ax.errorbar([r["mixture"]["mass_ratio"] for r in pts], [r[field] for r in pts],
                        [r[field + "_error"] for r in pts], fmt="o", color="k", label="DSMC")
        ax.set_xscale("log")
        ax.set(xlabel=r"$\mu=m_1/m_2$", ylabel=f"${label}$",
               title=rf"USF, $d=2$, $\sigma_1=\sigma_2$, $x_1=1/2$, $\alpha=0.9$ (Fig. {number})")
        ax.title.set_fontsize(9)
        ax.legend(fontsize=8)
    _save(fig, out / "fig_dsmc_usf_p_eta.png")


def fig_eta(results: list[dict], out: pathlib.Path) -> None:
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    a = np.linspace(0.5, 1.0, 51)
    for mu, color in ((4.0, "C3"), (1.0, "C0")):
        mix = Mixture.create(dim=3, mass_ratio=mu, size_ratio=1.0, alpha=a, x_1=0.5)
        for approx, style in zip(_approximations(), ("-", "--", ":")):
            try:
                eta = kinetic.transport_coefficients(mix, "free", approx, on_invalid="ignore").eta_star
                ax.plot(a, eta, style, color=color, lw=1.0, label=f"{approx}, $\\mu={mu:g}$")
            except Exception as exc:  # noqa: BLE001
                logger.warning("eta curve %s failed: %r", approx, exc)
        pts = [r for r in results if r["mixture"]["mass_ratio"] == mu]
        if pts:
            ax.errorbar([r["mixture"]["alpha_12"] for r in pts], [r["eta_star"] for r in pts],
                        [r["eta_star_error"] for r in pts], fmt="o", color=color, label=f"DSMC, $\\mu={mu:g}$")
    ax.set(xlabel=r"$\alpha$", ylabel=r"$\eta^*$",
           title=r"HCS shear viscosity, $d=3$, $x_1=1/2$, $\sigma_1=\sigma_2$")
    ax.legend(fontsize=7)
    _save(fig, out / "fig_dsmc_eta_alpha.png")


# ------------------------------------------------------------------------------ tables
def _fmt(v, e) -> str:
    if v is None or not np.isfinite(v):
        return "—"
    if e is None or not np.isfinite(e):
        return f"{v:.5g}"
    return f"{v:.5g} ± {e:.2g}"


def _fresh_tracer_theory(record: dict) -> dict:
    """Theory at the record's mixture from the kinetic core as imported now (it may have grown)."""
    from granhydro.dsmc.transport import tracer_theory

    try:
        return tracer_theory(Mixture(**record["mixture"]), record["driving"])
    except Exception as exc:  # noqa: BLE001
        logger.warning("theory for %s failed: %r", record["mixture"], exc)
        return record.get("theory", {})


def markdown(all_results: dict[str, list[dict]]) -> str:
    lines = ["# DSMC against kinetic theory", ""]
    tracer_rows = all_results.get("tracer", []) + all_results.get("einstein", []) + all_results.get("D_alpha", [])
    if tracer_rows:
        lines += ["## Tracer diffusion and mobility (reduced as `granhydro transport`, tracer limit)", "",
                  "| d | m1/m2 | s1/s2 | a12 | a22 | driving | T1/T2 | T1/T2 sonine | D* (MSD) | D* (GK) | D* o1 | "
                  "D* o2 | D* MSA | chi* | chi* o1 | chi* o2 | eps' | eps | eps o2 |", "|" + "---|" * 19]
        for r in tracer_rows:
            m = r["mixture"]
            th = _fresh_tracer_theory(r)
            o1 = th.get("order1_sonine", th.get("order1_maxwellian", {}))
            o2 = th.get("tracer_order2", {})
            msa = th.get("order1_modified_sonine", {})
            lines.append("| " + " | ".join([
                str(m["dim"]), f"{m['mass_ratio']:g}", f"{m['size_ratio']:g}", f"{m['alpha_12']:g}",
                f"{m['alpha_22']:g}", r["driving"], _fmt(r["temperature_ratio"], r["temperature_ratio_error"]),
                _fmt(o1.get("temperature_ratio"), None),
                _fmt(r["D_star"], r["D_star_error"]), _fmt(r["D_star_green_kubo"], r["D_star_green_kubo_error"]),
                _fmt(o1.get("D_star"), None), _fmt(o2.get("D"), None), _fmt(msa.get("D_star"), None),
                _fmt(r["chi_star"], r["chi_star_error"]), _fmt(o1.get("chi_star"), None), _fmt(o2.get("chi"), None),
                _fmt(r["eps_prime"], r["eps_prime_error"]), _fmt(r["eps"], r["eps_error"]),
                _fmt(o2.get("eps"), None)]) + " |")
        lines.append("")
    if all_results.get("usf"):
        lines += ["## Steady uniform shear flow (DSMC vs Grad)", "",
                  "| d | m1/m2 | s1/s2 | alpha | T1/T2 | Grad | a* | Grad | p* | Grad | eta* | Grad | N1 | Grad | "
                  "N2 |", "|" + "---|" * 15]
        for r in all_results["usf"]:
            m, g = r["mixture"], r["grad"]
            lines.append("| " + " | ".join([
                str(m["dim"]), f"{m['mass_ratio']:g}", f"{m['size_ratio']:g}", f"{m['alpha_12']:g}",
                _fmt(r["temperature_ratio"], r["temperature_ratio_error"]), _fmt(g["temperature_ratio"], None),
                _fmt(r["shear_rate_star"], r["shear_rate_star_error"]), _fmt(g["shear_rate_star"], None),
                _fmt(r["pressure_star"], r["pressure_star_error"]), _fmt(g["pressure_star"], None),
                _fmt(r["viscosity_star"], r["viscosity_star_error"]), _fmt(g["viscosity_star"], None),
                _fmt(r["normal_stress_1"], r["normal_stress_1_error"]), _fmt(g["normal_stress_1"], None),
                _fmt(r["normal_stress_2"], r["normal_stress_2_error"])]) + " |")
        lines.append("")
    if all_results.get("eta"):
        from granhydro.dsmc.transport import viscosity_theory

        for r in all_results["eta"]:
            r["theory"] = viscosity_theory(Mixture(**r["mixture"]), r["driving"])
        approx = sorted({k for r in all_results["eta"] for k in r["theory"]})
        lines += ["## Shear viscosity eta* (a* -> 0)", "",
                  "| d | m1/m2 | x1 | alpha | driving | DSMC | " + " | ".join(approx) + " |",
                  "|" + "---|" * (6 + len(approx))]
        for r in all_results["eta"]:
            m = r["mixture"]
            lines.append("| " + " | ".join([str(m["dim"]), f"{m['mass_ratio']:g}", f"{m['x_1']:g}",
                                            f"{m['alpha_12']:g}", r["driving"], _fmt(r["eta_star"], r["eta_star_error"])]
                                           + [_fmt(r["theory"].get(a), None) for a in approx]) + " |")
        lines.append("")
    return "\n".join(lines)


def section_of(record: dict) -> str:
    """The section a result record belongs to (by its kind, driving and mixture)."""
    spec = record.get("spec", {})
    kind = spec.get("kind")
    m = record["mixture"]
    if kind == "usf":
        return "usf"
    if kind == "eta":
        return "eta"
    if record.get("driving") == "free":
        return "D_alpha"
    if m["alpha_12"] == 1.0 and m["alpha_22"] == 1.0:
        return "tracer"
    return "einstein"


def _refit(rec: dict) -> None:
    """Recompute chi*, eps', eps of a tracer record with the current zero-force extrapolation."""
    if not rec.get("chi_at_force"):
        return
    from granhydro.dsmc.transport import _extrapolate_zero_force

    f, c, e = (np.asarray(rec[k], dtype=float) for k in ("forces_star", "chi_at_force", "chi_at_force_error"))
    chi, chi_err, slope = _extrapolate_zero_force(f, c, e)
    d, de, g, ge = rec["D_star"], rec["D_star_error"], rec["temperature_ratio"], rec["temperature_ratio_error"]
    eps_p = d / chi
    eps_p_err = abs(eps_p) * math.hypot(de / d, chi_err / chi)
    rec.update(chi_star=chi, chi_star_error=chi_err, chi_fit_slope=slope, eps_prime=eps_p, eps_prime_error=eps_p_err,
               eps=eps_p / g, eps_error=abs(eps_p / g) * math.hypot(eps_p_err / eps_p, ge / g))


def load_results(paths: list[pathlib.Path], only: list[str]) -> dict[str, list[dict]]:
    """Result records from dsmc_transport.json files or JSON-lines files, grouped by section."""
    results: dict[str, list[dict]] = {s: [] for s in only}
    for path in paths:
        text = path.read_text()
        try:
            doc = json.loads(text)
            records = [r for rs in doc["results"].values() for r in rs] if isinstance(doc, dict) and "results" in doc \
                else [doc]
        except json.JSONDecodeError:
            records = [json.loads(line) for line in text.splitlines() if line.strip()]
        for rec in records:
            _refit(rec)
            sec = section_of(rec)
            if sec in results:
                results[sec].append(rec)
    return results


def _draw(results: dict[str, list[dict]], only: list[str], out: pathlib.Path) -> None:
    drawers = {"tracer": fig_elastic, "einstein": fig_einstein, "D_alpha": fig_d_alpha, "usf": fig_usf,
               "eta": fig_eta}
    for section in only:
        drawers[section](results.get(section, []), out)
    (out / "dsmc_transport.md").write_text(markdown(results))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("figures"), help="output directory")
    parser.add_argument("--quick", action="store_true", help="tiny runs (smoke test; large errors)")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--only", default=",".join(SECTIONS), help=f"comma-separated subset of {SECTIONS}")
    parser.add_argument("--results", nargs="+", type=pathlib.Path, default=None,
                        help="redraw from saved results (dsmc_transport.json, or JSON-lines files of "
                             "as_dict() records with a 'spec'), without running DSMC")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    only = [s.strip() for s in args.only.split(",") if s.strip()]
    bad = [s for s in only if s not in SECTIONS]
    if bad:
        print(f"granhydro: error: --only: unknown section(s) {bad}; choose from {SECTIONS}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    if args.results:
        results = load_results(args.results, only)
        _draw(results, only, args.out)
        return 0
    specs = _specs(args.quick)
    todo = [(s, spec) for s in only for spec in specs[s]]
    t0 = time.perf_counter()
    if args.jobs > 1:
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            done = list(pool.map(_run, [spec for _, spec in todo]))
    else:
        done = [_run(spec) for _, spec in todo]
    results: dict[str, list[dict]] = {s: [] for s in only}
    for (section, _), res in zip(todo, done):
        results[section].append(res)
    _draw(results, only, args.out)
    (args.out / "dsmc_transport.json").write_text(json.dumps(
        {"results": results, "wall_time_s": time.perf_counter() - t0, "quick": args.quick,
         "approximations": _approximations(), "has_tracer_diffusion": hasattr(kinetic, "tracer_diffusion")},
        indent=1, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))
    (args.out / "dsmc_transport.md").write_text(markdown(results))
    logger.info("all done in %.0f s", time.perf_counter() - t0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
