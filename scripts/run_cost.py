#!/usr/bin/env python3
"""Where the wall time of a `packice run` folder went, per speed: the DEM steps and the step,
the wall time before the first floe woke (open water and the approach) and after it (in the
ice), the awake floes on average, the wall time per step and per awake floe-step, and the
stages' shares. A run's cost is steps x awake floes x cost per awake floe-step; this prints
the three factors, so that a target in minutes can be set against the one that must fall.

    scripts/run_cost.py run-quick [run-paper-c60 ...] [--json]

It reads the folder as scripts/compare.py does (its summary.json checked, each speed's
timeseries_U*.csv found the same way) and uses summary.json's steps, dt_s, wall_s,
floe_steps and stage_seconds and the time series' t_s, floes_awake and wall_s: the first
sample with a floe awake splits the wall time.
"""

import argparse
import csv
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from compare import InputError, Run  # noqa: E402

STAGES = ("broad_phase", "forces", "integrate", "checks", "sleep")


def split_at_first_wake(rows):
    """The simulated time and the wall time (s) at the last sample before a floe first woke,
    from the time series rows (dicts of t_s, floes_awake, wall_s); the whole series if none
    ever woke."""
    t_open, wall_open = 0.0, 0.0
    for r in rows:
        if int(r["floes_awake"]) > 0:
            return t_open, wall_open
        t_open, wall_open = float(r["t_s"]), float(r["wall_s"])
    return t_open, wall_open


def speed_cost(speed, rows):
    """The cost figures of one speed of summary.json, with its time-series rows."""
    steps = speed["steps"]
    wall = speed["wall_s"]
    awake_steps, coasting_steps = speed["floe_steps"]
    stages = speed["stage_seconds"]
    t_open, wall_open = split_at_first_wake(rows)
    t_end = float(rows[-1]["t_s"]) if rows else 0.0
    dt = speed["dt_s"]
    ice_steps = max(steps - round(t_open / dt), 0) if dt > 0 else 0
    out = {
        "speed_mps": speed["speed_mps"],
        "steps": steps,
        "dt_s": dt,
        "simulated_s": t_end,
        "wall_s": wall,
        "open_water_s": t_open,
        "open_water_wall_s": wall_open,
        "ice_wall_s": wall - wall_open,
        "ice_steps": ice_steps,
        "awake_mean": awake_steps / ice_steps if ice_steps else 0.0,
        "coasting_share": coasting_steps / awake_steps if awake_steps else 0.0,
        "ms_per_ice_step": 1e3 * (wall - wall_open) / ice_steps if ice_steps else 0.0,
        "us_per_awake_floe_step": 1e6 * (wall - wall_open) / awake_steps if awake_steps else 0.0,
        "stage_share": {k: stages.get(k, 0.0) / wall if wall > 0 else 0.0 for k in STAGES},
    }
    return out


def run_cost(folder):
    """The cost figures of every speed of a run folder."""
    run = Run(pathlib.Path(folder))
    out = []
    for speed in run.summary["speeds"]:
        series = run.timeseries_path(speed["speed_mps"])
        rows = list(csv.DictReader(series.open())) if series else []
        out.append(speed_cost(speed, rows))
    return {"folder": str(folder), "scene": run.summary["scene"],
            "threads": run.summary.get("threads"), "speeds": out}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", help="run folders (with summary.json)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args(argv)
    try:
        runs = [run_cost(f) for f in args.folders]
    except (InputError, OSError, KeyError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(runs, indent=1))
        return 0
    print(
        "run                U m/s     steps  dt s       wall s  open water s (wall s)  in ice wall s"
        "  awake  coasting  ms/step  us/awake floe-step  broad/forces/integrate/sleep %"
    )
    for run in runs:
        for s in run["speeds"]:
            share = s["stage_share"]
            print(
                f"{pathlib.Path(run['folder']).name:<18} {s['speed_mps']:5.3f} {s['steps']:9d}"
                f"  {s['dt_s']:.3e} {s['wall_s']:8.1f}  {s['open_water_s']:6.2f} ({s['open_water_wall_s']:7.1f})"
                f"         {s['ice_wall_s']:8.1f}  {s['awake_mean']:6.0f}  {100 * s['coasting_share']:5.0f} %"
                f"  {s['ms_per_ice_step']:7.3f}  {s['us_per_awake_floe_step']:18.3f}"
                f"  {100 * share['broad_phase']:.0f}/{100 * share['forces']:.0f}"
                f"/{100 * share['integrate']:.0f}/{100 * share['sleep']:.0f}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
