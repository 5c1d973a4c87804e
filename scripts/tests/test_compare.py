"""Tests of scripts/compare.py and scripts/ice_formulas.py on the fixture runs in
fixtures/ (two `quick` fields, seeds 1 and 2, at 0.997 and 1.304 m/s; see fixtures/README.md):
the numbers it prints and writes against values worked out here by hand, the figures, the
comparisons it reports as impossible, and clear errors (no traceback) on bad input."""

import csv
import json
import math
import pathlib
import subprocess
import sys

import pytest

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]
FIXTURES = pathlib.Path(__file__).resolve().parent / "fixtures"
SEED1 = FIXTURES / "quick_seed1"
SEED2 = FIXTURES / "quick_seed2"
G = 9.80665
# t(0.975) at one degree of freedom: the Cauchy's quantile tan(pi (0.975 - 1/2)) = 12.7062.
T1 = math.tan(0.475 * math.pi)

sys.path.insert(0, str(SCRIPTS))
import compare  # noqa: E402
import ice_formulas  # noqa: E402


def run_compare(*args, data=None):
    cmd = [sys.executable, str(SCRIPTS / "compare.py"), *map(str, args)]
    if data is not None:
        cmd += ["--data", str(data)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


def summary(folder):
    return json.loads((folder / "summary.json").read_text())


def speed(folder, u):
    return next(s for s in summary(folder)["speeds"] if s["speed_mps"] == u)


def read_rows(out):
    with (out / "comparison.csv").open(newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def ensemble(tmp_path_factory):
    """compare.py on both fixture fields, with no reference CSV."""
    out = tmp_path_factory.mktemp("ensemble")
    empty = tmp_path_factory.mktemp("nodata")
    r = run_compare(SEED1, SEED2, "--out", out / "cmp", data=empty)
    assert r.returncode == 0, r.stderr
    return r, out / "cmp", empty


# --- the formulas, by hand -------------------------------------------------------------

FIXTURE_SHIP = dict(beam_m=0.72, lpp_m=4.82, thickness_m=0.02, ice_density_kg_m3=917.0,
                    concentration=0.60)


def by_hand(u):
    """The three formulas at the fixture's ship and ice, worked out term by term."""
    fn = u / math.sqrt(G * 4.82)            # by ship length
    fr = u / math.sqrt(G * 0.60 * 0.02)     # by concentration x thickness
    common = 917.0 * 0.72 * 0.02 * u ** 2   # rho_i B h U^2
    return {
        "huang2021": 0.20 * common * 0.60 ** 1.5 / fn,
        "polarroute-slender": 0.5 * 4.4 * fr ** -0.8267 * common * 0.60 ** 2,
        "polarroute-blunt": 0.5 * 16.1 * fr ** -1.7937 * common * 0.60 ** 3,
    }


def test_formulas_match_the_hand_values():
    p = ice_formulas.Parameters(**FIXTURE_SHIP)
    # At 1.304 m/s: Fn = 0.18967, Fr = 3.8013; 11.004, 5.896 and 3.559 N.
    assert by_hand(1.304)["huang2021"] == pytest.approx(11.004, abs=5e-4)
    assert by_hand(1.304)["polarroute-slender"] == pytest.approx(5.8964, abs=5e-4)
    assert by_hand(1.304)["polarroute-blunt"] == pytest.approx(3.5590, abs=5e-4)
    for u in (0.997, 1.304):
        hand = by_hand(u)
        for f in ice_formulas.FORMULAS:
            assert f.resistance_n(p, u) == pytest.approx(hand[f.id], rel=1e-12), f.id


def test_froude_numbers_are_the_sources_own():
    p = ice_formulas.Parameters(**FIXTURE_SHIP)
    assert ice_formulas.froude_length(p, 1.304) == pytest.approx(0.18967, abs=1e-5)
    assert ice_formulas.froude_ice(p, 1.304) == pytest.approx(3.80125, abs=1e-5)


def test_a_formula_without_a_beam_is_not_evaluated():
    p = ice_formulas.Parameters(**dict(FIXTURE_SHIP, beam_m=None))
    rows = ice_formulas.evaluate_all(p, 1.0)
    assert all(r["value_n"] is None and "beam_m" in r["note"] for r in rows)


# --- the run points and the ensemble ---------------------------------------------------

# --- Student's t ------------------------------------------------------------------------

def test_t_quantile_matches_the_standard_table_at_and_beyond_30_dof():
    # t(0.975, dof) of a standard t table, to its three decimals; the old table stopped at 30.
    table = {1: 12.706, 2: 4.303, 5: 2.571, 10: 2.228, 30: 2.042, 31: 2.040, 40: 2.021,
             60: 2.000, 100: 1.984, 120: 1.980, 1000: 1.962}
    for dof, t in table.items():
        assert abs(compare.t975(dof) - t) <= 0.0005, (dof, compare.t975(dof))
    # To 1e-13 against the incomplete beta at 30 digits (mpmath 1.3), the same values the
    # Rust tests of src/stats.rs use, and the closed forms at 1 and 2 dof.
    for p, dof, t in [(0.975, 3, 3.1824463052837096), (0.975, 10, 2.2281388519862747),
                      (0.975, 30, 2.0422724563012383), (0.975, 31, 2.0395134463964085),
                      (0.975, 40, 2.0210753903062734), (0.975, 100, 1.9839715185235523),
                      (0.975, 1000, 1.9623390808264085), (0.995, 7, 3.499483297350494),
                      (0.9, 4, 1.533206274058944)]:
        assert compare.t_quantile(p, dof) == pytest.approx(t, rel=1e-13), (p, dof)
        assert compare.t_quantile(1 - p, dof) == -compare.t_quantile(p, dof)
    for p in (0.6, 0.975, 0.9995):
        assert compare.t_quantile(p, 1) == pytest.approx(math.tan(math.pi * (p - 0.5)), rel=1e-13)
        a = 2 * p - 1
        assert compare.t_quantile(p, 2) == pytest.approx(a * math.sqrt(2 / (1 - a * a)),
                                                        rel=1e-13)


def test_forty_one_fields_get_the_t_interval_of_40_dof():
    # 41 independent values 0, 1, ..., 40: mean 20, s^2 = 41 * 42 / 12 = 143.5, so the
    # half-width is t(0.975, 40) sqrt(143.5 / 41) = 2.0211 * 1.8708 (the old table's 2.042
    # made it 1 % wide).
    mean, ci = compare.mean_interval([float(k) for k in range(41)])
    assert mean == 20.0
    assert ci == pytest.approx(2.0210753903062734 * math.sqrt(143.5 / 41), rel=1e-13)


def test_formula_rows_are_written_and_printed_at_the_runs_parameters(ensemble):
    r, out, _ = ensemble
    rows = [x for x in read_rows(out) if x["kind"] == "formula"]
    assert len(rows) == 6  # three formulas at two speeds
    for x in rows:
        u = float(x["speed_mps"])
        hand = by_hand(u)[x["reference_set"]]
        assert float(x["reference_value_n"]) == pytest.approx(hand, rel=1e-5)
        assert f"{hand:.2f}" in r.stdout
        assert x["validity"] == "unknown"
        dev = 100 * (float(x["value_n"]) - hand) / hand
        assert float(x["deviation_pct"]) == pytest.approx(dev, rel=1e-4)


def test_two_fields_give_the_t_interval_of_their_spread(ensemble):
    r, out, _ = ensemble
    rows = read_rows(out)
    for u in (0.997, 1.304):
        a = speed(SEED1, u)["ice_resistance_n"]["mean"]
        b = speed(SEED2, u)["ice_resistance_n"]["mean"]
        # n = 2: s = |a - b| / sqrt(2), half-width t(0.975, 1) s / sqrt(2) = T1 |a - b| / 2.
        mean, ci = (a + b) / 2, T1 * abs(a - b) / 2
        ice = [x for x in rows if x["quantity"] == "ice_resistance"
               and float(x["speed_mps"]) == u]
        assert ice and all(float(x["value_n"]) == pytest.approx(mean, rel=1e-5) for x in ice)
        assert all(float(x["ci95_n"]) == pytest.approx(ci, rel=1e-5) for x in ice)
        assert all(x["seeds"] == "1 2" and "t over 2 fields" in x["interval"] for x in ice)
        assert f"{mean:.2f} ± {ci:.2f}" in r.stdout
        # The total: each field's ice + Holtrop-Mennen, combined the same way.
        ow = speed(SEED1, u)["open_water_resistance_n"]
        assert ow == speed(SEED2, u)["open_water_resistance_n"]
        assert f"total resistance: {mean + ow:.2f} ± {ci:.2f} N" in r.stdout
        assert f"open-water resistance: {ow:.2f} N (Holtrop-Mennen (1982), exact)" in r.stdout


def test_one_run_keeps_its_own_block_interval(tmp_path):
    r = run_compare(SEED1, "--out", tmp_path / "one", data=tmp_path)
    assert r.returncode == 0, r.stderr
    x = speed(SEED1, 1.304)["ice_resistance_n"]
    assert f"{x['mean']:.2f} ± {x['ci95']:.2f}" in r.stdout
    rows = [y for y in read_rows(tmp_path / "one") if y["quantity"] == "ice_resistance"
            and float(y["speed_mps"]) == 1.304]
    assert float(rows[0]["ci95_n"]) == pytest.approx(x["ci95"], rel=1e-5)
    assert "block averaging of one run" in rows[0]["interval"]


def test_the_three_figures_are_valid_pngs(ensemble):
    import matplotlib.image
    _, out, _ = ensemble
    for name in ("fig6_force_history.png", "fig7_total_resistance.png",
                 "fig8_open_water_and_ice_resistance.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", name
        image = matplotlib.image.imread(out / name)
        assert image.shape[0] > 200 and image.shape[1] > 300, name
    md = (out / "comparison.md").read_text()
    assert "fig7_total_resistance.png" in md and "## Could not be compared" in md


def test_missing_references_are_reported(ensemble):
    r, out, data = ensemble
    assert "could not be compared:" in r.stdout
    assert f"paper model test [19]: no digitised values in {data}/" in r.stdout
    assert "paper CFD-DEM results (Zou et al.): no digitised values" in r.stdout
    md = (out / "comparison.md").read_text()
    assert "paper model test [19]: no digitised values" in md


# --- a user's reference set ------------------------------------------------------------

def write_reference(folder, text):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "mine.csv").write_text(text)
    return folder


def test_a_reference_csv_gives_the_relative_deviation(tmp_path):
    data = write_reference(tmp_path / "data", (
        "# a made-up set for the test\n"
        "set,source,kind,quantity,speed_mps,value_n,uncertainty_n,how_obtained,concentration\n"
        "zou-model-test,test set Fig. 7,model test,total_resistance,1.304,40.0,2.0,test,0.6\n"
        "zou-model-test,test set Fig. 7,model test,total_resistance,0.537,10.0,,test,0.6\n"
        "other,test set Tab. 1,CFD,ice_resistance,0.997,12.0,,test,0.8\n"))
    r = run_compare(SEED1, SEED2, "--out", tmp_path / "cmp", data=data)
    assert r.returncode == 0, r.stderr
    a = speed(SEED1, 1.304)["ice_resistance_n"]["mean"]
    b = speed(SEED2, 1.304)["ice_resistance_n"]["mean"]
    ow = speed(SEED1, 1.304)["open_water_resistance_n"]
    total, ci = (a + b) / 2 + ow, T1 * abs(a - b) / 2
    row, = [x for x in read_rows(tmp_path / "cmp") if x["reference_set"] == "zou-model-test"]
    assert row["quantity"] == "total_resistance" and row["kind"] == "model test"
    assert float(row["deviation_pct"]) == pytest.approx(100 * (total - 40) / 40, rel=1e-4)
    assert float(row["deviation_ci95_pct"]) == pytest.approx(
        100 * math.hypot(ci, 2.0) / 40, rel=1e-4)
    assert f"{100 * (total - 40) / 40:+.1f}" in r.stdout
    # The paper's model test is now there, but without its Fig. 8 quantities.
    assert "paper model test [19]: no digitised values" not in r.stdout
    assert "paper model test [19]: no open-water resistance rows" in r.stdout
    # A row at a speed no run sailed, and one for another concentration.
    assert "total resistance at U = 0.537 m/s: no run point at this speed" in r.stdout
    assert "the reference is for C = 0.8, the run has C = 0.6" in r.stdout


# --- bad input -------------------------------------------------------------------------

def assert_clean_error(r, *fragments):
    assert r.returncode != 0
    assert "Traceback" not in r.stderr and "Traceback" not in r.stdout
    assert r.stderr.startswith("error: "), r.stderr
    for f in fragments:
        assert f in r.stderr, r.stderr


def test_a_missing_folder_is_a_clear_error(tmp_path):
    r = run_compare(tmp_path / "nowhere", "--out", tmp_path / "cmp")
    assert_clean_error(r, "no such folder")


def test_a_folder_without_summary_is_a_clear_error(tmp_path):
    (tmp_path / "run").mkdir()
    r = run_compare(tmp_path / "run", "--out", tmp_path / "cmp")
    assert_clean_error(r, "summary.json` not found", "packice run")


def test_a_broken_summary_is_a_clear_error(tmp_path):
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "summary.json").write_text("{\"scene\": ")
    r = run_compare(tmp_path / "run", "--out", tmp_path / "cmp")
    assert_clean_error(r, "not valid JSON")
    (tmp_path / "run" / "summary.json").write_text("{\"scene\": \"x\", \"seed\": 1}")
    r = run_compare(tmp_path / "run", "--out", tmp_path / "cmp")
    assert_clean_error(r, "has no `speeds`")


def test_the_same_field_twice_is_refused(tmp_path):
    r = run_compare(SEED1, SEED1, "--out", tmp_path / "cmp", data=tmp_path)
    assert_clean_error(r, "both ran the field of seed 1")


def test_a_bad_reference_csv_is_a_clear_error(tmp_path):
    data = write_reference(tmp_path / "data", (
        "set,source,kind,quantity,speed_mps,value_n\n"
        "x,somewhere,guess,ice_resistance,1.304,10\n"))
    r = run_compare(SEED1, "--out", tmp_path / "cmp", data=data)
    assert_clean_error(r, "mine.csv`, row 1", "kind `guess`")
    data = write_reference(tmp_path / "data", "set,source,kind,speed_mps,value_n\n")
    r = run_compare(SEED1, "--out", tmp_path / "cmp", data=data)
    assert_clean_error(r, "missing column(s) quantity")
