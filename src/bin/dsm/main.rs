//! `dsm`: the command line over the library. First the thesis's scenes,
//! each from a scene file (TOML) or flags into an output directory, with
//! progress on stderr (`dsm cap`, `dsm cylinder …`, `dsm lame`, `dsm
//! lame-table`, `dsm landscape …`); then the mesh tools, which bridge ABAQUS
//! meshes, the legacy `init` arrays, LAMMPS data files and ParaView:
//!
//! ```text
//! dsm info mesh.inp                                   # counts, quality, bounding box, sets
//! dsm topology mesh.inp --E 70e3 --nu 0.3 --t 0.1 -o model.txt
//! dsm lammps-data model.txt -o shell.data [--script in.shell]
//! dsm lammps-data mesh.inp --shell hinge --E 1 --nu 0.3 --t 0.01 -o shell.data --script in.shell
//! dsm vtk model.txt -o shell.vtu [--coords deformed.txt]   # or: dsm vtk mesh.inp -o mesh.vtu
//! ```
//!
//! The binary parses arguments, dispatches, reports progress and draws the
//! charts; the protocols and every CSV it writes come from the library
//! (`dsm::scenes::<scene>` and its `report` module, `dsm::io`), so a Rust or
//! Python user gets the same files. One module per command (a folder where
//! a command has parts: `cap/`, `cylinder/`, `lame/`).
//!
//! Errors go to stderr as `dsm: error: …` with exit status 1 (2 for usage errors).

mod cap;
mod chart;
mod cylinder;
mod disconnectivity;
mod lame;
mod lame_table;
mod progress;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use dsm::io::abaqus::{read_inp, InpOptions};
use dsm::io::{lammps, legacy_text, read_text, vtk, write_text};
use dsm::topology::{build_legacy, BuildOptions, LegacyModel, Orientation, ShellMaterial};
use dsm::{DsmError, Result};

