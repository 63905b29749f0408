"""Bad input, one class of error per test: one-line ``granhydro: error: ...`` naming the key or flag,
exit code 2, never a traceback.  Every case is refused during validation (no run starts)."""

import subprocess
import sys

import pytest

from granhydro.cli import main

T, H1, HL, H2 = ("transport_default.toml", "hcs_1d_transverse.toml", "hcs_1d_longitudinal.toml",
                 "hcs_2d_clusters.toml")


def refused(args, capsys, needle):
    """Run the CLI in-process; assert exit 2, one line on stderr naming ``needle``, no traceback."""
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in args])
    err = capsys.readouterr().err
    assert exc.value.code == 2, err
    assert "Traceback" not in err and err.count("\n") == 1 and err.startswith("granhydro: error: "), err
    for n in [needle] if isinstance(needle, str) else needle:
        assert n in err, err
    return err


def run_set(root, tmp_path, case, overrides):
    args = ["run", root / "cases" / case, "--out", tmp_path / "out"]
    for o in overrides if isinstance(overrides, (list, tuple)) else [overrides]:
        args += ["--set", o]
    return args


# ---- every case-file key: type ------------------------------------------------------------------
@pytest.mark.parametrize("case,override,needle", [
    (T, "mixture.dim=2.5", "mixture.dim must be an integer"),
    (T, "mixture.dim=true", "mixture.dim must be an integer"),
    (T, "mixture.mass_ratio='heavy'", "mixture.mass_ratio must be a number"),
    (T, "mixture.size_ratio=[1]", "mixture.size_ratio must be a number"),
    (T, "mixture.alpha='x'", "mixture.alpha must be a number or a list"),
    (T, "mixture.alpha=[0.9,'a',0.8]", "mixture.alpha[]"),
    (T, "mixture.x1=true", "mixture.x1 must be a number"),
    (T, "scene.kind=3", "scene.kind must be a string"),
    (T, "scene.kind=[1]", "scene.kind must be a string"),
    (T, "scene.driving=1", "scene.driving must be a string"),
    (T, "scene.approximation=false", "scene.approximation must be a string"),
    (T, "output.figures=1", "output.figures must be a boolean"),
    (H1, "output.snapshots=2.5", "output.snapshots must be an integer"),
    (H1, "scene.n_cells=64.0", "scene.n_cells must be an integer"),
    (H1, "scene.length='auto'", "scene.length must be a number"),
    (H1, "scene.k_over_kc=[0.5]", "scene.k_over_kc must be a number"),
    (H1, "scene.transverse=1", "scene.transverse must be a boolean"),
    (H1, "initial.mode=1", "initial.mode must be a string"),
    (H1, "initial.n=1.5", "initial.n must be an integer"),
    (H1, "initial.branch='0'", "initial.branch must be an integer"),
    (H1, "initial.amplitude='small'", "initial.amplitude must be a number"),
    (H1, "initial.seed=1.0", "initial.seed must be an integer"),
    (H1, "run.t_end='long'", "run.t_end must be a number"),
    (H1, "run.dt=[0]", "run.dt must be a number"),
    (H1, "run.solver=4", "run.solver must be a string"),
    (H1, "run.method=4", "run.method must be a string"),
    (H1, "run.rtol='1e-6'", "run.rtol must be a number"),
    (H1, "run.atol=true", "run.atol must be a number"),
    (H1, "run.fit_window=0.5", "run.fit_window must be a list"),
    (H1, "run.n_samples=1e3", "run.n_samples must be an integer"),
    (H1, "run.cfl='half'", "run.cfl must be a number"),
    (H2, "scene.boxes='4'", "scene.boxes must be a number"),
    (H2, "scene.efolds=[1]", "scene.efolds must be a number"),
    (H2, "scene.max_mach=false", "scene.max_mach must be a number"),
    (T, "stress.solvers='rk4'", "stress.solvers must be a list"),
])
def test_key_types(root, tmp_path, capsys, case, override, needle):
    refused(run_set(root, tmp_path, case, override), capsys, needle)


