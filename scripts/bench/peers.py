#!/usr/bin/env python3
"""packice against LIGGGHTS on the peer scenes, in the same run on the same machine.

    python3 scripts/bench/peers.py [--packice target/release/packice] [--n 50000]
        [--scenes settle dense] [--threads 1 2] [--repeats 5] [--work DIR] [--json FILE]

For each scene and thread count it runs `packice bench --data FILE --threads T --json` and
LIGGGHTS (`liggghts`, Debian's package, with `scripts/bench/peer.liggghts`; `mpirun -np T` for
T > 1) one after the other, `--repeats` times, interleaved so that a change in the machine's
load falls on both, and prints the median loop times, the particle-steps per second and their
ratio as a Markdown table, with each engine's end state (kinetic energies) as the check that
the same physics ran. The scene files are written by `gen_scene.py` into `--work` when absent.

Only the standard library; LIGGGHTS is not installed by CI (`apt-get install liggghts`).
"""

import argparse
import json
import re
import shutil
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
STEPS = 2000
LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps")


def box(data: Path) -> dict:
    """The box faces of a LAMMPS data file's header."""
    faces = {}
    with data.open() as f:
        for line in f:
            parts = line.split()
            for lo, hi in (("xlo", "xhi"), ("ylo", "yhi"), ("zlo", "zhi")):
                if parts[2:4] == [lo, hi]:
                    faces[lo], faces[hi] = parts[0], parts[1]
            if line.strip() == "Atoms":
                break
    missing = {"xlo", "xhi", "ylo", "yhi", "zlo"} - faces.keys()
    if missing:
        sys.exit(f"{data}: no {', '.join(sorted(missing))} in the header")
    return faces


def liggghts(data: Path, threads: int) -> tuple[float, float, float]:
    """LIGGGHTS' timed loop (s) and its end state (translational, rotational KE, J)."""
    faces = box(data)
    cmd = ["liggghts", "-in", str(HERE / "peer.liggghts"), "-log", "none", "-var", "data", str(data)]
    for k in ("xlo", "xhi", "ylo", "yhi", "zlo"):
        cmd += ["-var", k, faces[k]]
    if threads > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(threads)] + cmd
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    loops = [(float(t), int(n)) for t, n in LOOP.findall(out)]
    timed = [t for t, n in loops if n == STEPS]
    state = re.search(rf"^\s+{STEPS + 1}\s+\d+\s+(\S+)\s+(\S+)\s*$", out, re.M)
    if not timed or not state:
        sys.exit(f"LIGGGHTS printed no timed loop of {STEPS} steps:\n{out[-2000:]}")
    return timed[0], float(state.group(1)), float(state.group(2))


def packice(exe: str, data: Path, threads: int) -> tuple[float, float, float]:
    """packice's timed loop (s) and its end state."""
    cmd = [exe, "bench", "--data", str(data), "--threads", str(threads), "--json"]
    r = json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
    return r["loop_s"], r["translational_ke_j"], r["rotational_ke_j"]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--packice", default="target/release/packice")
    p.add_argument("--n", type=int, default=50000, help="spheres per scene")
    p.add_argument("--scenes", nargs="+", default=["settle", "dense"])
    p.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--work", type=Path, default=Path("bench-cache/peers"))
    p.add_argument("--json", type=Path, help="also write the figures here")
    a = p.parse_args()
    if shutil.which("liggghts") is None:
        sys.exit("liggghts is not installed (Debian: apt-get install liggghts)")
    a.work.mkdir(parents=True, exist_ok=True)
    rows = []
    for scene in a.scenes:
        data = a.work / f"{scene}-{a.n}.data"
        if not data.exists():
            subprocess.run(
                [sys.executable, str(HERE / "gen_scene.py"), scene, str(a.n), str(data)], check=True
            )
        for threads in a.threads:
            ours, theirs = [], []
            for _ in range(a.repeats):
                ours.append(packice(a.packice, data, threads))
                theirs.append(liggghts(data, threads))
            t_ours = statistics.median(r[0] for r in ours)
            t_theirs = statistics.median(r[0] for r in theirs)
            rows.append(
                {
                    "scene": scene,
                    "n": a.n,
                    "threads": threads,
                    "packice_loop_s": t_ours,
                    "liggghts_loop_s": t_theirs,
                    "packice_mps": a.n * STEPS / t_ours / 1e6,
                    "liggghts_mps": a.n * STEPS / t_theirs / 1e6,
                    "ratio": t_theirs / t_ours,
                    "packice_loops_s": [r[0] for r in ours],
                    "liggghts_loops_s": [r[0] for r in theirs],
                    "packice_ke_j": ours[0][1:],
                    "liggghts_ke_j": theirs[0][1:],
                }
            )
            r = rows[-1]
            print(
                f"{scene} {a.n} on {threads}: packice {t_ours:.3f} s, LIGGGHTS {t_theirs:.3f} s "
                f"(medians of {a.repeats}), ratio {r['ratio']:.2f}",
                file=sys.stderr,
            )
    print(
        "| scene | threads | packice (M particle-steps/s) | LIGGGHTS (M particle-steps/s) | ratio "
        "| KE packice (J) | KE LIGGGHTS (J) |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['scene']} | {r['threads']} | {r['packice_mps']:.1f} | {r['liggghts_mps']:.1f} "
            f"| {r['ratio']:.2f} | {r['packice_ke_j'][0]:.4f}, {r['packice_ke_j'][1]:.5f} "
            f"| {r['liggghts_ke_j'][0]:.4f}, {r['liggghts_ke_j'][1]:.5f} |"
        )
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
