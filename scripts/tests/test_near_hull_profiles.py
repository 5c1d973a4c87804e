"""Tests of scripts/near_hull_profiles.py's readers on files written here: OpenFOAM fields in
ASCII and binary give back their values, and the hull's travel comes from packice's bow."""

import pathlib
import sys

import numpy as np

SCRIPTS = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(SCRIPTS))
import near_hull_profiles  # noqa: E402

HEADER = """FoamFile
{{
    version     2.0;
    format      {fmt};
    class       {cls};
    object      {obj};
}}
dimensions      [0 1 -1 0 0 0 0];
"""


def test_ascii_vectors_and_binary_scalars_read_back(tmp_path):
    vectors = np.array([[1.0, -2.0, 3.5], [0.25, 0.0, -1e-3]])
    text = HEADER.format(fmt="ascii", cls="volVectorField", obj="U")
    text += "internalField   nonuniform List<vector> \n2\n(\n"
    text += "".join(f"({a} {b} {c})\n" for a, b, c in vectors) + ")\n;\n\nboundaryField\n{\n}\n"
    (tmp_path / "U").write_text(text)
    assert np.array_equal(near_hull_profiles.internal_field(tmp_path / "U", 3), vectors)

    scalars = np.array([0.0, 1.0, 0.5, 7.25e-4])
    head = HEADER.format(fmt="binary", cls="volScalarField", obj="nut")
    raw = (head + "internalField   nonuniform List<scalar> \n4\n(").encode()
    raw += scalars.astype("<f8").tobytes() + b")\n;\n\nboundaryField\n{\n}\n"
    (tmp_path / "nut").write_bytes(raw)
    assert np.array_equal(near_hull_profiles.internal_field(tmp_path / "nut", 1), scalars)


def test_the_travel_is_the_bow_s_advance_since_the_first_step(tmp_path):
    rows = ["t_s,bow_x_m,heave_m", "0.01,6.0,0", "3.0,9.0,0", "6.0,13.5,0"]
    (tmp_path / "timeseries_U1.304.csv").write_text("\n".join(rows) + "\n")
    assert near_hull_profiles.travel_at(tmp_path, "6") == 7.5
    assert abs(near_hull_profiles.travel_at(tmp_path, "4.5") - 5.25) < 1e-12