# ---- every case-file key: range (and non-finite numbers) --------------------------------------
@pytest.mark.parametrize("case,override,needle", [
    (T, "mixture.dim=4", "mixture.dim"),
    (T, "mixture.mass_ratio=0", "mixture.mass_ratio"),
    (T, "mixture.mass_ratio=inf", ["mixture.mass_ratio", "finite"]),
    (T, "mixture.size_ratio=-2", "mixture.size_ratio"),
    (T, "mixture.alpha=1.5", "mixture.alpha"),
    (T, "mixture.alpha=nan", ["mixture.alpha", "finite"]),
    (T, "mixture.alpha=[0.9,0.8]", "mixture.alpha"),
    (T, "mixture.alpha=[0.9,0.8,0]", "mixture.alpha[2] must lie in (0, 1]"),
    (T, "mixture.alpha=1.3", "mixture.alpha must lie in (0, 1]"),
    (T, "mixture.x1=-0.1", "mixture.x1"),
    (T, "mixture.x1=1.0001", "mixture.x1"),
    (T, "scene.kind='columnn'", "scene.kind"),
    (T, "scene.driving='shaken'", "scene.driving"),
    (T, "scene.approximation='grad'", "scene.approximation"),
    (H1, "scene.driving='gaussian'", "scene.driving must be 'free'"),
    (H1, "scene.n_cells=4", "scene.n_cells"),
    (H1, "scene.n_cells=1000000000000", "scene.n_cells"),
    (H2, "scene.n_cells=100000", "scene.n_cells"),
    (H1, "scene.length=-1", "scene.length"),
    (H1, "scene.length=1e-300", "scene.length"),
    (H1, "scene.length=nan", ["scene.length", "finite"]),
    (H1, "scene.k_over_kc=0", "scene.k_over_kc"),
    (H1, "scene.k_over_kc=inf", ["scene.k_over_kc", "finite"]),
    (H1, "mixture.x1=-0.1", "mixture.x1"),
    (HL, "mixture.x1=1.1", "mixture.x1"),
    (HL, ["mixture.x1=0.0", "initial.branch=1"], "concentration (tracer diffusion) mode"),
    (H1, "initial.mode='sideways'", "initial.mode"),
    (H2, "initial.mode='longitudinal'", "initial.mode"),
    (HL, "initial.branch=4", "initial.branch"),
    (H1, "initial.n=0", "initial.n"),
    (H1, "initial.amplitude=0", "initial.amplitude"),
    (H1, "initial.amplitude=inf", ["initial.amplitude", "finite"]),
    (H1, "initial.seed=-1", "initial.seed"),
    (H1, ["initial.mode='transverse'", "scene.transverse=false"], "scene.transverse"),
    (H1, "run.t_end=0", "run.t_end"),
    (H1, "run.t_end=1e300", "run.t_end"),
    (H2, "run.t_end=-1", "run.t_end"),
    (H1, "run.dt=-0.1", "run.dt"),
    (H1, "run.dt=1e-300", "run.dt"),
    (H1, "run.solver='euler'", "run.solver"),
    (H1, "run.solver='granhydro-imex'", "run.solver"),
    (H2, "run.solver='runge-kutta'", "run.solver"),
    (H1, "run.method='foo'", "run.method"),
    (H1, "run.rtol=-1", "run.rtol"),
    (H1, "run.atol=0", "run.atol"),
    (H1, "run.fit_window=[0.5,2]", "run.fit_window"),
    (H1, "run.fit_window=['a',1]", "run.fit_window"),
    (H1, "run.n_samples=5", "run.n_samples"),
    (H1, "run.n_samples=100000000000", "run.n_samples"),
    (H1, "run.cfl=0", "run.cfl"),
    (H1, "run.cfl=1.5", "run.cfl"),
    (H2, "scene.boxes=0", "scene.boxes"),
    (H2, "scene.efolds=-1", "scene.efolds"),
    (H2, "scene.max_mach=-1", "scene.max_mach"),
    (H1, "output.snapshots=0", "output.snapshots"),
    (H1, "output.snapshots=-3", "output.snapshots"),
    (T, "run.t_end=1", "[run]"),
])
def test_key_ranges(root, tmp_path, capsys, case, override, needle):
    refused(run_set(root, tmp_path, case, override), capsys, needle)
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


