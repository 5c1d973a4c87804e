#!/usr/bin/env python3
"""The ship-ice longitudinal force of a `packice run` folder, per speed, over the averaging
window of its summary.json: mean with its 95 % interval, standard deviation, 99th percentile
and maximum of the ice resistance (minus ice_fx_n, the means over each 1 ms coupling
interval), the numbers behind the paper's Fig. 6 remark that the extremes grow with speed.
The mean and its interval are the run's own rule (src/stats.rs): block averaging over 10
blocks, so over the window they are the summary's; over a stretch of bow positions (--bow) it sets runs with
different windows side by side on the same floes.

    scripts/force_stats.py run-quick [--json]
    scripts/force_stats.py run-paper-c60 --bow 23 28   # one stretch of field for every speed
"""

import argparse
import csv
import json
import math
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from compare import mean_interval  # noqa: E402

# Blocks of the interval, as the run's (src/stats.rs BLOCKS).
BLOCKS = 10


def percentile(sorted_values, q):
    """Linear interpolation between order statistics (numpy's default)."""
    if not sorted_values:
        return math.nan
    pos = q * (len(sorted_values) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(sorted_values) - 1)
    return sorted_values[lo] + (pos - lo) * (sorted_values[hi] - sorted_values[lo])


def block_average(samples):
    """Mean and 95 % half-width of a correlated series, as the run computes its own
    (src/stats.rs block_average): up to BLOCKS consecutive blocks of equal length, at least
    2 samples each, the first samples that do not fill a block left out, and Student's t
    over the block means; None for fewer than 4 samples."""
    if len(samples) < 4:
        return None
    n = min(BLOCKS, len(samples) // 2)
    size = len(samples) // n
    used = samples[len(samples) - n * size:]
    means = [sum(used[k * size:(k + 1) * size]) / size for k in range(n)]
    return mean_interval(means)


def speed_stats(run_dir, speed, bow=None):
    """Over the speed's window, or over the rows with the bow in [bow[0], bow[1]) m."""
    t0, t1 = speed["window_s"]
    path = run_dir / f"timeseries_U{speed['speed_mps']:.3f}.csv"
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    if bow is None:
        kept = [r for r in rows if t0 <= float(r["t_s"]) <= t1]
    else:
        kept = [r for r in rows if bow[0] <= float(r["bow_x_m"]) < bow[1]]
    force = [-float(r["ice_fx_n"]) for r in kept]
    if len(force) >= 2:
        t0, t1 = float(kept[0]["t_s"]), float(kept[-1]["t_s"])
    if len(force) < 2:
        return None
    n = len(force)
    mean = sum(force) / n
    sd = math.sqrt(sum((x - mean) ** 2 for x in force) / (n - 1))
    ordered = sorted(force)
    blocks = block_average(force)
    return {
        "speed_mps": speed["speed_mps"],
        "window_s": [t0, t1],
        "samples": n,
        # The mean of the blocks (the samples they use), as the run's own mean.
        "mean_n": blocks[0] if blocks else mean,
        "ci95_n": blocks[1] if blocks else None,
        "sd_n": sd,
        "p99_n": percentile(ordered, 0.99),
        "min_n": ordered[0],
        "max_n": ordered[-1],
        "finished": speed["finished"],
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir", type=pathlib.Path, help="a packice run folder")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.add_argument("--bow", nargs=2, type=float, metavar=("FROM_M", "TO_M"),
                        help="over the bow positions FROM_M <= x < TO_M instead of the window")
    args = parser.parse_args()
    try:
        summary = json.loads((args.run_dir / "summary.json").read_text())
    except (OSError, ValueError) as e:
        sys.exit(f"error: reading {args.run_dir / 'summary.json'}: {e}")
    rows = [speed_stats(args.run_dir, s, args.bow) for s in summary["speeds"]]
    rows = [r for r in rows if r is not None]
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    over = (f"the bow at {args.bow[0]:g}-{args.bow[1]:g} m" if args.bow
            else "each speed's window")
    print(f"{summary['scene']}: ship-ice longitudinal force over {over}")
    print(f"{'U (m/s)':>7}  {'window (s)':>13}  {'mean (N, 95 %)':>15}  {'sd (N)':>7}  "
          f"{'p99 (N)':>7}  {'max (N)':>7}")
    for r in rows:
        w = f"{r['window_s'][0]:.2f}-{r['window_s'][1]:.2f}"
        ci = "" if r["ci95_n"] is None else f" ± {r['ci95_n']:.2f}"
        mean = f"{r['mean_n']:.2f}{ci}"
        print(f"{r['speed_mps']:>7.3f}  {w:>13}  {mean:>15}  {r['sd_n']:>7.2f}  "
              f"{r['p99_n']:>7.2f}  {r['max_n']:>7.2f}"
              + ("" if r["finished"] else "  (interrupted)"))


if __name__ == "__main__":
    main()
