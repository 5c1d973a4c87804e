#!/usr/bin/env python3
"""Compares packice run folders with published resistances: a table (comparison.md,
comparison.csv) and figures like the paper's Fig. 6 (ship-ice longitudinal force against
time at each speed), Fig. 7 (total resistance against speed) and Fig. 8 (open-water and ice
resistance against speed), with 95 % intervals as error bars.

    scripts/compare.py run-quick --out cmp
    scripts/compare.py run-quick run-quick-seed1 run-quick-seed2 --out cmp   # an ensemble

A RUN_DIR is a folder written by `packice run` or `packice serve`: its summary.json (the
resistances per speed), run.json (the scene's text, for the ship and ice the formulas are
evaluated at) and timeseries_U<speed>.csv (for Fig. 6; the columns t_s and ice_fx_n).

Run folders of the same scene (the same scene text in run.json and the same --duration) form
one series, combined as `packice ensemble` combines `--seed` runs: at each speed the
fields' ice resistances are independent samples, so the series' value is their mean and its
95 % interval Student's t (n - 1 degrees of freedom, exact at any n) times their standard
deviation over sqrt(n); the total is combined the same way from each field's total. A speed
that only one run of a series finished keeps that run's own interval (block averaging of its
time series, 10 blocks). Two folders of one series with the same seed are refused (the same
field twice is not an independent sample). The open-water resistance is packice's
Holtrop-Mennen (1982) value, exact, or in the coupled mode the CFD's with its interval.

References are the CSV files in scripts/data/ (the schema is in scripts/data/README.md),
matched to a run point of the same quantity at the same speed (within --speed-tol), and the
published empirical formulas of scripts/ice_formulas.py evaluated at each run's own ship,
ice and speed. The relative deviation is (run - reference) / reference; its interval holds
the run's 95 % interval and the reference's stated uncertainty (taken as a 95 % half-width),
added in quadrature. The comparisons that could not be made are printed with the reason.
"""

import argparse
import io
import json
import math
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import ice_formulas  # noqa: E402

QUANTITIES = {
    "ice_resistance": "ice resistance",
    "open_water_resistance": "open-water resistance",
    "total_resistance": "total resistance",
}
KINDS = ("model test", "full scale", "CFD", "formula", "rule")
REQUIRED_COLUMNS = ("set", "source", "kind", "quantity", "speed_mps", "value_n")
OPTIONAL_COLUMNS = ("uncertainty_n", "how_obtained", "conditions", "concentration",
                    "thickness_m", "beam_m", "notes")
# Conditions a reference row may state; a run with other values is not compared with it.
CONDITION_COLUMNS = {"concentration": "C", "thickness_m": "h", "beam_m": "B"}

# The published sets the paper compares with, reported when scripts/data/ has none of them.
EXPECTED_SETS = [
    ("zou-model-test", "paper model test [19]",
     "it is published only as figures: Fig. 7 total, Fig. 8 open-water and ice resistance",
     ("total_resistance", "open_water_resistance", "ice_resistance")),
    ("zou-cfd-dem", "paper CFD-DEM results (Zou et al.)",
     "they are published only as figures: Figs. 6-8",
     ("total_resistance", "open_water_resistance", "ice_resistance")),
]

FIGURES = {
    "fig6": "fig6_force_history.png",
    "fig7": "fig7_total_resistance.png",
    "fig8": "fig8_open_water_and_ice_resistance.png",
}


class InputError(Exception):
    """Bad input: printed as `error: ...` with a non-zero exit, no traceback."""


# --- Student's t, exact, as packice's src/stats.rs -------------------------------------------

def t_two_sided(t, dof):
    """P(|T| < t), t >= 0, for Student's t with dof >= 1 degrees of freedom: the finite sums
    of Abramowitz and Stegun (1964) 26.7.3 (odd dof) and 26.7.4 (even dof) in powers of
    c = cos(theta), theta = atan(t / sqrt(dof)); for whole dof they equal the regularised
    incomplete beta 1 - I_x(dof/2, 1/2) at x = dof / (dof + t^2)."""
    theta = math.atan(t / math.sqrt(dof))
    sin, cos = math.sin(theta), math.cos(theta)
    c2 = cos * cos
    odd = dof % 2 == 1
    terms = (dof - 3) // 2 if odd else (dof - 2) // 2
    term = total = 1.0
    for j in range(1, terms + 1):
        term *= ((2 * j) / (2 * j + 1) if odd else (2 * j - 1) / (2 * j)) * c2
        total += term
    if odd:
        return 2.0 / math.pi * (theta + (sin * cos * total if dof > 1 else 0.0))
    return sin * total


