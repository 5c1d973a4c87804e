#!/usr/bin/env bash
# Records the open-water flow that packice ships (assets/flows/LEVEL): the paper's hull on
# one of foam_case's mesh levels (coarse, refined, medium), coupled (`packice serve`, heave
# and pitch free) with quick's ice
# field moved out of the ship's path (x from 15 m; the ship's bow sails from 6 m to 10 m at
# most), at each speed, averaged over the last second of the run (--window). One-way coupling: the flow
# does not depend on the ice, so open water serves every field (docs/coupled.md, "The shipped
# recordings"). On 2 cores about 15 minutes a speed on coarse.
#
#   scripts/record_flows.sh [--mesh LEVEL] [--np N] [--spacing S] [--into DIR]
#                           [--hold | --pose-from DIR | --pose HEAVE:PITCH]
#                           [--write-interval W]
#                           [--side-damping on|off] [--stabilised-turbulence on|off]
#                           [--window S]
#                           [SPEED:END_TIME[:DT] ...]
#
# --hold: record without the start's heave transient (docs/coupled.md). After each speed's
# free run (made first if it is not there), the sinkage and trim it settles to
# (scripts/settled_pose.py on its time series) are held fixed in a second run from t = 0,
# and that run is recorded (its work folder held_U<speed>; --into defaults to
# assets/flows/LEVEL-held). --pose-from DIR takes the settled pose from another level's work
# folder instead (DIR/out_U<speed>/timeseries_U<speed>.csv, e.g. coarse's for refined: at
# 1.304 m/s their free runs settle 0.3 mm and 0.25 mrad apart) and makes no free run here.
# --pose HEAVE:PITCH holds the pose given (m, rad; docs/scenes.md's start_heave_m and
# start_pitch_rad, e.g. -0.01022:0.00205, refined's fit at 1.304 m/s in docs/coupled.md) for
# every speed asked, with no free run: for a level whose free run, or the one it would
# borrow, is not on this machine.
#
# --write-interval W: the solver writes its fields every W s of CFD time (default: at the
# end only), and packice saves its state at each write, so that a run stopped by a crash or
# the end of a session can go on from its latest write (foam_case/Allrun --resume).
#
# --window S: average the last S seconds of the run (default 1; e.g. 2.35, one period of the
# held runs' resistance swing, docs/coupled.md). A run stopped with another window is not
# resumed with this one (its scene differs).
#
# --side-damping on: the case damps the tank's transverse sloshing in the last metre before its
# side wall (foam_case/README.md); such runs have their own work folder (LEVEL-side-damped)
# and --into defaults to assets/flows/LEVEL[-held]-side-damped.
#
# --stabilised-turbulence on: the case keeps k-omega SST's turbulence at the free surface from
# growing without bound (foam_case/README.md); such runs have their own work folder
# (LEVEL[-side-damped]-stabilised) and --into defaults to assets/flows/LEVEL[-held]...-stabilised.
#
# S is the sample grid's spacing in m (the scene's [flow] sample_spacing_m; default 0.1 on
# coarse, 0.05 on refined and medium, whose cells beside the hull are 1.25-2.5 cm).
# DT is the CFD's fixed step (default 0.01 s; refined's 1.25 cm cells at the hull want
# 0.0075 s at 1.304 m/s: the interface's Courant number reached 0.98 there).
# Defaults: --mesh coarse, --np 2, --into assets/flows/LEVEL, 1.304:3.0 0.997:3.5 0.690:4.2
# 0.537:3.5. Each level runs in its own copy of foam_case in the work folder
# (${TMPDIR:-/tmp}/packice-record/LEVEL), never in the repository's (which the tests clean);
# a speed whose recording is already there is not run again, and one stopped after a write
# (--write-interval) goes on from its latest write: a stopped script goes on where it was.
set -euo pipefail
np=2
mesh=coarse
spacing=
into=
hold=0
pose_from=
pose_given=
write_interval=
side_damping=off
stabilised=off
window=1
runs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --np) np=$2; shift 2 ;;
    --mesh) mesh=$2; shift 2 ;;
    --spacing) spacing=$2; shift 2 ;;
    --into) into=$2; shift 2 ;;
    --hold) hold=1; shift ;;
    --pose-from) hold=1; pose_from=$(realpath "$2"); shift 2 ;;
    --pose) hold=1; pose_given=$2; shift 2 ;;
    --write-interval) write_interval=$2; shift 2 ;;
    --side-damping) side_damping=$2; shift 2 ;;
    --stabilised-turbulence) stabilised=$2; shift 2 ;;
    --window) window=$2; shift 2 ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) runs+=("$1"); shift ;;
  esac
