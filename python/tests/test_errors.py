"""Bad inputs raise ValueError / TypeError with dsm's message, never read wrongly.

References: the same call on a clean C-contiguous float64 copy (converted
inputs must give exactly its result), and the messages and status codes of
dsm::DsmError (docs/README-ffi.md).
"""

import numpy as np
import pytest

import dsm


@pytest.fixture
def model(sheet):
    return dsm.Model.from_inp(sheet[0], "hinge", E=1000.0, nu=0.3, t=0.05)


def test_wrong_shapes(model, sheet):
    x = sheet[2]
    with pytest.raises(ValueError, match=r"x has shape \(%d,\), expected \(%d,\)" % (x.size - 1, x.size)) as e:
        model.energy(x[:-1])
    assert e.value.status == 2
    with pytest.raises(ValueError, match=r"use \.ravel\(\)"):
        model.energy_gradient(x.reshape(-1, 3))
    with pytest.raises(ValueError, match="shape"):
        model.energy(np.float64(1.0))
    with pytest.raises(ValueError, match=r"p has shape"):
        model.hessp(x, x[:3])


def test_non_finite_values(model, sheet):
    x = sheet[2].copy()
    x[7] = np.nan
    with pytest.raises(ValueError, match=r"x\(8\) = NaN is not finite") as e:
        model.energy_gradient(x)
    assert e.value.status == 3
    x[7] = np.inf
    with pytest.raises(ValueError, match="not finite"):
        model.hessian(x)
    y = sheet[2].copy()
    p = np.ones_like(y)
    p[0] = np.nan
    with pytest.raises(ValueError, match=r"v\(1\) = NaN is not finite"):
        model.hessp(y, p)


def test_wrong_dtypes(model, sheet):
    x = sheet[2]
    with pytest.raises(TypeError, match="complex128"):
        model.energy(x.astype(complex))
    with pytest.raises(TypeError, match="real numbers"):
        model.energy(np.zeros(x.size, dtype=bool))
    with pytest.raises(TypeError):
        model.energy(["a"] * x.size)
    with pytest.raises(TypeError):
        model.energy(None)


def test_converted_inputs_give_the_same_result(model, sheet):
    x = sheet[2]
    e, g = model.energy_gradient(x)
    wide = np.zeros((x.size, 2))
    wide[:, 0] = x
    strided = wide[:, 0]  # a non-contiguous view
    assert not strided.flags.c_contiguous
    e2, g2 = model.energy_gradient(strided)
    assert e2 == e
    np.testing.assert_array_equal(g2, g)
    assert model.energy(list(x)) == e
    x32 = x.astype(np.float32)
    assert model.energy(x32) == model.energy(x32.astype(np.float64))
    big = np.round(x * 1000).astype(np.int64)
    assert model.energy(big) == model.energy(big.astype(np.float64))
    assert model.energy(x[::-1][::-1]) == e
    # Fortran-ordered 1-D is contiguous either way
    assert model.energy(np.asfortranarray(x)) == e


def test_bad_constructor_arguments(sheet, tmp_path):
    with pytest.raises(ValueError, match='shell = "shell": expected'):
        dsm.Model.from_inp(sheet[0], "shell", E=1.0, nu=0.3, t=0.1)
    with pytest.raises(ValueError, match="nu"):
        dsm.Model.from_inp(sheet[0], "hinge", E=1.0, nu=0.7, t=0.1)
    # a file-system failure is an OSError (here FileNotFoundError), status DSM_IO = 9
    with pytest.raises(FileNotFoundError, match="cannot read") as missing:
        dsm.Model.from_inp(tmp_path / "missing.inp", "hinge", E=1.0, nu=0.3, t=0.1)
    assert missing.value.status == 9
    bad = tmp_path / "bad.inp"
    bad.write_text("*Node\n1, 0, 0, 0\n2, 1, 0, 0\n3, 0, 1, 0\n*Element, type=S3\n1, 1, 2, 9\n")
    with pytest.raises(ValueError, match="bad.inp"):
        dsm.Model.from_inp(bad, "hinge", E=1.0, nu=0.3, t=0.1)
    with pytest.raises(TypeError):
        dsm.Model.from_inp(sheet[0], "hinge", 1.0, 0.3, 0.1)  # material is keyword-only
    m = dsm.Model.from_inp(sheet[0], "hinge", E=1.0, nu=0.3, t=0.1)
    with pytest.raises(OverflowError):
        m.set_threads(-1)


def test_overflow_is_reported_not_returned(model, sheet):
    x = sheet[2] * 1e200
    with pytest.raises(ValueError, match="not finite"):
        model.energy_gradient(x)