#[derive(Parser)]
#[command(
    name = "dsm",
    version,
    about = "Discrete thin-shell mechanics: the thesis's scenes (cap, cylinder, Lamé) from scene files into output directories; landscapes; mesh and LAMMPS tools",
    long_about = "Discrete thin-shell mechanics: the thesis's scenes, each from a scene file \
                  (TOML) or flags into an output directory (CSV, PNG and .vtu, progress on stderr).\n\n\
                  The scenes:\n  \
                  dsm cap [--scene cap.toml] --out DIR                 spherical-cap snap-through (thesis 3.3)\n  \
                  dsm cylinder buckling|survey|connect|escape|routes|phase|convergence|design ...   compressed cylinder (3.4)\n  \
                  dsm lame [--buckling|--relax] --out DIR              Lame wrinkling of a floating annulus (ch. 4)\n  \
                  dsm lame-table --dir DIR --csv table.csv             thesis Table 4.4 from relaxed rows\n  \
                  dsm landscape graph --db DIR --out graph.png         disconnectivity graph of a database\n\n\
                  Models: the Koiter membrane with hinge, averaged or quadratic-fit bending, and \
                  the thesis's spring network (the cylinder's model; the legacy init arrays).\n\n\
                  Mesh and interop tools (ABAQUS .inp, the legacy init arrays, LAMMPS, ParaView):\n  \
                  dsm info mesh.inp\n  dsm topology mesh.inp --E 70e3 --nu 0.3 --t 0.1 -o model.txt\n  \
                  dsm lammps-data model.txt -o shell.data --script in.shell\n  dsm vtk model.txt -o shell.vtu"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Spherical-cap snap-through (thesis §3.3): indent, release, NEB + string barrier, saddle check.
    ///
    /// Writes cap.csv (also to stdout), the indentation curve and paths as CSV,
    /// the charts of Figs. 3.6–3.9 as PNG and the natural / transition /
    /// inverted states as .vtu into --out. Progress goes to stderr.
    Cap(cap::CapArgs),
    /// Axially compressed cylinder (thesis §3.4): linear buckling, stable states, landscape survey.
    Cylinder(cylinder::CylinderArgs),
    /// Wrinkling of a floating annulus (thesis Chapter 4, Lamé setup): buckling analysis, relaxed patterns.
    Lame(lame::LameArgs),
    /// Compose relaxed thesis Table 4.4 rows into a CSV and the regime diagram (scripts/lame_table4_4.sh).
    LameTable(lame_table::LameTableArgs),
    /// Energy-landscape databases: `dsm landscape graph --db DIR --out g.png` draws the disconnectivity graph.
    Landscape(disconnectivity::LandscapeArgs),
    /// Print counts, mesh quality, bounding box and sets of an ABAQUS .inp mesh.
    Info {
        /// ABAQUS input file with *Node and S3/S3R/STRI3 *Element blocks.
        mesh: PathBuf,
        /// Skip unknown keywords instead of failing.
        #[arg(long)]
        allow_unknown: bool,
    },
    /// Build the legacy init arrays (bonds, dihedrals, S, r0, B, phi0) from a mesh.
    ///
    /// S = E t (2-D Young's modulus; the network's Poisson ratio is always 1/3)
    /// and B = E t^3 / (12 (1 - nu^2)) (flexural rigidity); r0 and phi0 are
    /// measured on the mesh, so it is the stress-free rest state.
    Topology {
        /// ABAQUS input file.
        mesh: PathBuf,
        /// Young's modulus E (force / length^2).
        #[arg(long = "E", value_name = "E", allow_negative_numbers = true)]
        young: f64,
        /// Poisson's ratio nu, in (-1, 0.5]; enters B only.
        #[arg(long = "nu", value_name = "NU", allow_negative_numbers = true)]
        poisson: f64,
        /// Shell thickness t (length).
        #[arg(long = "t", value_name = "T", allow_negative_numbers = true)]
        thickness: f64,
        /// Output file (dsm legacy model text format).
        #[arg(short, long)]
        output: PathBuf,
        /// Merge bond types whose rest lengths differ by at most this (length).
        #[arg(long, value_name = "TOL")]
        r0_tol: Option<f64>,
        /// Merge dihedral types whose phi0 differ by at most this (radians).
        #[arg(long, value_name = "TOL")]
        phi0_tol: Option<f64>,
        /// Re-orient triangles consistently (BFS) instead of rejecting the mesh.
        #[arg(long)]
        reorient: bool,
        /// Triangles with area <= TOL * (longest edge)^2 are rejected as degenerate.
        #[arg(long, value_name = "TOL", default_value_t = 1e-12)]
        degenerate_tol: f64,
        /// Skip unknown keywords in the .inp instead of failing.
        #[arg(long)]
        allow_unknown: bool,
    },
    /// Write a LAMMPS data file: of a legacy model (bond harmonic + dihedral fourier),
    /// or, with --shell, of a Koiter shell from an .inp mesh for the dsm LAMMPS plugin.
    ///
    /// Shell output (docs/README-lammps.md): membrane + the chosen bending model
    /// (angle dsm/membrane, dihedral dsm/hinge or angle dsm/averaged|dsm/quadfit),
    /// rest coordinates and stencils as per-atom data; the script loads the plugin.
    LammpsData {
        /// Legacy model text file (from `dsm topology`), or an ABAQUS .inp mesh with --shell.
        model: PathBuf,
        /// Koiter shell styles from an .inp mesh: bending model hinge, averaged, quadfit or none.
        #[arg(long, value_name = "BENDING")]
        shell: Option<String>,
        /// Young's modulus E (with --shell).
        #[arg(long = "E", value_name = "E", allow_negative_numbers = true)]
        young: Option<f64>,
        /// Poisson's ratio nu (with --shell).
        #[arg(long = "nu", value_name = "NU", allow_negative_numbers = true)]
        poisson: Option<f64>,
        /// Shell thickness t (with --shell).
        #[arg(long = "t", value_name = "T", allow_negative_numbers = true)]
        thickness: Option<f64>,
        /// Path of dsmplugin.so written into the script (with --shell).
        #[arg(long, value_name = "SO", default_value = "build/lammps/dsmplugin.so")]
        plugin: String,
        /// Output LAMMPS data file.
        #[arg(short, long)]
        output: PathBuf,
        /// Also write a LAMMPS input script that reads the data file and evaluates the energy.
        #[arg(long, value_name = "FILE")]
        script: Option<PathBuf>,
    },
    /// Write a ParaView .vtu: a legacy model (with energy densities) or an .inp mesh (with its sets).
    Vtk {
        /// Legacy model text file (needs its triangles section) or ABAQUS .inp file.
        input: PathBuf,
        /// Output .vtu file.
        #[arg(short, long)]
        output: PathBuf,
        /// Deformed coordinates, one "x y z" row per node (model input only):
        /// adds displacement and the per-triangle membrane/bending energy densities there.
        #[arg(long, value_name = "FILE")]
        coords: Option<PathBuf>,
        /// Skip unknown keywords in an .inp instead of failing.
        #[arg(long)]
        allow_unknown: bool,
    },
}

