//! LAMMPS data files and input scripts for the Koiter shell models, run by
//! the dsm LAMMPS plugin (`plugins/lammps/`, `make lammps-plugin`; see
//! `docs/README-lammps.md`). The legacy spring network's standard-style
//! output is [`super::lammps`].
//!
//! **Topology** (what LAMMPS stores, all in the data file, `atom_style molecular`):
//! - one atom per node (`id mol type x y z`, 1-based ids = node + 1), at the
//!   current positions (the rest shape unless a configuration is given);
//! - one angle of type 1 per triangle (`angle_style dsm/membrane`), atoms in
//!   the triangle's order;
//! - hinge bending: one dihedral of type 1 per interior edge
//!   (`dihedral_style dsm/hinge`), atoms `[wing1, i, j, wing2]` of
//!   [`crate::topology::Topology::hinges`];
//! - triangle-averaged / quadratic-fit bending: one angle of type 2 per 6-node
//!   stencil (`angle_style hybrid dsm/membrane dsm/averaged|dsm/quadfit`),
//!   atoms = its central triangle `(c0, c1, c2)`. LAMMPS has no 6-atom
//!   topology, so the outer atoms `o0, o1, o2` and the stencil's area weight
//!   are per-atom data of `c0` (section `Stencils`, read into
//!   `fix property/atom i2_dsm_stencil 4S d2_dsm_weight S ghost yes`; slot
//!   `s` of atom `c0` holds `[c1, o0, o1, o2]` as ids and the weight, `S` the
//!   largest number of stencils sharing a `c0`, unused slots 0). Being
//!   per-atom data, it migrates with the atoms between ranks, and each rank
//!   reaches the outer atoms as ghosts (the communication cutoff, as in the
//!   thesis's §2.4 styles).
//! - rest coordinates of every atom (section `Rest`, read into
//!   `fix property/atom d2_dsm_rest 3 ghost yes`): each element's rest data
//!   is computed from them by dsm's kernels, so nothing per element is
//!   stored beyond the topology (no per-element types).
//!
//! The material `E nu t` (one type) goes into the input script's
//! `angle_coeff` / `dihedral_coeff` lines. Numbers are written with Rust's
//! shortest round-trip formatting, so LAMMPS reads back exactly our values.
//! The box is non-periodic (`boundary m m m`): the styles use absolute rest
//! coordinates, so periodic images are not supported.

use std::fmt::Write as _;

use super::lammps::bounding_box;
use crate::error::{DsmError, Result};
use crate::kernels::stencil::stencils;
use crate::mesh::TriMesh;
use crate::shell::{Bending, Koiter};
use crate::topology::Topology;

/// A data file and an input script for one shell.
#[derive(Clone, Debug, PartialEq)]
pub struct ShellLammps {
    /// The LAMMPS data file (text).
    pub data: String,
    /// The input script (text) that loads the plugin, reads `data` and runs `run 0`.
    pub script: String,
    /// The communication cutoff written into the script (length).
    pub comm_cutoff: f64,
}

/// Options of [`shell_lammps`].
#[derive(Clone, Debug, PartialEq)]
pub struct ShellLammpsOptions {
    /// Path of the data file as the script names it.
    pub data_file: String,
    /// Path of `dsmplugin.so` as the script's default (`-var dsmplugin PATH` overrides it).
    pub plugin: String,
    /// Current positions (node-major, `3 nnode`); `None`: the rest shape.
    pub positions: Option<Vec<f64>>,
    /// Communication cutoff as a multiple of the longest edge (rest or
    /// current); `> 2` so that a rank sees every atom of its stencils.
    pub cutoff_edges: f64,
}

impl Default for ShellLammpsOptions {
    fn default() -> Self {
        Self {
            data_file: "shell.data".into(),
            plugin: "build/lammps/dsmplugin.so".into(),
            positions: None,
            cutoff_edges: 3.0,
        }
    }
}

