#!/bin/bash
# The OpenFOAM side's own checks, against the mock peer, on scratch overset cases:
#
#   coupling/tests/run_checks.sh [--workdir DIR] [--only NAME[,NAME...]]
#
# Checks (names for --only): serial pose probes rotation parallel nopeer refuse kill killpar
# stopok stopfail baddict nofo. About 3-4 minutes on 2 cores. Needs coupling/Allwmake done,
# openfoam-examples, python3 with pyzmq and numpy. Ends with 'N passed, N failed' and exit
# status 0 when all passed.
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
work=/tmp/packice-coupling-checks
only=""
while [ $# -gt 0 ]; do
    case "$1" in
        --workdir) work="$2"; shift 2 ;;
        --only) only=",$2,"; shift 2 ;;
        -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "run_checks.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
export WM_PROJECT_DIR=/usr/share/openfoam
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$work"
tests="$here/tests"
pass=0
fail=0
port=$((5700 + RANDOM % 200))

want() { [ -z "$only" ] || [[ "$only" == *",$1,"* ]]; }
ok() { echo "PASS: $*"; pass=$((pass + 1)); }
ko() { echo "FAIL: $*"; fail=$((fail + 1)); }

newcase() {   # newcase NAME [make_case options]: a new case on a new port, in $c
    local name="$1"; shift
    port=$((port + 1))
    "$tests/make_case.sh" "$work/$name" --port "$port" "$@" > "$work/$name.make.log" 2>&1 \
        || { cat "$work/$name.make.log" >&2; return 1; }
    c="$work/$name/background"
}

startmock() {  # startmock LOG [mock options]: sets MOCK_PID
    local log="$1"; shift
    python3 "$tests/mock_packice.py" --endpoint "tcp://127.0.0.1:$port" --timeout 60 "$@" > "$log" 2>&1 &
    MOCK_PID=$!
    sleep 0.5
}

stopmock() {  # give the mock 5 s to finish by itself, then end it; sets MOCK_RC
    for _ in $(seq 1 50); do
        kill -0 "$MOCK_PID" 2>/dev/null || break
        sleep 0.1
    done
    if kill -0 "$MOCK_PID" 2>/dev/null; then
        kill "$MOCK_PID" 2>/dev/null
    fi
    wait "$MOCK_PID" 2>/dev/null
    MOCK_RC=$?
}

solve() {  # solve CASE NP LOG: runs the solver (timeout 300 s), sets SOLVE_RC, SOLVE_S
    local c="$1" np="$2" log="$3" t0
    t0=$(date +%s.%N)
    if [ "$np" -gt 1 ]; then
        (cd "$c" && { [ -d processor0 ] || decomposePar -force > log.decomposePar 2>&1; } \
            && timeout 300 mpirun --allow-run-as-root --oversubscribe -np "$np" overInterDyMFoam -parallel) > "$log" 2>&1
    else
        (cd "$c" && timeout 300 overInterDyMFoam) > "$log" 2>&1
    fi
    SOLVE_RC=$?
    SOLVE_S=$(python3 -c "import time; print(round(time.time() - $t0, 1))")
}

setentry() {  # setentry CASE ENTRY VALUE (in system/controlDict)
    (cd "$1" && foamDictionary -entry "$2" -set "$3" system/controlDict > /dev/null)
}

# --- serial: runs, sampled values have the right shapes (the mock checks), pose ---------
if want serial || want pose || want parallel; then
    newcase serial --steps 10 || exit 1
    startmock "$work/serial.mock.log" --record "$work/serial.jsonl" --velocity 0.2
    solve "$c" 1 "$work/serial.log"
    stopmock
    if [ "$SOLVE_RC" -eq 0 ] && [ "$MOCK_RC" -eq 0 ] && grep -q 'goodbye at' "$work/serial.mock.log"; then
        ok "serial: 10 coupled steps, goodbye, the mock found no protocol violation ($SOLVE_S s)"
    else
        ko "serial: solver rc $SOLVE_RC, mock rc $MOCK_RC (see $work/serial.log, $work/serial.mock.log)"
    fi
    nmoved=$(sed -n 's/.*Applying solid body motion packiceMotion to \([0-9]*\) points.*/\1/p' "$work/serial.log")
    if python3 "$tests/check_pose.py" "$c" 0.05 --velocity 0.2 --moved "${nmoved:-0}" > "$work/pose.log" 2>&1; then
        ok "pose: the zone is at the commanded translation at t = 0.05 ($(grep -o 'largest error [^;]*' "$work/pose.log"))"
    else
        ko "pose: $(cat "$work/pose.log")"
    fi
fi

