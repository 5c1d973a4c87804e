"""Tests of scripts/recording_surface.py on a recording written here: a planar surface's
slope by hand, and a node at the probes' bound counted and its wall of water seen."""

import pathlib
import sys

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(SCRIPTS))
import recording_surface  # noqa: E402


def recording(eta):
    """A 0.1 m grid over x 3..6 m, |y| <= 1 m, eta(x, y) at each node (None: no sample)."""
    nx, ny, step = 31, 21, 0.1
    z = [eta(3.0 + step * i, -1.0 + step * j) for j in range(ny) for i in range(nx)]
    return {"grid": {"x0": 3.0, "y0": -1.0, "step": step, "nx": nx, "ny": ny},
            "surface_z": z, "hull": {"length_m": 5.0}}


def test_a_planar_surface_has_its_slope_everywhere():
    # eta = 0.03 x - 0.04 y: |grad eta| = 0.05; a "hull" of missing nodes at x < 3.5.
    r = recording_surface.surface_report(recording(
        lambda x, y: None if x < 3.45 else 0.03 * x - 0.04 * y - 0.15))
    assert r["nodes_at_probe_bound"] == 0
    for ring in r["rings"].values():
        assert abs(ring["mean"] - 0.05) < 1e-9 and abs(ring["max"] - 0.05) < 1e-9


def test_a_node_at_the_probe_bound_is_counted_and_its_slope_seen():
    # Still water but one node reported at the top of the probes (0.1 m), 0.1 m from a
    # missing node: its neighbours see (0.1 - 0) / 0.2 = 0.5.
    def eta(x, y):
        if abs(x - 4.5) < 1e-9 and abs(y) < 1e-9:
            return None
        if abs(x - 4.6) < 1e-9 and abs(y) < 1e-9:
            return 0.1
        return 0.0
    r = recording_surface.surface_report(recording(eta))
    assert r["nodes_at_probe_bound"] == 1
    assert abs(r["largest_slope"] - 0.5) < 1e-12
