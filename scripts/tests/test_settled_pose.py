"""Tests of scripts/settled_pose.py on time series written here: a damped oscillation about a
known value, held at its start for the ramp, gives back that value, its period and damping."""

import csv
import math
import pathlib
import sys

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(SCRIPTS))
import settled_pose  # noqa: E402


def write_series(path, heave, pitch, hold_s=0.5, end_s=3.0, dt=0.01):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "bow_x_m", "heave_m", "pitch_rad"])
        for k in range(1, round(end_s / dt) + 1):
            t = k * dt
            s = max(0.0, t - hold_s)
            w.writerow([t, 6.0, heave(s), pitch(s)])


def damped(c, period, zeta):
    w = 2 * math.pi / period
    lam = zeta * w / math.sqrt(1 - zeta * zeta)
    # Released from rest at 0: x(0) = 0, x'(0) = 0.
    a = -c
    b = a * lam / w
    return lambda s: c + math.exp(-lam * s) * (a * math.cos(w * s) + b * math.sin(w * s))


def test_a_damped_swing_released_at_the_ramps_end_settles_where_it_was_made_to(tmp_path):
    path = tmp_path / "timeseries_U1.304.csv"
    write_series(path, damped(-0.0105, 2.0, 0.2), damped(0.002, 1.8, 0.15))
    got = settled_pose.settled(str(path))
    h, p = got["heave_m"], got["pitch_rad"]
    assert abs(h["c"] + 0.0105) < 1e-6 and abs(h["period_s"] - 2.0) < 1e-3
    assert abs(h["zeta"] - 0.2) < 1e-3 and h["free_from_s"] == 0.5
    assert abs(p["c"] - 0.002) < 1e-7 and abs(p["period_s"] - 1.8) < 1e-3
    # The last period's mean is the cruder estimate: off by the swing's remainder.
    assert abs(h["last_period_mean"] + 0.0105) < 2e-3


def test_a_quantity_held_throughout_is_refused(tmp_path):
    path = tmp_path / "timeseries_U1.304.csv"
    write_series(path, lambda s: 0.0, damped(0.002, 1.8, 0.15))
    try:
        settled_pose.settled(str(path))
    except SystemExit as e:
        assert "heave_m is held" in str(e)
    else:
        raise AssertionError("a held heave was fitted")