/// The LAMMPS data file and input script of the Koiter shell `mesh` (rest
/// shape) with `material` and `bending` (membrane always; `Bending::None`:
/// membrane only). Fails on an invalid material, a mesh the models reject
/// (non-manifold, zero-area triangles, no interior triangle for the 6-node
/// models), wrong or non-finite positions, or `cutoff_edges <= 2`.
pub fn shell_lammps(
    mesh: &TriMesh,
    material: Koiter,
    bending: Bending,
    opts: &ShellLammpsOptions,
) -> Result<ShellLammps> {
    material.validate()?;
    let rest = mesh.coordinates();
    let n = mesh.nnode();
    let x = match &opts.positions {
        Some(p) if p.len() != rest.len() => {
            return Err(DsmError::shape(format!(
                "positions: {} values for {n} nodes (need {})",
                p.len(),
                rest.len()
            )))
        }
        Some(p) => {
            crate::error::check_finite("positions", p)?;
            p.clone()
        }
        None => rest.clone(),
    };
    if !(opts.cutoff_edges.is_finite() && opts.cutoff_edges > 2.0) {
        return Err(DsmError::invalid(format!(
            "cutoff_edges = {} must be finite and > 2 (a stencil spans two edges)",
            opts.cutoff_edges
        )));
    }
    // Validates the mesh the way the models do (orientation, manifold, areas).
    crate::shell::shell_model(mesh, material, bending)?;
    let topo = Topology::new(n, &mesh.triangles)?;
    let st = match bending {
        Bending::Averaged | Bending::QuadFit => stencils(&rest, &mesh.triangles)?,
        _ => Vec::new(),
    };
    let hinges: &[[usize; 4]] = if bending == Bending::Hinge {
        &topo.hinges
    } else {
        &[]
    };
    let mut longest = 0.0f64;
    for tri in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            for p in [&rest, &x] {
                let d2: f64 = (0..3).map(|d| (p[3 * a + d] - p[3 * b + d]).powi(2)).sum();
                longest = longest.max(d2.sqrt());
            }
        }
    }
    let comm_cutoff = opts.cutoff_edges * longest;
    // stencil slots per central node c0
    let mut slots: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for (k, s) in st.iter().enumerate() {
        slots[s.nodes[0]].push((k, s.weight));
    }
    let nslot = slots.iter().map(Vec::len).max().unwrap_or(0);

    let mut d = String::new();
    let _ = writeln!(
        d,
        "LAMMPS data file written by dsm {}: Koiter shell, membrane + {} bending (dsm LAMMPS plugin)\n",
        env!("CARGO_PKG_VERSION"),
        bending.name()
    );
    let nangle = mesh.triangles.len() + st.len();
    let _ = writeln!(d, "{n} atoms\n1 atom types");
    let _ = writeln!(
        d,
        "{nangle} angles\n{} angle types",
        if st.is_empty() { 1 } else { 2 }
    );
    if !hinges.is_empty() {
        let _ = writeln!(d, "{} dihedrals\n1 dihedral types", hinges.len());
    }
    let (lo, hi) = bounding_box(&x);
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let margin = if extent > 0.0 { 0.05 * extent } else { 1.0 };
    let _ = writeln!(d);
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(
            d,
            "{:e} {:e} {name}lo {name}hi",
            lo[k] - margin,
            hi[k] + margin
        );
    }
    let _ = writeln!(d, "\nMasses\n\n1 1\n\nAtoms # molecular\n");
    for (i, p) in x.chunks(3).enumerate() {
        let _ = writeln!(d, "{} 1 1 {:e} {:e} {:e}", i + 1, p[0], p[1], p[2]);
    }
    let _ = writeln!(d, "\nAngles\n");
    for (k, t) in mesh.triangles.iter().enumerate() {
        let _ = writeln!(d, "{} 1 {} {} {}", k + 1, t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let m = mesh.triangles.len();
    for (k, s) in st.iter().enumerate() {
        let c = s.nodes;
        let _ = writeln!(d, "{} 2 {} {} {}", m + k + 1, c[0] + 1, c[1] + 1, c[2] + 1);
    }
    if !hinges.is_empty() {
        let _ = writeln!(d, "\nDihedrals\n");
        for (k, h) in hinges.iter().enumerate() {
            let _ = writeln!(
                d,
                "{} 1 {} {} {} {}",
                k + 1,
                h[0] + 1,
                h[1] + 1,
                h[2] + 1,
                h[3] + 1
            );
        }
    }
    let _ = writeln!(d, "\nRest\n");
    for (i, p) in rest.chunks(3).enumerate() {
        let _ = writeln!(d, "{} {:e} {:e} {:e}", i + 1, p[0], p[1], p[2]);
    }
    if nslot > 0 {
        let _ = writeln!(d, "\nStencils\n");
        for (i, own) in slots.iter().enumerate() {
            let mut ints = Vec::with_capacity(4 * nslot);
            let mut ws = Vec::with_capacity(nslot);
            for s in 0..nslot {
                match own.get(s) {
                    Some(&(k, w)) => {
                        let v = st[k].nodes;
                        ints.extend([v[1], v[3], v[4], v[5]].map(|a| (a + 1).to_string()));
                        ws.push(format!("{w:e}"));
                    }
                    None => {
                        ints.extend(["0", "0", "0", "0"].map(String::from));
                        ws.push("0".into());
                    }
                }
            }
            let _ = writeln!(d, "{} {} {}", i + 1, ints.join(" "), ws.join(" "));
        }
    }

    let script = script(&ShellScript {
        data_file: &opts.data_file,
        plugin: &opts.plugin,
        material,
        bending,
        nslot,
        comm_cutoff,
    });
    Ok(ShellLammps {
        data: d,
        script,
        comm_cutoff,
    })
}

struct ShellScript<'a> {
    data_file: &'a str,
    plugin: &'a str,
    material: Koiter,
    bending: Bending,
    nslot: usize,
    comm_cutoff: f64,
}

