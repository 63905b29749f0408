"""The case-key reference states the DSMC column's defaults as the code has them (docs/reference/case_keys.toml).

The reference had kept "Default 30" particles per cell, "15 x" the diffusion time and 4 blocks after the code
had moved to 240, 5 x and 8 (found in session 10); this test fails on such a stale default."""

from __future__ import annotations

import pathlib
import re
import tomllib

from granhydro.dsmc import column as C

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _entries() -> dict:
    return tomllib.loads((ROOT / "docs" / "reference" / "case_keys.toml").read_text())["dsmc"]["column"]


def _assert_states(key: str, stated: str, code) -> None:
    """``stated`` (the text after "Default" or the table cell) names the code default ``code`` of ``key``."""
    token = stated.split()[0].strip('"`.,;')
    if isinstance(code, bool):
        assert token == str(code).lower(), (key, token, code)
    elif isinstance(code, (int, float)):
        assert float(token) == float(code), (key, token, code)
    else:
        assert token == code, (key, token, code)


def test_every_column_dsmc_key_states_the_code_default():
    entries = _entries()
    assert set(entries) == set(C.DEFAULTS)
    for key, text in entries.items():
        m = re.search(r"Default:?\s+(.*)$", text)
        assert m, f"{key}: no 'Default' in the reference"
        stated = m.group(1)
        code = C.DEFAULTS[key]
        if stated.startswith(("automatic", "``particles_per_cell``")):
            assert not code, f"{key}: the reference says automatic, the code default is {code!r}"
            continue
        _assert_states(key, stated, code)


def test_automatic_rules_in_the_reference_match_the_code():
    e = _entries()
    assert f"{C.PARTICLES_PER_CELL:g} per cell" in e["particles_per_cell"]
    assert f"at most {C.AUTO_MAX_PARTICLES:g} particles" in e["particles_per_cell"]
    assert f"at least {C.AUTO_MIN_PARTICLES_PER_CELL:g} per cell" in e["particles_per_cell"]
    assert f"at most {C.DT_CROSSING:g} dz/v_th" in e["dt"]
    assert f"{C.AUTO_MAX_SAMPLING:g} x the diffusion time" in e["max_sampling"]
    assert f"{C.AUTO_BLOCK:g} x the diffusion time" in e["block"]
    assert f"{C.AUTO_TRANSIENT:g} x the column's diffusion time" in e["transient"]


def test_the_column_guide_table_states_the_code_defaults():
    """docs/guide/dsmc-column.md, Case keys: | `key` | default | meaning | for every [dsmc] key it lists."""
    text = (ROOT / "docs" / "guide" / "dsmc-column.md").read_text()
    section = text[text.index("## Case keys"):text.index("## Outputs")]
    rows = re.findall(r"^\| `(\w+)` \| ([^|]+) \|", section, flags=re.M)
    assert len(rows) >= 15
    for key, stated in rows:
        assert key in C.DEFAULTS, key
        stated = stated.strip()
        code = C.DEFAULTS[key]
        if stated.startswith(("auto", "0 = ")) or "t_D" in stated:  # automatic (0 in the code), or its value
            assert not code, (key, stated, code)
            continue
        _assert_states(key, stated, code)
