"""Scene ``hcs_1d`` with ``scene.model = "dsmc"``: the periodic box solved by DSMC of the Boltzmann equation.

The same case file as the Navier-Stokes box (:mod:`granhydro.hydro.scenes.box1d`) gives the same box
length L (``scene.length``, or 0 = sized from the mixture's k_c and ``scene.k_over_kc``), the same mode
k = 2 pi n/L (``initial.n``), the same seeded mode (``initial.mode`` "transverse" or "longitudinal",
``initial.branch``), the same window (``run.t_end``, ``run.fit_window`` as fractions of t_end,
``run.n_samples`` samples), and a ``growth`` record with the same keys and units (k in 1/l, rates
in nu0H, perturbations ~ exp(i k s + s tau), growth = Re s), plus ``simulated_se``.

DSMC numerics ([dsmc] section, :data:`DEFAULTS`): cell size (mean free paths), particles per cell,
step (mean free times), replicas, root seed (replica seeds spawned with numpy SeedSequence),
amplitude of the seeded mode (the NS box's ``initial.amplitude`` = 1e-4 is far below the particle
noise, so the DSMC has its own; the linear rate does not depend on it), warm-up and threads.

Theory (``theory``): the eigenvalue at k of the case's ``scene.approximation`` (first Sonine with the
Maxwellian reference by default; "modified_sonine" = MSA); ``theories`` holds all three, and at
alpha = 1 ``theory_exact`` is the shear mode with the exact Chapman-Enskog viscosity
(:data:`granhydro.kinetic.elastic_viscosity.EXACT_VISCOSITY_FACTOR`).
"""

from __future__ import annotations

import json
import logging
import math
import os
import pathlib
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..kinetic import transport_coefficients
from ..kinetic.elastic_viscosity import EXACT_VISCOSITY_FACTOR
from ..kinetic.mixture import APPROXIMATIONS, ParameterError
from ..linear import longitudinal_modes, transverse_mode

__all__ = ["DEFAULTS", "box_spec", "run_dsmc_box", "write_outputs", "theory_rates", "console_text"]

log = logging.getLogger(__name__)

# dt = 0.1 mean free times: the elastic viscosity moved by -1.6 +- 0.7 % (L = 12) and -1.4 +- 1.0 % (L = 5) from
# dt = 0.2 to 0.1 (cells 0.2 -> 0.1 alone: no change), i.e. ~2 % at 0.2 and ~0.5 % at 0.1 if O(dt^2)
# (benchmarks/dsmc_box_shear.json: elastic_refine, numerics, numerics_dt)
DEFAULTS = {"cell_size": 0.2, "particles_per_cell": 40.0, "particles": 0, "dt": 0.1, "replicas": 32, "seed": 0,
            "amplitude": 0.0, "warmup": 5.0, "threads": 0}
MIN_PARTICLES = 10_000  # dsmc.particles = 0 (auto): max(particles_per_cell * cells, 10000) per replica
MAX_EFOLDS = 3.0  # t_end = min(run.t_end, 3/|s_theory|)
START_AMPLITUDE, FINAL_AMPLITUDE = 0.1, 0.2  # auto amplitude (dsmc.amplitude = 0), see auto_amplitude


def auto_amplitude(rate: float, t_end: float) -> float:
    """dsmc.amplitude = 0: A = min(0.1, 0.2 exp(-rate t_end)) [-]: a decaying mode starts at 0.1 v0H, a growing one
    ends (theory) at 0.2 at most.  Measured on the Fig. 7 shear mode (k = k_c/2, t_end = 20): A = 0.1 (ending
    at ~0.6) lowers the rate by 3.5 %; the O(A^2) bias at a final 0.2 is ~(0.2/0.6)^2 of that, ~0.4 %."""
    return min(START_AMPLITUDE, FINAL_AMPLITUDE * math.exp(-rate * t_end))


def _case_mixture(case):
    from ..cases import mixture_from_section

    return mixture_from_section(case["mixture"])


