"""A disconnectivity graph with matplotlib, from a dsm landscape database.

dsm.landscape.Database reads a survey's directory (minima.csv,
transition_states.csv, states/; docs/README-landscape.md): the tables come as
numpy structured arrays and graph() gives the disconnectivity tree's levels,
nodes and line segments. The default database is docs/cylinder, the thesis
§3.4 cylinder survey (A0 = 0.8, lambda = 0.9986) that `dsm cylinder survey` wrote.

    python examples/python/landscape_plot.py [--db docs/cylinder] [--out landscape.png]
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import dsm  # noqa: E402

here = pathlib.Path(__file__).resolve().parents[2]
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--db", default=str(here / "docs" / "cylinder"), help="database directory")
parser.add_argument("--out", default="landscape.png", help="PNG file to write")
parser.add_argument("--levels", type=int, default=20)
args = parser.parse_args()

db = dsm.landscape.Database(args.db)
m, ts = db.minima, db.transition_states
print(db)
for row in m[["id", "label", "energy_r"]]:
    print(f"  minimum {row['id']}: {row['label']:>4}  E_r = {row['energy_r']:.6f}")
g = db.graph(levels=args.levels)
print(f"graph: {len(g.nodes)} nodes, {len(g.leaves())} leaves, {len(g.levels)} levels; "
      f"isolated minima {g.isolated}, above the top {g.above_top}")

fig, ax = plt.subplots(figsize=(6, 4.5))
drawn = [g.nodes[i].minimum for i in g.leaves()]
lowest = min(drawn, key=lambda i: m["energy_r"][i])  # the lowest drawn minimum, in red
for (x0, e0), (x1, e1), leaf in g.segments:
    ax.plot([x0, x1], [e0, e1], color="tab:red" if leaf == lowest else "k", lw=1.2)
for i in g.leaves():
    n = g.nodes[i]
    ax.annotate(m["label"][n.minimum], (n.x, n.bottom), textcoords="offset points",
                xytext=(0, -4), ha="center", va="top", fontsize=8)
ax.set_xticks([])
ax.set_ylabel(r"$E_r$")
ax.set_title(f"{pathlib.Path(args.db).name}: {len(m)} minima, {len(ts)} transition states")
fig.tight_layout()
fig.savefig(args.out, dpi=120)
print(f"wrote {args.out}")