# ---- unknown keys and sections: did-you-mean --------------------------------------------------
@pytest.mark.parametrize("case,override,needle", [
    (T, "mixture.alpah=0.5", "did you mean 'alpha'"),
    (T, "mixture.mass=2", "did you mean 'mass_ratio'"),
    (T, "scene.drving='free'", "did you mean 'driving'"),
    (T, "scene.n_cells=64", "unknown key scene.n_cells"),  # not a transport key
    (H1, "scene.ncells=64", "did you mean 'n_cells'"),
    (H1, "initial.amplitud=0.1", "did you mean 'amplitude'"),
    (H1, "run.sovler='scipy'", "did you mean 'solver'"),
    (H1, "output.snapshot=3", "did you mean 'snapshots'"),
    (T, "stress.solver=['scipy-BDF']", "did you mean 'solvers'"),
    (T, "mixtures.dim=2", "did you mean 'mixture'"),
    (T, "foo.bar=1", "unknown section [foo]"),
])
def test_unknown_keys_suggest(root, tmp_path, capsys, case, override, needle):
    refused(run_set(root, tmp_path, case, override), capsys, needle)


def test_required_section_and_defaults(tmp_path, capsys):
    """[mixture] is required; every other key is optional (defaults fill in)."""
    bad = tmp_path / "no_mixture.toml"
    bad.write_text('[scene]\nkind = "transport"\n')
    refused(["run", bad, "--out", tmp_path / "o"], capsys, "missing section [mixture]")
    ok = tmp_path / "minimal.toml"
    ok.write_text("[mixture]\n")
    assert main(["run", str(ok), "--out", str(tmp_path / "o2")]) == 0


# ---- the case file itself ----------------------------------------------------------------------
@pytest.mark.parametrize("text,needle", [
    ("[mixture]\ndim = \n", ["TOML syntax error", "line 2", "bad.toml"]),
    ("[mixture]\ndim = 3\n[mixture]\n", ["TOML syntax error", "line 3"]),
    ("[mixture\n", ["TOML syntax error", "line 1"]),
    ("[mixture]\nalpha = [0.9, 0.8\n", ["TOML syntax error", "bad.toml"]),
    ("mixture = 3\n", "[mixture] must be a table"),
    ("", "missing section [mixture]"),
])
def test_case_file_syntax(tmp_path, capsys, text, needle):
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    refused(["run", bad, "--out", tmp_path / "o"], capsys, needle)


def test_case_file_missing_unreadable_binary(tmp_path, capsys):
    refused(["run", tmp_path / "missing.toml", "--out", tmp_path / "o"], capsys, ["not found", "missing.toml"])
    refused(["run", tmp_path, "--out", tmp_path / "o"], capsys, "not found")  # a directory
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe[mixture]")
    refused(["run", binary, "--out", tmp_path / "o"], capsys, ["bin.toml", "UTF-8"])
    for cmd in ("growth", "convergence"):
        refused([cmd, tmp_path / "missing.toml", "--out", tmp_path / "o"], capsys, "not found")


# ---- --set overrides ---------------------------------------------------------------------------
@pytest.mark.parametrize("override,needle", [
    ("nonsense", "--set expects section.key=value"),
    ("mixture.alpha", "--set expects section.key=value"),
    ("mixture=3", "--set expects section.key=value"),
    ("=3", "--set expects section.key=value"),
    (".alpha=0.5", "unknown section []"),
    ("nosuch.alpha=0.5", "unknown section [nosuch]"),
    ("mixture.x1.y=3", "unknown key mixture.x1.y"),
    ("mixture.dim=abc", "mixture.dim must be an integer"),  # bare word -> string
    ("mixture.x1=[1", "mixture.x1 must be a number"),  # unparsable TOML -> string
    ("mixture.alpha={a=1}", "mixture.alpha must be a number or a list"),
])
def test_bad_overrides(root, tmp_path, capsys, override, needle):
    refused(run_set(root, tmp_path, T, override), capsys, needle)


