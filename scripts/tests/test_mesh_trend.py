"""Tests of scripts/mesh_trend.py on study folders written here: three levels whose ice
resistance is L + C h^p on every field (plus what the field adds, the same on every level)
give back the order p and the limit L, for a constant and a varying refinement ratio; a
change within its interval over the fields, and changes of opposite sign, are refused with
the reason."""

import json
import math
import pathlib
import subprocess
import sys

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(SCRIPTS))
import mesh_trend  # noqa: E402

FIELD = {1: 0.0, 2: 3.0, 3: -2.0, 4: 1.5}
# The limit is that of the mean over the fields.
FIELD_MEAN = sum(FIELD.values()) / len(FIELD)


def write_study(folder, levels, jitter=None):
    """levels: {value: f(h)}; run seed s of value v is f + FIELD[s] (+ jitter(v, s))."""
    (folder / "results").mkdir(parents=True)
    for value, f in levels.items():
        for seed, offset in FIELD.items():
            extra = jitter(value, seed) if jitter else 0.0
            run = {"value": value, "seed": seed, "speed_mps": 1.304,
                   "ice_resistance_n": {"mean": f + offset + extra, "ci95": 1.0, "blocks": 10}}
            name = f"flow={value.replace(':', '_').replace('/', '_')}_seed{seed}.json"
            (folder / "results" / name).write_text(json.dumps(run))
    return folder


def power_law(h, limit=10.0, c=4000.0, p=2.0):
    return limit + c * h ** p


def test_a_known_order_and_limit_come_back_for_a_constant_ratio(tmp_path):
    hs = {"coarse": 0.05, "medium": 0.025, "fine": 0.0125}
    write_study(tmp_path, {v: power_law(h) for v, h in hs.items()})
    out = mesh_trend.trend(mesh_trend.read_runs([tmp_path]), list(hs.items()))
    rich = out["richardson"]
    assert rich is not None, out["note"]
    assert math.isclose(rich["order"], 2.0, rel_tol=1e-9)
    assert math.isclose(rich["limit_n"], 10.0 + FIELD_MEAN, rel_tol=1e-9)
    # The field offsets cancel in the paired changes: 4000 (0.025^2 - 0.05^2) = -7.5 N.
    assert math.isclose(out["changes"][0]["mean_n"], -7.5, rel_tol=1e-9)
    assert out["changes"][0]["ci95_n"] < 1e-9


def test_a_varying_ratio_is_solved_by_the_fixed_point(tmp_path):
    hs = {"coarse": 0.05, "medium": 0.03, "fine": 0.0125}
    write_study(tmp_path, {v: power_law(h, p=1.5, c=300.0) for v, h in hs.items()})
    out = mesh_trend.trend(mesh_trend.read_runs([tmp_path]), list(hs.items()))
    rich = out["richardson"]
    assert rich is not None, out["note"]
    assert math.isclose(rich["order"], 1.5, rel_tol=1e-7)
    assert math.isclose(rich["limit_n"], 10.0 + FIELD_MEAN, rel_tol=1e-7)


def test_a_change_within_the_spread_of_the_fields_is_refused(tmp_path):
    hs = {"coarse": 0.05, "medium": 0.025, "fine": 0.0125}
    # A field-to-field scatter of +-4 N on the finest level swamps its 1.9 N change.
    noise = lambda v, s: (4.0 if s % 2 else -4.0) if v == "fine" else 0.0  # noqa: E731
    write_study(tmp_path, {v: power_law(h) for v, h in hs.items()}, jitter=noise)
    out = mesh_trend.trend(mesh_trend.read_runs([tmp_path]), list(hs.items()))
    assert out["richardson"] is None
    assert "not resolved by these fields" in out["note"]


def test_changes_of_opposite_sign_are_refused_as_oscillating(tmp_path, capsys):
    write_study(tmp_path, {"coarse": 20.0, "medium": 10.0, "fine": 14.0})
    code = mesh_trend.main([str(tmp_path), "--level", "coarse=0.05", "--level", "medium=0.025",
                            "--level", "fine=0.0125"])
    assert code == 0
    assert "differ in sign" in capsys.readouterr().out


def test_changes_that_grow_on_refinement_are_refused_as_diverging(tmp_path):
    # -1 N from the coarsest to the middle level, then -2 N to the finest, at a ratio of 2:
    # Celik's absolute value alone would give an order of 1 and a limit.
    write_study(tmp_path, {"coarse": 20.0, "medium": 19.0, "fine": 17.0})
    out = mesh_trend.trend(mesh_trend.read_runs([tmp_path]),
                           [("coarse", 0.05), ("medium", 0.025), ("fine", 0.0125)])
    assert out["richardson"] is None
    assert "do not shrink on refinement" in out["note"]


def test_one_common_field_prints_the_note_rather_than_failing(tmp_path, capsys):
    write_study(tmp_path, {"coarse": 20.0, "medium": 19.0, "fine": 17.0})
    for f in (tmp_path / "results").glob("*seed[234].json"):
        if "fine" in f.name:
            f.unlink()
    code = mesh_trend.main([str(tmp_path), "--level", "coarse=0.05", "--level", "medium=0.025",
                            "--level", "fine=0.0125"])
    assert code == 0
    assert "on at least two common fields" in capsys.readouterr().out


def test_a_malformed_level_is_refused_with_a_message(tmp_path):
    write_study(tmp_path, {"coarse": 20.0})
    out = subprocess.run([sys.executable, str(SCRIPTS / "mesh_trend.py"), str(tmp_path),
                          "--level", "coarse=big"], capture_output=True, text=True)
    assert out.returncode == 1
    assert "--level wants VALUE=H" in out.stderr
    same = subprocess.run([sys.executable, str(SCRIPTS / "mesh_trend.py"), str(tmp_path),
                           "--level", "coarse=0.05", "--level", "fine=0.05"],
                          capture_output=True, text=True)
    assert same.returncode == 1
    assert "the same cell size" in same.stderr