fn script(s: &ShellScript) -> String {
    let (e, nu, t) = (s.material.young, s.material.poisson, s.material.thickness);
    let mut o = String::new();
    let _ = writeln!(
        o,
        "# dsm Koiter shell (membrane + {} bending) in LAMMPS through the dsm plugin.\n\
         # Run: lmp -in <this script> [-var dsmplugin /path/to/dsmplugin.so]; under MPI:\n\
         # mpiexec -np N lmp -in <this script>. pe = dsm's energy, f = -grad E.\n\
         variable       dsmplugin index {}\n\
         plugin         load ${{dsmplugin}}\n\
         units          lj          # the data file is in the caller's units; lj does no conversion\n\
         dimension      3\n\
         boundary       m m m       # non-periodic (the styles use absolute rest coordinates)\n\
         atom_style     molecular\n\
         atom_modify    sort 0 0.0",
        s.bending.name(),
        s.plugin
    );
    let stencil = s.nslot > 0;
    let bend_style = match s.bending {
        Bending::Averaged => "dsm/averaged",
        Bending::QuadFit => "dsm/quadfit",
        _ => "",
    };
    if stencil {
        let _ = writeln!(o, "angle_style    hybrid dsm/membrane {bend_style}");
    } else {
        let _ = writeln!(o, "angle_style    dsm/membrane");
    }
    if s.bending == Bending::Hinge {
        let _ = writeln!(o, "dihedral_style dsm/hinge");
    }
    let _ = writeln!(
        o,
        "fix            dsmrest all property/atom d2_dsm_rest 3 ghost yes"
    );
    let mut read = format!("read_data      {} fix dsmrest NULL Rest", s.data_file);
    if stencil {
        let _ = writeln!(
            o,
            "fix            dsmstencil all property/atom i2_dsm_stencil {} d2_dsm_weight {} ghost yes",
            4 * s.nslot,
            s.nslot
        );
        read.push_str(" fix dsmstencil NULL Stencils");
    }
    let _ = writeln!(o, "{read}");
    if stencil {
        let _ = writeln!(o, "angle_coeff    1 dsm/membrane {e:e} {nu:e} {t:e}");
        let _ = writeln!(o, "angle_coeff    2 {bend_style} {e:e} {nu:e} {t:e}");
    } else {
        let _ = writeln!(o, "angle_coeff    1 {e:e} {nu:e} {t:e}");
    }
    if s.bending == Bending::Hinge {
        let _ = writeln!(o, "dihedral_coeff 1 {e:e} {nu:e} {t:e}");
    }
    let _ = writeln!(
        o,
        "comm_modify    cutoff {:e}  # >= 2 edges: a rank must see all atoms of its elements\n\
         thermo_style   custom step pe eangle edihed fnorm fmax\n\
         thermo_modify  norm no format float %23.16e\n\
         run            0",
        s.comm_cutoff
    );
    o
}