def t_quantile(p, dof):
    """The p quantile (0 < p < 1) of Student's t with dof >= 1 degrees of freedom: the root of
    t_two_sided at 2 p - 1, by doubling a bracket from [0, 1] and bisecting it until it is one
    float wide (within 1e-14 relative; no table, so as right beyond 30 dof as below)."""
    if not 0.0 < p < 1.0 or dof < 1:
        raise ValueError(f"t quantile at p = {p}, dof = {dof}")
    if p < 0.5:
        return -t_quantile(1.0 - p, dof)
    target = 2.0 * p - 1.0
    lo, hi = 0.0, 1.0
    while math.isfinite(hi) and t_two_sided(hi, dof) < target:
        lo, hi = hi, 2.0 * hi
    while True:
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            return hi
        if t_two_sided(mid, dof) < target:
            lo = mid
        else:
            hi = mid


def t975(dof):
    """Student's t at 97.5 % (two-sided 95 %), exact; 0 degrees of freedom taken as 1."""
    return t_quantile(0.975, max(dof, 1))


def mean_interval(values):
    """Mean and 95 % half-width of independent samples (None for fewer than 2)."""
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return mean, None
    var = sum((x - mean) ** 2 for x in values) / (n - 1)
    return mean, t975(n - 1) * math.sqrt(var / n)


# --- run folders ---------------------------------------------------------------------------

def read_json(path, what):
    try:
        return json.loads(path.read_text())
    except OSError as e:
        raise InputError(f"reading `{path}`: {e.strerror}") from None
    except ValueError as e:
        raise InputError(f"`{path}` is not valid JSON ({e}): is it {what}?") from None


def check_summary(path, s):
    def need(obj, key, where):
        if not isinstance(obj, dict) or key not in obj:
            raise InputError(f"`{path}`: {where} has no `{key}`: not a packice summary.json")
        return obj[key]
    for key in ("scene", "seed", "speeds"):
        need(s, key, "the file")
    if not isinstance(s["speeds"], list):
        raise InputError(f"`{path}`: `speeds` is not a list")
    for k, sp in enumerate(s["speeds"]):
        where = f"speeds[{k}]"
        for key in ("speed_mps", "finished", "ice_resistance_n", "open_water_resistance_n",
                    "window_s"):
            need(sp, key, where)
        ice = sp["ice_resistance_n"]
        if ice is not None:
            for key in ("mean", "ci95", "blocks"):
                need(ice, key, f"{where}.ice_resistance_n")


def scene_parameters(manifest, summary):
    """The ship and ice the formulas need, from the scene text of run.json."""
    if manifest is None:
        return None, "the folder has no run.json (the scene's text)"
    try:
        import tomllib
    except ModuleNotFoundError:  # Python < 3.11
        try:
            import tomli as tomllib
        except ModuleNotFoundError:
            return None, "reading the scene needs Python 3.11 (tomllib) or the tomli package"
    try:
        scene = tomllib.loads(manifest.get("scene_source", ""))
        ice = scene["ice"]
        hull = scene["ship"]["hull"]
        sources = {
            "thickness_m": "[ice] thickness_m",
            "ice_density_kg_m3": "[ice] density_kg_m3",
            "concentration": "[ice.field] concentration (the target; the generator meets "
                             "the exact floe counts)",
        }
        beam = lpp = None
        if hull.get("type") == "parametric":
            beam, lpp = float(hull["beam_m"]), float(hull["lpp_m"])
            sources["beam_m"] = "[ship.hull] beam_m"
            sources["lpp_m"] = "[ship.hull] lpp_m"
        else:
            sources["beam_m"] = "not recorded (an STL hull)"
            sp = next((x for x in summary["speeds"] if x.get("froude")), None)
            if sp is not None:
                lpp = sp["speed_mps"] ** 2 / (ice_formulas.GRAVITY_MPS2 * sp["froude"] ** 2)
                sources["lpp_m"] = "from summary.json's froude (U / sqrt(g Lpp))"
        return ice_formulas.Parameters(
            beam_m=beam, lpp_m=lpp, thickness_m=float(ice["thickness_m"]),
            ice_density_kg_m3=float(ice["density_kg_m3"]),
            concentration=float(ice["field"]["concentration"]), sources=sources), None
    except (tomllib.TOMLDecodeError, KeyError, TypeError, ValueError) as e:
        return None, f"run.json's scene text could not be read ({type(e).__name__}: {e})"


