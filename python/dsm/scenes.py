"""The thesis's scenes, from the same keys as the TOML scene files.

``cap(**keys)``, ``cylinder(**keys)`` and ``lame(**keys)`` build a scene and
return an object with ``.model`` (:class:`dsm.Model`), ``.problem``
(:class:`dsm.Problem`: the scene's fixed DOFs and loads) and ``.x0`` (a start
on the problem's free DOFs). Keys are the fields of ``dsm::scenes::cap::CapScene``,
``cylinder::CylinderScene`` and ``lame::LameScene`` (``docs/README-solvers.md``,
``docs/README-cylinder.md``, ``docs/README-lame.md``); nested tables are dicts
(``lame(mesh={"h_inner": 4.0})``); ``None`` leaves a key at its default. A
scene file may be given first (``cap("cap.toml", rings=8)``): keys override it.
Unknown keys and bad values raise ``ValueError`` with the library's message.

The protocols the ``dsm`` CLI runs return dataclasses whose fields are the
CSV columns the CLI writes:

- :func:`run_cap` -- ``dsm cap``: a ``cap.csv`` row, plus the indentation curve,
  the NEB / string bands and the natural, transition and inverted states;
- :func:`run_lame_buckling` -- ``dsm lame --buckling``;
- :func:`run_cylinder_buckling` -- ``dsm cylinder buckling``.

Each runs with the interpreter released (other Python threads go on).
"""

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np

from . import _dsm

__all__ = [
    "cap",
    "cylinder",
    "lame",
    "run_cap",
    "run_lame_buckling",
    "run_cylinder_buckling",
    "CapResult",
    "LameBucklingResult",
    "CylinderBucklingResult",
]


def cap(path=None, /, **keys):
    """The spherical cap of thesis §3.3 (``dsm::scenes::cap``).

    Returns a ``Cap`` with ``.model``, ``.problem``, ``.x0`` (the natural state,
    free DOFs), ``.mirrored()`` (a start for the inverted state), ``.apex_z(y)``,
    ``.relax(y0)`` (the library's Newton relaxation, as ``dsm cap``),
    ``.thickness``, ``.height``, ``.gtol``, ``.apex``, ``.boundary``, ``.triangles``.
    """
    return _dsm.cap_scene(path, keys)


def cylinder(path=None, /, **keys):
    """The axially compressed cylinder of thesis §3.4 (``dsm::scenes::cylinder``).

    ``.x0`` is the affinely compressed state at the scene's ``lambda``;
    ``.relax(y0)`` the library's Newton relaxation; energies over ``.kb`` are ``E_r``.
    """
    return _dsm.cylinder_scene(path, keys)


def lame(path=None, /, **keys):
    """The Lamé setup of thesis Chapter 4 (``dsm::scenes::lame``).

    ``.x0`` is the flat rest state; ``problem.energy(y) + .load_offset`` is
    the thesis's total energy.
    """
    return _dsm.lame_scene(path, keys)


@dataclass
class CapResult:
    """One ``dsm cap`` run: the ``cap.csv`` columns, then the case files' contents.

    Barrier fields are ``None`` where the CSV leaves them empty (a monostable
    cap, or a path method that did not converge).
    """

    alpha: float
    lambda_d: float
    thickness: float
    nodes: int
    regime: str
    max_indent_force: float
    released_apex_z: float
    barrier: Optional[float]
    neb_barrier: Optional[float]
    string_barrier: Optional[float]
    neb_iterations: Optional[int]
    string_iterations: Optional[int]
    rollbacks: Optional[int]
    pushes: Optional[int]
    ts_negative_eigenvalues: Optional[int]
    seconds: float
    #: ``indentation_<tag>.csv``: travel, apex_z, force, elastic_energy, converged (arrays)
    indentation: Dict[str, np.ndarray] = field(repr=False)
    #: ``path_<tag>_<method>.csv`` per method run (``"neb"``, ``"string"``): image,
    #: arc_length, s_l1, energy, apex_z (arrays), converged, ts_index
    paths: Dict[str, Dict[str, Any]] = field(repr=False)
    #: the natural, transition (``None`` when monostable) and inverted states, free DOFs
    natural: np.ndarray = field(repr=False)
    transition_state: Optional[np.ndarray] = field(repr=False)
    inverted: np.ndarray = field(repr=False)

    CSV_COLUMNS = (
        "alpha,lambda_d,thickness,nodes,regime,max_indent_force,released_apex_z,barrier,"
        "neb_barrier,string_barrier,neb_iterations,string_iterations,rollbacks,pushes,"
        "ts_negative_eigenvalues,seconds"
    ).split(",")

    def row(self) -> Dict[str, Any]:
        """The ``cap.csv`` row as a dict (column -> value)."""
        return {c: getattr(self, c) for c in self.CSV_COLUMNS}


def _arrays(d):
    out = {}
    for k, v in d.items():
        out[k] = np.asarray(v) if isinstance(v, list) else v
    return out


def run_cap(path=None, /, verbose=False, **keys) -> CapResult:
    """``dsm cap`` on one scene (indent, release, NEB + string, saddle check).

    ``verbose=True`` prints the library's progress notes on stderr.
    """
    d = _dsm.run_cap(path, keys, verbose)
    d["indentation"] = _arrays(d["indentation"])
    d["paths"] = {k: _arrays(v) for k, v in d["paths"].items()}
    return CapResult(**d)


@dataclass
class LameBucklingResult:
    """One ``dsm lame --buckling`` run: its CSV columns, then the flat state.

    ``critical_load_factor`` is ``None`` where the CLI prints ``inf`` (stable
    up to the largest load factor tried); ``wrinkle_number`` is then 0.
    """

    r_in: float
    r_out: float
    bending: float
    stretching: float
    gamma_in: float
    gamma_out: float
    substrate: float
    nodes: int
    critical_load_factor: Optional[float]
    wrinkle_number: int
    flat_total_energy: float
    flat_iterations: int


def run_lame_buckling(path=None, /, verbose=False, **keys) -> LameBucklingResult:
    """``dsm lame --buckling``: linear buckling of the flat prestressed annulus."""
    return LameBucklingResult(**_dsm.run_lame_buckling(path, keys, verbose))


@dataclass
class CylinderBucklingResult:
    """One ``dsm cylinder buckling`` run: its CSV columns, then the bisection."""

    aspect: float
    rt: float
    nodes: int
    critical_lambda: float
    classical_lambda: float
    #: half-width of the last bracket of critical_lambda
    bracket: float
    #: every evaluated shortening ratio: lambda, stable, eigenvalue, energy_r
    samples: List[Dict[str, Any]] = field(repr=False)


def run_cylinder_buckling(path=None, /, verbose=False, **keys) -> CylinderBucklingResult:
    """``dsm cylinder buckling``: critical shortening ratio of the unbuckled state."""
    return CylinderBucklingResult(**_dsm.run_cylinder_buckling(path, keys, verbose))
