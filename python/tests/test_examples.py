"""The scripts of examples/python (shown in docs/README-python.md) run as
written, on small settings so that this stays quick.

Checks: exit status 0, and the facts each script prints that the docs quote
(both minimisers and dsm's Newton at one inverted state; the eigenvalue
signs of minima and saddle; ASE's band and dsm's barrier; the graph PNG).
"""

import os
import re
import subprocess
import sys

import pytest

from conftest import ROOT

EXAMPLES = ROOT / "examples" / "python"


def run(script, *args, cwd=None):
    r = subprocess.run([sys.executable, str(EXAMPLES / script), *map(str, args)], capture_output=True,
                       text=True, timeout=300, cwd=cwd)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_every_example_is_documented_and_tested():
    docs = (ROOT / "docs" / "README-python.md").read_text()
    scripts = sorted(p.name for p in EXAMPLES.glob("*.py"))
    assert scripts == ["eigsh_hessian.py", "landscape_plot.py", "minimize_cap.py", "neb_cap_ase.py"]
    for s in scripts:
        assert f"examples/python/{s}" in docs, s


def test_minimize_cap():
    out = run("minimize_cap.py", "--rings", 6)
    apex = [float(v) for v in re.findall(r"apex z (-?[\d.]+)", out)]
    assert len(apex) == 3 and all(a < 0 for a in apex)
    assert max(apex) - min(apex) < 1e-3


def test_eigsh_hessian():
    out = run("eigsh_hessian.py", "--rings", 5, "--k", 4)
    negative = dict(re.findall(r"(\w+): H .*; (\d+) negative", out))
    assert negative == {"natural": "0", "inverted": "0", "transition": "1"}


def test_neb_cap_ase():
    pytest.importorskip("ase")
    out = run("neb_cap_ase.py", "--rings", 5, "--steps", 150)
    ase_barrier = float(re.search(r"ASE NEB .*barrier ([\d.e+]+)", out).group(1))
    dsm_barrier = float(re.search(r"run_cap on the same cap: bistable, barrier ([\d.e+]+)", out).group(1))
    # a short FIRE run is above the converged band's top, but not far above it
    assert dsm_barrier * 0.99 < ase_barrier < dsm_barrier * 1.3


def test_landscape_plot(tmp_path):
    pytest.importorskip("matplotlib")
    db = ROOT / "docs" / "cylinder"  # its default; read-only, nothing written there
    before = sorted(os.listdir(db))
    out = run("landscape_plot.py", "--out", tmp_path / "graph.png")
    assert sorted(os.listdir(db)) == before
    assert "8 minima, 4 transition states" in out
    png = (tmp_path / "graph.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10000
