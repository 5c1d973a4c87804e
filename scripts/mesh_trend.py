#!/usr/bin/env python3
"""The ice resistance's trend over CFD mesh levels, from a `packice study --knob flow` whose
values are the levels' recordings: each level's mean over the fields, the paired change
from one level to the next finer with its 95 % t interval over the fields, and Richardson's
order of convergence and limit (for a refinement ratio that differs between the two steps,
the fixed-point form of Celik et al., J. Fluids Eng. 130 (2008) 078001), or why they cannot
be made: fewer than three levels with the same fields, a change within its interval (not
resolved by these fields), changes of opposite sign (oscillating, not in the asymptotic
range), or no positive order.

    scripts/mesh_trend.py STUDY_DIR [STUDY_DIR ...] --level VALUE=H --level VALUE=H --level VALUE=H [--json]

VALUE is a study value (`recorded:assets/flows/coarse-held`), H the level's cell size, m, at
the place its changes are claimed for (docs/coupled.md says which). The runs are the study
folders' `results/*.json`, whatever build made them: give only folders whose runs share
their physics.
"""

import argparse
import json
import math
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from compare import InputError, mean_interval  # noqa: E402


def read_runs(folders):
    """{value: {seed: ice resistance, N}} of the folders' saved runs."""
    runs = {}
    for folder in folders:
        files = sorted((folder / "results").glob("*.json"))
        if not files:
            raise InputError(f"`{folder}` has no results/*.json: not a packice study folder")
        for f in files:
            try:
                r = json.loads(f.read_text())
                value, seed = r["value"], r["seed"]
                mean = (r.get("ice_resistance_n") or {}).get("mean")
            except (OSError, ValueError, KeyError, TypeError) as e:
                raise InputError(f"`{f}` is not a study run ({e})") from None
            if mean is None:
                continue
            mine = runs.setdefault(value, {})
            if seed in mine and mine[seed] != mean:
                raise InputError(f"two different runs of {value}, seed {seed}: give one folder "
                                 "per physics")
            mine[seed] = mean
    return runs


def observed_order(d21, d32, r21, r32):
    """Richardson's order p from the changes d21 = f2 - f1 and d32 = f3 - f2 (1 finest) with
    the ratios r21 = h2 / h1 and r32 = h3 / h2: the fixed point of
    p = |ln|d32 / d21| + q(p)| / ln r21, q(p) = ln((r21^p - s) / (r32^p - s)),
    s = sign(d32 / d21) (Celik et al. 2008); None where it does not converge."""
    s = math.copysign(1.0, d32 / d21)
    p = abs(math.log(abs(d32 / d21))) / math.log(r21)
    for _ in range(200):
        a, b = r21 ** p - s, r32 ** p - s
        if a <= 0.0 or b <= 0.0:
            return None
        inner = math.log(abs(d32 / d21)) + math.log(a / b)
        # Celik's absolute value makes every order positive; a negative inner value is a
        # sequence whose changes grow on refinement: diverging, with no order.
        if inner <= 0.0:
            return None
        new = inner / math.log(r21)
        if abs(new - p) < 1e-12:
            return new
        p = new
    return None