class Run:
    """One run folder: summary.json, run.json (if any) and the scene's parameters."""

    def __init__(self, path):
        self.path = path
        if not path.exists():
            raise InputError(f"`{path}`: no such folder")
        if not path.is_dir():
            raise InputError(f"`{path}` is not a folder (a run folder of `packice run` or "
                             f"`packice serve` is expected)")
        summary_path = path / "summary.json"
        if not summary_path.is_file():
            raise InputError(f"`{summary_path}` not found: is `{path}` a folder written by "
                             f"`packice run` or `packice serve` (one that has finished or "
                             f"been stopped)?")
        self.summary = read_json(summary_path, "a packice summary.json")
        check_summary(summary_path, self.summary)
        manifest_path = path / "run.json"
        self.manifest = (read_json(manifest_path, "a packice run.json")
                         if manifest_path.is_file() else None)
        self.params, self.params_problem = scene_parameters(self.manifest, self.summary)

    @property
    def seed(self):
        return self.summary["seed"]

    def key(self):
        m = self.manifest or {}
        return (self.summary["scene"], m.get("scene_source"), m.get("duration_s"))

    def timeseries_path(self, speed):
        exact = self.path / f"timeseries_U{speed:.3f}.csv"
        if exact.is_file():
            return exact
        for p in sorted(self.path.glob("timeseries_U*.csv")):
            try:
                if abs(float(p.stem[len("timeseries_U"):]) - speed) < 5e-4:
                    return p
            except ValueError:
                continue
        return None


class Series:
    """Runs of one scene (text and duration), each on its own field."""

    def __init__(self, runs, label):
        self.runs = runs
        self.label = label
        self.scene = runs[0].summary["scene"]
        self.params = next((r.params for r in runs if r.params is not None), None)
        self.params_problem = None if self.params else runs[0].params_problem
        seeds = {}
        for r in runs:
            if r.seed in seeds:
                raise InputError(
                    f"`{seeds[r.seed].path}` and `{r.path}` both ran the field of seed "
                    f"{r.seed}: the same field twice is not an independent sample "
                    f"(`packice run {self.scene} --seed K` runs another)")
            seeds[r.seed] = r
        self.seeds = [r.seed for r in runs]

    def speeds(self):
        return sorted({sp["speed_mps"] for r in self.runs for sp in r.summary["speeds"]})

    def speed_lines(self, speed):
        return [(r, sp) for r in self.runs for sp in r.summary["speeds"]
                if sp["speed_mps"] == speed]


def group_series(runs):
    groups = {}
    for r in runs:
        groups.setdefault(r.key(), []).append(r)
    durations = {}
    for (scene, _, duration) in groups:
        durations.setdefault(scene, []).append(duration)
    series, seen = [], {}
    for (scene, _, duration), members in groups.items():
        label = scene
        if len(durations[scene]) > 1:
            # Runs of one scene name with other texts or durations: one series each.
            seen[scene] = seen.get(scene, 0) + 1
            label = f"{scene} #{seen[scene]}"
            if len(set(durations[scene])) > 1:
                label += f" ({duration:g} s)" if duration else " (to the ice's end)"
        series.append(Series(members, label))
    for s in series:
        versions = {r.summary.get("packice_version") for r in s.runs}
        if len(versions) > 1:
            print(f"warning: series {s.label} mixes packice versions "
                  f"{', '.join(sorted(str(v) for v in versions))}", file=sys.stderr)
    return series


# --- run points ----------------------------------------------------------------------------

def open_water_of(sp):
    """(value, ci95 or None, what): the CFD's in the coupled mode, else Holtrop-Mennen."""
    cfd = (sp.get("coupled") or {}).get("open_water_cfd_n")
    if cfd:
        return cfd["mean"], cfd["ci95"], "CFD"
    return sp["open_water_resistance_n"], None, "Holtrop-Mennen"


