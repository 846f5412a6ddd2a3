"""dsm.Model.legacy against the thesis's Fortran interface.

The Fortran link driver (tests/fortran/legacy_path.f90, run by `make test`
through `make linktest-programs`) writes every `init` argument it passed and,
at several points, x and the energy, gradient and Hessian its `compev` /
`comph` returned (es24.16: every double round-trips). Here the same arrays go
through `dsm.Model.legacy` (1-based ids, Fortran shapes) and the results must
equal the Fortran program's to 1e-14, as capi/tests/ffi_link.rs requires of the
Rust API. Without the driver's output (a plain `make pytest`) the comparison
skips, saying why; `make test` sets DSM_PY_REQUIRE_LINK=1, and a missing file
then fails.
"""

import os
import pathlib

import numpy as np
import pytest

import dsm


def _files():
    d = os.environ.get("DSM_LINK_DIR")
    compilers = os.environ.get("DSM_LINK_COMPILERS", "gfortran").split()
    if not d:
        return []
    return [pathlib.Path(d) / f"fortran-{c}" / "legacy_shared.txt" for c in compilers]


def parse(text):
    """The driver's file: mesh blocks with nnode, blist/dlist (column-major),
    S, r0_, B, phi0_, and points (x, e, v, h)."""
    tok = iter(text.split())

    def num():  # Fortran may write exponents with a D
        return float(next(tok).replace("D", "E").replace("d", "e"))

    meshes = []
    for w in tok:
        if w == "mesh":
            meshes.append({"points": []})
        elif w == "nnode":
            meshes[-1]["nnode"] = int(next(tok))
        elif w in ("blist", "dlist"):
            r, c = int(next(tok)), int(next(tok))
            vals = np.array([int(next(tok)) for _ in range(r * c)])
            meshes[-1][w] = vals.reshape(c, r).T  # column-major -> (rows, cols)
        elif w in ("S", "r0_", "B", "phi0_"):
            n = int(next(tok))
            meshes[-1][w] = np.array([num() for _ in range(n)])
        elif w == "point":
            meshes[-1]["points"].append({"label": next(tok)})
        elif w in ("x", "e", "v", "h"):
            n = int(next(tok))
            meshes[-1]["points"][-1][w] = np.array([num() for _ in range(n)])
        else:
            raise ValueError(f"unexpected token {w!r}")
    return meshes


def test_legacy_matches_the_fortran_driver():
    files = _files()
    present = [f for f in files if f.exists()]
    if os.environ.get("DSM_PY_REQUIRE_LINK") == "1":
        assert files and present == files, f"Fortran driver output missing: {files}"
    if not present:
        pytest.skip("no Fortran driver output (DSM_LINK_DIR): `make test` runs the driver first")
    for f in present:
        meshes = parse(f.read_text())
        assert len(meshes) == 2
        for mesh in meshes:
            m = dsm.Model.legacy(mesh["blist"], mesh["dlist"], mesh["S"], mesh["r0_"],
                                 mesh["B"], mesh["phi0_"], mesh["nnode"])
            assert m.nnode == mesh["nnode"]
            assert mesh["points"]
            for pt in mesh["points"]:
                e, g = m.energy_gradient(pt["x"])
                assert abs(e - pt["e"][0]) <= 1e-14 * max(abs(pt["e"][0]), 1e-300), (f, pt["label"])
                assert np.abs(g - pt["v"]).max() <= 1e-14 * np.abs(pt["v"]).max()
                if "h" in pt:
                    h = pt["h"].reshape(m.ndof, m.ndof, order="F")
                    dense = m.hessian(pt["x"]).toarray()
                    assert np.abs(dense - h).max() <= 1e-14 * np.abs(h).max()


def lattice():
    """Two equilateral triangles (4 nodes, 5 bonds, 1 dihedral), 1-based ids."""
    blist = np.array([[1, 2, 1], [2, 3, 1], [3, 1, 1], [2, 4, 1], [4, 3, 1]])
    dlist = np.array([[1, 2, 3, 4, 1]])
    x = np.array([0, 0, 0, 1, 0, 0, 0.5, 0.8660254037844386, 0, 1.5, 0.8660254037844386, 0.1])
    return blist, dlist, x


def test_legacy_arrays_are_one_based_and_checked():
    blist, dlist, x = lattice()
    m = dsm.Model.legacy(blist, dlist, [2.0], [1.0], [0.5], [0.0], 4, coordinates=x)
    np.testing.assert_array_equal(m.rest_coordinates(), x)
    assert m.terms == ["bond", "dihedral"]
    bad = blist.copy()
    bad[1, 0] = 9
    with pytest.raises(ValueError, match=r"blist\(2,1\) = 9 is outside 1..nnode = 4") as err:
        dsm.Model.legacy(bad, dlist, [2.0], [1.0], [0.5], [0.0], 4)
    assert err.value.status == 1
    bad[1, 0] = 0  # a 0-based id is out of range too
    with pytest.raises(ValueError, match="outside 1..nnode"):
        dsm.Model.legacy(bad, dlist, [2.0], [1.0], [0.5], [0.0], 4)
    with pytest.raises(ValueError, match=r"size\(blist, 2\) = 4, expected 3"):
        dsm.Model.legacy(np.ones((5, 4), dtype=int), dlist, [2.0], [1.0], [0.5], [0.0], 4)
    with pytest.raises(ValueError, match=r"size\(S\) = 2 but size\(r0_\) = 1"):
        dsm.Model.legacy(blist, dlist, [2.0, 3.0], [1.0], [0.5], [0.0], 4)
    with pytest.raises(ValueError, match="nnode = 0 must be positive"):
        dsm.Model.legacy(blist, dlist, [2.0], [1.0], [0.5], [0.0], 0)
    with pytest.raises(ValueError, match="not a type"):
        dsm.Model.legacy(blist, np.array([[1, 2, 3, 4, 2]]), [2.0], [1.0], [0.5], [0.0], 4)
    with pytest.raises(TypeError, match="integers"):
        dsm.Model.legacy(blist.astype(float), dlist, [2.0], [1.0], [0.5], [0.0], 4)
    with pytest.raises(ValueError, match="no rest coordinates"):
        dsm.Model.legacy(blist, dlist, [2.0], [1.0], [0.5], [0.0], 4).rest_coordinates()
