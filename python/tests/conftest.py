"""Shared helpers of the dsm Python tests.

Reference values never come from the binding itself: they are central
differences, the Rust API run by ``examples/python_reference.rs`` (no binding
involved), the ``dsm`` CLI, or the Fortran link driver's output file
(``tests/fortran/legacy_path.f90``). ``make pytest`` builds the first two;
``make test`` also runs the Fortran driver first.
"""

import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
RELEASE = pathlib.Path(os.environ.get("CARGO_TARGET_DIR") or ROOT / "target") / "release"


def _built(env, rel, how):
    path = pathlib.Path(os.environ.get(env) or RELEASE / rel)
    if not path.exists():
        pytest.fail(f"{path} is missing: build it with `{how}` (make pytest does)")
    return path


@pytest.fixture(scope="session")
def reference_tool():
    """The Rust reference program (examples/python_reference.rs)."""
    return _built("DSM_PY_REFERENCE", "examples/python_reference",
                  "cargo build --release --example python_reference")


@pytest.fixture(scope="session")
def dsm_cli():
    """The dsm command-line tool."""
    return _built("DSM_BIN", "dsm", "cargo build --release --bin dsm")


def parse_blocks(text):
    """``name count`` followed by ``count`` numbers, repeated -> {name: array}."""
    tok = text.split()
    out, k = {}, 0
    while k < len(tok):
        name, n = tok[k], int(tok[k + 1])
        out[name] = np.array([float(v) for v in tok[k + 2:k + 2 + n]])
        k += 2 + n
    return out


def run_reference(tool, *args):
    r = subprocess.run([str(tool), *map(str, args)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return parse_blocks(r.stdout)


def write_inp(path, points, triangles):
    """An ABAQUS .inp with ``*Node`` and S3 ``*Element`` blocks (1-based labels)."""
    lines = ["*Heading", "*Node"]
    lines += ["%d, %r, %r, %r" % (i + 1, *map(float, p)) for i, p in enumerate(points)]
    lines.append("*Element, type=S3")
    lines += ["%d, %d, %d, %d" % (e + 1, *(int(v) + 1 for v in t)) for e, t in enumerate(triangles)]
    path.write_text("\n".join(lines) + "\n")
    return path


def curved_sheet(nx=6, ny=5):
    """A saddle-shaped patch (z = 0.15 (x² − y²)) of (nx+1)(ny+1) nodes, both
    diagonals used alternately; triangles consistently oriented."""
    pts = []
    for j in range(ny + 1):
        for i in range(nx + 1):
            x, y = i / nx - 0.5, 0.8 * (j / ny - 0.5)
            pts.append((x, y, 0.15 * (x * x - y * y)))
    tris = []
    for j in range(ny):
        for i in range(nx):
            a, b = j * (nx + 1) + i, j * (nx + 1) + i + 1
            c, d = a + nx + 1, b + nx + 1
            tris += [(a, b, d), (a, d, c)] if (i + j) % 2 == 0 else [(a, b, c), (b, d, c)]
    return np.array(pts), np.array(tris)


def perturbation(ndof, amplitude=0.02):
    """A fixed smooth perturbation of the coordinates (no randomness)."""
    k = np.arange(ndof)
    return amplitude * np.sin(1.3 * k + 0.4) * np.cos(0.7 * k)


@pytest.fixture(scope="session")
def sheet(tmp_path_factory):
    """(path of the .inp, rest coordinates, perturbed coordinates, path of those)."""
    d = tmp_path_factory.mktemp("sheet")
    pts, tris = curved_sheet()
    inp = write_inp(d / "sheet.inp", pts, tris)
    rest = pts.ravel()
    x = rest + perturbation(rest.size)
    coords = d / "x.txt"
    coords.write_text("\n".join(repr(float(v)) for v in x) + "\n")
    return inp, rest, x, coords


def central_gradient(f, x, h=1e-6):
    g = np.empty_like(x)
    for i in range(x.size):
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        g[i] = (f(xp) - f(xm)) / (2 * h)
    return g


def central_hessian(grad, x, h=1e-6):
    """Columns (g(x + h e_i) − g(x − h e_i)) / 2h, dense."""
    n = x.size
    H = np.empty((n, n))
    for i in range(n):
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        H[:, i] = (grad(xp) - grad(xm)) / (2 * h)
    return H