def run_points(series, skipped):
    """The series' points: dicts (series, speed_mps, quantity, value_n, ci95_n, interval,
    fields, seeds)."""
    points = []
    for u in series.speeds():
        lines = series.speed_lines(u)
        fields = []
        for r, sp in lines:
            if sp["finished"] and sp["ice_resistance_n"] is not None:
                fields.append((r, sp))
            else:
                why = ("not finished (`packice run --resume` it first)" if not sp["finished"]
                       else "no ice resistance (the ship was never wholly in the ice)")
                skipped.append(f"{series.label}, U = {u:.3f} m/s of `{r.path}`: {why}")
        base = {"series": series.label, "scene": series.scene, "speed_mps": u}
        # Open water: the same for every field on the embedded flow.
        ow = [open_water_of(sp) for _, sp in lines]
        kinds = {k for _, _, k in ow}
        if kinds == {"Holtrop-Mennen"}:
            value = sum(v for v, _, _ in ow) / len(ow)
            points.append(dict(base, quantity="open_water_resistance", value_n=value,
                               ci95_n=None, interval="Holtrop-Mennen (1982), exact",
                               fields=len(ow), seeds=[r.seed for r, _ in lines]))
        else:
            value, ci = mean_interval([v for v, _, _ in ow])
            if ci is None:
                ci = ow[0][1]
            points.append(dict(base, quantity="open_water_resistance", value_n=value,
                               ci95_n=ci, interval=f"CFD, {len(ow)} run(s)",
                               fields=len(ow), seeds=[r.seed for r, _ in lines]))
        if not fields:
            continue
        seeds = [r.seed for r, _ in fields]
        ice = [sp["ice_resistance_n"] for _, sp in fields]
        totals = [sp["ice_resistance_n"]["mean"] + open_water_of(sp)[0] for _, sp in fields]
        if len(fields) >= 2:
            m, ci = mean_interval([x["mean"] for x in ice])
            how = f"t over {len(fields)} fields (seeds {', '.join(map(str, seeds))})"
            points.append(dict(base, quantity="ice_resistance", value_n=m, ci95_n=ci,
                               interval=how, fields=len(fields), seeds=seeds))
            m, ci = mean_interval(totals)
            points.append(dict(base, quantity="total_resistance", value_n=m, ci95_n=ci,
                               interval=how, fields=len(fields), seeds=seeds))
        else:
            (_, sp), = fields
            x = sp["ice_resistance_n"]
            how = f"block averaging of one run ({x['blocks']} blocks, seed {seeds[0]})"
            points.append(dict(base, quantity="ice_resistance", value_n=x["mean"],
                               ci95_n=x["ci95"], interval=how, fields=1, seeds=seeds))
            ow_ci = open_water_of(sp)[1]
            ci = x["ci95"] if ow_ci is None else math.hypot(x["ci95"], ow_ci)
            points.append(dict(base, quantity="total_resistance", value_n=totals[0],
                               ci95_n=ci, interval=how, fields=1, seeds=seeds))
    return points


# --- references ----------------------------------------------------------------------------

def load_references(data_dir):
    """Rows of every CSV in `data_dir`, checked against the schema."""
    import pandas as pd
    rows = []
    if not data_dir.is_dir():
        raise InputError(f"`{data_dir}`: no such folder of reference sets (--data)")
    for path in sorted(data_dir.glob("*.csv")):
        try:
            # Comment lines are dropped here, not by pandas: a `#` inside a field stays.
            lines = [x for x in path.read_text().splitlines(keepends=True)
                     if not x.lstrip().startswith("#")]
            df = pd.read_csv(io.StringIO("".join(lines)), dtype=str, keep_default_na=False,
                             skipinitialspace=True)
        except (OSError, UnicodeDecodeError, ValueError) as e:
            raise InputError(f"`{path}`: not a readable CSV ({e})") from None
        missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
        if missing:
            raise InputError(f"`{path}`: missing column(s) {', '.join(missing)} (the schema "
                             f"is in scripts/data/README.md)")
        unknown = [c for c in df.columns if c not in REQUIRED_COLUMNS + OPTIONAL_COLUMNS]
        if unknown:
            raise InputError(f"`{path}`: unknown column(s) {', '.join(unknown)} (the schema "
                             f"is in scripts/data/README.md)")
        for i, rec in enumerate(df.to_dict("records")):
            where = f"`{path}`, row {i + 1}"
            rec = {k: v.strip() for k, v in rec.items()}
            for c in ("set", "source"):
                if not rec[c]:
                    raise InputError(f"{where}: `{c}` is empty")
            if rec["kind"] not in KINDS:
                raise InputError(f"{where}: kind `{rec['kind']}` is not one of "
                                 f"{', '.join(KINDS)}")
            if rec["quantity"] not in QUANTITIES:
                raise InputError(f"{where}: quantity `{rec['quantity']}` is not one of "
                                 f"{', '.join(QUANTITIES)}")
            for c in ("speed_mps", "value_n", "uncertainty_n") + tuple(CONDITION_COLUMNS):
                v = rec.get(c, "")
                if v == "":
                    rec[c] = None
                    continue
                try:
                    rec[c] = float(v)
                except ValueError:
                    raise InputError(f"{where}: `{c}` = `{v}` is not a number") from None
                if not math.isfinite(rec[c]):
                    raise InputError(f"{where}: `{c}` = `{v}` is not finite")
            for c in ("speed_mps", "value_n"):
                if rec[c] is None:
                    raise InputError(f"{where}: `{c}` is empty")
            if rec["speed_mps"] <= 0:
                raise InputError(f"{where}: speed_mps must be positive")
            if rec["value_n"] == 0:
                raise InputError(f"{where}: value_n is 0 (no relative deviation from it)")
            rec["file"] = path.name
            rows.append(rec)
    return rows


