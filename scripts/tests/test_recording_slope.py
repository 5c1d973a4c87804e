"""Tests of scripts/recording_slope.py on a recording written here: a planar surface with the
nodes of a 'hull' missing keeps its slope exactly from nodal differences, while the
half-step differences of renormalised heights flatten it next to the hole."""

import json
import pathlib
import sys

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(SCRIPTS))
import recording_slope  # noqa: E402


def test_a_planar_surface_keeps_its_slope_next_to_missing_nodes(tmp_path):
    nx, ny, h = 12, 9, 0.1
    a, b = 0.05, -0.02
    velocity, surface = [], []
    for j in range(ny):
        for i in range(nx):
            x, y = i * h, j * h
            hull = 0.45 <= x <= 0.75 and 0.25 <= y <= 0.55
            velocity.append(None if hull else [0.0, 0.0, 0.0])
            surface.append(None if hull else a * x + b * y)
    rec = {"grid": {"x0": 0.0, "y0": 0.0, "step": h, "nx": nx, "ny": ny},
           "mirrored": False, "velocity": velocity, "surface_z": surface}
    path = tmp_path / "flow_U1.000.json"
    path.write_text(json.dumps(rec))
    r = recording_slope.Recording(str(path))
    # Just outside the hole, in a cell with corners inside it.
    for x, y in [(0.42, 0.41), (0.61, 0.22), (0.78, 0.5)]:
        gx, gy = r.slope_nodal(x, y)
        assert abs(gx - a) < 1e-12 and abs(gy - b) < 1e-12, (x, y)
    # Today's rule is exact away from the hole, and not next to it.
    gx, gy = r.slope_before(0.15, 0.15)
    assert abs(gx - a) < 1e-12 and abs(gy - b) < 1e-12
    gx, gy = r.slope_before(0.42, 0.41)
    assert abs(gx - a) > 1e-3 or abs(gy - b) > 1e-3