# --- the samples against OpenFOAM's own probes (cellPoint) ----------------------------------
if want probes; then
    newcase probes --steps 5 || exit 1
    xy="0.05 0.1; 0.1 1.0; 1.0 0.2; 0.9 0.9"
    python3 "$tests/probes_check.py" add "$c" --xy "$xy" --z 0.5
    startmock "$work/probes.mock.log" --record "$work/probes.jsonl" \
        --points "0.05 0.1 0.5; 0.1 1.0 0.5; 1.0 0.2 0.5; 0.9 0.9 0.5"
    solve "$c" 1 "$work/probes.log"
    stopmock
    if [ "$SOLVE_RC" -eq 0 ] && python3 "$tests/probes_check.py" compare "$c" "$work/probes.jsonl" \
            --xy "$xy" --z 0.5 > "$work/probes.check.log" 2>&1; then
        ok "probes: $(cat "$work/probes.check.log")"
    else
        ko "probes: solver rc $SOLVE_RC; $(cat "$work/probes.check.log" 2>/dev/null)"
    fi
fi

# --- rotation: yaw and pitch rates -------------------------------------------------------
if want rotation; then
    newcase rotation --steps 10 || exit 1
    startmock "$work/rotation.mock.log" --velocity 0.1 --yaw-rate 0.5 --pitch-rate 0.3
    solve "$c" 1 "$work/rotation.log"
    stopmock
    if [ "$SOLVE_RC" -eq 0 ] && [ "$MOCK_RC" -eq 0 ] && python3 "$tests/check_pose.py" "$c" 0.05 --velocity 0.1 \
            --yaw-rate 0.5 --pitch-rate 0.3 > "$work/rotation.pose.log" 2>&1; then
        ok "rotation: the zone is at the commanded pose (yaw and pitch) ($(grep -o 'largest error [^;]*' "$work/rotation.pose.log")), hull_centroid follows it"
    else
        ko "rotation: solver rc $SOLVE_RC, mock rc $MOCK_RC; $(cat "$work/rotation.pose.log" 2>/dev/null)"
    fi
fi

# --- parallel: same forces and samples as serial -----------------------------------------
if want parallel; then
    newcase parallel --steps 10 || exit 1
    startmock "$work/parallel.mock.log" --record "$work/parallel.jsonl" --velocity 0.2 --expect-ranks 2
    solve "$c" 2 "$work/parallel.log"
    stopmock
    if [ "$SOLVE_RC" -eq 0 ] && [ "$MOCK_RC" -eq 0 ] \
        && python3 "$tests/compare_records.py" "$work/serial.jsonl" "$work/parallel.jsonl" \
            --force-digits 3 --sample-digits 3 > "$work/compare.log" 2>&1; then
        ok "parallel: mpirun -np 2 agrees with serial ($(grep -o 'worst relative force.*' "$work/compare.log"))"
    else
        ko "parallel: solver rc $SOLVE_RC, mock rc $MOCK_RC; $(cat "$work/compare.log" 2>/dev/null)"
    fi
fi

# --- no peer: fatal after the timeout ------------------------------------------------------
if want nopeer; then
    newcase nopeer --steps 5 --timeout 3 || exit 1
    solve "$c" 1 "$work/nopeer.log"
    msg="no reply from packice at tcp://127.0.0.1:$port within 3 s"
    if [ "$SOLVE_RC" -ne 0 ] && grep -q "$msg" "$work/nopeer.log" && ! grep -q '^Time = ' "$work/nopeer.log"; then
        ok "nopeer: no packice -> fatal '$msg', rc $SOLVE_RC, after $SOLVE_S s, no time step run"
    else
        ko "nopeer: rc $SOLVE_RC (see $work/nopeer.log)"
    fi
fi

# --- refuse: fatal with the reason ----------------------------------------------------------
if want refuse; then
    newcase refuse --steps 5 --timeout 5 || exit 1
    startmock "$work/refuse.mock.log" --refuse "mock refuses: protocol version 3 asked"
    solve "$c" 1 "$work/refuse.log"
    stopmock
    if [ "$SOLVE_RC" -ne 0 ] && grep -q 'packice refused the coupling: mock refuses: protocol version 3 asked' "$work/refuse.log" \
        && ! grep -q '^Time = ' "$work/refuse.log"; then
        ok "refuse: the solver stops before its first step, rc $SOLVE_RC, reason printed"
    else
        ko "refuse: rc $SOLVE_RC (see $work/refuse.log)"
    fi
fi

