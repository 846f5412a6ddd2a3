"""dsm: discrete thin-shell mechanics for numpy, scipy and ASE.

- :class:`Model`: energy, gradient, exact sparse Hessian (``scipy.sparse.csc_array``)
  and Hessian-vector products of a shell or legacy spring network, on node-major
  coordinates ``x[3*i + d]`` of shape ``(ndof,)``;
- :class:`Problem`: a model with fixed DOFs and loads, on its free DOFs;
- :mod:`dsm.scenes`: the thesis's scenes (cap, cylinder, Lamé) from the same keys
  as the TOML scene files, and the protocols the ``dsm`` CLI runs;
- :mod:`dsm.landscape`: the energy-landscape database and disconnectivity graphs;
- :mod:`dsm.ase`: an ASE calculator (needs ``ase``).

Errors: a bad argument raises ``ValueError`` (``TypeError`` for a wrong dtype)
with dsm's message; ``err.status`` is dsm's stable numeric status code.
"""

from ._dsm import Model, Problem, __version__

from . import landscape, scenes

__all__ = ["Model", "Problem", "scenes", "landscape", "ase", "__version__"]


def __getattr__(name):
    # dsm.ase imports ASE, an optional dependency: only on first use
    if name == "ase":
        import importlib

        return importlib.import_module(".ase", __name__)
    raise AttributeError(f"module 'dsm' has no attribute {name!r}")
