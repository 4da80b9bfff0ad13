"""`bhraster solve`: the CSV contract of docs/conventions.md, malformed input, and the table method."""

import csv
import io
import os
import subprocess
import sys

import numpy as np
import pytest

from bhraster.physics import solve_rays

OUT_HEADER = "p,phi_deg,v,order,psi_deg,gamma_deg,length,time,redshift,magnification"


def run_solve(text, *args):
    env = dict(os.environ)
    src = os.path.join(os.path.dirname(__file__), "..", "src")
    env["PYTHONPATH"] = os.path.abspath(src) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-m", "bhraster.cli.main", "solve", *args],
                          input=text, capture_output=True, text=True, env=env, timeout=300)


def test_solve_rows_in_order_with_empty_fields_for_missing_rays():
    text = "p,phi_deg,v,order\n5,90,10,0\n5,90,10,1\n0.5,30,10,0\n400,179,30,3\n"
    r = run_solve(text)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == OUT_HEADER
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert [row["order"] for row in rows] == ["0", "1", "0", "3"]
    assert rows[2]["psi_deg"] == "" and rows[2]["magnification"] == ""
    s = solve_rays(5.0, np.radians(90.0), 10.0, 1)
    assert float(rows[1]["psi_deg"]) == pytest.approx(np.degrees(s.psi), abs=1e-12)
    assert float(rows[0]["redshift"]) == pytest.approx(np.sqrt((1 - 1 / 5) / (1 - 1 / 10)))


@pytest.mark.parametrize("text, needle", [
    ("p,phi,v,order\n5,90,10,0\n", "row 1"),
    ("p,phi_deg,v,order\n5,90,10,0\n5,abc,10,0\n", "row 3"),
    ("p,phi_deg,v,order\n5,90,10\n", "row 2"),
    ("p,phi_deg,v,order\n5,190,10,0\n", "row 2"),
    ("p,phi_deg,v,order\n5,90,10,7\n", "row 2"),
    ("p,phi_deg,v,order\nnan,90,10,0\n", "row 2"),
    ("", "row 1"),
])
def test_malformed_input(text, needle):
    r = run_solve(text)
    assert r.returncode == 2
    assert r.stdout == ""
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and needle in err[0], r.stderr


def test_table_method_predicts_exact_within_table_error():
    text = "p,phi_deg,v,order\n" + "".join(
        f"{p},{f},{v},{k}\n" for p, f, v, k in
        [(5, 40, 10, 0), (20, 120, 30, 0), (8, 170, 30, 1), (3, 10, 50, 1)])
    r = run_solve(text, "--method", "table", "--table-size", "test")
    assert r.returncode == 0, r.stderr
    e = run_solve(text)
    for a, b in zip(csv.DictReader(io.StringIO(r.stdout)), csv.DictReader(io.StringIO(e.stdout))):
        assert float(a["psi_deg"]) == pytest.approx(float(b["psi_deg"]), abs=0.2)
        assert float(a["length"]) == pytest.approx(float(b["length"]), rel=1e-2)
