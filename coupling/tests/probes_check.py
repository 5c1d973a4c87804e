#!/usr/bin/env python3
"""Check packiceCoupling's samples against OpenFOAM's own `probes` function object.

    probes_check.py add CASE --xy "0.05 0.1; 0.1 1.0" --z 0.5 --surface "0.45 0.65 21"
    probes_check.py compare CASE RECORD.jsonl --xy ... --z ... --surface ...

`add` puts a `probes` function object (interpolationScheme cellPoint) into
CASE/system/controlDict at the points (x, y, z) and at the surface probes (x, y, z_k).
`compare` reads its output and the mock's --record file and checks, step by step, the
velocity at the points and surface_z computed from the probed alpha.water by
PROTOCOL.md's rule. Use points in background cells away from the moving zone (where the
background is calculated and `probes`' first cell is the right one). Exit 0 when they
agree to 1e-9.
"""

import argparse
import json
import re
import sys

import numpy as np


def parse(a):
    xy = [[float(v) for v in s.split()] for s in a.xy.split(";") if s.strip()]
    zmin, zmax, n = a.surface.split()
    zs = np.linspace(float(zmin), float(zmax), int(n))
    return xy, zs


def add(a):
    xy, zs = parse(a)
    pts = [f"({x!r} {y!r} {a.z!r})" for x, y in xy]
    for x, y in xy:
        pts += [f"({x!r} {y!r} {float(z)!r})" for z in zs]
    block = """    packiceProbesCheck
    {
        type            probes;
        libs            (sampling);
        writeControl    timeStep;
        writeInterval   1;
        fields          (U alpha.water);
        interpolationScheme cellPoint;
        probeLocations
        (
            %s
        );
    }
""" % "\n            ".join(pts)
    path = f"{a.case}/system/controlDict"
    s = open(path).read()
    i = s.rindex("}")
    open(path, "w").write(s[:i] + block + s[i:])
    return 0


def load(path, vec):
    rows = {}
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        t = round(float(line.split()[0]), 9)
        if vec:
            rows[t] = np.array([[float(v) for v in s.split()] for s in re.findall(r"\(([^)]*)\)", line)])
        else:
            rows[t] = np.array([float(v) for v in line.split()[1:]])
    return rows


def compare(a):
    xy, zs = parse(a)
    m, nz = len(xy), len(zs)
    U = load(f"{a.case}/postProcessing/packiceProbesCheck/0/U", True)
    A = load(f"{a.case}/postProcessing/packiceProbesCheck/0/alpha.water", False)
    worst_u = worst_z = 0.0
    steps = 0
    for line in open(a.record):
        r = json.loads(line)
        if r.get("type") != "step":
            continue
        t = round(r["time"], 9)
        u = np.array(r["velocity"][:m], dtype=float)
        worst_u = max(worst_u, float(np.abs(u - U[t][:m]).max()))
        for j in range(m):
            al = A[t][m + nz * j: m + nz * (j + 1)]
            zsurf = zs[-1] if np.all(al >= 0.5) else zs[0]
            for k in range(nz - 1):
                if (al[k] >= 0.5) != (al[k + 1] >= 0.5):
                    zsurf = zs[k] + (0.5 - al[k]) * (zs[k + 1] - zs[k]) / (al[k + 1] - al[k])
                    break
            worst_z = max(worst_z, abs(zsurf - r["surface_z"][j]))
        steps += 1
    ok = steps > 0 and worst_u < 1e-9 and worst_z < 1e-9
    print(f"probes_check: {steps} steps, {m} points: largest |velocity - probes| {worst_u:.3g} m/s,"
          f" largest |surface_z - from probed alpha| {worst_z:.3g} m: {'OK' if ok else 'FAILED'}")
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["add", "compare"])
    ap.add_argument("case")
    ap.add_argument("record", nargs="?")
    ap.add_argument("--xy", default="0.05 0.1; 0.1 1.0")
    ap.add_argument("--z", type=float, default=0.5)
    ap.add_argument("--surface", default="0.45 0.65 21")
    a = ap.parse_args()
    return add(a) if a.what == "add" else compare(a)


if __name__ == "__main__":
    sys.exit(main())
