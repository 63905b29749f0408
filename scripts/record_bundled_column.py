"""Record the bundled DSMC column as it ships: ``granhydro run cases/column_dsmc.toml`` into a benchmarks folder.

Runs the command (numba cache warm: run it once before), times it, and writes ``run_info.json`` beside the
run's own files: the wall and CPU time of the command, the DSMC's share, the sampled diffusion times, and the
four numbers against (a) the previous record (``--previous``) and (b) the dt -> 0 limit of the lie-split runs
of ``benchmarks/dsmc_column_dt.json`` (the time-step study), each as a difference in combined SE.

    PYTHONPATH=src python scripts/record_bundled_column.py --out benchmarks/dsmc_column_bundled_s11 \\
        --previous benchmarks/dsmc_column_bundled_s10 --what "..."
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import resource
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
KEYS = ("x1_bottom10", "x1_top10", "dz_cm", "T_mid")


def _against(this: dict, other: dict, other_se: dict) -> dict:
    out = {}
    for k in KEYS:
        comb = math.hypot(this[k + "_se"], other_se[k])
        out[k] = {"this": this[k], "se": this[k + "_se"], "other": other[k], "other_se": other_se[k],
                  "relative": (this[k] - other[k]) / abs(other[k]), "difference_in_combined_se": (this[k] - other[k]) / comb}
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--previous", default="")
    ap.add_argument("--what", default="cases/column_dsmc.toml run as bundled")
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    if out.exists():
        sys.exit(f"{out} exists: a record is never overwritten")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    cmd = [sys.executable, "-m", "granhydro.cli", "run", str(ROOT / "cases" / "column_dsmc.toml"), "--out", str(out)]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    res = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if res.returncode != 0:
        sys.exit(res.stderr)
    (out / "command.log").write_text(res.stdout + res.stderr)
    s = json.loads((out / "summary.json").read_text())
    d = s["dsmc"]
    info = {"what": a.what, "load_average_after": list(os.getloadavg()), "command_wall_s": wall,
            "command_user_cpu_s": r1.ru_utime - r0.ru_utime, "dsmc_wall_time_s": d["wall_time_s"],
            "collisions": d["collisions"], "collisions_per_second": d["collisions_per_second"],
            "sampling_per_replica": d["numerics"]["sampling_per_replica"],
            "diffusion_times_sampled": d["numerics"]["sampling_per_replica"] / d["numerics"]["diffusion_time_estimate"],
            "target_se_reached": d["numerics"].get("targets_reached"), "split": d["numerics"].get("split"),
            "dt": d["numerics"]["dt"]}
    if a.previous:
        p = json.loads((pathlib.Path(a.previous) / "summary.json").read_text())["dsmc"]
        info["against_previous"] = {"record": a.previous, **_against(d, p, {k: p[k + "_se"] for k in KEYS})}
    dtj = ROOT / "benchmarks" / "dsmc_column_dt.json"
    if dtj.exists():
        f = json.loads(dtj.read_text())["lie_fit"]
        info["against_lie_dt0_limit"] = _against(d, {k: f[k]["q0"] for k in KEYS}, {k: f[k]["q0_se"] for k in KEYS})
    (out / "run_info.json").write_text(json.dumps(info, indent=1))
    print(json.dumps({k: info[k] for k in ("command_wall_s", "dsmc_wall_time_s", "diffusion_times_sampled")}))


if __name__ == "__main__":
    main()