def trend(runs, levels):
    """levels: [(value, h)], any order. The levels from coarsest to finest, the changes and
    the estimate (or the reason there is none)."""
    missing = [v for v, _ in levels if v not in runs]
    if missing:
        raise InputError(f"no runs of {', '.join(missing)} in the study folders")
    levels = sorted(levels, key=lambda vh: -vh[1])
    seeds = sorted(set.intersection(*(set(runs[v]) for v, _ in levels)))
    rows = []
    for v, h in levels:
        m, ci = mean_interval([runs[v][s] for s in seeds]) if seeds else (None, None)
        rows.append({"value": v, "h_m": h, "mean_n": m, "ci95_n": ci})
    changes = []
    for (a, _), (b, _) in zip(levels, levels[1:]):
        diffs = [runs[b][s] - runs[a][s] for s in seeds]
        m, ci = mean_interval(diffs) if diffs else (None, None)
        changes.append({"from": a, "to": b, "mean_n": m, "ci95_n": ci,
                        "resolved": ci is not None and abs(m) > ci})
    out = {"seeds": seeds, "levels": rows, "changes": changes, "richardson": None, "note": None}
    if len(levels) < 3 or len(seeds) < 2:
        out["note"] = (f"needs three levels on at least two common fields, has {len(levels)} "
                       f"on {len(seeds)}")
        return out
    # The three finest: 1 finest, 3 coarsest.
    (v3, h3), (v2, h2), (v1, h1) = levels[-3:]
    c32, c21 = changes[-2], changes[-1]
    d32, d21 = -c32["mean_n"], -c21["mean_n"]  # f3 - f2 and f2 - f1, as Celik writes them
    if not (c32["resolved"] and c21["resolved"]):
        out["note"] = (f"the changes between the levels ({c32['mean_n']:+.2f} N, "
                       f"{c21['mean_n']:+.2f} N) are not both outside their 95 % intervals "
                       f"({c32['ci95_n']:.2f} N, {c21['ci95_n']:.2f} N): the mesh's effect is "
                       "not resolved by these fields")
        return out
    if d21 * d32 < 0:
        out["note"] = (f"the changes between the levels ({c32['mean_n']:+.2f} N, "
                       f"{c21['mean_n']:+.2f} N) differ in sign: oscillating, not in the "
                       "asymptotic range")
        return out
    r21, r32 = h2 / h1, h3 / h2
    p = observed_order(d21, d32, r21, r32)
    if p is None or p <= 0.0:
        out["note"] = (f"the changes between the levels ({c32['mean_n']:+.2f} N, "
                       f"{c21['mean_n']:+.2f} N) do not shrink on refinement: no positive "
                       "order of convergence")
        return out
    f1 = rows[-1]["mean_n"]
    limit = f1 - d21 / (r21 ** p - 1.0)
    out["richardson"] = {"order": p, "ratios": [r21, r32], "limit_n": limit,
                         "finest_minus_limit_n": f1 - limit}
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("folders", nargs="+", type=pathlib.Path, help="study output folders")
    p.add_argument("--level", action="append", required=True, metavar="VALUE=H",
                   help="a study value and its cell size, m (three or more)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    a = p.parse_args(argv)
    try:
        levels = []
        for item in a.level:
            value, sep, h = item.rpartition("=")
            try:
                h = float(h)
            except ValueError:
                h = math.nan
            if not sep or not value or not h > 0.0:
                raise InputError(f"--level wants VALUE=H with H a cell size > 0 in m, not "
                                 f"{item!r}")
            levels.append((value, h))
        sizes = [h for _, h in levels]
        if len(set(sizes)) != len(sizes):
            raise InputError(f"--level: two levels have the same cell size ({sizes}): the "
                             "levels must differ in H")
        result = trend(read_runs(a.folders), levels)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    if a.json:
        print(json.dumps(result, indent=1))
        return 0
    def fmt(m, ci):
        if m is None:
            return "-"
        return f"{m:7.2f}" + ("" if ci is None else f" ± {ci:5.2f}")

    print(f"fields: {', '.join(map(str, result['seeds']))}")
    for r in result["levels"]:
        print(f"  h = {r['h_m']:.4f} m  {r['value']:<45} {fmt(r['mean_n'], r['ci95_n'])} N")
    for c in result["changes"]:
        print(f"  {c['from']} -> {c['to']}: {fmt(c['mean_n'], c['ci95_n'])} N (paired)"
              f"{'' if c['resolved'] else ', not resolved'}")
    rich = result["richardson"]
    if rich:
        print(f"Richardson: order {rich['order']:.2f} (ratios {rich['ratios'][0]:.2f}, "
              f"{rich['ratios'][1]:.2f}), limit {rich['limit_n']:.2f} N; the finest level "
              f"{rich['finest_minus_limit_n']:+.2f} N from it")
    else:
        print(f"Richardson: not made: {result['note']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
