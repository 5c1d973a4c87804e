"""Tests of scripts/cfd_open_water.py on a cfd_U*.csv written here: the window's resistance
(block averaged as the run's summary), its parts, its range, the cost of a step and the
nodes not in water, worked out by hand; a folder without a CFD log is refused."""

import math
import pathlib
import subprocess
import sys

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(SCRIPTS))
import cfd_open_water  # noqa: E402

# Student's t at 97.5 % (tables), 9 degrees of freedom.
T9 = 2.262157
HEADER = ("t_s,dt_s,fx_pressure_n,fx_viscous_n,wait_s,nodes_asked,nodes_not_water,"
          "max_extra_depth_m")


def write_log(folder, n=40, dt=0.05):
    """Step k (t = dt k, k = 1..n): pressure -k N, viscous -1 N (a resistance of k + 1 N),
    2 s of waiting, k % 4 of 100 nodes not in water, lowered 0.001 k m at most."""
    rows = [HEADER]
    rows += [f"{dt * k},{dt},{-float(k)},-1.0,2.0,100,{k % 4},{0.001 * k}"
             for k in range(1, n + 1)]
    (folder / "cfd_U1.304.csv").write_text("\n".join(rows) + "\n")
    return folder


def test_the_last_second_is_block_averaged_with_its_parts(tmp_path):
    r = cfd_open_water.open_water(write_log(tmp_path) / "cfd_U1.304.csv")
    # The last second: t = 1.0 .. 2.0 s, steps 20..40 (21 steps; 10 blocks of 2, the first
    # step left out), resistances 22..41 N over the blocks: block means 22.5, 24.5, .., 40.5.
    assert r["cfd_steps"] == 21
    assert r["window_s"] == [1.0, 2.0]
    assert math.isclose(r["resistance_n"], 31.5, rel_tol=1e-12)
    block_sd = 2.0 * math.sqrt(55.0 / 6.0)
    assert math.isclose(r["ci95_n"], T9 * block_sd / math.sqrt(10.0), rel_tol=1e-6)
    assert r["range_n"] == [21.0, 41.0]
    assert math.isclose(r["pressure_n"], 30.0, rel_tol=1e-12)
    assert math.isclose(r["viscous_n"], 1.0, rel_tol=1e-12)
    assert r["s_per_cfd_step"] == 2.0
    assert r["not_in_water_pct"] == [0.0, 3.0]
    assert math.isclose(r["deepest_lowering_m"], 0.040, rel_tol=1e-12)


def test_a_window_given_is_the_one_used(tmp_path):
    r = cfd_open_water.open_water(write_log(tmp_path) / "cfd_U1.304.csv", 0.5, 0.7)
    # Steps 10..14: resistances 11..15 N (2 blocks of 2, the first left out: 12.5 and 14.5).
    assert r["cfd_steps"] == 5
    assert math.isclose(r["resistance_n"], 13.5, rel_tol=1e-12)


def test_a_folder_without_a_cfd_log_is_refused_with_a_message(tmp_path):
    out = subprocess.run([sys.executable, str(SCRIPTS / "cfd_open_water.py"), str(tmp_path)],
                         capture_output=True, text=True)
    assert out.returncode == 1
    assert "holds no cfd_U*.csv" in out.stderr
