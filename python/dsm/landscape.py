"""Energy-landscape databases (``dsm::landscape``) and their disconnectivity graphs.

>>> db = dsm.landscape.Database("docs/cylinder")
>>> db.minima["energy_r"], db.transition_states[["min_a", "min_b"]]
>>> x = db.load_minimum(3)            # coordinates, read from states/ now
>>> g = db.graph(levels=20)           # the disconnectivity tree
>>> for (x0, e0), (x1, e1), m in g.segments: plt.plot([x0, x1], [e0, e1])

The layout of a database directory is documented in ``docs/README-landscape.md``.
"""

from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from . import _dsm

__all__ = ["Database", "Graph", "Node", "Level"]

_MINIMA_TYPES = {
    "id": np.int64,
    "energy_r": np.float64,
    "rows": np.int64,
    "dimples": np.int64,
    "negative_eigenvalues": np.int64,
    "energy": np.float64,
}
_TS_TYPES = {
    "id": np.int64,
    "min_a": np.int64,
    "min_b": np.int64,
    "energy_r": np.float64,
    "negative_eigenvalues": np.int64,
    "energy": np.float64,
    "path_length": np.float64,
    "barrier_from_a": np.float64,
    "barrier_from_b": np.float64,
}


def _structured(columns, types):
    """A numpy structured array from a dict of equal-length columns (in order)."""
    n = len(next(iter(columns.values()))) if columns else 0
    dtype = []
    for name, values in columns.items():
        if name in types:
            dtype.append((name, types[name]))
        elif values and isinstance(values[0], str):
            dtype.append((name, "U%d" % max(1, max(len(v) for v in values))))
        elif name in ("label", "outcome"):
            dtype.append((name, "U1"))
        else:
            dtype.append((name, np.float64))
    out = np.zeros(n, dtype=dtype)
    for name, values in columns.items():
        out[name] = values
    return out


@dataclass
class Node:
    """A node of the compressed disconnectivity tree: a superbasin or a leaf.

    Drawn as a vertical line from ``(x, top)`` to ``(x, bottom)`` and a line
    from ``(x, bottom)`` to each child's ``(x, top)``.
    """

    top: float
    bottom: float
    x: float
    parent: Optional[int]
    children: List[int]
    #: ids of all minima in the superbasin (a leaf: its cluster), ascending
    minima: List[int]
    #: a leaf's representative (lowest) minimum, else None
    minimum: Optional[int]


@dataclass
class Level:
    """One energy level and its superbasins (sets of minimum ids)."""

    energy: float
    basins: List[List[int]]


@dataclass
class Route:
    """A route of transition states between two minima: its highest
    ``energy`` (``energy_r``), the ``saddle`` (transition-state id) at that
    energy (None for a route without a step), the ``minima`` along it and
    the ``transition_states`` between them."""

    energy: float
    saddle: Optional[int]
    minima: List[int]
    transition_states: List[int]


@dataclass
class Graph:
    """A disconnectivity graph (``dsm::landscape::disconnectivity::Graph``)."""

    nodes: List[Node]
    #: indices into ``nodes`` of the roots, left to right
    roots: List[int]
    #: the levels, lowest first
    levels: List[Level]
    #: minima with no transition state at or below the top
    isolated: List[int]
    #: minima above the top level (not drawn)
    above_top: List[int]
    #: every line of the drawing: ((x, energy), (x, energy), leaf minimum or None)
    segments: List[Tuple[Tuple[float, float], Tuple[float, float], Optional[int]]]

    def leaves(self) -> List[int]:
        """Indices of the leaves, left to right."""
        leaves = [i for i, n in enumerate(self.nodes) if not n.children]
        return sorted(leaves, key=lambda i: self.nodes[i].x)

    def plot(self, ax=None, labels=None, color="k", **line_kw):
        """Draws the graph with matplotlib on ``ax`` (default: the current axes).

        ``labels``: a sequence indexed by minimum id (e.g. ``db.minima["label"]``)
        written under the leaves. Returns ``ax``.
        """
        import matplotlib.pyplot as plt

        ax = ax if ax is not None else plt.gca()
        for (x0, e0), (x1, e1), _ in self.segments:
            ax.plot([x0, x1], [e0, e1], color=color, **line_kw)
        if labels is not None:
            for i in self.leaves():
                n = self.nodes[i]
                ax.annotate(str(labels[n.minimum]), (n.x, n.bottom), textcoords="offset points",
                            xytext=(0, -10), ha="center", va="top", fontsize=8)
        ax.set_xticks([])
        ax.set_ylabel("energy")
        return ax


