"""Numbers come from files: check every marked number in the case comments and the Markdown pages
against the file it names, and flag the unmarked run times and accuracies in the case comments.

Marker convention (the same ``FILE:path;format`` spec as the docs' ``{bench}`` role,
``docs/_ext/granhydro_docs.py``: ``FILE`` under ``benchmarks/``, a dotted path with ``[key]`` for a key
that holds dots and ``*`` for a range over a list or dict, an optional format after ``;``):

* TOML comments (``cases/*.toml``): the number, then ``[bench: FILE:path;format]``, e.g.
  ``# Expected result: relative_error 4.7e-5 [bench: cases.json:cases.hcs_1d_longitudinal.result.growth.0.relative_error;sci]``
  A bound that a test asserts instead of a measured value: ``< 1e-10 [test: tests/hydro/test_column.py::test_name]``
  (the test function must exist and hold that number as a literal).
* Markdown (``README.md``, ``docs/**/*.md``): the number, then ``<!-- bench: FILE:path;format -->``
  (invisible on GitHub and in the built docs), e.g. ``2.3 s<!-- bench: quickstart_ci.json:quickstart.wall_s;s -->``.
  In pages built by Sphinx the ``{bench}`` role is better still: the build inserts the number.

The check: the text right before a marker must end with the value formatted as the spec says (the
stated rounding: ``.2g``, ``.1f``, ``sci`` = 2 significant digits as ``4.7e-5``, ``s`` = seconds to 2
digits, ``%``; none = 4 significant digits), ``-``, ``–`` and the minus sign ``−`` counting as the same dash.
Unmarked in a case comment: a number with a time unit (``12 s``, ``2 min``, ``ms``), a number in
e-notation (``1e-16``: an accuracy), a percentage or a number of SEs, with no marker after it on
the same line.  A line may opt out with ``[not measured]`` after the number (a parameter or a
definition, not a result).

    python scripts/check_numbers.py            # report; exit 1 on any mismatch or unmarked number
    python scripts/check_numbers.py --fix      # rewrite the marked numbers to what the files say
    python scripts/check_numbers.py --list     # every marked number with its value
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))

from granhydro_docs import bench_lookup, format_value  # noqa: E402  (the docs' own reader)

TOML_MARK = re.compile(r"\[(bench|test):\s*((?:[^\[\]]|\[[^\]]*\])+?)\s*\]")  # a [key] may sit inside
MD_MARK = re.compile(r"<!--\s*bench:\s*(.+?)\s*-->")
NUMBER = r"[-+\u2212]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
# a value (or a range a-b) with an optional unit, at the end of the text before a marker
VALUE_AT_END = re.compile(rf"({NUMBER}(?:\s*[-–]\s*{NUMBER})?(?:\s*(?:s|min|ms|%|SE|h))?)\s*$")
CANDIDATE = re.compile(rf"(?<![\w.^/*])~?\s*({NUMBER})(\s*(?:s|min|ms|%|SE)(?!\w))?")
OPT_OUT = "[not measured]"


@dataclasses.dataclass
class Finding:
    path: pathlib.Path
    line: int
    kind: str  # "mismatch", "unreadable", "unmarked", "ok"
    text: str
    written: str = ""
    want: str = ""
    spec: str = ""


def _norm(s: str) -> str:
    return re.sub(r"\s+", " ", s.replace("–", "-").replace("\u2212", "-")).strip()


def expected(spec: str) -> str:
    """The value a ``FILE:path;format`` spec says, formatted (raises on a missing file or key)."""
    spec, _, fmt = spec.replace(";", "|", 1).partition("|")
    return format_value(bench_lookup(spec.strip()), fmt.strip())


def _test_holds(spec: str, number: str) -> str | None:
    """None if test ``path::name`` exists and holds ``number`` as a literal, else why not."""
    path, _, name = spec.partition("::")
    f = ROOT / path
    if not f.is_file():
        return f"no file {path}"
    tree = ast.parse(f.read_text(encoding="utf-8"))
    fn = next((n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) and n.name == name),
              None)
    if fn is None:
        return f"no test {name} in {path}"
    try:
        want = float(re.sub(r"[^0-9eE.+-]", "", number))
    except ValueError:
        return f"cannot read the number {number!r}"
    consts = [c.value for c in ast.walk(fn) if isinstance(c, ast.Constant) and isinstance(c.value, (int, float))]
    return None if any(abs(c - want) <= 1e-12 * max(abs(want), 1e-300) for c in consts) else \
        f"{name} holds no literal {want:g}"


def _check_marker(path, lineno, before: str, kind: str, spec: str, out: list) -> tuple[str, str] | None:
    m = VALUE_AT_END.search(before)
    written = m.group(1) if m else ""
    if kind == "test":
        why = _test_holds(spec, written) if written else "no number before the marker"
        out.append(Finding(path, lineno, "ok" if why is None else "mismatch", before.strip()[-60:], written,
                           why or written, spec))
        return None
    try:
        want = expected(spec)
    except Exception as exc:  # noqa: BLE001 - any failure to read is reported as such
        out.append(Finding(path, lineno, "unreadable", before.strip()[-60:], written, repr(exc), spec))
        return None
    ok = bool(written) and _agrees(written, want)
    out.append(Finding(path, lineno, "ok" if ok else "mismatch", before.strip()[-60:], written, want, spec))
    if ok or not written:
        return None
    unit = _unit(written)
    return written, want if _unit(want) or not unit else f"{want} {unit}"


def _unit(value: str) -> str:
    m = re.search(r"(?:\d|\.)\s*(s|min|ms|%|SE|h)$", value.strip())
    return m.group(1) if m else ""


def _agrees(written: str, want: str) -> bool:
    """The written value is the file's (formatted) value; a unit written after a unit-less value is allowed."""
    w, v = _norm(written), _norm(want)
    if w == v:
        return True
    unit = _unit(w)
    return bool(unit) and not _unit(v) and _norm(w[: w.rfind(unit)]) == v