def theory_rates(mix, k: float, mode: str, branch: int = 0) -> dict:
    """Re s at k for each approximation (and the exact-viscosity shear mode at alpha = 1) [nu0H]."""
    out = {}
    for app in APPROXIMATIONS:
        try:
            tc = transport_coefficients(mix, "free", app, on_invalid="ignore")
            out[app] = (float(transverse_mode(tc, k)) if mode == "transverse"
                        else float(longitudinal_modes(tc, k).eigenvalues[branch].real))
        except Exception as exc:  # noqa: BLE001 - one approximation failing must not stop the run
            log.info("theory %s unavailable: %s", app, exc)
            out[app] = None
    alphas = (float(mix.alpha_11), float(mix.alpha_22), float(mix.alpha_12))
    if mode == "transverse" and all(a == 1.0 for a in alphas) and float(mix.mass_ratio) == 1.0 \
            and float(mix.size_ratio) == 1.0:
        tc = transport_coefficients(mix, "free", "maxwellian")
        out["exact"] = float(-EXACT_VISCOSITY_FACTOR[mix.dim] * tc.eta_star * k ** 2)
    return out


def box_spec(case: dict):
    """(BoxSpec, context dict) for a validated hcs_1d case with scene.model = 'dsmc'; ValueError/ParameterError
    (one line, naming the key) before anything is written."""
    from ..dsmc.box import BoxSpec, check_spec, hcs_temperature_ratio, mean_free_path, mean_free_time
    from ..hydro.scenes.box1d import box_length

    sc, ini, run = case["scene"], case.get("initial", {}), case.get("run", {})
    ds = {**DEFAULTS, **case.get("dsmc", {})}
    mix = _case_mixture(case)
    mode = ini.get("mode", "transverse")
    n_mode = int(ini.get("n", 1))
    L = box_length(case)
    lam, tmf = mean_free_path(mix), mean_free_time(mix)
    n_cells = max(int(math.ceil(L / (ds["cell_size"] * lam) - 1e-9)), 4)
    # the noise of a Fourier amplitude goes as N^(-1/2) whatever the cells: small boxes get more particles per cell
    particles = int(ds["particles"]) or max(int(round(ds["particles_per_cell"] * n_cells)), MIN_PARTICLES)
    t_case = float(run.get("t_end", 20.0))
    n_samples = int(run.get("n_samples", 200))
    k = 2.0 * math.pi * n_mode / L
    approximation = sc.get("approximation", "maxwellian")
    branch0 = 0 if mode == "transverse" else int(ini.get("branch", 0))
    s_theory = theory_rates(mix, k, mode, branch0).get(approximation)
    # a mode is followed for at most MAX_EFOLDS e-folds of its theory rate: past that a decaying replica mean sinks
    # into the particle noise, and a growing one (with the HCS's other unstable modes, grown from the noise) leaves
    # the linear regime; the window fractions then apply to this shorter t_end
    t_end = t_case if not s_theory else min(t_case, MAX_EFOLDS / abs(s_theory))
    dt = float(ds["dt"]) * tmf
    interval = t_end / n_samples
    sample_every = max(1, int(round(interval / dt)))
    dt = interval / sample_every  # whole steps per sample
    vector = left = None
    branch = "transverse"
    if mode == "longitudinal":
        branch = int(ini.get("branch", 0))
        tc = transport_coefficients(mix, "free", approximation)
        s_branch = complex(longitudinal_modes(tc, k).eigenvalues[branch])
        w, V = np.linalg.eig(_matrix_at(tc, k))
        j = int(np.argmin(np.abs(w - s_branch)))
        vector = V[:, j] / V[np.argmax(np.abs(V[:, j])), j]  # largest component real and positive
        vector = vector / np.linalg.norm(vector)
        left = np.linalg.inv(V)[j]
        left = left / (left @ vector)  # left @ vector = 1
        if float(mix.x_1) in (0.0, 1.0) and abs(vector[0]) > 0.5:
            raise ValueError(f"initial.branch = {branch} is the concentration mode; a pure species "
                             f"(mixture.x1 = {float(mix.x_1):g}) cannot carry it: choose another branch")
    theories = theory_rates(mix, k, mode, 0 if branch == "transverse" else branch)
    if theories.get(approximation) is None:
        raise ValueError(f"scene.approximation = {approximation!r} has no eigenvalue for this mixture")
    amplitude = float(ds["amplitude"]) or auto_amplitude(theories[approximation], t_end)
    zeta = _zeta(mix, approximation)
    # the warm-up lasts at most one e-fold of the fastest HCS growth (the k -> 0 shear mode, zeta*/2)
    warmup = min(float(ds["warmup"]), 2.0 / zeta) if zeta > 0 else float(ds["warmup"])
    spec = BoxSpec(mixture=mix, length=L, n_mode=n_mode, n_cells=n_cells, particles=particles, dt=dt,
                   warmup=warmup, t_end=t_end, sample_every=sample_every, mode=mode,
                   amplitude=amplitude, vector=vector, left=left, gamma=hcs_temperature_ratio(mix))
    check_spec(spec)
    w = run.get("fit_window", [0.25, 1.0])
    ctx = {"L": L, "k": k, "n": n_mode, "mode": mode, "branch": branch, "approximation": approximation,
           "theories": theories, "theory": theories[approximation], "window": (float(w[0]) * t_end, float(w[1]) * t_end),
           "replicas": int(ds["replicas"]), "seed": int(ds["seed"]), "threads": int(ds["threads"]),
           "lambda": lam, "t_mf": tmf, "dsmc": ds, "interval": interval, "t_end_case": t_case}
    return spec, ctx