fn main() -> ExitCode {
    progress::install_logger();
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("dsm: error: {}", e.message);
            ExitCode::FAILURE
        }
    }
}

fn run(cmd: Command) -> Result<()> {
    match cmd {
        Command::Cap(args) => cap::run(&args),
        Command::Cylinder(args) => cylinder::run(args),
        Command::Lame(args) => lame::run(args),
        Command::LameTable(args) => lame_table::run(&args),
        Command::Landscape(args) => disconnectivity::run(&args),
        Command::Info {
            mesh,
            allow_unknown,
        } => {
            let m = read_inp(
                &mesh,
                InpOptions {
                    allow_unknown_keywords: allow_unknown,
                },
            )?;
            print!(
                "{}",
                dsm::io::inp_info::info_text(&mesh.display().to_string(), &m)?
            );
            Ok(())
        }
        Command::Topology {
            mesh,
            young,
            poisson,
            thickness,
            output,
            r0_tol,
            phi0_tol,
            reorient,
            degenerate_tol,
            allow_unknown,
        } => {
            let mat = ShellMaterial::new(young, poisson, thickness)?;
            let m = read_inp(
                &mesh,
                InpOptions {
                    allow_unknown_keywords: allow_unknown,
                },
            )?;
            let opts = BuildOptions {
                r0_tolerance: r0_tol,
                phi0_tolerance: phi0_tol,
                orientation: if reorient {
                    Orientation::Reorient
                } else {
                    Orientation::Reject
                },
                degenerate_tolerance: degenerate_tol,
            };
            let (s, b) = mat.legacy_parameters();
            let mut legacy = build_legacy(&m.points, &m.triangles, s, b, &opts)
                .map_err(|e| in_file(&mesh, e))?;
            legacy.node_sets = m.nsets.into_iter().collect();
            write_text(&output, &legacy_text::to_string(&legacy))?;
            eprintln!(
                "dsm: {} nodes, {} triangles -> {} bonds ({} types), {} dihedrals ({} types); \
                 S = {s:e}, B = {b:e}{}; wrote {}",
                legacy.nnode(),
                legacy.triangles.len(),
                legacy.arrays.blist_rows,
                legacy.arrays.r0.len(),
                legacy.arrays.dlist_rows,
                legacy.arrays.phi0.len(),
                if legacy.flipped > 0 {
                    format!("; re-oriented {} triangles", legacy.flipped)
                } else {
                    String::new()
                },
                output.display()
            );
            if (poisson - 1.0 / 3.0).abs() > 1e-12 {
                eprintln!(
                    "dsm: note: the spring network's in-plane Poisson ratio is 1/3 whatever nu is; \
                     nu = {poisson} only enters B"
                );
            }
            Ok(())
        }
        Command::LammpsData {
            model,
            shell: Some(bending),
            young,
            poisson,
            thickness,
            plugin,
            output,
            script,
        } => shell_lammps_data(
            &model,
            &bending,
            [young, poisson, thickness],
            plugin,
            &output,
            script.as_deref(),
        ),
        Command::LammpsData {
            model,
            output,
            script,
            ..
        } => {
            let legacy = read_model(&model)?;
            write_text(&output, &lammps::to_data_string(&legacy))?;
            if let Some(sc) = script {
                write_text(
                    &sc,
                    &lammps::input_script_with_groups(&output.to_string_lossy(), &legacy.node_sets),
                )?;
            }
            eprintln!("dsm: wrote {}", output.display());
            Ok(())
        }
        Command::Vtk {
            input,
            output,
            coords,
            allow_unknown,
        } => {
            if input
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("inp"))
            {
                if coords.is_some() {
                    return Err(DsmError::invalid(
                        "--coords needs a legacy model input, not an .inp mesh",
                    ));
                }
                let m = read_inp(
                    &input,
                    InpOptions {
                        allow_unknown_keywords: allow_unknown,
                    },
                )?;
                let mut w = vtk::VtuWriter::new(&m.points, &m.triangles);
                for (name, members) in &m.nsets {
                    let mut v = vec![0.0; m.points.len()];
                    members.iter().for_each(|&i| v[i] = 1.0);
                    w = w.point_scalar(&format!("nset {name}"), &v);
                }
                for (name, members) in &m.elsets {
                    let mut v = vec![0.0; m.triangles.len()];
                    members.iter().for_each(|&i| v[i] = 1.0);
                    w = w.cell_scalar(&format!("elset {name}"), &v);
                }
                w.write(&output)?;
            } else {
                let legacy = read_model(&input)?;
                if legacy.triangles.is_empty() {
                    return Err(DsmError::invalid(format!(
                        "{}: the model has no triangles section, so there is no surface to write",
                        input.display()
                    )));
                }
                let rest = &legacy.coordinates;
                let x = match &coords {
                    Some(c) => dsm::io::read_coords(c, legacy.nnode())?,
                    None => rest.clone(),
                };
                let model = legacy.to_model()?;
                let u: Vec<f64> = x.iter().zip(rest).map(|(a, b)| a - b).collect();
                let mut w = vtk::VtuWriter::from_coordinates(&x, &legacy.triangles)
                    .point_vector("displacement", &u);
                for (name, d) in vtk::energy_density_by_term(&model, &legacy.triangles, rest, &x)? {
                    let label = match name {
                        "bond" => "membrane energy density",
                        "dihedral" => "bending energy density",
                        other => other,
                    };
                    w = w.cell_scalar(label, &d);
                }
                w.write(&output)?;
            }
            eprintln!("dsm: wrote {}", output.display());
            Ok(())
        }
    }
}

