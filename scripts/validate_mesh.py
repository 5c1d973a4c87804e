#!/usr/bin/env python3
"""Independent check of packice's mesh and VTK output.

Reads each file with meshio (STL, VTU, legacy VTK) or, for VTK XML PolyData (.vtp, which meshio
does not read), with the standard library's XML parser, and reports, for every closed surface
it finds:
  - watertight: every undirected edge is used by exactly two triangles (or polygon sides);
  - oriented:   every directed edge is used once, its reverse once (consistent winding);
  - volume:     the enclosed volume by the divergence theorem (positive = outward normals).
For .vtp floe files each floe (8 points, 6 quads) is checked as its own closed box.

usage: validate_mesh.py FILE [FILE ...] [--json]
Exit status 1 when any surface is open, inconsistently oriented or inward-facing.
"""
import argparse
import json
import sys
import warnings
import xml.etree.ElementTree as ET
from collections import Counter

import numpy as np


def surface_report(points, faces):
    """Checks a list of polygons (lists of point indices) over `points`."""
    directed = Counter()
    for f in faces:
        for k in range(len(f)):
            directed[(f[k], f[(k + 1) % len(f)])] += 1
    undirected = Counter()
    for (a, b), n in directed.items():
        undirected[(min(a, b), max(a, b))] += n
    open_edges = sum(1 for n in undirected.values() if n == 1)
    non_manifold = sum(1 for n in undirected.values() if n > 2)
    same_way = sum(1 for n in directed.values() if n > 1)
    volume = 0.0
    for f in faces:
        p0 = points[f[0]]
        for k in range(1, len(f) - 1):
            volume += np.dot(p0, np.cross(points[f[k]], points[f[k + 1]])) / 6.0
    return {
        "faces": len(faces),
        "open_edges": open_edges,
        "non_manifold_edges": non_manifold,
        "edges_traversed_twice_the_same_way": same_way,
        "watertight": bool(open_edges == 0 and non_manifold == 0),
        "oriented": bool(same_way == 0),
        "volume": float(volume),
        "outward": bool(volume > 0.0),
    }


def weld(points, faces):
    """Merges bit-identical points (STL repeats each corner per triangle)."""
    index = {}
    remap = np.empty(len(points), dtype=np.int64)
    unique = []
    for i, p in enumerate(points):
        key = tuple(float(c) + 0.0 for c in p)
        if key not in index:
            index[key] = len(unique)
            unique.append(p)
        remap[i] = index[key]
    return np.array(unique), [[int(remap[i]) for i in f] for f in faces]


def read_meshio(path):
    import meshio

    with warnings.catch_warnings():
        # meshio's binary-STL size test overflows a numpy integer on ASCII files (harmless).
        warnings.simplefilter("ignore", RuntimeWarning)
        mesh = meshio.read(path)
    faces = []
    for block in mesh.cells:
        if block.type in ("triangle", "quad", "polygon"):
            faces.extend(block.data.tolist())
    points, faces = weld(np.asarray(mesh.points, dtype=float), faces)
    return [("surface", points, faces)]


def read_vtp_floes(path):
    root = ET.parse(path).getroot()
    piece = root.find("./PolyData/Piece")
    pts = np.array(piece.find("./Points/DataArray").text.split(), dtype=float).reshape(-1, 3)
    arrays = {a.get("Name"): a for a in piece.find("./Polys").findall("DataArray")}
    conn = np.array(arrays["connectivity"].text.split(), dtype=np.int64)
    offsets = np.array(arrays["offsets"].text.split(), dtype=np.int64)
    starts = np.concatenate(([0], offsets[:-1]))
    polys = [conn[s:e].tolist() for s, e in zip(starts, offsets)]
    if len(pts) % 8 or len(polys) != 6 * (len(pts) // 8):
        return [("polydata", pts, polys)]
    return [
        ("floe %d" % k, pts, polys[6 * k : 6 * k + 6]) for k in range(len(pts) // 8)
    ]


def check(path):
    surfaces = read_vtp_floes(path) if path.endswith(".vtp") else read_meshio(path)
    reports = [dict(name=name, **surface_report(p, f)) for name, p, f in surfaces]
    ok = all(r["watertight"] and r["oriented"] and r["outward"] for r in reports)
    return {"file": path, "surfaces": len(reports), "ok": ok, "reports": reports}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+")
    ap.add_argument("--json", action="store_true", help="print one JSON object per file")
    args = ap.parse_args()
    all_ok = True
    for path in args.files:
        result = check(path)
        all_ok &= result["ok"]
        if args.json:
            print(json.dumps(result if len(result["reports"]) < 50 else
                             {**result, "reports": result["reports"][:1]}))
            continue
        bad = [r for r in result["reports"] if not (r["watertight"] and r["oriented"] and r["outward"])]
        total_volume = sum(r["volume"] for r in result["reports"])
        print("%s: %d closed surface(s), %s; total volume %.9g m^3"
              % (path, result["surfaces"], "all watertight, oriented, outward" if not bad else "%d defective" % len(bad), total_volume))
        for r in bad[:5]:
            print("  %s: %d open edges, %d non-manifold edges, %d edges traversed twice the same way, volume %.6g"
                  % (r["name"], r["open_edges"], r["non_manifold_edges"], r["edges_traversed_twice_the_same_way"], r["volume"]))
    sys.exit(0 if all_ok else 1)


if __name__ == "__main__":
    main()
