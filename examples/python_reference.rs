//! Reference values for the Python package's tests (`python/tests/`),
//! computed with the Rust API alone, no binding involved.
//!
//! ```text
//! python_reference model MESH.inp SHELL E NU T COORDS   # energy, gradient and sparse Hessian at COORDS
//! python_reference cap-relax SCENE.toml                 # the library's relaxation of a cap from its mirrored state
//! python_reference hold-db DIR                          # a landscape database writer: holds DIR's lock until stdin closes
//! ```
//!
//! `SHELL` is `hinge`, `averaged`, `quadfit`, `none` or `network` (the model
//! `dsm.Model.from_inp` builds, as `dsm topology` / `dsm lammps-data --shell`
//! do); `COORDS` holds `ndof` numbers (any whitespace). Output: blocks
//! `name count` followed by `count` numbers, each printed so that it reads
//! back to the same double. `hold-db` prints `locked MINIMA` (the number of
//! minima it read) once it holds the writer's lock, then waits for the end
//! of its standard input before it lets go.

use std::io::Write;
use std::path::Path;

use dsm::io::abaqus::{read_inp, InpOptions};
use dsm::landscape::Database;
use dsm::mesh::TriMesh;
use dsm::scenes::cap::CapScene;
use dsm::shell::{shell_model, Bending, Koiter};
use dsm::sparse::SparseHessian;
use dsm::topology::{build_legacy, BuildOptions};
use dsm::{DsmError, Model, Result};

/// `name count`, then the values (shortest round-trip form).
fn block(name: &str, values: &[f64]) {
    println!("{name} {}", values.len());
    for v in values {
        println!("{v:e}");
    }
}

/// `name count`, then the indices.
fn indices(name: &str, values: &[usize]) {
    println!("{name} {}", values.len());
    for v in values {
        println!("{v}");
    }
}

fn model(mesh: &Path, shell: &str, e: f64, nu: f64, t: f64) -> Result<Model> {
    let m = read_inp(mesh, InpOptions::default())?;
    let mesh = TriMesh {
        points: m.points,
        triangles: m.triangles,
    };
    let material = Koiter::new(e, nu, t)?;
    let bending = match shell {
        "hinge" => Bending::Hinge,
        "averaged" => Bending::Averaged,
        "quadfit" => Bending::QuadFit,
        "none" => Bending::None,
        "network" => {
            let (s, b) = material.legacy_parameters();
            let opts = BuildOptions {
                degenerate_tolerance: 1e-12,
                ..Default::default()
            };
            return build_legacy(&mesh.points, &mesh.triangles, s, b, &opts)?.to_model();
        }
        other => return Err(DsmError::invalid(format!("unknown shell {other:?}"))),
    };
    shell_model(&mesh, material, bending)
}

fn number(s: &str) -> Result<f64> {
    s.parse()
        .map_err(|_| DsmError::invalid(format!("not a number: {s:?}")))
}

fn run(args: &[String]) -> Result<()> {
    match args {
        [cmd, mesh, shell, e, nu, t, coords] if cmd == "model" => {
            let m = model(Path::new(mesh), shell, number(e)?, number(nu)?, number(t)?)?;
            let text = dsm::io::read_text(Path::new(coords))?;
            let x: Vec<f64> = text.split_whitespace().map(number).collect::<Result<_>>()?;
            let mut g = vec![0.0; m.ndof()];
            let energy = m.energy_gradient(&x, &mut g)?;
            let mut h = SparseHessian::new(m.sparse_pattern());
            m.hessian_sparse(&x, &mut h)?;
            block("energy", &[energy]);
            block("gradient", &g);
            let p = h.pattern();
            indices("col_ptr", p.col_ptr());
            indices("row_idx", p.row_idx());
            block("values", h.values());
            Ok(())
        }
        [cmd, scene] if cmd == "cap-relax" => {
            let s: CapScene = dsm::scenes::from_toml_file(Path::new(scene))?;
            let cap = s.build()?;
            let r = cap.minimise(&cap.mirrored())?;
            block("energy", &[r.energy]);
            block("apex_z", &[cap.apex_z(&r.x)?]);
            block("converged", &[if r.converged() { 1.0 } else { 0.0 }]);
            block("x", &r.x);
            Ok(())
        }
        [cmd, dir] if cmd == "hold-db" => {
            let db = Database::open_or_create(dir)?;
            println!("locked {}", db.minima().len());
            std::io::stdout()
                .flush()
                .map_err(|e| DsmError::invalid(format!("stdout: {e}")))?;
            std::io::copy(&mut std::io::stdin(), &mut std::io::sink())
                .map_err(|e| DsmError::invalid(format!("stdin: {e}")))?;
            drop(db);
            Ok(())
        }
        _ => Err(DsmError::invalid(
            "usage: python_reference model MESH.inp SHELL E NU T COORDS | cap-relax SCENE.toml \
             | hold-db DIR",
        )),
    }
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("python_reference: {}", e.message);
            std::process::ExitCode::FAILURE
        }
    }
}
