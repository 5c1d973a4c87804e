#!/usr/bin/env bash
# Records the open-water flow that packice ships (assets/flows/coarse): the paper's hull on
# foam_case's coarse mesh, coupled (`packice serve`, heave and pitch free) with quick's ice
# field moved out of the ship's path (x from 15 m; the ship's bow sails from 6 m to 10 m at
# most), at each speed, averaged over the last second of the run. One-way coupling: the flow
# does not depend on the ice, so open water serves every field (docs/coupled.md, "The shipped
# recordings"). About 15 minutes a speed on 2 cores.
#
#   scripts/record_flows.sh [--np N] [--into DIR] [SPEED:END_TIME ...]
#
# Defaults: --np 2, --into assets/flows/coarse, 1.304:3.0 0.997:3.5 0.690:4.2 0.537:3.5.
# A speed whose recording is already in the work folder (${TMPDIR:-/tmp}/packice-record) is
# not run again: a stopped script goes on where it was.
set -euo pipefail
np=2
into=
runs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --np) np=$2; shift 2 ;;
    --into) into=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) runs+=("$1"); shift ;;
  esac
done
[ ${#runs[@]} -gt 0 ] || runs=(1.304:3.0 0.997:3.5 0.690:4.2 0.537:3.5)
# --into and PACKICE are taken from the caller's folder; the rest from the repository's.
[ -z "$into" ] || into=$(realpath -m "$into")
[ -z "${PACKICE:-}" ] || PACKICE=$(realpath "$PACKICE")
cd "$(dirname "$0")/.."
into=${into:-assets/flows/coarse}
packice=${PACKICE:-target/release/packice}
[ -x "$packice" ] || { echo "error: $packice not built (cargo build --release)" >&2; exit 1; }
work=${TMPDIR:-/tmp}/packice-record
mkdir -p "$work" "$into"
for run in "${runs[@]}"; do
  # packice names its files with the speed to 3 decimals (flow_U0.690.json).
  speed=$(printf '%.3f' "${run%%:*}")
  end=${run##*:}
  record_after=$(python3 -c "print(round($end - 1.0, 6))")
  scene=$work/open_U$speed.toml
  "$packice" scene show quick | sed \
    -e 's/^name = "quick"/name = "quick-open-water"/' \
    -e "s/^description = .*/description = \"quick with its ice field out of the ship's path: open water for a recording\"/" \
    -e 's/^x_start_m = 7.0/x_start_m = 15.0/' \
    -e 's/^vtk = true/vtk = false/' -e 's/^png = true/png = false/' \
    -e "s/^model = \"potential\"/model = \"openfoam\"\nrecord_after_s = $record_after/" > "$scene"
  grep -q '^x_start_m = 15.0' "$scene" && grep -q '^model = "openfoam"' "$scene" \
    || { echo "error: quick's scene text changed; update $0" >&2; exit 1; }
  out=$work/out_U$speed
  if [ ! -f "$out/flow_U$speed.json" ]; then
    rm -rf "$out"
    echo "== $speed m/s to t = $end s, recorded from $record_after s ($(date -u +%T))"
    PACKICE="$(realpath "$packice")" foam_case/Allrun --mesh coarse --scene "$scene" \
      --speed "$speed" --end-time "$end" --np "$np" --out "$out" --timeout 600
  fi
  cp "$out/flow_U$speed.json" "$into/"
  python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["speeds"][0]
ow = s["coupled"]["open_water_cfd_n"]
print(f"{s['speed_mps']} m/s: open water from the CFD {ow['mean']:.2f} +- {ow['ci95']:.2f} N "
      f"(Holtrop-Mennen {s['holtrop_mennen_n']:.2f} N), {s['coupled']['cfd_steps']} CFD steps, "
      f"{s['wall_s']:.0f} s")
PY
done
ls -l "$into"
