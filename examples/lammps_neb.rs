//! LAMMPS NEB of the default spherical cap (thesis §3.3, α = 0.2, λ_d = 5,
//! Koiter membrane + hinge) through the dsm plugin, one partition (one MPI
//! rank) per image, against dsm's own NEB barrier.
//!
//! ```text
//! make lammps-venv lammps-plugin
//! cargo run --release --example lammps_neb -- [IMAGES=6] [OUT=build/lammps-neb]
//! ```
//!
//! dsm runs the cap protocol (indent, release, NEB with `IMAGES` intervals);
//! its initial band (natural state, probing states, inverted state, with the
//! symmetry-breaking bump) is written as one coordinate file per replica, and
//! LAMMPS runs `neb` (`min_style fire`, 1500 steps, then 3000 with the
//! climbing image) from it with the cap's constraints as `fix setforce` (rim
//! z, apex x y, the rim node on +x y). Prints both barriers. Needs the LAMMPS of
//! `make lammps-venv` (or `DSM_LAMMPS_PYTHON`) and `build/lammps/dsmplugin.so`
//! (or `DSM_LAMMPS_PLUGIN`); without them it writes the files only.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use dsm::io::lammps_shell::{
    neb_input, neb_progress, shell_lammps, NebOptions, ShellLammpsOptions,
};
use dsm::progress::Silent;
use dsm::scenes::cap::{self, CapScene};
use dsm::shell::{Bending, Koiter};

fn main() -> dsm::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let images: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(6);
    let out = PathBuf::from(args.get(2).cloned().unwrap_or("build/lammps-neb".into()));
    std::fs::create_dir_all(&out).map_err(|e| dsm::DsmError::invalid(e.to_string()))?;
    let scene = CapScene {
        images,
        string: false,
        ..CapScene::default()
    };
    let t0 = Instant::now();
    let (cap, report) = cap::run(&scene, &Silent)?;
    let ours = report
        .transition
        .as_ref()
        .and_then(|t| t.barrier())
        .ok_or_else(|| dsm::DsmError::invalid("the default cap should be bistable"))?;
    let t_dsm = t0.elapsed().as_secs_f64();
    println!(
        "dsm: {} nodes, t = {:.4}, NEB barrier ({images} intervals) {ours:.6} in {t_dsm:.1} s (whole protocol)",
        cap.mesh.nnode(),
        cap.thickness
    );
    let band = cap::initial_band(&cap, &report.samples, &report.release.state, &Silent)?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = std::env::var_os("DSM_LAMMPS_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("build/lammps-venv/bin/python"));
    let plugin = std::env::var_os("DSM_LAMMPS_PLUGIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("build/lammps/dsmplugin.so"));
    let material = Koiter::new(scene.young, scene.poisson, cap.thickness)?;
    let opts = ShellLammpsOptions {
        data_file: "cap.data".into(),
        plugin: plugin.to_string_lossy().into(),
        ..Default::default()
    };
    let files = shell_lammps(&cap.mesh, material, Bending::Hinge, &opts)?;
    let full: Vec<Vec<f64>> = band
        .iter()
        .map(|y| cap.problem.expand(y))
        .collect::<dsm::Result<_>>()?;
    let neb = NebOptions {
        ftol: 0.0245,
        ..Default::default()
    };
    let (script, coords) = neb_input(&files, &full, &cap.constraints, &neb)?;
    let write = |name: &str, text: &str| {
        std::fs::write(out.join(name), text).map_err(|e| dsm::DsmError::invalid(e.to_string()))
    };
    write("cap.data", &files.data)?;
    write("in.neb", &script)?;
    for (k, c) in coords.iter().enumerate() {
        write(&format!("coords.{}", k + 1), c)?;
    }
    let Some(pkg) = lammps_pkg(&python) else {
        println!(
            "no LAMMPS at {}: wrote the NEB files into {}",
            python.display(),
            out.display()
        );
        return Ok(());
    };
    let bin = python.parent().unwrap();
    let t1 = Instant::now();
    let res = Command::new(bin.join("mpiexec"))
        .args(["-np", &band.len().to_string()])
        .arg(pkg.join("lmp"))
        .args([
            "-partition",
            &format!("{}x1", band.len()),
            "-in",
            "in.neb",
            "-nocite",
        ])
        .current_dir(&out)
        .env("LD_LIBRARY_PATH", bin.parent().unwrap().join("lib"))
        .env("OMP_NUM_THREADS", "1")
        .output()
        .map_err(|e| dsm::DsmError::invalid(e.to_string()))?;
    let t_lmp = t1.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&res.stdout);
    if !res.status.success() {
        return Err(dsm::DsmError::invalid(format!(
            "LAMMPS NEB failed:\n{stdout}\n{}",
            String::from_utf8_lossy(&res.stderr)
        )));
    }
    let (steps, fmax, ebf) = neb_progress(&stdout)
        .ok_or_else(|| dsm::DsmError::invalid(format!("no NEB output:\n{stdout}")))?;
    println!(
        "lammps: NEB barrier (EBF) {ebf:.6} after {steps} steps, max replica force {fmax:.3e}, {:.1} s on {} ranks",
        t_lmp,
        band.len()
    );
    println!(
        "relative difference {:.3e} (target < 1e-2)",
        (ebf - ours).abs() / ours
    );
    Ok(())
}

fn lammps_pkg(python: &Path) -> Option<PathBuf> {
    let out = Command::new(python)
        .args([
            "-c",
            "import importlib.util as u; print(u.find_spec('lammps').submodule_search_locations[0])",
        ])
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
}
