"""Tests of scripts/flow_lines.py: the flat-plate boundary layer against its formula worked
out by hand, and the fore/aft means of a small CSV written here."""

import csv
import pathlib
import sys

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(SCRIPTS))
import flow_lines  # noqa: E402


def test_flat_plate_layer_by_hand():
    # U = 1.304 m/s, 2.4 m from the stem: Re = 1.304 * 2.4 / 1.1386e-6 = 2.7487e6,
    # delta = 0.37 * 2.4 * Re^-0.2 = 0.04577 m; 2 cm off: 1 - (0.02 / 0.04577)^(1/7).
    re = 1.304 * 2.4 / 1.1386e-6
    delta = 0.37 * 2.4 * re ** -0.2
    assert abs(delta - 0.04577) < 1e-5
    expected = 1.0 - (0.02 / delta) ** (1.0 / 7.0)
    assert abs(flow_lines.flat_plate_u(2.4, 0.02, 1.304) - expected) < 1e-12
    assert abs(expected - 0.1116) < 1e-3
    # Outside the layer the water is at rest; at the wall it moves with the plate.
    assert flow_lines.flat_plate_u(2.4, 0.05, 1.304) == 0.0
    assert flow_lines.flat_plate_u(2.4, 1e-12, 1.304) > 0.97


def test_side_means_fore_and_aft(tmp_path):
    path = tmp_path / "lines.csv"
    header = ["line", "s_m", "x_m", "y_m", "panel_u_mps", "panel_v_mps",
              "recorded_u_mps", "recorded_v_mps", "recorded_surface_z_m"]
    rows = []
    for line, _ in flow_lines.OFFSETS:
        for x, rec in [(0.0, 0.2), (1.0, 0.4), (3.0, 0.6), (4.0, "")]:
            rows.append([line, x, x, 0.3, -0.1, 0.05, rec, 0.0 if rec != "" else "", 0.0])
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    stem, table = flow_lines.side_table(flow_lines.read(path), speed=2.0)
    assert stem == 4.0
    by = {(line, half): (n, cfd, panel) for line, half, n, cfd, panel, _ in table}
    # Midship at x = 2: aft holds x = 0 and 1 (0.2 and 0.4 m/s), fore x = 3 (0.6; the point
    # at 4 has no recorded water).
    for key, (n, cfd) in {("side_2cm", "aft"): (2, 0.15), ("side_2cm", "fore"): (1, 0.3)}.items():
        assert by[key][0] == n
        assert abs(by[key][1] - cfd) < 1e-12
        assert abs(by[key][2] + 0.05) < 1e-12


def test_displacement_thickness_by_hand():
    # Side means per line: CFD - panel excess 0.5, 0.2, 0.1, 0.0 at 2, 5, 10, 20 cm; with 1 at
    # the wall the trapezoid gives 0.02*0.75 + 0.03*0.35 + 0.05*0.15 + 0.10*0.05 = 0.038 m.
    table = []
    for (line, _), e in zip(flow_lines.OFFSETS, [0.5, 0.2, 0.1, 0.0]):
        for half in ("fore", "aft"):
            table.append((line, half, 3, e - 0.1, -0.1, 0.0))
    out = {h: v for h, *v in flow_lines.displacement_thickness(table, 4.0, 2.0, 1.304)}
    cfd, plate, exact = out["fore"]
    assert abs(cfd - 0.038) < 1e-12
    # The flat plate with u = 0 at every line: only the wall's panel, 0.02 * 0.5.
    assert abs(plate - 0.01) < 1e-12
    # Fore: 1 m from the stem (the fore half's middle), delta/8.
    x = 1.0
    assert abs(exact - 0.37 * x * (1.304 * x / flow_lines.NU) ** -0.2 / 8) < 1e-12
    assert out["aft"][2] > exact