/// `dsm lammps-data mesh.inp --shell BENDING --E --nu --t`: data file and
/// script of a Koiter shell for the dsm LAMMPS plugin.
fn shell_lammps_data(
    mesh: &Path,
    bending: &str,
    material: [Option<f64>; 3],
    plugin: String,
    output: &Path,
    script: Option<&Path>,
) -> Result<()> {
    use dsm::io::lammps_shell::{shell_lammps, ShellLammpsOptions};
    use dsm::shell::{Bending, Koiter};
    let bending: Bending = bending
        .parse()
        .map_err(|e: DsmError| DsmError::invalid(format!("--shell: {}", e.message)))?;
    let [Some(e), Some(nu), Some(t)] = material else {
        return Err(DsmError::invalid("--shell needs --E, --nu and --t"));
    };
    let m = read_inp(mesh, InpOptions::default())?;
    let tri = dsm::mesh::TriMesh {
        points: m.points,
        triangles: m.triangles,
    };
    let opts = ShellLammpsOptions {
        data_file: output.to_string_lossy().into(),
        plugin,
        ..Default::default()
    };
    let out =
        shell_lammps(&tri, Koiter::new(e, nu, t)?, bending, &opts).map_err(|e| in_file(mesh, e))?;
    write_text(output, &out.data)?;
    if let Some(sc) = script {
        write_text(sc, &out.script)?;
    }
    eprintln!(
        "dsm: {} nodes, {} triangles, membrane + {} bending; comm cutoff {:e}; wrote {}",
        tri.points.len(),
        tri.triangles.len(),
        bending.name(),
        out.comm_cutoff,
        output.display()
    );
    Ok(())
}

fn in_file(path: &Path, e: DsmError) -> DsmError {
    e.prefixed(path.display())
}

fn read_model(path: &Path) -> Result<LegacyModel> {
    legacy_text::from_str(&read_text(path)?).map_err(|e| in_file(path, e))
}
