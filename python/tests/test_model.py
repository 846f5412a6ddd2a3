"""dsm.Model: energy, gradient, Hessian and Hessian-vector products.

References: central differences of the binding's own energy (gradient) and
gradient (Hessian), and the Rust API on the same .inp mesh and coordinates
(examples/python_reference.rs: `dsm::io::abaqus::read_inp` + `shell_model` /
`build_legacy`, no binding involved).
"""

import numpy as np
import pytest
import scipy.sparse

import dsm
from conftest import central_gradient, central_hessian, run_reference

SHELLS = ["hinge", "averaged", "quadfit", "network"]
MATERIAL = dict(E=1000.0, nu=0.3, t=0.05)


@pytest.fixture(params=SHELLS)
def shell(request):
    return request.param


def model_of(sheet, shell):
    return dsm.Model.from_inp(sheet[0], shell, **MATERIAL)


def test_shape_and_rest(sheet, shell):
    m = model_of(sheet, shell)
    inp, rest, x, _ = sheet
    assert m.nnode == rest.size // 3 and m.ndof == rest.size
    np.testing.assert_array_equal(m.rest_coordinates(), rest)
    # the rest shape is the zero-energy, zero-force state of every model
    e, g = m.energy_gradient(rest)
    assert abs(e) < 1e-12 and np.abs(g).max() < 1e-9


def test_gradient_matches_central_differences(sheet, shell):
    m = model_of(sheet, shell)
    x = sheet[2]
    e, g = m.energy_gradient(x)
    assert e == pytest.approx(m.energy(x), rel=1e-14)
    fd = central_gradient(m.energy, x)
    assert np.abs(g - fd).max() <= 1e-6 * np.abs(g).max()


def test_hessian_matches_differences_of_the_gradient(sheet, shell):
    m = model_of(sheet, shell)
    x = sheet[2]
    H = m.hessian(x)
    assert isinstance(H, scipy.sparse.csc_array) and H.shape == (m.ndof, m.ndof)
    dense = H.toarray()
    fd = central_hessian(lambda y: m.energy_gradient(y)[1], x)
    scale = np.abs(dense).max()
    assert np.abs(dense - fd).max() <= 1e-5 * scale
    assert np.abs(dense - dense.T).max() <= 1e-12 * scale
    p = np.cos(0.37 * np.arange(m.ndof))
    assert np.abs(m.hessp(x, p) - H @ p).max() <= 1e-12 * scale * m.ndof


def test_same_numbers_as_the_rust_api(sheet, shell, reference_tool):
    inp, _, x, coords = sheet
    ref = run_reference(reference_tool, "model", inp, shell, MATERIAL["E"], MATERIAL["nu"],
                        MATERIAL["t"], coords)
    m = model_of(sheet, shell)
    e, g = m.energy_gradient(x)
    assert e == pytest.approx(ref["energy"][0], rel=1e-14)
    assert np.abs(g - ref["gradient"]).max() <= 1e-14 * np.abs(ref["gradient"]).max()
    H = m.hessian(x)
    # the CSC pattern is the Rust model's, entry for entry
    np.testing.assert_array_equal(H.indptr, ref["col_ptr"].astype(np.int64))
    np.testing.assert_array_equal(H.indices, ref["row_idx"].astype(np.int64))
    assert np.abs(H.data - ref["values"]).max() <= 1e-14 * np.abs(ref["values"]).max()


def test_alias_threads_and_determinism(sheet):
    inp, _, x, _ = sheet
    m1 = dsm.Model.from_inp(inp, "hinge", **MATERIAL)
    m2 = dsm.Model.from_inp(inp, "hinge", **MATERIAL)
    m2.set_threads(2)
    assert m2.threads == 2
    assert m1.getEnergyGradient(x)[0] == m1.energy_gradient(x)[0]
    e1, g1 = m1.energy_gradient(x)
    e2, g2 = m2.energy_gradient(x)
    assert e1 == pytest.approx(e2, rel=1e-12)
    np.testing.assert_allclose(g1, g2, rtol=0, atol=1e-12 * np.abs(g1).max())
    # Hessians do not depend on the thread count, bit for bit
    np.testing.assert_array_equal(m1.hessian(x).data, m2.hessian(x).data)
    # same inputs, same thread count: same result
    assert m2.energy_gradient(x)[0] == e2


def test_set_threads_on_a_shared_model_is_refused(sheet):
    m = dsm.Model.from_inp(sheet[0], "hinge", **MATERIAL)
    p = dsm.Problem(m, fixed=[0, 1, 2])
    with pytest.raises(ValueError, match="shared"):
        m.set_threads(2)
    assert p.model is m


def test_outputs_are_new_arrays(sheet):
    m = model_of(sheet, "hinge")
    x = sheet[2].copy()
    x0 = x.copy()
    _, g = m.energy_gradient(x)
    g[:] = 0.0
    H = m.hessian(x)
    H.indices[:] = 0  # a caller scribbling on one Hessian ...
    H2 = m.hessian(x)  # ... does not touch the next one
    assert H2.has_sorted_indices and np.all(np.diff(H2.indptr) > 0)
    np.testing.assert_array_equal(x, x0)  # the input is not modified
    assert np.abs(m.energy_gradient(x)[1]).max() > 0
