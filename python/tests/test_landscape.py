"""dsm.landscape.Database: the CSV tables as structured arrays, states on
demand, and the disconnectivity tree.

References: a 4-minimum database written here by hand (CSV and the documented
binary state format, docs/README-landscape.md) whose superbasins, tree and
x-layout are worked out by hand from the documented construction; and
docs/cylinder (a real survey) read with Python's csv module. Opening is
read-only: checked against the directory's files before and after, and
against a real writer (the Rust API's Database::open_or_create in
examples/python_reference.rs) holding the database's lock.
"""

import csv
import fcntl
import os
import subprocess
import struct

import numpy as np
import pytest

import dsm
from conftest import ROOT

MINIMA = """id,energy_r,label,rows,dimples,negative_eigenvalues,energy,depth
0,0,a,1,1,0,0.0,7.5
1,1,b,1,2,0,10.0,
2,0.5,c,1,1,0,5.0,2.5
3,3,d,2,4,0,30.0,1
"""
TS = """id,min_a,min_b,energy_r,negative_eigenvalues,energy,path_length,barrier_from_a,barrier_from_b
0,0,1,2,1,20,4.5,2,1
1,1,2,1.5,1,15,3.0,0.5,1
"""
ATTEMPTS = """min_a,min_b,outcome
0,1,connected
1,2,connected
0,3,failed
"""


@pytest.fixture
def db_dir(tmp_path):
    d = tmp_path / "db"
    (d / "states").mkdir(parents=True)
    (d / "minima.csv").write_text(MINIMA)
    (d / "transition_states.csv").write_text(TS)
    (d / "attempts.csv").write_text(ATTEMPTS)
    x = np.array([1.0, -2.5, 3.25, 1e-300])
    (d / "states" / "min_2.f64").write_bytes(b"DSMSTATE" + struct.pack("<Q", x.size) + x.astype("<f8").tobytes())
    return d, x


def test_tables(db_dir):
    db = dsm.landscape.Database(db_dir[0])
    m, t, a = db.minima, db.transition_states, db.attempts
    assert len(m) == 4 and len(t) == 2 and len(a) == 3
    np.testing.assert_array_equal(m["energy_r"], [0, 1, 0.5, 3])
    assert list(m["label"]) == ["a", "b", "c", "d"]
    np.testing.assert_array_equal(m["dimples"], [1, 2, 1, 4])
    np.testing.assert_array_equal(m["depth"][[0, 2, 3]], [7.5, 2.5, 1])
    assert np.isnan(m["depth"][1])  # an empty field is a missing value
    assert db.minima_extra == ["depth"]
    np.testing.assert_array_equal(t["min_a"], [0, 1])
    np.testing.assert_array_equal(t["path_length"], [4.5, 3.0])
    assert list(a["outcome"]) == ["connected", "connected", "failed"]
    assert "4 minima" in repr(db)


def test_states_on_demand(db_dir):
    d, x = db_dir
    db = dsm.landscape.Database(d)
    np.testing.assert_array_equal(db.load_minimum(2), x)
    with pytest.raises(FileNotFoundError, match="min_0.f64"):  # DSM_IO, an OSError
        db.load_minimum(0)  # no file
    with pytest.raises(ValueError, match="outside 0..4"):
        db.load_minimum(4)
    with pytest.raises(ValueError, match="outside"):
        db.load_transition_state(-1)
    # written after opening: still found, since states are read when asked for
    y = np.arange(3.0)
    (d / "states" / "ts_1.f64").write_bytes(b"DSMSTATE" + struct.pack("<Q", 3) + y.tobytes())
    np.testing.assert_array_equal(db.load_transition_state(1), y)


def test_graph_by_hand(db_dir):
    """Levels 0, 0.5, 1, 1.5, 2 (lowest minimum to the highest state); minimum
    3 lies above the top. Superbasins: {0}; {0},{2}; {0},{1},{2}; {0},{1,2};
    {0,1,2}. Tree: root {0,1,2} -> leaf 0 and node {1,2} -> leaves 2, 1
    (children by lowest energy, left to right): leaves at x = 0 (min 0),
    1 (min 2), 2 (min 1), node {1,2} at 1.5, root at 0.75."""
    g = dsm.landscape.Database(db_dir[0]).graph(levels=5)
    assert [lv.energy for lv in g.levels] == pytest.approx([0, 0.5, 1, 1.5, 2])
    assert [lv.basins for lv in g.levels] == [[[0]], [[0], [2]], [[0], [1], [2]], [[0], [1, 2]], [[0, 1, 2]]]
    assert g.above_top == [3] and g.isolated == []
    assert len(g.nodes) == 5 and len(g.roots) == 1
    root = g.nodes[g.roots[0]]
    assert root.minima == [0, 1, 2] and root.parent is None and root.x == pytest.approx(0.75)
    left, right = (g.nodes[c] for c in root.children)
    assert left.minimum == 0 and left.x == 0 and left.bottom == 0
    assert right.minima == [1, 2] and right.x == pytest.approx(1.5)
    assert [g.nodes[c].minimum for c in right.children] == [2, 1]
    assert [g.nodes[i].minimum for i in g.leaves()] == [0, 2, 1]
    assert [g.nodes[i].bottom for i in g.leaves()] == [0, 0.5, 1]
    # every segment joins a node's ends or a node to its child
    ends = {(n.x, n.top) for n in g.nodes} | {(n.x, n.bottom) for n in g.nodes}
    assert g.segments and all(a in ends and b in ends for a, b, _ in g.segments)
    with pytest.raises(ValueError, match=r"levels = 1 must be in \[2, "):
        dsm.landscape.Database(db_dir[0]).graph(levels=1)
    with pytest.raises(ValueError, match="cluster_key"):
        dsm.landscape.Database(db_dir[0]).graph(cluster_key="colour")


