"""Result files shared by the analysis commands: STEM.json (the whole result), STEM.csv (its rows)."""

from __future__ import annotations

import csv
import json
import pathlib


def write_json_and_csv(out_dir, stem: str, document: dict, rows: list[dict], columns) -> dict[str, pathlib.Path]:
    """Write ``document`` to out_dir/STEM.json and ``rows`` (keys beyond ``columns`` dropped) to
    out_dir/STEM.csv; returns {"json", "csv", "png"} paths (the figure is the caller's)."""
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {ext: out / f"{stem}.{ext}" for ext in ("json", "csv", "png")}
    paths["json"].write_text(json.dumps(document, indent=2))
    with paths["csv"].open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    return paths