def _matrix_at(tc, k):
    from ..linear import dispersion_matrices

    return dispersion_matrices(tc).at(k)


MIN_PROVISIONAL_REPLICAS = 4  # a jackknife SE over fewer replicas is itself too uncertain to show
# ... and at least a quarter of the run's replicas: on the bundled transverse case (32 replicas) the
# first 4 gave 0.0901 +- 0.0006 where the 32-replica scatter implies an SE of 0.0027 for 4 (a 3-dof SE
# is small by chance too often), printed as -7.3 SE against a final +0.01 SE
PROVISIONAL_FRACTION = 4
PROVISIONAL = "provisional.json"


def provisional_estimate(series: list, ctx: dict, spec, replicas: int, wall: float) -> dict:
    """The growth rate and its jackknife SE from the replicas done so far (the same grid, window and fit
    as the final record, on fewer replicas), while the run goes on."""
    from ..dsmc.box_growth import common_grid, replica_growth

    grid, amps = common_grid([s.tau for s in series], [s.amplitude for s in series], ctx["interval"], spec.t_end)
    real_mode = ctx["mode"] == "transverse" or abs(_imag_rate(spec, ctx)) < 1e-12
    est = replica_growth(grid, amps, ctx["window"], phase=0.0 if real_mode else None)
    theory = ctx["theory"]
    return {"provisional": True, "replicas_done": len(series), "replicas": replicas, "wall_time_s": wall,
            "k": ctx["k"], "mode": ctx["mode"], "simulated": est.rate, "simulated_se": est.rate_se, "theory": theory,
            "z_score": (est.rate - theory) / est.rate_se if est.rate_se > 0 else None, "snr_min": est.snr_min,
            "note": "provisional: the replicas done so far (jackknife SE over them); summary.json, written at the "
                    "end, is the result"}


def _provisional(out_dir, report, series, ctx, spec, replicas, wall, shown: list) -> None:
    try:
        with np.errstate(all="ignore"):
            rec = provisional_estimate(series, ctx, spec, replicas, wall)
    except (ValueError, ArithmeticError) as exc:  # e.g. a window still dominated by noise: no estimate yet
        log.info("no provisional estimate from %d replicas: %s", len(series), exc)
        return
    if out_dir is not None:
        out = pathlib.Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        _write_json(out / PROVISIONAL, rec)
    if report is not None and not shown:
        shown.append(True)
        z = f", {rec['z_score']:+.1f} SE" if rec["z_score"] is not None else ""
        report(f"provisional ({rec['replicas_done']} of {replicas} replicas, after {wall:.1f} s of DSMC): growth rate "
               f"{rec['simulated']:.5g} +- {rec['simulated_se']:.2g} (theory {rec['theory']:.5g}{z}); the run goes on"
               + (f" -> {pathlib.Path(out_dir) / PROVISIONAL}" if out_dir is not None else ""))


