#!/bin/bash
# Cost of the coupling per time step on the medium scratch case (about 47k cells):
#
#   coupling/tests/bench.sh [--steps N] [--jitter M] [--np NP] [--workdir DIR]
#
# Runs the case against the mock with 5 (the mock's default points), 1500 and 5000 points
# (random in the domain at z = 0.53, the calm surface there being z = 0.537; moved by up
# to M m in x and y each step, default 0.005), and prints the median over the steps after
# the first of: the solver's step (CPU time, from ExecutionTime), the forces, the sampling (and its parts) and
# the exchange, in ms. The first step (one-off set-up) is left out.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
steps=21; jitter=0.005; np=1; work=/tmp/packice-coupling-bench
while [ $# -gt 0 ]; do
    case "$1" in
        --steps) steps="$2"; shift 2 ;;
        --jitter) jitter="$2"; shift 2 ;;
        --np) np="$2"; shift 2 ;;
        --workdir) work="$2"; shift 2 ;;
        -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "bench.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
export WM_PROJECT_DIR=/usr/share/openfoam
port=$((5900 + RANDOM % 90))
"$here/tests/make_case.sh" "$work/medium" --size medium --port "$port" --steps "$steps" > "$work.make.log" 2>&1 \
    || { cat "$work.make.log"; exit 1; }
c="$work/medium/background"
if [ "$np" -gt 1 ]; then
    sed -i "s/numberOfSubdomains 2;/numberOfSubdomains $np;/; s/n (2 1 1);/n ($np 1 1);/" "$c/system/decomposeParDict"
    (cd "$c" && decomposePar -force > log.decomposePar 2>&1)
fi
printf '%-7s %9s %8s %9s %8s %8s %8s %9s\n' points step_cpu forces sampling fields grids search exchange
for n in 0 1500 5000; do
    python3 "$here/tests/mock_packice.py" --endpoint "tcp://127.0.0.1:$port" --n-points "$n" \
        --points-z 0.53 --jitter "$jitter" > "$work/mock.$n.log" 2>&1 &
    mock=$!
    sleep 0.5
    if [ "$np" -gt 1 ]; then
        (cd "$c" && mpirun --allow-run-as-root --oversubscribe -np "$np" overInterDyMFoam -parallel) > "$work/log.$n" 2>&1
    else
        (cd "$c" && overInterDyMFoam) > "$work/log.$n" 2>&1
    fi
    wait "$mock"
    python3 - "$work/log.$n" "$n" <<'EOF'
import re, statistics, sys
text = open(sys.argv[1]).read()
rows = re.findall(r"forces ([\d.e+-]+) ms, sampling ([\d.e+-]+) ms \(point fields ([\d.e+-]+), grids ([\d.e+-]+)[^,]*, search ([\d.e+-]+);.*exchange ([\d.e+-]+) ms", text)
clock = [float(x) for x in re.findall(r"^ExecutionTime = ([\d.e+-]+) s", text, re.M)]
wall = [1000 * (b - a) for a, b in zip(clock, clock[1:])]
rows = [[float(v) for v in r] for r in rows[1:]]
med = [statistics.median(col) for col in zip(*rows)]
n = int(sys.argv[2]) or 5
print(f"{n:<7d} {statistics.median(wall[1:]):9.1f} {med[0]:8.2f} {med[1]:9.2f} {med[2]:8.2f} {med[3]:8.2f} {med[4]:8.2f} {med[5]:9.2f}")
EOF
done
