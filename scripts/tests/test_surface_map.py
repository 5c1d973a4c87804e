"""Tests of scripts/surface_map.py's surface: a mirrored recording drawn on both sides of the
centreline from its y >= 0 rows (whatever rows its grid has below y = 0), heights in mm, and
nodes without water blank."""

import pathlib
import sys

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(SCRIPTS))
import surface_map  # noqa: E402


def recording(y0, ny, mirrored):
    nx, step = 3, 0.1
    nodes = [(i, j) for j in range(ny) for i in range(nx)]
    eta = [0.001 * (i + 10 * j) for i, j in nodes]
    velocity = [[0.0, 0.0, 0.0] for _ in nodes]
    velocity[0] = None  # node (0, 0): no water
    return {"grid": {"x0": 0.0, "y0": y0, "step": step, "nx": nx, "ny": ny},
            "surface_z": eta, "velocity": velocity, "mirrored": mirrored}


def test_a_half_grid_is_mirrored_about_the_centreline():
    xs, ys, rows = surface_map.surface(recording(0.0, 3, True))
    assert [round(y, 9) for y in ys] == [-0.2, -0.1, 0.0, 0.1, 0.2]
    assert rows[0] == rows[4] and rows[1] == rows[3]
    assert rows[2][0] is None and abs(rows[2][1] - 1.0) < 1e-12  # mm
    assert abs(rows[4][2] - 22.0) < 1e-12


def test_rows_below_the_centreline_of_a_mirrored_grid_are_replaced_by_the_mirror():
    xs, ys, rows = surface_map.surface(recording(-0.2, 5, True))
    assert [round(y, 9) for y in ys] == [-0.2, -0.1, 0.0, 0.1, 0.2]
    assert rows[0] == rows[4] and abs(rows[4][0] - 40.0) < 1e-12


def test_a_whole_grid_is_drawn_as_it_is():
    xs, ys, rows = surface_map.surface(recording(-0.1, 3, False))
    assert [round(y, 9) for y in ys] == [-0.1, 0.0, 0.1]
    assert rows[0][0] is None and abs(rows[2][1] - 21.0) < 1e-12
