"""dsm.Problem: fixed DOFs, loads, and the free-DOF energy, gradient and Hessian.

References: the model's own full-coordinate results restricted by hand
(numpy indexing), the load energy −f·x written out, and central differences.
"""

import numpy as np
import pytest

import dsm
from conftest import central_gradient

MATERIAL = dict(E=1000.0, nu=0.3, t=0.05)


@pytest.fixture
def setup(sheet):
    inp, rest, x, _ = sheet
    m = dsm.Model.from_inp(inp, "hinge", **MATERIAL)
    n = m.ndof
    fixed = np.array([0, 1, 2, 5, 3 * 7 + 2, n - 1])
    loads = np.zeros(n)
    loads[3 * 10 + 2] = -0.3
    loads[3 * 11] = 0.2
    p = dsm.Problem(m, fixed=fixed, loads=loads)
    return m, p, fixed, loads, x


def test_free_dofs_expand_restrict(setup):
    m, p, fixed, _, x = setup
    free = np.setdiff1d(np.arange(m.ndof), fixed)
    np.testing.assert_array_equal(p.free_dofs(), free)
    np.testing.assert_array_equal(p.fixed_dofs(), np.sort(fixed))
    assert p.dim == free.size and p.ndof == m.ndof
    y = p.restrict(x)
    np.testing.assert_array_equal(y, x[free])
    full = p.expand(y)
    np.testing.assert_array_equal(full[free], x[free])
    np.testing.assert_array_equal(full[fixed], m.rest_coordinates()[fixed])


def test_energy_gradient_hessian_on_the_free_dofs(setup):
    m, p, fixed, loads, x = setup
    free = p.free_dofs()
    y = p.restrict(x)
    full = p.expand(y)
    em, gm = m.energy_gradient(full)
    e, g = p.energy_gradient(y)
    assert e == pytest.approx(em - loads @ full, rel=1e-13)
    assert p.elastic_energy(y) == pytest.approx(em, rel=1e-14)
    np.testing.assert_allclose(g, (gm - loads)[free], rtol=0, atol=1e-13 * np.abs(gm).max())
    assert np.abs(g - central_gradient(p.energy, y)).max() <= 1e-6 * np.abs(g).max()
    H = p.hessian(y)
    Hm = m.hessian(full).toarray()
    assert H.shape == (p.dim, p.dim)
    np.testing.assert_allclose(H.toarray(), Hm[np.ix_(free, free)], rtol=0,
                               atol=1e-14 * np.abs(Hm).max())
    v = np.sin(np.arange(p.dim))
    np.testing.assert_allclose(p.hessp(y, v), H @ v, rtol=0, atol=1e-12 * np.abs(Hm).max() * p.dim)
    assert p.getEnergyGradient(y)[0] == e


def test_fixed_nodes_and_x_ref(sheet):
    m = dsm.Model.from_inp(sheet[0], "network", **MATERIAL)
    ref = m.rest_coordinates() + 0.01
    p = dsm.Problem(m, fixed_nodes=[0, 3], x_ref=ref)
    np.testing.assert_array_equal(p.fixed_dofs(), [0, 1, 2, 9, 10, 11])
    np.testing.assert_array_equal(p.reference(), ref)
    np.testing.assert_array_equal(p.expand(p.restrict(ref)), ref)


def test_out_of_range_ids_are_refused(sheet):
    m = dsm.Model.from_inp(sheet[0], "hinge", **MATERIAL)
    with pytest.raises(ValueError, match=r"fixed\[1\] = %d is outside 0..ndof = %d" % (m.ndof, m.ndof)):
        dsm.Problem(m, fixed=[0, m.ndof])
    with pytest.raises(ValueError, match="outside"):
        dsm.Problem(m, fixed=[-1])
    with pytest.raises(ValueError, match="fixed_nodes"):
        dsm.Problem(m, fixed_nodes=[m.nnode])
    with pytest.raises(TypeError, match="integers"):
        dsm.Problem(m, fixed=[0.5])
    with pytest.raises(ValueError, match="loads"):
        dsm.Problem(m, loads=np.zeros(3))
    loads = np.zeros(m.ndof)
    loads[4] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        dsm.Problem(m, loads=loads)


def test_wrong_free_vector(setup):
    m, p, *_ = setup
    with pytest.raises(ValueError, match="free DOFs"):
        p.energy(np.zeros(m.ndof))
    with pytest.raises(ValueError, match=r"expected \(%d,\)" % m.ndof):
        p.restrict(np.zeros(p.dim))
