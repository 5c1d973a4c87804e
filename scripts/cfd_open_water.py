#!/usr/bin/env python3
"""The open water of a coupled run folder (`packice serve`'s cfd_U<speed>.csv, one row a CFD
step): over a window of CFD time, the hull's resistance from the CFD (mean with its 95 %
interval by block averaging, as the run's summary computes it: src/stats.rs, src/run/coupled/
report.rs), its range, its pressure and viscous parts, what a CFD step cost (the seconds
packice waited for the solver), and how well the floes' sample points found water (the share
of nodes not in water at a step, and the deepest any was lowered). The numbers of the mesh
levels' table in docs/coupled.md.

    scripts/cfd_open_water.py OUT_FOLDER [--from T0] [--to T1] [--json]

Default window: the run's last second of CFD time.
"""

import argparse
import csv
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from compare import InputError  # noqa: E402
from force_stats import block_average  # noqa: E402

NEEDED = ("t_s", "fx_pressure_n", "fx_viscous_n", "wait_s", "nodes_asked", "nodes_not_water",
          "max_extra_depth_m")


def read_rows(path):
    try:
        with path.open(newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise InputError(f"reading `{path}`: {e.strerror}") from None
    if not rows:
        raise InputError(f"`{path}` has no CFD step")
    missing = [k for k in NEEDED if k not in rows[0]]
    if missing:
        raise InputError(f"`{path}` has no column {', '.join(missing)}: not a packice cfd_U*.csv")
    return rows


def open_water(path, t_from=None, t_to=None):
    """The window's figures of one cfd_U<speed>.csv."""
    rows = read_rows(path)
    times = [float(r["t_s"]) for r in rows]
    t_to = times[-1] if t_to is None else t_to
    t_from = t_to - 1.0 if t_from is None else t_from
    kept = [r for r, t in zip(rows, times) if t_from - 1e-9 <= t <= t_to + 1e-9]
    if len(kept) < 4:
        raise InputError(f"`{path}`: {len(kept)} CFD steps in {t_from}-{t_to} s, fewer than 4")
    pressure = [-float(r["fx_pressure_n"]) for r in kept]
    viscous = [-float(r["fx_viscous_n"]) for r in kept]
    total = [p + v for p, v in zip(pressure, viscous)]
    mean, ci95 = block_average(total)
    not_water = [float(r["nodes_not_water"]) / max(float(r["nodes_asked"]), 1.0) for r in kept]
    return {
        "file": path.name,
        "window_s": [float(kept[0]["t_s"]), float(kept[-1]["t_s"])],
        "cfd_steps": len(kept),
        "resistance_n": mean,
        "ci95_n": ci95,
        "range_n": [min(total), max(total)],
        "pressure_n": sum(pressure) / len(pressure),
        "viscous_n": sum(viscous) / len(viscous),
        "s_per_cfd_step": sum(float(r["wait_s"]) for r in kept) / len(kept),
        "not_in_water_pct": [100.0 * min(not_water), 100.0 * max(not_water)],
        "deepest_lowering_m": max(float(r["max_extra_depth_m"]) for r in kept),
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("folder", type=pathlib.Path, help="a coupled run's output folder")
    p.add_argument("--from", dest="t_from", type=float, help="window start, s of CFD time")
    p.add_argument("--to", dest="t_to", type=float, help="window end, s (default: the last step)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    a = p.parse_args(argv)
    try:
        files = sorted(a.folder.glob("cfd_U*.csv"))
        if not files:
            raise InputError(f"`{a.folder}` holds no cfd_U*.csv: not a coupled run's folder")
        results = [open_water(f, a.t_from, a.t_to) for f in files]
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    if a.json:
        print(json.dumps(results, indent=1))
        return 0
    print("file               window (s)   steps  R (N, 95 %)      range (N)     pressure / "
          "viscous (N)  s a step  not in water (%)  deepest (m)")
    for r in results:
        print(f"{r['file']:<17} {r['window_s'][0]:5.2f}-{r['window_s'][1]:5.2f} {r['cfd_steps']:6d}"
              f"  {r['resistance_n']:6.2f} ± {r['ci95_n']:5.2f}  {r['range_n'][0]:5.1f}-"
              f"{r['range_n'][1]:5.1f}  {r['pressure_n']:8.2f} / {r['viscous_n']:6.2f}"
              f"  {r['s_per_cfd_step']:8.2f}  {r['not_in_water_pct'][0]:5.1f}-"
              f"{r['not_in_water_pct'][1]:5.1f}  {r['deepest_lowering_m']:10.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