class Database:
    """A landscape database directory, read when opened.

    ``minima``, ``transition_states`` and ``attempts`` are numpy structured
    arrays with the CSV files' columns (extra numeric columns included, NaN
    where a row has none); coordinates are read on demand by
    :meth:`load_minimum` / :meth:`load_transition_state`. The database is
    opened read-only: no writer's lock is taken and nothing is created or
    written, so a database can be read while a survey is writing to it (each
    file is seen old or new, as the writer replaces files atomically).
    :meth:`to_pandas` gives DataFrames when pandas is installed.
    """

    def __init__(self, path):
        self._db = _dsm._Database(path)
        cols, self.minima_extra = self._db.minima_columns()
        self.minima = _structured(cols, _MINIMA_TYPES)
        cols, self.transition_states_extra = self._db.transition_states_columns()
        self.transition_states = _structured(cols, _TS_TYPES)
        self.attempts = _structured(self._db.attempts_columns(), {"min_a": np.int64, "min_b": np.int64})

    @property
    def path(self):
        """The database directory."""
        return self._db.path

    def load_minimum(self, id) -> np.ndarray:
        """Coordinates of minimum ``id`` (from ``states/min_<id>.f64``)."""
        return self._db.load_state("minimum", id)

    def load_transition_state(self, id) -> np.ndarray:
        """Coordinates of transition state ``id`` (from ``states/ts_<id>.f64``)."""
        return self._db.load_state("transition_state", id)

    def graph(self, levels=20, top=None, cluster_below=None, cluster_key="dimples",
              include_isolated=False, centre_lowest=False) -> Graph:
        """The disconnectivity graph over ``energy_r`` (options as
        ``dsm::landscape::disconnectivity::GraphOptions``; ``cluster_key`` is
        ``"dimples"``, ``"label"`` or ``"any"``)."""
        d = self._db.graph(levels, top, cluster_below, cluster_key, include_isolated, centre_lowest)
        return Graph(
            nodes=[Node(**n) for n in d["nodes"]],
            roots=d["roots"],
            levels=[Level(**lv) for lv in d["levels"]],
            isolated=d["isolated"],
            above_top=d["above_top"],
            segments=[(tuple(a), tuple(b), m) for a, b, m in d["segments"]],
        )

    def routes(self, from_, to, count=1) -> List[Route]:
        """Up to ``count`` lowest routes from minimum ``from_`` to minimum
        ``to`` sharing no transition state, lowest first (the first is the
        lowest route: its ``energy`` is the barrier top between the two;
        ``dsm::landscape::barriers::distinct_routes``). Empty when the two
        are not connected."""
        if count < 0:
            raise ValueError("count = %r must be >= 0" % (count,))
        return [Route(**r) for r in self._db.routes(from_, to, count)]

    def to_pandas(self):
        """``(minima, transition_states, attempts)`` as pandas DataFrames (needs pandas)."""
        import pandas as pd

        return (pd.DataFrame(self.minima), pd.DataFrame(self.transition_states),
                pd.DataFrame(self.attempts))

    def __repr__(self):
        return "dsm.landscape.Database(%r: %d minima, %d transition states)" % (
            str(self.path), len(self.minima), len(self.transition_states))
