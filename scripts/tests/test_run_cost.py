"""Tests of scripts/run_cost.py on a run folder written here, with hand-worked figures: the
wall time split at the first woken floe, the steps in the ice, the awake floes on average and
the cost per awake floe-step."""

import json
import math
import subprocess
import sys
import pathlib

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]


def run_folder(tmp_path):
    """One speed: 1000 steps of 1 ms, samples every 0.1 s; no floe awake up to t = 0.3 s
    (wall 0.6 s), then 50 awake; 40 000 awake floe-steps in all, 10 000 of them coasting;
    10 s of wall time, 6 of them in the forces stage."""
    (tmp_path / "summary.json").write_text(json.dumps({
        "scene": "synthetic",
        "seed": 1,
        "threads": 1,
        "speeds": [{
            "speed_mps": 1.0,
            "finished": True,
            "ice_resistance_n": None,
            "open_water_resistance_n": 1.0,
            "window_s": [0.3, 1.0],
            "steps": 1000,
            "dt_s": 1e-3,
            "wall_s": 10.0,
            "floe_steps": [40000, 10000],
            "stage_seconds": {"broad_phase": 1.0, "forces": 6.0, "integrate": 2.0,
                              "checks": 0.0, "sleep": 0.5},
        }],
    }))
    rows = ["t_s,floes_awake,wall_s"]
    for k in range(1, 11):
        t = 0.1 * k
        awake = 0 if t < 0.35 else 50
        wall = 0.2 * k if t < 0.35 else 0.6 + (10.0 - 0.6) * (t - 0.3) / 0.7
        rows.append(f"{t},{awake},{wall}")
    (tmp_path / "timeseries_U1.000.csv").write_text("\n".join(rows) + "\n")
    return tmp_path


def cost(folder):
    out = subprocess.run([sys.executable, str(SCRIPTS / "run_cost.py"), str(folder), "--json"],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)[0]["speeds"][0]


def test_the_wall_time_splits_at_the_first_woken_floe(tmp_path):
    s = cost(run_folder(tmp_path))
    assert math.isclose(s["open_water_s"], 0.3)
    assert math.isclose(s["open_water_wall_s"], 0.6)
    assert math.isclose(s["ice_wall_s"], 9.4)
    # 300 of the 1000 steps in open water.
    assert s["ice_steps"] == 700


def test_the_cost_is_steps_times_awake_floes_times_cost_per_floe_step(tmp_path):
    s = cost(run_folder(tmp_path))
    # 40 000 floe-steps over 700 steps in the ice.
    assert math.isclose(s["awake_mean"], 40000 / 700)
    assert math.isclose(s["coasting_share"], 0.25)
    assert math.isclose(s["ms_per_ice_step"], 1e3 * 9.4 / 700)
    assert math.isclose(s["us_per_awake_floe_step"], 1e6 * 9.4 / 40000)
    assert math.isclose(
        s["ice_steps"] * s["awake_mean"] * s["us_per_awake_floe_step"] * 1e-6, s["ice_wall_s"])
    assert math.isclose(s["stage_share"]["forces"], 0.6)


def test_a_folder_without_a_summary_is_an_error(tmp_path):
    out = subprocess.run([sys.executable, str(SCRIPTS / "run_cost.py"), str(tmp_path)],
                         capture_output=True, text=True)
    assert out.returncode == 1
    assert "summary.json" in out.stderr
