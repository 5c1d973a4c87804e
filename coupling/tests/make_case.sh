#!/bin/bash
# Build a scratch overset case for testing libpackiceCoupling.so: the tutorial
# multiphase/overInterDyMFoam/floatingBody of openfoam-examples, coarsened, with its
# body zone moved by packiceMotion and the function object packiceCoupling.
#
#   coupling/tests/make_case.sh CASE_DIR [--size small|medium] [--port PORT]
#                               [--timeout S] [--steps N] [--dt DT]
#
# small: about 26k cells (tests); medium: about 45k cells (timings).
# The case is in CASE_DIR/background; run it with
#   cd CASE_DIR/background && overInterDyMFoam
# Needs: openfoam, openfoam-examples, coupling/lib/libpackiceCoupling.so built.
set -euo pipefail

usage() { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; }

[ $# -ge 1 ] || { usage; exit 2; }
case "$1" in -h|--help) usage; exit 0 ;; esac
dir="$1"; shift
size=small; port=5555; timeout=10; steps=20; dt=0.005
while [ $# -gt 0 ]; do
    case "$1" in
        --size) size="$2"; shift 2 ;;
        --port) port="$2"; shift 2 ;;
        --timeout) timeout="$2"; shift 2 ;;
        --steps) steps="$2"; shift 2 ;;
        --dt) dt="$2"; shift 2 ;;
        -h|--help) usage; exit 0 ;;
        *) echo "make_case.sh: unknown option $1" >&2; exit 2 ;;
    esac
done

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
lib="$here/lib/libpackiceCoupling.so"
[ -f "$lib" ] || { echo "make_case.sh: $lib not built (run coupling/Allwmake)" >&2; exit 1; }
tut=/usr/share/doc/openfoam-examples/examples/multiphase/overInterDyMFoam/floatingBody
[ -d "$tut" ] || { echo "make_case.sh: $tut missing (apt-get install openfoam-examples)" >&2; exit 1; }
export WM_PROJECT_DIR=/usr/share/openfoam

case "$size" in
    small)  bg="30 30 26"; body="16 16 19" ;;
    medium) bg="36 36 31"; body="19 19 22" ;;
    *) echo "make_case.sh: --size small|medium" >&2; exit 2 ;;
esac

rm -rf "$dir"
mkdir -p "$dir"
cp -r "$tut/." "$dir/"
find "$dir" -name '*.gz' -exec gunzip -f {} +
chmod -R u+w "$dir"
endtime="$(python3 -c "print(round($steps*$dt, 10))")"

run() {   # run APP [ARGS] in the current folder, into log.APP
    local app="$1"; shift
    "$app" "$@" > "log.$app" 2>&1 || { echo "make_case.sh: $app failed, see $PWD/log.$app" >&2; tail -n 20 "log.$app" >&2; exit 1; }
}

# --- the body mesh
(
    cd "$dir/floatingBody"
    sed -i "s/hex (0 1 2 3 4 5 6 7) (40 40 45)/hex (0 1 2 3 4 5 6 7) ($body)/" system/blockMeshDict
    run blockMesh
    run topoSet
    run subsetMesh -overwrite c0 -patch floatingObject
)

# --- the background, merged, zones, fields
cd "$dir/background"
sed -i "s/hex (0 1 2 3 4 5 6 7) (80 80 70)/hex (0 1 2 3 4 5 6 7) ($bg)/" system/blockMeshDict
run blockMesh
run mergeMeshes . ../floatingBody -overwrite
cat > system/topoSetDict <<'EOF'
FoamFile { version 2.0; format ascii; class dictionary; object topoSetDict; }
actions
(
    { name c0; type cellSet; action new; source regionToCell; insidePoints ((0.1 0.1 0.1)); }
    { name c1; type cellSet; action new; source cellToCell; set c0; }
    { name c1; type cellSet; action invert; }
    { name hullZone; type cellZoneSet; action new; source setToCellZone; set c1; }
);
EOF
run topoSet
rm -rf 0 && cp -r 0.orig 0
run setFields

cat > constant/turbulenceProperties <<'EOF'
FoamFile { version 2.0; format ascii; class dictionary; object turbulenceProperties; }
simulationType laminar;
EOF

cat > constant/dynamicMeshDict <<EOF
FoamFile { version 2.0; format ascii; class dictionary; object dynamicMeshDict; }
motionSolverLibs ("$lib");
dynamicFvMesh   dynamicOversetFvMesh;
solver          multiSolidBodyMotionSolver;
multiSolidBodyMotionSolverCoeffs
{
    hullZone
    {
        solidBodyMotionFunction packiceMotion;
    }
}
EOF

sed -i 's/method          cellVolumeWeight;/method          inverseDistance;/' system/fvSchemes

cat > system/controlDict <<EOF
FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }
libs            (overset "$lib");
application     overInterDyMFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         $endtime;
deltaT          $dt;
writeControl    timeStep;
writeInterval   $steps;
purgeWrite      0;
writeFormat     ascii;
writePrecision  12;
writeCompression off;
timeFormat      general;
timePrecision   8;
runTimeModifiable no;
adjustTimeStep  no;
maxCo           1.5;
maxAlphaCo      2.0;
maxDeltaT       1;
functions
{
    packice
    {
        type        packiceCoupling;
        libs        ("$lib");
        endpoint    "tcp://127.0.0.1:$port";
        timeout     $timeout;
        patches     (floatingObject);
        symmetry    none;
        rho         rho;
        alpha       alpha.water;
    }
}
EOF

cat > system/decomposeParDict <<'EOF'
FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }
numberOfSubdomains 2;
method          hierarchical;
coeffs { n (2 1 1); }
EOF

ncells="$(checkMesh -constant 2>/dev/null | awk '/^ *cells:/ {print $2; exit}')"
echo "make_case.sh: case in $dir/background ($ncells cells, $steps steps of $dt s, port $port)"