@pytest.mark.parametrize("overrides,needle", [
    (["scene.particles_per_area=-1"], "scene.particles_per_area must be > 0"),
    (["scene.particles_per_area=0", "scene.driving='stochastic'"], "needs scene.driving = 'free'"),
    (["scene.cooling_number=0"], "scene.cooling_number must be > 0"),
    (["scene.cooling_numbr=4"], "did you mean 'cooling_number'"),
    (["mixture.x1=0.0"], "mixture.x1 (the column mean) must lie in (0, 1)"),
    (["mixture.x1=1"], "mixture.x1 (the column mean) must lie in (0, 1)"),
])
def test_bad_column_sizing(root, tmp_path, capsys, overrides, needle):
    refused(run_set(root, tmp_path, "column_free.toml", overrides), capsys, needle)


def test_overrides_on_growth_and_convergence(root, tmp_path, capsys):
    for cmd in ("growth", "convergence"):
        refused([cmd, root / "cases" / H1, "--out", tmp_path / "o", "--set", "scene.n_cels=64"], capsys,
                "did you mean 'n_cells'")
        refused([cmd, root / "cases" / H1, "--out", tmp_path / "o", "--set", "bad"], capsys, "--set")


# ---- a grid too coarse for the requested mode --------------------------------------------------
@pytest.mark.parametrize("case,overrides", [
    (H1, ["scene.n_cells=16", "initial.n=8"]),
    (H1, ["scene.n_cells=16", "initial.n=9"]),
    (HL, ["scene.n_cells=256", "initial.n=200"]),
    (H2, ["scene.n_cells=32", "initial.mode='transverse'", "initial.n=16"]),
])
def test_grid_too_coarse_for_mode(root, tmp_path, capsys, case, overrides):
    refused(run_set(root, tmp_path, case, overrides), capsys, ["initial.n", "too large for scene.n_cells", "pi"])


def test_grid_too_coarse_for_the_unstable_band(root, tmp_path, capsys):
    """Mode resolved, but the grid Nyquist mode lies in the unstable band: refused before stepping."""
    refused(run_set(root, tmp_path, H1, ["scene.n_cells=32", "initial.n=8"]), capsys,
            ["grid-scale mode grows", "Nyquist", "too coarse"])


