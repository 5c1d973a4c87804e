#!/usr/bin/env python3
"""The stiff and extreme table of docs/stiff-cases.md: runs `packice check` on each row's
scene and prints the Markdown table from the checks' JSON reports.

    python3 scripts/stiff_table.py [--packice target/release/packice] [--duration 1.0] [--only TEXT]

About 10 minutes on two cores. The rows are the ones tests/check_scene.rs runs for 0.3 s.
"""
import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

THIN = [
    "ice.thickness_m=0.005",
    "ice.classes=[{length_m = 1.0, width_m = 1.0, probability = 1.0}]",
    "ice.field.concentration=0.4",
]

# (case, scene, --set assignments, extra arguments)
ROWS = [
    ("as shipped (rounded plates)", "quick", [], []),
    ("composite floes", "quick", ["ice.floe_model=composite"], []),
    ("E = 9 GPa (full-scale ice)", "quick", ["ice.youngs_modulus_pa=9e9"], []),
    ("ship at 3 m/s", "quick", [], ["--speed", "3"]),
    ("C = 0.82", "quick", ["ice.field.concentration=0.82"], []),
    ("C = 0.90", "quick", ["ice.field.concentration=0.9"], []),
    ("C = 0.90, paper-c60's field", "paper-c60", ["ice.field.concentration=0.9"], []),
    ("floes 5 mm thin, 1 m wide (C = 0.4)", "quick", THIN, []),
    ("the same, composite", "quick", THIN + ["ice.floe_model=composite"], []),
    ("restitution 0.05", "quick",
     ["contact.ice_ice.normal_restitution=0.05", "contact.ship_ice.normal_restitution=0.05"], []),
    ("restitution 0.95", "quick",
     ["contact.ice_ice.normal_restitution=0.95", "contact.ship_ice.normal_restitution=0.95"], []),
    ("friction 0", "quick", ["contact.ice_ice.friction=0", "contact.ship_ice.friction=0"], []),
    ("friction 1", "quick", ["contact.ice_ice.friction=1", "contact.ship_ice.friction=1"], []),
    ("dt = 1e-3 s requested", "quick", ["time.dt_s=1e-3"], []),
]


def command(scene, sets, extra, duration, json_path, packice):
    cmd = [packice, "check", scene, "--duration", str(duration), "--json", str(json_path)]
    for s in sets:
        cmd += ["--set", s]
    return cmd + extra


def shown(scene, sets, extra):
    """The command as a user types it."""
    parts = ["packice check", scene]
    parts += [f"--set '{s}'" if " " in s or "[" in s else f"--set {s}" for s in sets]
    return " ".join(parts + extra)


def cells(report):
    rows = {r["check"]: r for r in report["rows"]}
    f = report["figures"]
    h = f["thickness_m"]
    verdicts = [r["verdict"] for r in report["rows"]]
    verdict = "fail" if "fail" in verdicts else "refused" if "refused" in verdicts else "pass"
    bad = [r for r in report["rows"] if r["verdict"] != "pass"]
    why = "; ".join(f"{r['check']}: {r['value']} ({r['note'] or r['limit']})" for r in bad)
    if "finite state" not in rows:
        return ["", "", "", "", verdict, why, f"{report['wall_s']:.0f}"]
    return [
        f"{f['dt_s']:.2e} / {f['dt_limit_s']:.2e}",
        f"{100 * f['max_floe_overlap_m'] / h:.1f} / {100 * f['max_hull_overlap_m'] / h:.1f}",
        f"{f['max_floe_speed_mps'] / report['speed_mps']:.2f}",
        f"{100 * f['energy_residual_fraction']:+.2f} ({100 * f['energy_bound_fraction']:.2f})",
        verdict,
        why,
        f"{report['wall_s']:.0f}",
    ]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--packice", default="target/release/packice")
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--only", metavar="TEXT", help="only the rows whose case contains TEXT")
    args = ap.parse_args()
    print("| case | command | dt / limit, s | overlap floe-floe / hull, % of h | fastest floe / U "
          "| energy residual (bound), % | verdict | why | wall, s |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for k, (case, scene, sets, extra) in enumerate(ROWS):
            if args.only and args.only not in case:
                continue
            path = Path(tmp) / f"{k}.json"
            done = subprocess.run(command(scene, sets, extra, args.duration, path, args.packice),
                                  capture_output=True, text=True)
            if not path.exists():
                sys.exit(f"{case}: packice check wrote no report:\n{done.stderr}")
            report = json.loads(path.read_text())
            row = [case, f"`{shown(scene, sets, extra)}`"] + cells(report)
            print("| " + " | ".join(row) + " |", flush=True)


if __name__ == "__main__":
    main()
