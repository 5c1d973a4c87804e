"""Tests of scripts/recording_wake.py on recordings written here: the share of nodes above
the wake rule's 1 % of U, and the bands by distance from the centreline, by hand."""

import math
import pathlib
import sys

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(SCRIPTS))
import recording_wake  # noqa: E402


def recording(speed, velocity, surface=lambda x, y: 0.0):
    """A 0.1 m grid over x 0..1 m, |y| <= 2 m, velocity(x, y) and surface(x, y) at each node
    (None: none)."""
    nx, ny, step = 11, 41, 0.1
    nodes = [(step * i, -2.0 + step * j) for j in range(ny) for i in range(nx)]
    return {"grid": {"x0": 0.0, "y0": -2.0, "step": step, "nx": nx, "ny": ny},
            "velocity": [velocity(x, y) for x, y in nodes],
            "surface_z": [surface(x, y) for x, y in nodes], "speed_mps": speed}


def test_water_faster_than_one_percent_of_u_inside_a_band_is_counted_there():
    # At U = 2 m/s: 0.05 m/s (2.5 % of U) within |y| < 0.95 m, 0.01 m/s (0.5 %) beyond.
    r = recording_wake.wake_report(recording(
        2.0, lambda x, y: [0.03, -0.04, 0.0] if abs(y) < 0.95 else [0.0, 0.006, 0.008]))
    near, far = r["bands"]["0.0-0.5"], r["bands"]["1.5-2.5"]
    assert near["moving_share"] == 1.0 and abs(near["median_over_u"] - 0.025) < 1e-12
    assert far["moving_share"] == 0.0 and abs(far["median_over_u"] - 0.005) < 1e-12
    # 19 of the 41 rows move: |y| <= 0.9 m.
    assert abs(r["all"]["moving_share"] - 19 / 41) < 1e-12


def test_nodes_without_a_sample_are_left_out():
    r = recording_wake.wake_report(recording(
        1.0, lambda x, y: None if x < 0.45 else [0.5, 0.0, 0.0]))
    assert r["all"]["nodes"] == 6 * 41 and r["all"]["moving_share"] == 1.0


def test_water_that_follows_a_steady_wave_is_told_apart_from_noise():
    # A transverse wave of the ship's speed, eta = a cos(k x), k = g / U^2, with its
    # forward velocity u = g eta / U (the linearised free surface in the ship's frame).
    u_ship, a = 1.304, 0.003
    k = recording_wake.G / u_ship ** 2
    eta = lambda x, y: a * math.cos(k * x)
    r = recording_wake.wake_report(recording(
        u_ship, lambda x, y: [recording_wake.G * eta(x, y) / u_ship, 0.0, 0.0], eta))
    w = r["bands"]["1.5-2.5"]["waves"]
    assert abs(w["u_eta_correlation"] - 1.0) < 1e-9
    assert abs(w["median_u_over_g_eta_by_u"] - 1.0) < 0.05
    # The same speeds with no such surface: no correlation to speak of.
    r = recording_wake.wake_report(recording(
        u_ship, lambda x, y: [recording_wake.G * eta(x, y) / u_ship, 0.0, 0.0],
        lambda x, y: a * math.sin(3.7 * x + 11.0 * y)))
    assert abs(r["bands"]["1.5-2.5"]["waves"]["u_eta_correlation"]) < 0.5