done
if [ -n "$pose_given" ]; then
  [ -z "$pose_from" ] || { echo "error: give --pose or --pose-from, not both" >&2; exit 1; }
  [[ "$pose_given" =~ ^-?[0-9]+(\.[0-9]+)?(e-?[0-9]+)?:-?[0-9]+(\.[0-9]+)?(e-?[0-9]+)?$ ]] \
    || { echo "error: --pose wants HEAVE_M:PITCH_RAD (e.g. -0.01022:0.00205), not '$pose_given'" >&2; exit 1; }
fi
[ ${#runs[@]} -gt 0 ] || runs=(1.304:3.0 0.997:3.5 0.690:4.2 0.537:3.5)
# --into and PACKICE are taken from the caller's folder; the rest from the repository's.
[ -z "$into" ] || into=$(realpath -m "$into")
[ -z "${PACKICE:-}" ] || PACKICE=$(realpath "$PACKICE")
cd "$(dirname "$0")/.."
case "$mesh" in coarse|refined|medium) ;;
  *) echo "error: --mesh must be coarse, refined or medium, not '$mesh'" >&2; exit 1 ;; esac
case "$side_damping" in on|off) ;;
  *) echo "error: --side-damping must be on or off, not '$side_damping'" >&2; exit 1 ;; esac
case "$stabilised" in on|off) ;;
  *) echo "error: --stabilised-turbulence must be on or off, not '$stabilised'" >&2; exit 1 ;; esac
suffix=
[ "$hold" = 0 ] || suffix=-held
damped=
[ "$side_damping" = off ] || damped=-side-damped
[ "$stabilised" = off ] || damped=$damped-stabilised
suffix=$suffix$damped
into=${into:-assets/flows/$mesh$suffix}
if [ -z "$spacing" ]; then
  [ "$mesh" = coarse ] && spacing=0.1 || spacing=0.05