/// Settings of a LAMMPS NEB run ([`neb_input`]).
#[derive(Clone, Debug, PartialEq)]
pub struct NebOptions {
    /// `fix neb` spring constant (force / length).
    pub spring: f64,
    /// FIRE timestep (LAMMPS `timestep`, lj units).
    pub timestep: f64,
    /// Stop when the largest replica force is below this (force).
    pub ftol: f64,
    /// Steps without, then with the climbing image.
    pub steps: [usize; 2],
    /// Output every this many steps.
    pub every: usize,
}

impl Default for NebOptions {
    fn default() -> Self {
        Self {
            spring: 100.0,
            timestep: 0.002,
            ftol: 1e-3,
            steps: [1500, 3000],
            every: 250,
        }
    }
}

/// The input of a LAMMPS NEB with one partition per replica
/// (`mpiexec -np R lmp -partition Rx1 -in in.neb`): the script (the shell
/// script `shell` minus its `run 0`, plus one `fix setforce` per set of
/// constrained components, `fix neb`, `min_style fire`, `neb … each
/// coords.${u}`) and one coordinate file per replica (`coords.1` …, text:
/// the atom count, then `id x y z`). `band` holds full node-major
/// coordinates, first and last replica the end states; `constraints` are
/// fixed `(node, component)` pairs, 0-based. Fails on fewer than 3
/// replicas, a wrong length or an out-of-range constraint.
pub fn neb_input(
    shell: &ShellLammps,
    band: &[Vec<f64>],
    constraints: &[(usize, usize)],
    opts: &NebOptions,
) -> Result<(String, Vec<String>)> {
    let nnode = band.first().map_or(0, |b| b.len() / 3);
    if band.len() < 3 || band.iter().any(|b| b.len() != 3 * nnode) || nnode == 0 {
        return Err(DsmError::shape(
            "neb_input: need at least 3 replicas of the same 3 nnode coordinates",
        ));
    }
    let mut mask = vec![0u8; nnode];
    for &(n, c) in constraints {
        if n >= nnode || c > 2 {
            return Err(DsmError::invalid(format!(
                "neb_input: constraint (node {}, component {c}) out of range",
                n + 1
            )));
        }
        mask[n] |= 1 << c;
    }
    let mut s = shell.script.replace("run            0\n", "").replace(
        "atom_modify    sort 0 0.0",
        "atom_modify    sort 0 0.0 map array",
    );
    for m in 1u8..8 {
        let ids: Vec<String> = (0..nnode)
            .filter(|&i| mask[i] == m)
            .map(|i| (i + 1).to_string())
            .collect();
        if ids.is_empty() {
            continue;
        }
        let comp = |b: u8| if m & b != 0 { "0.0" } else { "NULL" };
        let _ = writeln!(s, "group          fixed{m} id {}", ids.join(" "));
        let _ = writeln!(
            s,
            "fix            fixed{m} fixed{m} setforce {} {} {}",
            comp(1),
            comp(2),
            comp(4)
        );
    }
    let _ = writeln!(
        s,
        "fix            band all neb {:e} parallel ideal\n\
         timestep       {:e}\n\
         min_style      fire\n\
         min_modify     norm max\n\
         variable       u uloop {}\n\
         neb            0.0 {:e} {} {} {} each coords.${{u}}",
        opts.spring,
        opts.timestep,
        band.len(),
        opts.ftol,
        opts.steps[0],
        opts.steps[1],
        opts.every
    );
    let coords = band
        .iter()
        .map(|x| {
            let mut c = format!("{nnode}\n");
            for (i, p) in x.chunks(3).enumerate() {
                let _ = writeln!(c, "{} {:e} {:e} {:e}", i + 1, p[0], p[1], p[2]);
            }
            c
        })
        .collect();
    Ok((s, coords))
}

/// The last NEB progress line of LAMMPS's universe output (screen):
/// `(step, largest replica force, forward barrier EBF)`; `None` if absent.
pub fn neb_progress(stdout: &str) -> Option<(usize, f64, f64)> {
    let line = stdout.lines().rfind(|l| {
        let t: Vec<&str> = l.split_whitespace().collect();
        t.len() > 8 && t[0].parse::<usize>().is_ok() && t[6].parse::<f64>().is_ok()
    })?;
    let t: Vec<&str> = line.split_whitespace().collect();
    Some((t[0].parse().ok()?, t[1].parse().ok()?, t[6].parse().ok()?))
}
