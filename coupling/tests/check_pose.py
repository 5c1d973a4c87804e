#!/usr/bin/env python3
"""Check that the moving zone of a case sits at the pose mock_packice.py commanded.

    check_pose.py CASE TIME --velocity 0.2 [--yaw-rate R] [--pitch-rate Q]
                  [--centre0 "0.5 0.5 0.4"] [--moved N]

Reads CASE/constant/polyMesh/points (the rest positions x0) and CASE/TIME/polyMesh/points
(written by the solver), and checks, with the pose of PROTOCOL.md's formula at TIME
(c = centre0 + v t, angles = rates t, R = Rz(yaw) Ry(pitch) Rx(roll)):
every point that moved is at c + R (x0 - centre0) to 1e-9 m, and (with --moved) that N
points moved. Exit status 0 when it holds.
"""

import argparse
import re
import sys

import numpy as np


def read_points(path):
    text = open(path).read()
    body = text[text.index("}") + 1:] if "FoamFile" in text else text
    m = re.search(r"(\d+)\s*\(", body)
    n = int(m.group(1))
    nums = re.findall(r"\(([^()]*)\)", body[m.end() - 1:])
    pts = np.array([[float(v) for v in s.split()] for s in nums[:n]])
    assert pts.shape == (n, 3), pts.shape
    return pts


def rotation(a):
    r, p, y = a
    Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case")
    ap.add_argument("time")
    ap.add_argument("--velocity", type=float, default=0.2)
    ap.add_argument("--yaw-rate", type=float, default=0.0)
    ap.add_argument("--pitch-rate", type=float, default=0.0)
    ap.add_argument("--centre0", default="0.5 0.5 0.4")
    ap.add_argument("--moved", type=int, default=0)
    a = ap.parse_args()

    x0 = read_points(f"{a.case}/constant/polyMesh/points")
    x = read_points(f"{a.case}/{a.time}/polyMesh/points")
    t = float(a.time)
    c0 = np.array([float(v) for v in a.centre0.split()])
    c = c0 + np.array([a.velocity, 0, 0]) * t
    R = rotation(np.array([0.0, a.pitch_rate, a.yaw_rate]) * t)
    expected = c + (x0 - c0) @ R.T
    moved = np.linalg.norm(x - x0, axis=1) > 1e-12
    err = np.linalg.norm(x[moved] - expected[moved], axis=1)
    still = np.linalg.norm(x[~moved] - expected[~moved], axis=1)
    print(f"check_pose: t = {t}: {moved.sum()} of {len(x)} points moved; "
          f"largest error {err.max() if err.size else float('nan'):.3g} m; "
          f"displacement {np.mean(x[moved] - x0[moved], axis=0) if moved.any() else 0}")
    ok = moved.any() and err.max() < 1e-9
    if a.moved and moved.sum() != a.moved:
        print(f"check_pose: expected {a.moved} moved points")
        ok = False
    if still.size and still.min() < 1e-12 and not np.allclose(c, c0) and moved.sum() == 0:
        ok = False
    print("check_pose: OK" if ok else "check_pose: FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