fi
packice=${PACKICE:-target/release/packice}
[ -x "$packice" ] || { echo "error: $packice not built (cargo build --release)" >&2; exit 1; }
work=${TMPDIR:-/tmp}/packice-record/$mesh$damped
mkdir -p "$work" "$into"
# The case copy keeps its mesh between speeds (Allrun remeshes only when its inputs change).
bash coupling/Allwmake >/dev/null || { echo "error: coupling/Allwmake failed" >&2; exit 1; }
lib=$(pwd -P)/coupling/lib/libpackiceCoupling.so
# Only foam_case's tracked files: not a mesh or results a test left in the repository's.
mkdir -p "$work/case"
git ls-files -z foam_case | xargs -0 tar c | tar x -C "$work/case" --strip-components=1
# recorded OUT: whether OUT holds a run that ended cleanly (packice writes its files, the
# recording included, when it fails too).
recorded() {
  [ -f "$1/flow_U$speed.json" ] && python3 - "$1/summary.json" <<'PY'
import json, sys
try:
    ended = json.load(open(sys.argv[1]))["speeds"][0]["coupled"]["ended"]
except (OSError, ValueError, KeyError, IndexError, TypeError):
    sys.exit(1)
sys.exit(1 if ended is None or str(ended).startswith("failed") else 0)
PY
}
# run_case OUT SCENE [HELD]: this speed's coupled run of SCENE into OUT, going on from the
# latest write of a run of the same scene that stopped there (foam_case/Allrun --resume),
# else afresh (with SCENE kept in OUT as scene_given.toml, to tell later what it ran, and the
# held scene HELD as held_scene.toml, which pose it holds).
run_case() {
  local out=$1 scene=$2 held=${3:-} resume=()
  if compgen -G "$out/checkpoints/U$speed.cfd/*.ckpt" > /dev/null \
     && cmp -s "$scene" "$out/scene_given.toml" \
     && [ "$(sed -n 's/.* out=//p' "$work/case/system/runKey" 2>/dev/null)" = "$out" ]; then
    echo "   (going on from the latest write of the run stopped in $out)"
    resume=(--resume)
  else
    rm -rf "$out"
    mkdir -p "$out" && cp "$scene" "$out/scene_given.toml"
    [ -z "$held" ] || cp "$held" "$out/held_scene.toml"
  fi
  PACKICE="$(realpath "$packice")" PACKICE_COUPLING_LIB=$lib "$work/case/Allrun" \
    --mesh "$mesh" --scene "$scene" \
    --speed "$speed" --end-time "$end" --dt "$dt" --np "$np" --out "$out" --timeout 600 \
    --write-interval "${write_interval:-$end}" --side-damping "$side_damping" \
    --stabilised-turbulence "$stabilised" "${resume[@]}"
}
for run in "${runs[@]}"; do
  # packice names its files with the speed to 3 decimals (flow_U0.690.json).
  speed=$(printf '%.3f' "${run%%:*}")
  rest=${run#*:}
  end=${rest%%:*}
  dt=0.01
  [ "$rest" = "$end" ] || dt=${rest#*:}
  # Printed as Python prints it (5.0, not 5): the scene's text keys the runs made before.
  [[ "$window" =~ ^[0-9]+(\.[0-9]+)?$ && "$end" =~ ^[0-9]+(\.[0-9]+)?$ ]] \
    || { echo "error: --window $window and the end time $end must be numbers of seconds" >&2; exit 1; }
  record_after=$(python3 -c "w, e = float($window), $end; print(round(e - w, 6) if 0 < w < e else '')")
  [ -n "$record_after" ] || { echo "error: --window $window does not fit in a run to t = $end s" >&2; exit 1; }
  scene=$work/open_U$speed.toml
  "$packice" scene show quick | sed \
    -e 's/^name = "quick"/name = "quick-open-water"/' \
    -e "s/^description = .*/description = \"quick with its ice field out of the ship's path: open water for a recording\"/" \
    -e 's/^x_start_m = 7.0/x_start_m = 15.0/' \
    -e 's/^vtk = true/vtk = false/' -e 's/^png = true/png = false/' \
    -e "s/^model = \"potential\"/model = \"openfoam\"\nrecord_after_s = $record_after\nsample_spacing_m = $spacing/" > "$scene"
  grep -q '^x_start_m = 15.0' "$scene" && grep -q '^model = "openfoam"' "$scene" \
    || { echo "error: quick's scene text changed; update $0" >&2; exit 1; }
  out=$work/out_U$speed
  [ -z "$pose_from" ] || out=$pose_from/out_U$speed
  # The free run: recorded as it was asked (its window and end time), or, for --hold, any
  # that finished (only its settled pose is used).
  if [ -z "$pose_given" ] && { ! recorded "$out" || { [ "$hold" = 0 ] && ! cmp -s "$scene" "$out/scene_given.toml"; }; }; then
    [ -z "$pose_from" ] || { echo "error: no free run in $out" >&2; exit 1; }
    echo "== $speed m/s to t = $end s (step $dt s), recorded from $record_after s ($(date -u +%T))"
    run_case "$out" "$scene"
  fi
  if [ "$hold" = 1 ]; then
    # The free run's settled pose (or the one given), held from the start.
    if [ -n "$pose_given" ]; then
      heave=${pose_given%%:*} pitch=${pose_given#*:}
    else
      pose=$(python3 scripts/settled_pose.py "$out/timeseries_U$speed.csv" | tail -1)
      heave=$(sed -n 's/.*start_heave_m=\([^ ]*\).*/\1/p' <<<"$pose")
      pitch=$(sed -n 's/.*start_pitch_rad=\([^ ]*\).*/\1/p' <<<"$pose")
    fi
    [ -n "$heave" ] && [ -n "$pitch" ] || { echo "error: no settled pose from $out" >&2; exit 1; }
    held_scene=$work/held_U$speed.toml
    sed -e "s/^start_bow_x_m = \(.*\)/start_bow_x_m = \1\nstart_heave_m = $heave\nstart_pitch_rad = $pitch/" \
      -e 's/^heave = "free"/heave = "fixed"/' -e 's/^pitch = "free"/pitch = "fixed"/' \
      -e 's/^name = "quick-open-water"/name = "quick-open-water-held"/' "$scene" > "$held_scene"
    grep -q '^heave = "fixed"' "$held_scene" && grep -q '^pitch = "fixed"' "$held_scene" \
      && grep -q '^start_pitch_rad' "$held_scene" \
      || { echo "error: quick's [ship] text changed; update $0" >&2; exit 1; }
    scene=$held_scene
    out=$work/held_U$speed
    # A held run made, or begun, at another pose or to another end time is made again.
    cmp -s "$held_scene" "$out/held_scene.toml" || rm -rf "$out"
    if ! recorded "$out"; then
      echo "== $speed m/s held at heave $heave m, pitch $pitch rad, to t = $end s ($(date -u +%T))"
      run_case "$out" "$scene" "$held_scene"
    fi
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
