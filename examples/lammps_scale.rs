//! Scale run of the dsm LAMMPS plugin: a large perturbed Lamé annulus
//! (R_in = 50, R_out = 500 as in thesis Table 4.4; membrane + hinge) under
//! `mpiexec -np 1` and `-np 2`: energy against dsm's, time per force
//! evaluation, memory per rank.
//!
//! ```text
//! make lammps-venv lammps-plugin
//! cargo run --release --example lammps_scale -- [N_RADIAL=150] [OUT=build/lammps-scale] [hinge|averaged|quadfit]
//! ```
//!
//! Per rank count it runs `run 0` (one energy + force evaluation) and
//! `minimize 0 0 100 100` (CG, 100 iterations, the line search's extra
//! evaluations counted from LAMMPS's "force evaluations") and prints a table.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use dsm::io::lammps_shell::{shell_lammps, ShellLammpsOptions};
use dsm::mesh::annulus;
use dsm::shell::{shell_model, Bending, Koiter};

fn main() -> dsm::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let n_radial: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(150);
    let out = PathBuf::from(args.get(2).cloned().unwrap_or("build/lammps-scale".into()));
    let bending = match args.get(3).map(String::as_str) {
        None | Some("hinge") => Bending::Hinge,
        Some("averaged") => Bending::Averaged,
        Some("quadfit") => Bending::QuadFit,
        Some(other) => {
            return Err(dsm::DsmError::invalid(format!(
                "bending {other}: hinge, averaged or quadfit"
            )))
        }
    };
    std::fs::create_dir_all(&out).map_err(|e| dsm::DsmError::invalid(e.to_string()))?;
    let (mesh, _, _) = annulus(50.0, 500.0, n_radial);
    let h = 450.0 / n_radial as f64;
    let material = Koiter::new(500.0, 0.3, 0.0236)?;
    // a smooth out-of-plane perturbation of amplitude 0.1 h (wrinkle-like, 20 waves)
    let mut x = mesh.coordinates();
    for p in x.chunks_mut(3) {
        let (r, th) = ((p[0] * p[0] + p[1] * p[1]).sqrt(), p[1].atan2(p[0]));
        p[2] = 0.1 * h * (20.0 * th).cos() * ((r - 50.0) / 450.0 * std::f64::consts::PI).sin();
    }
    let model = shell_model(&mesh, material, bending)?;
    let mut g = vec![0.0; x.len()];
    let t0 = Instant::now();
    let e_dsm = model.energy_gradient(&x, &mut g)?;
    let t_dsm = t0.elapsed().as_secs_f64();
    println!(
        "annulus ({}): {} nodes, {} triangles, h = {h:.3}; dsm energy {e_dsm:.15e} (energy+gradient {:.3} s, dsm's threads)",
        bending.name(),
        mesh.nnode(),
        mesh.triangles.len(),
        t_dsm
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = std::env::var_os("DSM_LAMMPS_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("build/lammps-venv/bin/python"));
    let plugin = std::env::var_os("DSM_LAMMPS_PLUGIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("build/lammps/dsmplugin.so"));
    let opts = ShellLammpsOptions {
        data_file: "annulus.data".into(),
        plugin: plugin.to_string_lossy().into(),
        positions: Some(x.clone()),
        ..Default::default()
    };
    let files = shell_lammps(&mesh, material, bending, &opts)?;
    std::fs::write(out.join("annulus.data"), &files.data)
        .map_err(|e| dsm::DsmError::invalid(e.to_string()))?;
    let script = files.script
        + "variable pev equal pe\nvariable pef format pev %.17e\nprint \"DSM_ENERGY ${pef}\"\n\
           min_style cg\nminimize 0.0 0.0 100 100\n";
    std::fs::write(out.join("in.scale"), script)
        .map_err(|e| dsm::DsmError::invalid(e.to_string()))?;
    let bin = python.parent().unwrap().to_path_buf();
    let pkg = Command::new(&python)
        .args(["-c", "import importlib.util as u; print(u.find_spec('lammps').submodule_search_locations[0])"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
    let Some(pkg) = pkg else {
        println!("no LAMMPS at {}: wrote {}", python.display(), out.display());
        return Ok(());
    };
    println!("| ranks | energy rel. diff vs dsm | run 0 (s) | minimize: iterations, force evals | s per force eval | memory per rank (MB, max) |");
    println!("|---|---|---|---|---|---|");
    for ranks in [1, 2] {
        let t = Instant::now();
        let res = Command::new(bin.join("mpiexec"))
            .args(["-np", &ranks.to_string()])
            .arg(pkg.join("lmp"))
            .args([
                "-in",
                "in.scale",
                "-nocite",
                "-log",
                &format!("log.np{ranks}"),
            ])
            .current_dir(&out)
            .env("LD_LIBRARY_PATH", bin.parent().unwrap().join("lib"))
            .env("OMP_NUM_THREADS", "1")
            .output()
            .map_err(|e| dsm::DsmError::invalid(e.to_string()))?;
        let wall = t.elapsed().as_secs_f64();
        let s = String::from_utf8_lossy(&res.stdout);
        if !res.status.success() {
            return Err(dsm::DsmError::invalid(format!("LAMMPS failed:\n{s}")));
        }
        let e: f64 = s
            .lines()
            .find_map(|l| l.strip_prefix("DSM_ENERGY "))
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or(f64::NAN);
        let loops: Vec<f64> = s
            .lines()
            .filter_map(|l| l.strip_prefix("Loop time of "))
            .filter_map(|l| l.split_whitespace().next()?.parse().ok())
            .collect();
        let evals = s
            .lines()
            .find_map(|l| l.trim().strip_prefix("Iterations, force evaluations = "))
            .unwrap_or("?")
            .to_string();
        let nev: f64 = evals
            .split_whitespace()
            .nth(1)
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN);
        let mem = s
            .lines()
            .rfind(|l| l.contains("Per MPI rank memory allocation"))
            .and_then(|l| l.split('=').nth(1))
            .and_then(|v| v.split('|').nth(2))
            .map(|v| v.split_whitespace().next().unwrap_or("?").to_string())
            .unwrap_or("?".into());
        println!(
            "| {ranks} | {:.2e} | {:.3} | {evals} | {:.4} | {mem} |",
            (e - e_dsm).abs() / e_dsm.abs(),
            loops.first().copied().unwrap_or(f64::NAN),
            loops.get(1).copied().unwrap_or(f64::NAN) / nev,
        );
        eprintln!("(np {ranks}: {wall:.1} s wall including start-up and reading the data file)");
    }
    Ok(())
}