def condition_mismatch(ref, params):
    if params is None:
        return None
    for col, sym in CONDITION_COLUMNS.items():
        want = ref.get(col)
        have = getattr(params, col)
        if want is not None and have is not None and abs(want - have) > 1e-6 * abs(want):
            return f"the reference is for {sym} = {want:g}, the run has {sym} = {have:g}"
    return None


def comparison_row(point, ref_name, ref_set, kind, source, ref_value, ref_unc, validity,
                   note):
    dev = 100.0 * (point["value_n"] - ref_value) / ref_value
    spread = [x for x in (point["ci95_n"], ref_unc) if x is not None]
    dev_ci = (100.0 * math.sqrt(sum(x * x for x in spread)) / abs(ref_value)
              if spread else None)
    return {
        "series": point["series"], "scene": point["scene"],
        "seeds": " ".join(map(str, point["seeds"])), "speed_mps": point["speed_mps"],
        "quantity": point["quantity"], "value_n": point["value_n"],
        "ci95_n": point["ci95_n"], "interval": point["interval"],
        "reference_set": ref_set, "reference": ref_name, "kind": kind, "source": source,
        "reference_value_n": ref_value, "reference_uncertainty_n": ref_unc,
        "deviation_pct": dev, "deviation_ci95_pct": dev_ci, "validity": validity,
        "note": note,
    }


def compare(series_list, refs, speed_tol, skipped, data_label="scripts/data/"):
    """Comparison rows and the run points of every series."""
    rows, all_points = [], []
    used = set()
    for s in series_list:
        points = run_points(s, skipped)
        all_points += points
        # Published formulas at the run's own parameters.
        if s.params is None:
            skipped.append(f"{s.label}: the formulas were not evaluated: {s.params_problem}")
        for p in points:
            if p["quantity"] != "ice_resistance" or s.params is None:
                continue
            for ev in ice_formulas.evaluate_all(s.params, p["speed_mps"]):
                f = ev["formula"]
                if ev["value_n"] is None:
                    skipped.append(f"{s.label}, U = {p['speed_mps']:.3f} m/s, {f.name}: "
                                   f"{ev['note']}")
                    continue
                rows.append(comparison_row(p, f.name, f.id, "formula", f.citation,
                                           ev["value_n"], None, ev["inside"], ev["note"]))
        # Reference sets of scripts/data/.
        for i, ref in enumerate(refs):
            match = [p for p in points if p["quantity"] == ref["quantity"]
                     and abs(p["speed_mps"] - ref["speed_mps"]) <= speed_tol]
            if not match:
                continue
            used.add(i)
            why = condition_mismatch(ref, s.params)
            if why:
                skipped.append(f"{s.label}, U = {ref['speed_mps']:.3f} m/s, {ref['set']} "
                               f"({QUANTITIES[ref['quantity']]}): {why}")
                continue
            for p in match:
                rows.append(comparison_row(
                    p, f"{ref['set']}: {ref['source']}", ref["set"], ref["kind"],
                    ref["source"], ref["value_n"], ref["uncertainty_n"], "-",
                    ref.get("how_obtained") or ""))
    for i, ref in enumerate(refs):
        if i not in used:
            skipped.append(f"{ref['set']} ({ref['file']}), {QUANTITIES[ref['quantity']]} at "
                           f"U = {ref['speed_mps']:.3f} m/s: no run point at this speed "
                           f"(within {speed_tol:g} m/s)")
    sets = {r["set"]: r for r in refs}
    for set_id, name, published, quantities in EXPECTED_SETS:
        if set_id not in sets:
            skipped.append(f"{name}: no digitised values in {data_label} ({published}; "
                           f"scripts/data/README.md says how to add them, set = {set_id})")
            continue
        have = {r["quantity"] for r in refs if r["set"] == set_id}
        for q in quantities:
            if q not in have:
                skipped.append(f"{name}: no {QUANTITIES[q]} rows in {data_label}")
    order = [f.id for f in ice_formulas.FORMULAS]
    rows.sort(key=lambda r: (r["series"], r["speed_mps"], list(QUANTITIES).index(r["quantity"]),
                             r["kind"] != "formula",
                             order.index(r["reference_set"]) if r["kind"] == "formula" else 0,
                             r["reference"]))
    return rows, all_points