def check_toml(path: pathlib.Path, fix: bool = False) -> list[Finding]:
    out: list[Finding] = []
    lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    for i, line in enumerate(lines):
        hash_at = line.find("#")
        if hash_at < 0:
            continue
        comment = line[hash_at:]
        new, pos, spans = comment, 0, []
        for m in TOML_MARK.finditer(comment):
            before = comment[pos:m.start()]
            spans.append((pos, m.end()))
            repl = _check_marker(path, i + 1, before, m.group(1), m.group(2), out)
            if repl and fix:
                j = before.rstrip().rfind(repl[0])
                before_new = before[:j] + repl[1] + before[j + len(repl[0]):]
                new = new.replace(before + m.group(0), before_new + m.group(0), 1)
            pos = m.end()
        # unmarked numbers: outside any "number [marker]" pair and not opted out
        masked = comment
        for m in TOML_MARK.finditer(comment):
            b = comment[:m.start()]
            v = VALUE_AT_END.search(b)
            start = v.start(1) if v else m.start()
            masked = masked[:start] + " " * (m.end() - start) + masked[m.end():]
        for m in CANDIDATE.finditer(masked):
            if not (m.group(2) or "e" in m.group(1).lower()):
                continue
            after = masked[m.end():m.end() + len(OPT_OUT) + 2]
            if OPT_OUT in after:
                continue
            out.append(Finding(path, i + 1, "unmarked", comment.strip()[:100], m.group(0).strip()))
        if fix and new != comment:
            lines[i] = line[:hash_at] + new
    if fix:
        path.write_text("".join(lines), encoding="utf-8")
    return out


def check_markdown(path: pathlib.Path, fix: bool = False) -> list[Finding]:
    out: list[Finding] = []
    lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    for i, line in enumerate(lines):
        pos = 0
        new = line
        for m in MD_MARK.finditer(line):
            before = line[pos:m.start()]
            repl = _check_marker(path, i + 1, before, "bench", m.group(1), out)
            if repl and fix:
                j = before.rstrip().rfind(repl[0])
                new = new.replace(before + m.group(0), before[:j] + repl[1] + before[j + len(repl[0]):] + m.group(0), 1)
            pos = m.end()
        if fix and new != line:
            lines[i] = new
    if fix:
        path.write_text("".join(lines), encoding="utf-8")
    return out


def check_all(root: pathlib.Path = ROOT, fix: bool = False) -> list[Finding]:
    found = []
    for f in sorted((root / "cases").glob("*.toml")):
        found += check_toml(f, fix)
    for f in [root / "README.md", *sorted((root / "docs").rglob("*.md"))]:
        if f.is_file():
            found += check_markdown(f, fix)
    return found


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--fix", action="store_true", help="rewrite marked numbers to the values in their files")
    p.add_argument("--list", action="store_true", help="print every marked number with its value")
    a = p.parse_args(argv)
    found = check_all(fix=a.fix)
    bad = [f for f in found if f.kind != "ok"]
    for f in found if a.list else bad:
        rel = f.path.relative_to(ROOT)
        if f.kind == "unmarked":
            print(f"{rel}:{f.line}: unmarked number {f.written!r} (mark it [bench: FILE:path;fmt], or "
                  f"{OPT_OUT} if it is not a result): {f.text}")
        else:
            print(f"{rel}:{f.line}: {f.kind}: written {f.written!r}, {f.spec} says {f.want!r}")
    marked = sum(f.kind != "unmarked" for f in found)
    print(f"{marked} marked numbers, {sum(f.kind == 'ok' for f in found)} agree with their files; "
          f"{len(bad)} problems{' (fixed where a number was written)' if a.fix else ''}")
    return 1 if bad and not a.fix else 0


if __name__ == "__main__":
    sys.exit(main())