def run_dsmc_box(case: dict, out_dir=None, progress: bool = False, report=None):
    """Run the DSMC box; returns (summary, estimate, series); writes the outputs when out_dir is given.

    From ``max(MIN_PROVISIONAL_REPLICAS, replicas // PROVISIONAL_FRACTION)`` finished replicas on, the growth
    rate and SE of the replicas done so far go to ``out_dir/provisional.json`` after each further replica (the first also to ``report``,
    one line; ``granhydro run`` prints it), while the others run: a first result long before the end."""
    from ..dsmc.box import run_replica
    from ..dsmc.box_growth import common_grid, replica_growth

    spec, ctx = box_spec(case)
    R = ctx["replicas"]
    seqs = np.random.SeedSequence(ctx["seed"]).spawn(R)
    threads = ctx["threads"] or (os.cpu_count() or 1)
    threads = max(1, min(threads, R))
    t0 = time.perf_counter()
    from ..dsmc.box import compile_box

    compile_s = compile_box()
    t1 = time.perf_counter()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=R, desc="dsmc box replicas", unit="replica")
    series = [None] * R
    done: list = []
    shown: list = []
    with ThreadPoolExecutor(max_workers=threads) as ex:
        futs = {ex.submit(run_replica, spec, s): r for r, s in enumerate(seqs)}
        for f in _as_completed(futs):
            series[futs[f]] = f.result()
            done.append(futs[f])
            if bar is not None:
                bar.update(1)
            if max(MIN_PROVISIONAL_REPLICAS, R // PROVISIONAL_FRACTION) <= len(done) < R:  # in seed order: the same replicas whatever finished first
                _provisional(out_dir, report, [series[i] for i in sorted(done)], ctx, spec, R,
                             time.perf_counter() - t1, shown)
    if bar is not None:
        bar.close()
    wall = time.perf_counter() - t1
    grid, amps = common_grid([s.tau for s in series], [s.amplitude for s in series], ctx["interval"], spec.t_end)
    real_mode = ctx["mode"] == "transverse" or abs(_imag_rate(spec, ctx)) < 1e-12
    est = replica_growth(grid, amps, ctx["window"], phase=0.0 if real_mode else None)
    sim, se = est.rate, est.rate_se
    theory = ctx["theory"]
    rec = {"branch": ctx["branch"], "k": ctx["k"], "n": ctx["n"], "simulated": sim, "simulated_se": se,
           "theory": theory, "relative_error": abs(sim - theory) / abs(theory) if theory else math.inf,
           "ratio": sim / theory if theory else None, "ratio_se": se / abs(theory) if theory else None,
           "z_score": (sim - theory) / se if se > 0 else None,
           "theories": ctx["theories"], "snr_min": est.snr_min, "fit_points": est.n_points}
    if "exact" in ctx["theories"]:
        ex_ = ctx["theories"]["exact"]
        rec.update({"theory_exact": ex_, "ratio_exact": sim / ex_, "ratio_exact_se": se / abs(ex_),
                    "z_score_exact": (sim - ex_) / se if se > 0 else None})
    collisions = int(sum(s.collisions for s in series))
    steps = int(sum(s.steps for s in series))
    cpu = float(sum(s.wall_s for s in series))
    cpu_used = float(sum(s.cpu_s for s in series))
    warnings_ = []
    if est.snr_min < 10:
        warnings_.append(f"the replica-mean amplitude falls to {est.snr_min:.3g} standard errors inside the fit "
                         f"window: the rate is noise-limited (raise dsmc.replicas or dsmc.amplitude, or shorten the window)")
    ef = max(float(np.max(s.energy_mode_fraction)) for s in series)
    if ef > 0.05:
        warnings_.append(f"the flow at k (the seeded mode plus the spontaneous growth of the HCS's unstable modes "
                         f"from particle noise) carries up to {ef:.3g} of the kinetic energy: past the linear "
                         f"regime (shorten run.t_end or lower dsmc.amplitude)")
    ratios = np.concatenate([s.temperature_ratio for s in series])
    mix = spec.mixture
    summary = {
        "scene": "hcs_1d", "model": "dsmc", "status": "ok", "mode": ctx["mode"], "mixture": mix.as_dict(),
        "approximation": ctx["approximation"],
        "grid": {"length": spec.length, "n_cells": spec.n_cells, "dx": spec.length / spec.n_cells,
                 "k_dx": ctx["k"] * spec.length / spec.n_cells},
        "run": {"t_end": spec.t_end, "t_end_case": ctx["t_end_case"], "dt": spec.dt, "samples": int(grid.size),
                "sample_interval": ctx["interval"],
                "t_end_rule": f"min(run.t_end, {MAX_EFOLDS:g}/|s_theory|); window = run.fit_window x t_end"},
        "fit_window": list(ctx["window"]),
        "fit": "OLS of ln(replica-mean amplitude projected on the seeded phase) over the window; SE: "
               "delete-one jackknife over replicas",
        "growth": [rec],
        "dsmc": {"replicas": R, "particles": spec.particles, "particles_per_cell": spec.particles / spec.n_cells,
                 "counts": list(series[0].counts), "cell_size_mfp": spec.length / spec.n_cells / ctx["lambda"],
                 "dt_mft": spec.dt / ctx["t_mf"], "mean_free_path": ctx["lambda"], "mean_free_time": ctx["t_mf"],
                 "amplitude": spec.amplitude, "warmup": spec.warmup, "seed": ctx["seed"], "threads": threads,
                 "collisions": collisions, "steps": steps, "particle_steps": steps * spec.particles,
                 "wall_time_s": wall, "compile_time_s": compile_s, "replica_cpu_s": cpu,
                 "collisions_per_second": collisions / wall if wall > 0 else None,
                 "collisions_per_second_per_thread": collisions / cpu if cpu > 0 else None,
                 "replica_cpu_time_s": cpu_used,
                 "collisions_per_cpu_second": collisions / cpu_used if cpu_used > 0 else None,
                 "ns_per_particle_step_cpu": 1e9 * cpu_used / (steps * spec.particles) if steps else None,
                 "temperature_ratio": float(np.nanmean(ratios)) if np.isfinite(ratios).any() else None,
                 "mode_energy_fraction_max": ef,
                 "clock": "tau = int nu0(T_th) dt, T_th the thermal temperature (mode and centre-of-mass energy removed)"},
        "zeta_star_H": _zeta(mix, ctx["approximation"]), "warnings": warnings_,
        "units": "k in 1/l (l = v0H/nu0H = 1/(n_H sigma_12^(d-1))), rates in nu0H; perturbations ~ exp(i k s + s tau)",
    }
    if out_dir is not None:
        write_outputs(pathlib.Path(out_dir), case, summary, est, series,
                      figures=case.get("output", {}).get("figures", True))
    return summary, est, series


def console_text(s: dict, case_path: str, out, figures: bool = True) -> str:
    """What ``granhydro run`` prints after a DSMC box run (summary dict as run_dsmc_box returns it)."""
    g, ds = s["growth"][0], s["dsmc"]
    lines = [f"granhydro run {case_path}: hcs_1d by DSMC, mode={s['mode']}, L={s['grid']['length']:.6g}, "
             f"cells={s['grid']['n_cells']}, particles={ds['particles']} x {ds['replicas']} replicas",
             f"  branch {g['branch']}  k={g['k']:.6g}  simulated={g['simulated']:.6g} +- {g['simulated_se']:.2g}  "
             f"theory={g['theory']:.6g} ({s['approximation']})  ratio={g['ratio']:.4f} +- {g['ratio_se']:.4f}"]
    if "theory_exact" in g:
        lines.append(f"  exact-viscosity shear mode {g['theory_exact']:.6g}: ratio {g['ratio_exact']:.4f} +- "
                     f"{g['ratio_exact_se']:.4f}")
    lines.append(f"  fit window tau in [{s['fit_window'][0]:.4g}, {s['fit_window'][1]:.4g}], min S/N {g['snr_min']:.3g}")
    lines.append(f"  {ds['collisions']:.3e} collisions in {ds['wall_time_s']:.2f} s ({ds['collisions_per_second']:.3g}/s "
                 f"on {ds['threads']} threads; compile {ds['compile_time_s']:.2f} s)")
    lines += [f"  WARNING: {w}" for w in s["warnings"]]
    lines.append(f"wrote {pathlib.Path(out) / 'summary.json'}, amplitude.csv/.h5" + (", amplitude.png" if figures else ""))
    return "\n".join(lines)


def _imag_rate(spec, ctx) -> float:
    if ctx["mode"] == "transverse":
        return 0.0
    tc = transport_coefficients(spec.mixture, "free", ctx["approximation"])
    return float(longitudinal_modes(tc, ctx["k"]).eigenvalues[ctx["branch"]].imag)


def _zeta(mix, approximation):
    tc = transport_coefficients(mix, "free", approximation, on_invalid="ignore")
    return float(tc.state.zeta_star)


def _as_completed(futs):
    from concurrent.futures import as_completed

    return as_completed(futs)


def write_outputs(out: pathlib.Path, case: dict, summary: dict, est, series, figures: bool = True) -> None:
    """summary.json, amplitude.csv (tau, mean, SE, fit, theory), amplitude.h5 (every replica), amplitude.png."""
    import h5py

    out.mkdir(parents=True, exist_ok=True)
    g = summary["growth"][0]
    t = est.times
    fit = np.exp(est.intercept + g["simulated"] * t)
    ta = summary["fit_window"][0]
    j = int(np.argmin(np.abs(t - ta)))
    theo = est.mean[j] * np.exp(g["theory"] * (t - t[j]))
    np.savetxt(out / "amplitude.csv", np.column_stack([t, est.mean, est.se, fit, theo]), delimiter=",",
               header="tau,amplitude_mean,amplitude_se,fit,theory_through_window_start", comments="")
    tmp = out / "amplitude.h5.tmp"
    with h5py.File(tmp, "w") as h:
        h["tau"] = t
        h["amplitude_mean"], h["amplitude_se"] = est.mean, est.se
        h["replica_tau"] = np.array([s.tau[: min(len(x.tau) for x in series)] for s in series])
        n = min(len(x.tau) for x in series)
        h["replica_amplitude"] = np.array([s.amplitude[:n] for s in series])
        h["replica_fields"] = np.array([s.fields[:n] for s in series])
        h["replica_rates"] = est.replica_rates
        h.attrs["fields"] = "rho, theta, Pi, w (complex Fourier amplitudes at k, NS-box normalisation)"
        h.attrs["summary"] = json.dumps(summary)
    os.replace(tmp, out / "amplitude.h5")
    if figures:
        plot_amplitude(summary, est, out / "amplitude.png")
    _write_json(out / "summary.json", summary)
    _write_json(out / "run.json", {"case": case, "status": "ok", "message": "", "t_reached": summary["run"]["t_end"]})


def _write_json(path: pathlib.Path, obj) -> None:
    from .._json import write_json_atomic

    write_json_atomic(path, obj)


def plot_amplitude(summary: dict, est, path) -> None:
    """Replica-mean mode amplitude (+- 2 SE) against tau, the fit over the window and the theory's exponential."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    g = summary["growth"][0]
    t, m, se = est.times, est.mean, est.se
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.fill_between(t, np.maximum(m - 2 * se, 1e-300), m + 2 * se, color="C0", alpha=0.25, lw=0,
                    label=f"DSMC, mean of {summary['dsmc']['replicas']} replicas $\\pm$ 2 SE")
    ax.plot(t, m, color="C0", lw=1.2)
    ta, tb = summary["fit_window"]
    sel = (t >= ta) & (t <= tb)
    ax.plot(t[sel], np.exp(est.intercept + g["simulated"] * t[sel]), "k--", lw=1.2,
            label=f"fit: Re s = {g['simulated']:.4g} $\\pm$ {g['simulated_se']:.2g}")
    j = int(np.argmin(np.abs(t - ta)))
    ax.plot(t, m[j] * np.exp(g["theory"] * (t - t[j])), color="C3", lw=1.2,
            label=f"{summary['approximation']} eigenvalue {g['theory']:.4g}")
    if "theory_exact" in g:
        ax.plot(t, m[j] * np.exp(g["theory_exact"] * (t - t[j])), color="C2", lw=1.0, ls=":",
                label=f"exact viscosity {g['theory_exact']:.4g}")
    ax.axvspan(ta, tb, color="0.9", zorder=-1)
    ax.set_yscale("log")
    ax.set_xlabel(r"$\tau$ (HCS collision times $1/\nu_{0H}$)")
    lab = "$w_{y,k}/v_{0H}$" if summary["mode"] == "transverse" else "projected amplitude"
    ax.set_ylabel(f"mode amplitude {lab}")
    ax.set_title(f"DSMC box, {summary['mode']} mode, k = {g['k']:.4g}/l, L = {summary['grid']['length']:.4g} l",
                 fontsize=10)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