def test_routes_by_hand(db_dir):
    """The hand-made graph is the chain 0 -(TS 0, E 2)- 1 -(TS 1, E 1.5)- 2,
    with 3 isolated: from 0 to 2 the one route climbs to 2 at TS 0; from 2
    to 1 the route tops at 1.5 (TS 1, above both minima); asking for more
    routes gives no second one (none avoids TS 0); 3 is reachable from
    nothing; a minimum with itself is a route without a step."""
    db = dsm.landscape.Database(db_dir[0])
    r = db.routes(0, 2, count=3)
    assert len(r) == 1
    assert (r[0].energy, r[0].saddle, r[0].minima, r[0].transition_states) == (2, 0, [0, 1, 2], [0, 1])
    (b,) = db.routes(2, 1)
    assert (b.energy, b.saddle, b.minima, b.transition_states) == (1.5, 1, [2, 1], [1])
    assert db.routes(0, 3, count=2) == []
    (c,) = db.routes(1, 1, count=2)
    assert (c.energy, c.saddle, c.minima) == (1, None, [1])
    with pytest.raises(ValueError, match="to = 4: minimum ids are 0..4"):
        db.routes(0, 4)
    with pytest.raises(ValueError, match="count"):
        db.routes(0, 1, count=-1)


def snapshot(d):
    """Every path under ``d`` with its size and modification time."""
    out = {}
    for root, dirs, files in os.walk(d):
        for name in dirs + files:
            p = os.path.join(root, name)
            st = os.lstat(p)
            out[os.path.relpath(p, d)] = (st.st_size, st.st_mtime_ns)
    return out


def test_a_real_survey():
    d = ROOT / "docs" / "cylinder"  # the repository's own copy: opening it writes nothing
    before = snapshot(d)
    db = dsm.landscape.Database(d)
    with open(d / "minima.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(db.minima) == len(rows)
    for name in rows[0]:
        col = db.minima[name]
        for v, r in zip(col, rows):
            if name == "label":
                assert v == r[name]
            elif r[name] == "":
                assert np.isnan(v)
            else:
                assert float(v) == float(r[name])
    with open(d / "transition_states.csv") as f:
        ts = list(csv.DictReader(f))
    np.testing.assert_array_equal(db.transition_states["energy_r"], [float(r["energy_r"]) for r in ts])
    g = db.graph(levels=20)
    assert sorted(m for i in g.leaves() for m in g.nodes[i].minima) == sorted(
        set(range(len(rows))) - set(g.isolated) - set(g.above_top))
    assert snapshot(d) == before


def test_opening_creates_nothing(tmp_path):
    """No states/, no lock, no scene.toml: a reader writes nothing at all."""
    d = tmp_path / "db"
    d.mkdir()
    (d / "minima.csv").write_text(MINIMA)
    (d / "transition_states.csv").write_text(TS)
    before = snapshot(d)
    db = dsm.landscape.Database(d)
    assert len(db.minima) == 4 and len(db.attempts) == 0
    db.graph(levels=5)
    with pytest.raises(FileNotFoundError, match="min_0.f64"):  # DSM_IO, an OSError
        db.load_minimum(0)
    del db
    assert snapshot(d) == before
    assert sorted(os.listdir(d)) == ["minima.csv", "transition_states.csv"]


def test_reading_while_a_writer_holds_the_lock(db_dir, reference_tool):
    """A reader opened first does not stop the writer taking the lock, and a
    reader opened while the writer holds it works and touches nothing."""
    d = db_dir[0]
    first = dsm.landscape.Database(d)
    writer = subprocess.Popen([str(reference_tool), "hold-db", str(d)], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = writer.stdout.readline()
        assert line == "locked 4\n", writer.stderr.read() if not line else line
        assert (d / "lock").read_text().strip() == str(writer.pid)
        with open(d / "lock") as f, pytest.raises(BlockingIOError):
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)  # the writer's lock is real
        before = snapshot(d)
        db = dsm.landscape.Database(d)
        np.testing.assert_array_equal(db.minima["energy_r"], first.minima["energy_r"])
        assert len(db.transition_states) == 2 and len(db.attempts) == 3
        np.testing.assert_array_equal(db.load_minimum(2), db_dir[1])
        assert db.graph(levels=5).above_top == [3]
        assert snapshot(d) == before
    finally:
        writer.stdin.close()
        rc = writer.wait(timeout=60)
    assert rc == 0, writer.stderr.read()


def test_missing_directory(tmp_path):
    with pytest.raises(FileNotFoundError):
        dsm.landscape.Database(tmp_path / "nothing")
    assert not (tmp_path / "nothing").exists()
