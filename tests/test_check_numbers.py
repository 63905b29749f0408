"""Numbers come from files (issue 15): scripts/check_numbers.py finds every marked number in the case
comments and Markdown pages, checks it against its file with the stated rounding, flags unmarked run
times and accuracies in case comments, and can rewrite stale numbers."""

import importlib.util
import json
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("check_numbers", ROOT / "scripts" / "check_numbers.py")
check_numbers = importlib.util.module_from_spec(spec)
sys.modules["check_numbers"] = check_numbers  # dataclasses look their module up
spec.loader.exec_module(check_numbers)


def test_the_bundled_cases_and_pages_agree_with_their_files():
    found = check_numbers.check_all()
    bad = [f"{f.path.name}:{f.line}: {f.kind} {f.written!r} vs {f.want!r} ({f.spec})" for f in found if f.kind != "ok"]
    assert not bad, "\n".join(bad)
    per_case = {f.path.name for f in found if f.kind == "ok" and f.path.suffix == ".toml"}
    assert per_case == {p.name for p in (ROOT / "cases").glob("*.toml")}  # every bundled case quotes sourced numbers


@pytest.fixture
def tree(tmp_path, monkeypatch):
    """A small repository: benchmarks/x.json and an empty cases/ folder; the docs' reader points at it."""
    (tmp_path / "benchmarks").mkdir()
    (tmp_path / "cases").mkdir()
    (tmp_path / "benchmarks" / "x.json").write_text(json.dumps(
        {"run": {"wall_s": 12.34, "err": 4.66e-5, "cases": {"a.toml": {"cpu_s": 5.44}}, "se": [0.1, 0.3]}}))
    import granhydro_docs  # on sys.path through check_numbers (docs/_ext)

    monkeypatch.setattr(granhydro_docs, "BENCH", tmp_path / "benchmarks")
    return tmp_path


def test_marked_numbers_are_checked_with_their_rounding_and_fixed(tree):
    case = tree / "cases" / "c.toml"
    case.write_text("# run time 12 s [bench: x.json:run.wall_s;s], error 4.7e-5 [bench: x.json:run.err;sci],\n"
                    "# cpu 9.9 s [bench: x.json:run.cases[a.toml].cpu_s;s]; spread 0.1-0.3 [bench: x.json:run.se.*;.1f]\n"
                    "# stale: 3 s, 1e-16 and 2 % unmarked; 5 % [not measured] is a parameter\n"
                    "[mixture]\ndim = 3  # 10 s here is flagged too\n")
    found = check_numbers.check_toml(case)
    kinds = [(f.kind, f.written) for f in found]
    assert ("ok", "12 s") in kinds and ("ok", "4.7e-5") in kinds and ("ok", "0.1-0.3") in kinds
    assert ("mismatch", "9.9 s") in kinds  # the file says 5.4 s (seconds to 2 digits)
    unmarked = {f.written for f in found if f.kind == "unmarked"}
    assert unmarked == {"3 s", "1e-16", "2 %", "10 s"}
    check_numbers.check_toml(case, fix=True)
    text = case.read_text()
    assert "cpu 5.4 s [bench: x.json:run.cases[a.toml].cpu_s;s]" in text and "dim = 3" in text
    assert [f.kind for f in check_numbers.check_toml(case) if f.kind not in ("unmarked",)] == ["ok"] * 4


def test_markdown_markers_and_missing_keys(tree):
    page = tree / "README.md"
    page.write_text("Quick start in 12 s<!-- bench: x.json:run.wall_s;s -->, error 5e-5<!-- bench: x.json:run.err;sci -->, "
                    "gone 1 s<!-- bench: x.json:run.nothing;s -->\n")
    found = check_numbers.check_markdown(page)
    assert [f.kind for f in found] == ["ok", "mismatch", "unreadable"]
    assert found[1].want == "4.7e-5"


def test_a_test_marker_needs_the_test_and_its_literal(tree):
    t = tree / "tests"
    t.mkdir()
    (t / "test_a.py").write_text("def test_bound():\n    assert 1e-10 > 0\n")
    case = tree / "cases" / "c.toml"
    case.write_text("# residual < 1e-10 [test: tests/test_a.py::test_bound], below 1e-12 [test: tests/test_a.py::test_bound]\n")
    old = check_numbers.ROOT
    check_numbers.ROOT = tree
    try:
        found = check_numbers.check_toml(case)
    finally:
        check_numbers.ROOT = old
    assert [f.kind for f in found] == ["ok", "mismatch"]