# ---- CLI flags of every subcommand -------------------------------------------------------------
@pytest.mark.parametrize("args,needle", [
    ([], "give a command"),
    (["nonsense"], "invalid choice"),
    (["--bogus"], "--bogus"),
    (["transport", "--bogus"], "--bogus"),
    (["transport", "--dim", "x"], "--dim"),
    (["transport", "--dim", "4"], "--dim"),
    (["transport", "--x1", "nan"], "--x1"),
    (["transport", "--mass-ratio", "inf"], "--mass-ratio"),
    (["transport", "--size-ratio", "0"], "--size-ratio"),
    (["transport", "--alpha", "0.9", "--alpha11", "0.9"], "--alpha"),
    (["transport", "--alpha12", "0.9"], "--alpha11"),
    (["transport", "--driving", "shaken"], "--driving"),
    (["transport", "--approximation", "grad"], "--approximation"),
    (["dispersion", "--k", "a"], "--k"),
    (["dispersion", "--k", "0:inf:3"], "--k"),
    (["dispersion", "--k", "0:1:0"], "--k"),
    (["dispersion", "--driving", "stochastic"], "--driving"),
    (["dispersion", "--x1", "1.5"], "--x1"),
    (["dispersion", "--plot", "/proc/none/x.png", "--k", "0:1:3"], "--plot"),
    (["dispersion", "--bogus"], "--bogus"),
    (["run"], "give a case file"),
    (["run", "--bogus"], "--bogus"),
    (["run", "--resume", "/nonexistent/dir"], "cannot resume"),
    (["run", "x.toml", "--resume", "d"], "--resume"),
    (["growth"], "case"),
    (["growth", "{H1}", "--k-indices", "a"], "--k-indices"),
    (["growth", "{H1}", "--k-indices", "0"], "k"),
    (["growth", "{H1}", "--branch", "7"], "--branch"),
    (["growth", "{T}"], "hcs_1d"),
    (["growth", "{H1}", "--bogus"], "--bogus"),
    (["convergence"], "case"),
    (["convergence", "{H1}", "--grids", "x"], "--grids"),
    (["convergence", "{H1}", "--grids", "4"], "--grids"),
    (["convergence", "{H1}", "--tolerances", "a"], "--tolerances"),
    (["convergence", "{H1}", "--tolerances", "-1"], "--tolerances"),
    (["convergence", "{T}"], "convergence"),
    (["convergence", "{H1}", "--bogus"], "--bogus"),
    (["stress", "--bogus"], "--bogus"),
    (["stress", "--only", "no_such_case"], "--only"),
    (["stress", "--cases", "/nonexistent"], "--cases"),
    (["stress", "--quick", "yes"], "unrecognized arguments"),
])
def test_bad_flags_every_subcommand(root, tmp_path, capsys, args, needle):
    args = [a.format(H1=root / "cases" / H1, T=root / "cases" / T) for a in args]
    if args and args[0] in ("growth", "convergence", "stress") and "--out" not in args:
        args += ["--out", str(tmp_path / "o")]
    if args[:1] == ["stress"] and "--cases" not in args:
        args += ["--cases", str(root / "cases" / "stress")]
    refused(args, capsys, needle)


# ---- the output directory is never silently overwritten ----------------------------------------
@pytest.mark.parametrize("cmd", ["run", "growth", "convergence", "stress"])
def test_output_directory_not_overwritten(root, tmp_path, capsys, cmd):
    full = tmp_path / "full"
    full.mkdir()
    (full / "earlier.txt").write_text("an earlier run")
    args = {"run": ["run", root / "cases" / T], "growth": ["growth", root / "cases" / H1],
            "convergence": ["convergence", root / "cases" / H1],
            "stress": ["stress", "--cases", root / "cases" / "stress", "--only", "kinetic_size_ratio"]}[cmd]
    refused([*args, "--out", full], capsys, ["full", "--overwrite"])
    assert sorted(p.name for p in full.iterdir()) == ["earlier.txt"]
    a_file = tmp_path / "file.txt"
    a_file.write_text("x")
    refused([*args, "--out", a_file], capsys, ["--out", "not a directory"])


def test_stress_writes_and_refuses_second_time(root, tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["stress", "--cases", str(root / "cases" / "stress"), "--only", "kinetic_pure_species",
                 "--out", str(out)]) == 0
    assert (out / "stress.md").is_file() and (out / "stress.json").is_file()
    capsys.readouterr()
    refused(["stress", "--cases", root / "cases" / "stress", "--only", "kinetic_pure_species", "--out", out],
            capsys, "--overwrite")
    assert main(["stress", "--cases", str(root / "cases" / "stress"), "--only", "kinetic_pure_species",
                 "--out", str(out), "--overwrite"]) == 0


def test_no_traceback_from_the_console_script(root, tmp_path):
    """The installed entry point (a separate process) prints one line, exit 2."""
    for args in (["run", str(root / "cases" / T), "--out", str(tmp_path / "o"), "--set", "mixture=3"],
                 ["run", str(tmp_path / "nope.toml")], ["stress", "--only", "zzz"]):
        res = subprocess.run([sys.executable, "-m", "granhydro.cli", *args], capture_output=True, text=True,
                             cwd=root)
        assert res.returncode == 2 and "Traceback" not in res.stderr and res.stderr.count("\n") == 1, res.stderr