# --- killing the mock mid-run: fatal within the timeout (serial and parallel) ---------------
killcheck() {  # killcheck NAME NP
    local name="$1" np="$2" t_kill t_end
    newcase "$name" --steps 200 --timeout 4 || exit 1
    startmock "$work/$name.mock.log"
    ( solve "$c" "$np" "$work/$name.log"; echo "$SOLVE_RC" > "$work/$name.rc"; date +%s.%N > "$work/$name.end" ) &
    local solver=$!
    for _ in $(seq 1 600); do
        grep -q '^mock_packice: step 3 ' "$work/$name.mock.log" 2>/dev/null && break
        sleep 0.1
    done
    kill -9 "$MOCK_PID" 2>/dev/null
    t_kill=$(date +%s.%N)
    wait "$MOCK_PID" 2>/dev/null
    wait "$solver"
    t_end=$(cat "$work/$name.end")
    local rc; rc=$(cat "$work/$name.rc")
    local after; after=$(python3 -c "print(round($t_end - $t_kill, 1))")
    local msg="no reply from packice at tcp://127.0.0.1:$port within 4 s"
    local nmsg; nmsg=$(grep -c "$msg" "$work/$name.log")
    if [ "$rc" -ne 0 ] && [ "$nmsg" -ge "$np" ] && python3 -c "import sys; sys.exit(0 if $after < 4 + 10 else 1)"; then
        ok "$name: mock killed (-9) after step 3 -> rc $rc, '$msg' printed by $nmsg rank(s), solver gone $after s after the kill"
    else
        ko "$name: rc $rc, message $nmsg times, $after s after the kill (see $work/$name.log)"
    fi
}
want kill && killcheck kill 1
want killpar && killcheck killpar 2

# --- stop ok: fields written, exit 0; stop not ok: fatal ------------------------------------
if want stopok; then
    newcase stopok --steps 20 || exit 1
    startmock "$work/stopok.mock.log" --stop-after 4
    solve "$c" 1 "$work/stopok.log"
    stopmock
    if [ "$SOLVE_RC" -eq 0 ] && [ -f "$c/0.02/U" ] && [ ! -d "$c/0.025" ] && grep -q '^End' "$work/stopok.log"; then
        ok "stopok: stop (ok) at step 4 -> fields written at t = 0.02, rc 0"
    else
        ko "stopok: rc $SOLVE_RC, $(ls "$c")"
    fi
fi
if want stopfail; then
    newcase stopfail --steps 20 || exit 1
    startmock "$work/stopfail.mock.log" --stop-after 2 --stop-fail
    solve "$c" 1 "$work/stopfail.log"
    stopmock
    if [ "$SOLVE_RC" -ne 0 ] && grep -q 'packice stopped the run: mock: the ship left the ice' "$work/stopfail.log"; then
        ok "stopfail: stop (not ok) -> fatal with the reason, rc $SOLVE_RC"
    else
        ko "stopfail: rc $SOLVE_RC (see $work/stopfail.log)"
    fi
fi

# --- a bad dictionary stops the solver too --------------------------------------------------
if want baddict; then
    newcase baddict --steps 5 || exit 1
    setentry "$c" functions/packice/symmetry sideways
    solve "$c" 1 "$work/baddict.log"
    if [ "$SOLVE_RC" -ne 0 ] && grep -q 'symmetry must be none or y0' "$work/baddict.log" && ! grep -q '^Time = ' "$work/baddict.log"; then
        ok "baddict: 'symmetry sideways' -> fatal before the first step, rc $SOLVE_RC"
    else
        ko "baddict: rc $SOLVE_RC (see $work/baddict.log)"
    fi
    newcase baddict2 --steps 5 || exit 1
    (cd "$c" && foamDictionary -entry functions/packice/patches -remove system/controlDict > /dev/null)
    solve "$c" 1 "$work/baddict2.log"
    if [ "$SOLVE_RC" -ne 0 ] && grep -q "patches" "$work/baddict2.log" && ! grep -q '^Time = ' "$work/baddict2.log"; then
        ok "baddict: no 'patches' -> fatal before the first step, rc $SOLVE_RC"
    else
        ko "baddict: no patches: rc $SOLVE_RC (see $work/baddict2.log)"
    fi
fi

# --- packiceMotion without the function object: stops, does not run uncoupled ------------
if want nofo; then
    newcase nofo --steps 3 || exit 1
    (cd "$c" && foamDictionary -entry functions -remove system/controlDict > /dev/null)
    solve "$c" 1 "$work/nofo.log"
    if [ "$SOLVE_RC" -ne 0 ] && grep -q 'packiceMotion: no packiceCoupling function object is running' "$work/nofo.log"; then
        ok "nofo: zone on packiceMotion without packiceCoupling -> fatal at the first mesh motion, rc $SOLVE_RC"
    else
        ko "nofo: rc $SOLVE_RC (see $work/nofo.log)"
    fi
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