# --- output --------------------------------------------------------------------------------

def fmt(x, digits=2):
    return "-" if x is None else f"{x:.{digits}f}"


def fmt_pm(value, ci):
    return fmt(value) if ci is None else f"{value:.2f} ± {ci:.2f}"


def print_table(rows, points, skipped, series_list):
    for s in series_list:
        print(f"{s.label}: {len(s.runs)} run(s), seeds {', '.join(map(str, s.seeds))}")
    w = max([len("series")] + [len(s.label) for s in series_list])
    print(f"{'series':<{w}}  {'U (m/s)':>7}  {'quantity':<11}  {'run (N, 95 %)':>15}  "
          f"{'reference':<36}  {'ref (N)':>7}  {'dev (%)':>15}  inside")
    short = {"ice_resistance": "ice", "open_water_resistance": "open water",
             "total_resistance": "total"}
    for r in rows:
        dev = (f"{r['deviation_pct']:+.1f}" if r["deviation_ci95_pct"] is None
               else f"{r['deviation_pct']:+.1f} ± {r['deviation_ci95_pct']:.1f}")
        print(f"{r['series']:<{w}}  {r['speed_mps']:>7.3f}  {short[r['quantity']]:<11}  "
              f"{fmt_pm(r['value_n'], r['ci95_n']):>15}  {r['reference'][:36]:<36}  "
              f"{r['reference_value_n']:>7.2f}  {dev:>15}  {r['validity']}")
    if not rows:
        print("(no comparison could be made)")
    print("run points without a reference:" if rows else "run points:")
    compared = {(r["series"], r["speed_mps"], r["quantity"]) for r in rows}
    for p in points:
        if (p["series"], p["speed_mps"], p["quantity"]) not in compared:
            print(f"  {p['series']}, U = {p['speed_mps']:.3f} m/s, "
                  f"{QUANTITIES[p['quantity']]}: {fmt_pm(p['value_n'], p['ci95_n'])} N "
                  f"({p['interval']})")
    print("could not be compared:")
    for line in skipped:
        print(f"  - {line}")
    if not skipped:
        print("  (nothing)")


def write_csv(rows, path):
    import pandas as pd
    columns = ["series", "scene", "seeds", "speed_mps", "quantity", "value_n", "ci95_n",
               "interval", "reference_set", "reference", "kind", "source",
               "reference_value_n", "reference_uncertainty_n", "deviation_pct",
               "deviation_ci95_pct", "validity", "note"]
    pd.DataFrame(rows, columns=columns).to_csv(path, index=False, float_format="%.6g")


def md_cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def write_markdown(rows, points, skipped, series_list, figures, path):
    out = ["# Comparison with published resistances", "",
           "Written by `scripts/compare.py`. Deviation = (run - reference) / reference; its "
           "± holds the run's 95 % interval and the reference's uncertainty in quadrature.",
           "", "## Runs", ""]
    for s in series_list:
        dirs = ", ".join(f"`{r.path}`" for r in s.runs)
        out.append(f"- **{s.label}**: scene `{s.scene}`, seeds "
                   f"{', '.join(map(str, s.seeds))} ({dirs})")
        if s.params is not None:
            p = s.params
            vals = {"beam_m": p.beam_m, "lpp_m": p.lpp_m, "thickness_m": p.thickness_m,
                    "ice_density_kg_m3": p.ice_density_kg_m3,
                    "concentration": p.concentration}
            for k, v in vals.items():
                out.append(f"  - {k} = {'-' if v is None else f'{v:g}'} "
                           f"({p.sources.get(k, '')})")
        else:
            out.append(f"  - formulas not evaluated: {s.params_problem}")
    out += ["", "## Run points", "",
            "| series | U (m/s) | quantity | value (N) | 95 % (N) | interval |",
            "|---|---:|---|---:|---:|---|"]
    for p in points:
        out.append(f"| {p['series']} | {p['speed_mps']:.3f} | {QUANTITIES[p['quantity']]} | "
                   f"{p['value_n']:.2f} | {fmt(p['ci95_n'])} | {md_cell(p['interval'])} |")
    out += ["", "## Comparisons", "",
            "| series | U (m/s) | quantity | run (N) | 95 % (N) | reference | kind | "
            "ref (N) | ref ± (N) | deviation (%) | dev. 95 % (%) | inside validity |",
            "|---|---:|---|---:|---:|---|---|---:|---:|---:|---:|---|"]
    for r in rows:
        out.append(f"| {r['series']} | {r['speed_mps']:.3f} | {QUANTITIES[r['quantity']]} | "
                   f"{r['value_n']:.2f} | {fmt(r['ci95_n'])} | {md_cell(r['reference'])} | "
                   f"{r['kind']} | {r['reference_value_n']:.2f} | "
                   f"{fmt(r['reference_uncertainty_n'])} | {r['deviation_pct']:+.1f} | "
                   f"{fmt(r['deviation_ci95_pct'], 1)} | {md_cell(r['validity'])} |")
    if not rows:
        out.append("| (none) | | | | | | | | | | | |")
    out += ["", "## Could not be compared", ""]
    out += [f"- {md_cell(x)}" for x in skipped] or ["- (nothing)"]
    out += ["", "## Formulas", ""]
    for f in ice_formulas.FORMULAS:
        out += [f"- **{f.name}**: {f.equation}.", f"  Source: {f.citation}.",
                f"  Confirmed: {f.confirmed}.", f"  Validity: {f.validity}."]
    notes = {(r["series"], r["reference_set"]): r["note"] for r in rows
             if r["kind"] == "formula"}
    if notes:
        out += ["", "Where the runs lie against each formula's range (at the highest speed):", ""]
        out += [f"- {s}, {k}: {n}" for (s, k), n in notes.items()]
    out += ["", "## Figures", ""]
    for key, name in figures.items():
        out.append(f"![{key}]({name})")
    path.write_text("\n".join(out) + "\n")


