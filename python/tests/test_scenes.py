"""dsm.scenes: scenes from TOML keys, scipy on the cap, and the protocol runners.

References: the library's own relaxation of the cap run through the Rust API
(examples/python_reference.rs), and the `dsm` CLI's CSV output for the same
scene file (`dsm cap`, `dsm lame --buckling`, `dsm cylinder buckling`).
"""

import csv
import io
import subprocess
import threading
import time

import numpy as np
import pytest
from scipy.optimize import minimize

import dsm
from conftest import run_reference

SMALL_CAP = dict(rings=6, steps=10, images=6)


def toml_file(path, keys):
    def val(v):
        return str(v).lower() if isinstance(v, bool) else repr(v) if isinstance(v, float) else \
            '"%s"' % v if isinstance(v, str) else str(v)
    lines = [f"{k} = {val(v)}" for k, v in keys.items() if not isinstance(v, dict)]
    for k, v in keys.items():
        if isinstance(v, dict):
            lines.append(f"[{k}]")
            lines += [f"{kk} = {val(vv)}" for kk, vv in v.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def cli_csv(cli, *args):
    r = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert len(rows) == 1
    return rows[0]


def test_cap_scene_objects():
    c = dsm.scenes.cap(rings=6)
    assert isinstance(c.model, dsm.Model) and isinstance(c.problem, dsm.Problem)
    assert c.problem.model.nnode == c.model.nnode
    assert c.x0.shape == (c.problem.dim,)
    # the natural state is the rest state: zero energy and force
    e, g = c.problem.energy_gradient(c.x0)
    assert abs(e) < 1e-9 and np.abs(g).max() < 1e-9
    np.testing.assert_allclose(c.problem.expand(c.x0), c.model.rest_coordinates())
    assert c.apex_z(c.x0) == pytest.approx(c.height)
    # boundary z, apex x and y, and one more y are fixed (thesis §3.3 constraints)
    assert c.problem.ndof - c.problem.dim == len(c.boundary) + 3


def test_scene_keys_and_files(tmp_path):
    with pytest.raises(ValueError, match="unknown field `bogus`"):
        dsm.scenes.cap(bogus=1)
    with pytest.raises(ValueError, match="scene key `alpha` must be in"):
        dsm.scenes.cap(alpha=-0.1)
    with pytest.raises(ValueError, match="invalid type"):
        dsm.scenes.cap(rings="many")
    with pytest.raises(ValueError, match="unknown variant"):
        dsm.scenes.cap(model="koiter")
    f = toml_file(tmp_path / "cap.toml", {"rings": 5, "alpha": 0.25})
    c = dsm.scenes.cap(f, rings=6)  # keys override the file
    assert "alpha=0.25" in repr(c) and c.model.nnode == dsm.scenes.cap(rings=6, alpha=0.25).model.nnode
    assert dsm.scenes.cap(thickness=None).thickness == dsm.scenes.cap().thickness
    lame = dsm.scenes.lame(r_out=150.0, mesh={"h_inner": 4.0, "h_max": 30.0})
    assert lame.x0.shape == (lame.problem.dim,)
    with pytest.raises(ValueError, match="unknown field"):
        dsm.scenes.lame(mesh={"h_iner": 4.0})
    cyl = dsm.scenes.cylinder(aspect=0.3, rt=100.0, resolution=2.0)
    assert cyl.x0.shape == (cyl.problem.dim,)
    # ends = "clamped" (the default) holds two rings at each end, "pinned" one
    assert cyl.problem.ndof - cyl.problem.dim == 4 * 3 * cyl.mesh_size[0]
    pinned = dsm.scenes.cylinder(aspect=0.3, rt=100.0, resolution=2.0, ends="pinned")
    assert pinned.problem.ndof - pinned.problem.dim == 2 * 3 * pinned.mesh_size[0]


def test_scipy_minimize_reaches_the_librarys_relaxed_cap(tmp_path, reference_tool):
    """From the mirrored natural state, scipy (trust-krylov on the binding's
    energy, gradient and Hessian-vector products) and the library's Newton
    relaxation (run by the Rust API alone) reach the same inverted state."""
    keys = {"rings": 8}
    ref = run_reference(reference_tool, "cap-relax", toml_file(tmp_path / "cap.toml", keys))
    assert ref["converged"][0] == 1.0
    c = dsm.scenes.cap(**keys)
    p = c.problem
    res = minimize(p.energy_gradient, c.mirrored(), jac=True, hessp=p.hessp,
                   method="trust-krylov", options={"gtol": c.gtol})
    assert np.abs(p.energy_gradient(res.x)[1]).max() <= c.gtol
    assert res.fun == pytest.approx(ref["energy"][0], rel=1e-10)
    assert np.abs(res.x - ref["x"]).max() <= 1e-4 * c.thickness
    assert c.apex_z(res.x) == pytest.approx(ref["apex_z"][0], abs=1e-5 * c.thickness)
    assert c.apex_z(res.x) < 0  # inverted


@pytest.fixture(scope="module")
def cap_run_and_gil():
    """run_cap on a small cap in a worker thread while this thread keeps
    counting: returns the result, the duration of the worker's call, the
    longest stretch of that call in which this thread did not run, and how
    often it ran meanwhile."""
    out = {}

    def work():
        t0 = time.perf_counter()
        out["result"] = dsm.scenes.run_cap(**SMALL_CAP)
        out["span"] = (t0, time.perf_counter())

    worker = threading.Thread(target=work)
    stamps = []
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
        sum(range(200))  # a little pure-Python work, which needs the interpreter
    worker.join()
    t0, t1 = out["span"]
    stamps = np.array(stamps)
    inside = stamps[(stamps > t0) & (stamps < t1)]
    pause = np.diff(np.concatenate([[t0], inside, [t1]])).max()
    return out["result"], t1 - t0, pause, inside.size


def test_a_long_call_releases_the_interpreter(cap_run_and_gil):
    """Checked to fail when the binding keeps the interpreter during library
    calls: the pause is then the whole call."""
    _, seconds, longest_pause, count = cap_run_and_gil
    assert seconds > 0.3  # long enough to tell
    assert longest_pause < 0.25 * seconds, (longest_pause, seconds, count)
    assert count > 1000


def test_run_cap_matches_the_cli_row(cap_run_and_gil, dsm_cli, tmp_path):
    r, *_ = cap_run_and_gil
    row = cli_csv(dsm_cli, "cap", "--scene", toml_file(tmp_path / "cap.toml", SMALL_CAP),
                  "--out", tmp_path / "out", "--no-vtk")
    assert set(row) == set(dsm.scenes.CapResult.CSV_COLUMNS)
    mine = r.row()
    for k, v in row.items():
        if k == "seconds":
            continue
        if v == "":
            assert mine[k] is None, k
        elif k == "regime":
            assert mine[k] == v
        else:  # the CSV rounds: 6 decimals for thickness and apex z, 10 significant digits else
            tol = 1e-6 if k in ("thickness", "released_apex_z") else 1e-9 * abs(float(v))
            assert mine[k] == pytest.approx(float(v), abs=tol), k
    assert r.regime == "bistable" and r.barrier > 0
    n = SMALL_CAP["steps"] + 1
    assert all(len(v) == n for v in r.indentation.values())
    assert set(r.paths) == {"neb", "string"}
    assert r.natural.shape == r.inverted.shape == r.transition_state.shape
    # the written indentation curve is the same
    with open(tmp_path / "out" / "indentation_a0.2_l5.csv") as f:
        curve = list(csv.DictReader(f))
    np.testing.assert_allclose(r.indentation["force"], [float(c["force"]) for c in curve], rtol=1e-9, atol=1e-12)


def test_run_lame_buckling_matches_the_cli_row(dsm_cli, tmp_path):
    keys = {"r_out": 150.0, "mesh": {"h_inner": 3.0, "h_max": 30.0}}
    r = dsm.scenes.run_lame_buckling(**keys)
    row = cli_csv(dsm_cli, "lame", "--scene", toml_file(tmp_path / "lame.toml", keys), "--buckling")
    assert r.nodes == int(row["nodes"]) and r.wrinkle_number == int(row["wrinkle_number"])
    assert r.critical_load_factor == pytest.approx(float(row["critical_load_factor"]), abs=1e-8)
    assert r.r_out == 150.0 and r.gamma_in == float(row["gamma_in"])


def test_run_cylinder_buckling_matches_the_cli_row(dsm_cli):
    # aspect 0.6: long enough to buckle between the two clamped rings at each end
    r = dsm.scenes.run_cylinder_buckling(aspect=0.6, rt=100.0, resolution=2.0)
    row = cli_csv(dsm_cli, "cylinder", "buckling", "--aspect", 0.6, "--rt", 100, "--resolution", 2)
    assert r.nodes == int(row["nodes"])
    assert r.critical_lambda == pytest.approx(float(row["critical_lambda"]), abs=1e-8)
    assert r.classical_lambda == pytest.approx(float(row["classical_lambda"]), abs=1e-8)
    assert r.samples and r.classical_lambda < 1
