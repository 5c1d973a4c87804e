"""Tests of scripts/force_stats.py on a run folder written here: the window's mean and 95 %
interval by block averaging as the run computes them (src/stats.rs), worked out by hand,
and the selection of a stretch of bow positions."""

import json
import math
import subprocess
import sys
import pathlib

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]
# Student's t at 97.5 % (tables): 9 and 4 degrees of freedom.
T9, T4 = 2.262157, 2.776445


def run_folder(tmp_path, n):
    """A run of one speed whose force is 0, 1, ..., n - 1 N at the bow 20.0, 20.1, ... m."""
    window = [0.0, 0.001 * (n - 1)]
    (tmp_path / "summary.json").write_text(json.dumps({
        "scene": "synthetic",
        "speeds": [{"speed_mps": 1.0, "window_s": window, "finished": True}],
    }))
    rows = ["t_s,ice_fx_n,bow_x_m"]
    rows += [f"{0.001 * i},{-float(i)},{20.0 + 0.1 * i}" for i in range(n)]
    (tmp_path / "timeseries_U1.000.csv").write_text("\n".join(rows) + "\n")
    return tmp_path


def stats(folder, *args):
    out = subprocess.run([sys.executable, str(SCRIPTS / "force_stats.py"), str(folder),
                          "--json", *args], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)[0]


def test_the_window_is_block_averaged_as_the_run_does(tmp_path):
    # 25 samples: 10 blocks of 2, the first 5 samples left out; the block means are
    # 5.5, 7.5, ..., 23.5, whose standard deviation is 2 sqrt(55 / 6).
    r = stats(run_folder(tmp_path, 25))
    assert r["samples"] == 25
    assert math.isclose(r["mean_n"], 14.5, rel_tol=1e-12)
    expected = T9 * 2.0 * math.sqrt(55.0 / 6.0) / math.sqrt(10.0)
    assert math.isclose(r["ci95_n"], expected, rel_tol=1e-6)
    assert r["max_n"] == 24.0


def test_a_stretch_of_bow_positions_takes_only_its_rows(tmp_path):
    # The bow at 21-22 m: samples 10 to 19, 5 blocks of 2 with means 10.5, ..., 18.5.
    r = stats(run_folder(tmp_path, 25), "--bow", "21", "22")
    assert r["samples"] == 10
    assert math.isclose(r["mean_n"], 14.5, rel_tol=1e-12)
    assert math.isclose(r["ci95_n"], T4 * math.sqrt(10.0) / math.sqrt(5.0), rel_tol=1e-6)
    assert math.isclose(r["window_s"][0], 0.010) and math.isclose(r["window_s"][1], 0.019)


def test_too_few_samples_have_no_interval(tmp_path):
    r = stats(run_folder(tmp_path, 3))
    assert r["ci95_n"] is None
    assert math.isclose(r["mean_n"], 1.0)