def plot_figures(series_list, points, refs, out_dir, skipped):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    import pandas as pd

    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    written = {}

    # Fig. 6: the ship-ice longitudinal force against time, one panel per speed.
    speeds = sorted({u for s in series_list for u in s.speeds()})
    fig, axes = plt.subplots(max(len(speeds), 1), 1,
                             figsize=(8, 2.3 * max(len(speeds), 1) + 0.6), squeeze=False)
    if not speeds:
        axes[0, 0].text(0.5, 0.5, "no speed in the runs' summary.json", ha="center",
                        transform=axes[0, 0].transAxes)
    for ax, u in zip(axes[:, 0], speeds):
        k = 0
        for si, s in enumerate(series_list):
            for r, sp in s.speed_lines(u):
                path = r.timeseries_path(u)
                if path is None:
                    skipped.append(f"Fig. 6, {s.label}, U = {u:.3f} m/s: `{r.path}` has no "
                                   f"timeseries_U{u:.3f}.csv")
                    continue
                try:
                    ts = pd.read_csv(path, usecols=["t_s", "ice_fx_n"])
                except (OSError, ValueError) as e:
                    skipped.append(f"Fig. 6, `{path}`: not readable ({e})")
                    continue
                ax.plot(ts["t_s"], -ts["ice_fx_n"], lw=0.5, color=colours[k % len(colours)],
                        label=f"{s.label} seed {r.seed}")
                w0, w1 = sp["window_s"]
                if w1 > w0:
                    ax.axvspan(w0, w1, color=colours[k % len(colours)], alpha=0.08)
                k += 1
            for p in points:
                if (p["series"] == s.label and p["speed_mps"] == u
                        and p["quantity"] == "ice_resistance"):
                    ax.axhline(p["value_n"], color="k", ls="--", lw=0.8,
                               label=f"{s.label} mean {fmt_pm(p['value_n'], p['ci95_n'])} N")
        ax.set_title(f"U = {u:.3f} m/s", fontsize=9)
        ax.set_ylabel("force (N)")
        if k:
            ax.legend(fontsize=7, loc="upper left")
    axes[-1, 0].set_xlabel("t (s)")
    fig.suptitle("Ship-ice longitudinal contact force (cf. paper Fig. 6); shaded: window")
    fig.tight_layout()
    fig.savefig(out_dir / FIGURES["fig6"], dpi=110)
    plt.close(fig)
    written["fig6"] = FIGURES["fig6"]

    def run_series(ax, quantity, marker, label_suffix=""):
        for si, s in enumerate(series_list):
            pts = [p for p in points if p["series"] == s.label and p["quantity"] == quantity]
            if not pts:
                continue
            x = [p["speed_mps"] for p in pts]
            y = [p["value_n"] for p in pts]
            e = [p["ci95_n"] or 0.0 for p in pts]
            ax.errorbar(x, y, yerr=e, marker=marker, capsize=3, ls="-",
                        color=colours[si % len(colours)],
                        label=f"packice {s.label}{label_suffix}")

    def ref_points(ax, quantity, label_suffix=""):
        markers = "s^vD<>p*"
        sets = sorted({r["set"] for r in refs if r["quantity"] == quantity})
        for j, set_id in enumerate(sets):
            rr = [r for r in refs if r["set"] == set_id and r["quantity"] == quantity]
            ax.errorbar([r["speed_mps"] for r in rr], [r["value_n"] for r in rr],
                        yerr=[r["uncertainty_n"] or 0.0 for r in rr],
                        marker=markers[j % len(markers)], ls="none", capsize=3,
                        color="0.3", mfc="none", label=f"{set_id}{label_suffix}")

    # Fig. 7: total resistance against speed.
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    run_series(ax, "total_resistance", "o")
    ref_points(ax, "total_resistance")
    ax.set_xlabel("U (m/s)")
    ax.set_ylabel("total resistance (N)")
    ax.set_title("Total resistance (cf. paper Fig. 7); bars: 95 %", fontsize=10)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_dir / FIGURES["fig7"], dpi=110)
    plt.close(fig)
    written["fig7"] = FIGURES["fig7"]

    # Fig. 8: open-water and ice resistance against speed, with the formulas' curves.
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    run_series(axes[0], "open_water_resistance", "o")
    ref_points(axes[0], "open_water_resistance")
    run_series(axes[1], "ice_resistance", "o")
    ref_points(axes[1], "ice_resistance")
    styles = ["--", ":", "-."]
    for si, s in enumerate(series_list):
        ice_speeds = [p["speed_mps"] for p in points
                      if p["series"] == s.label and p["quantity"] == "ice_resistance"]
        if s.params is None or not ice_speeds:
            continue
        grid = np.linspace(0.9 * min(ice_speeds), 1.05 * max(ice_speeds), 60)
        for j, f in enumerate(ice_formulas.FORMULAS):
            if any(getattr(s.params, k) is None for k in f.needs):
                continue
            axes[1].plot(grid, [f.resistance_n(s.params, u) for u in grid],
                         ls=styles[j % len(styles)], lw=1, color=colours[si % len(colours)],
                         label=f"{f.name}" + (f" at {s.label}" if len(series_list) > 1
                                              else ""))
    for ax, what in zip(axes, ("open-water resistance", "ice resistance")):
        ax.set_xlabel("U (m/s)")
        ax.set_ylabel(f"{what} (N)")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    axes[0].set_title("Open water (cf. paper Fig. 8)", fontsize=10)
    axes[1].set_title("Ice (cf. paper Fig. 8); bars: 95 %", fontsize=10)
    fig.tight_layout()
    fig.savefig(out_dir / FIGURES["fig8"], dpi=110)
    plt.close(fig)
    written["fig8"] = FIGURES["fig8"]
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", type=pathlib.Path, metavar="RUN_DIR",
                        help="run folders of `packice run` or `packice serve`")
    parser.add_argument("--out", type=pathlib.Path, required=True, metavar="DIR",
                        help="folder for comparison.md, comparison.csv and the figures")
    parser.add_argument("--data", type=pathlib.Path, default=HERE / "data", metavar="DIR",
                        help="folder of reference CSV files [default: scripts/data]")
    parser.add_argument("--speed-tol", type=float, default=5e-4, metavar="MPS",
                        help="largest speed difference of a match, m/s [default: 0.0005]")
    args = parser.parse_args(argv)
    try:
        if not args.speed_tol >= 0:
            raise InputError("--speed-tol must be a non-negative speed")
        runs = [Run(p) for p in args.runs]
        series_list = group_series(runs)
        refs = load_references(args.data)
        skipped = []
        data_label = ("scripts/data/" if args.data == HERE / "data"
                      else f"{str(args.data).rstrip('/')}/")
        rows, points = compare(series_list, refs, args.speed_tol, skipped, data_label)
        try:
            args.out.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise InputError(f"creating `{args.out}`: {e.strerror}") from None
        figures = plot_figures(series_list, points, refs, args.out, skipped)
        write_csv(rows, args.out / "comparison.csv")
        write_markdown(rows, points, skipped, series_list, figures,
                       args.out / "comparison.md")
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print_table(rows, points, skipped, series_list)
    print(f"wrote {args.out / 'comparison.md'}, {args.out / 'comparison.csv'}, "
          + ", ".join(str(args.out / f) for f in figures.values()))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except BrokenPipeError:  # the table piped into `head`
        sys.stdout = None
        sys.exit(1)
