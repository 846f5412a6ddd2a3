//! The dsm LAMMPS plugin (issue 16): energies and forces of the Koiter shell
//! styles computed by LAMMPS (1 and 2 MPI ranks) against dsm's own model.
//!
//! Oracle: `dsm::shell::shell_model` (the assembled Rust model) on the same
//! mesh and configuration; LAMMPS only sees the data file and script that
//! `dsm::io::lammps_shell` writes, and evaluates each element through the
//! plugin and the C ABI, summing over ranks in its own order. Tolerance
//! 1e-12 relative (energy; forces relative to the largest force).
//!
//! Runs when a LAMMPS with the PLUGIN package and the plugin are available:
//! `DSM_LAMMPS_PYTHON` (a Python whose `lammps` package is the PyPI wheel;
//! default build/lammps-venv/bin/python) and `DSM_LAMMPS_PLUGIN` (default
//! build/lammps/dsmplugin.so), i.e. after `make lammps-venv lammps-plugin`.
//! Otherwise each test prints why it is skipped and passes. `DSM_SKIP_LAMMPS=1`
//! skips them explicitly.

mod shell_common;

use std::path::{Path, PathBuf};
use std::process::Command;

use dsm::io::lammps_shell::{shell_lammps, ShellLammpsOptions};
use dsm::mesh::{annulus, spherical_cap, TriMesh};
use dsm::shell::{shell_model, Bending, Koiter};
use shell_common::perturb;

/// Where the LAMMPS binary, its libraries and mpiexec are.
struct Lammps {
    lmp: PathBuf,
    libdir: PathBuf,
    mpiexec: PathBuf,
    plugin: PathBuf,
}

fn lammps() -> Option<Lammps> {
    if std::env::var_os("DSM_SKIP_LAMMPS").is_some_and(|v| v != "0") {
        eprintln!("skipped: DSM_SKIP_LAMMPS is set");
        return None;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = std::env::var_os("DSM_LAMMPS_PYTHON")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("build/lammps-venv/bin/python"));
    let plugin = std::env::var_os("DSM_LAMMPS_PLUGIN")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("build/lammps/dsmplugin.so"));
    if !python.exists() {
        eprintln!(
            "skipped: no LAMMPS Python at {} (make lammps-venv, or set DSM_LAMMPS_PYTHON)",
            python.display()
        );
        return None;
    }
    if !plugin.exists() {
        eprintln!(
            "skipped: no plugin at {} (make lammps-plugin, or set DSM_LAMMPS_PLUGIN)",
            plugin.display()
        );
        return None;
    }
    let out = Command::new(&python)
        .args([
            "-c",
            "import importlib.util as u; print(u.find_spec('lammps').submodule_search_locations[0])",
        ])
        .output()
        .ok()?;
    let pkg = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    let bin = python.parent()?.to_path_buf();
    let l = Lammps {
        lmp: pkg.join("lmp"),
        libdir: bin.parent()?.join("lib"),
        mpiexec: bin.join("mpiexec"),
        plugin,
    };
    if !l.lmp.exists() || !l.mpiexec.exists() {
        eprintln!(
            "skipped: {} or {} missing (the lammps[mpi] wheel provides both)",
            l.lmp.display(),
            l.mpiexec.display()
        );
        return None;
    }
    Some(l)
}

/// Energy and forces (node order) of `x` as LAMMPS computes them on `ranks` MPI ranks.
fn run_lammps(
    l: &Lammps,
    dir: &Path,
    mesh: &TriMesh,
    mat: Koiter,
    bending: Bending,
    x: &[f64],
    ranks: usize,
) -> (f64, Vec<f64>) {
    std::fs::create_dir_all(dir).unwrap();
    let opts = ShellLammpsOptions {
        data_file: "shell.data".into(),
        plugin: l.plugin.to_string_lossy().into(),
        positions: Some(x.to_vec()),
        ..Default::default()
    };
    let out = shell_lammps(mesh, mat, bending, &opts).unwrap();
    std::fs::write(dir.join("shell.data"), &out.data).unwrap();
    let script = format!(
        "{}variable pev equal pe\nvariable pef format pev %.17e\nprint \"DSM_ENERGY ${{pef}}\"\n\
         write_dump all custom forces.dump id fx fy fz modify sort id format float %.17e\n",
        out.script
    );
    std::fs::write(dir.join("in.shell"), script).unwrap();
    let mut cmd = Command::new(&l.mpiexec);
    cmd.args(["-np", &ranks.to_string()])
        .arg(&l.lmp)
        .args(["-in", "in.shell", "-log", "log.lammps", "-nocite"])
        .current_dir(dir)
        .env("LD_LIBRARY_PATH", &l.libdir)
        .env("OMP_NUM_THREADS", "1");
    let res = cmd.output().expect("mpiexec runs");
    let stdout = String::from_utf8_lossy(&res.stdout);
    assert!(
        res.status.success(),
        "LAMMPS failed in {}:\n{stdout}\n{}",
        dir.display(),
        String::from_utf8_lossy(&res.stderr)
    );
    let energy: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("DSM_ENERGY "))
        .expect("energy line")
        .trim()
        .parse()
        .unwrap();
    if ranks > 1 {
        assert!(
            stdout.contains(&format!("{ranks} by 1 by 1 MPI processor grid"))
                || stdout.contains(&format!("1 by {ranks} by 1 MPI processor grid"))
                || stdout.contains(&format!("1 by 1 by {ranks} MPI processor grid")),
            "not split over {ranks} ranks:\n{stdout}"
        );
    }
    let dump = std::fs::read_to_string(dir.join("forces.dump")).unwrap();
    let mut f = vec![f64::NAN; x.len()];
    let body = dump.split("ITEM: ATOMS id fx fy fz").nth(1).unwrap();
    for line in body.lines().filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        let i = v[0] as usize - 1;
        f[3 * i..3 * i + 3].copy_from_slice(&v[1..4]);
    }
    (energy, f)
}

fn compare(name: &str, mesh: &TriMesh, x: &[f64], mat: Koiter) {
    let Some(l) = lammps() else { return };
    let base = std::env::temp_dir().join(format!("dsm-lammps-{}-{name}", std::process::id()));
    for bending in [Bending::Hinge, Bending::Averaged, Bending::QuadFit] {
        let model = shell_model(mesh, mat, bending).unwrap();
        let mut g = vec![0.0; x.len()];
        let e_ref = model.energy_gradient(x, &mut g).unwrap();
        let fmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for ranks in [1, 2] {
            let dir = base.join(format!("{}-np{ranks}", bending.name()));
            let (e, f) = run_lammps(&l, &dir, mesh, mat, bending, x, ranks);
            let ferr = f
                .iter()
                .zip(&g)
                .fold(0.0f64, |m, (a, b)| m.max((a + b).abs()));
            println!(
                "{name} {} np={ranks}: E lammps {e:.16e} dsm {e_ref:.16e} rel {:.2e}; max|f + grad| / max|f| {:.2e}",
                bending.name(),
                (e - e_ref).abs() / e_ref.abs(),
                ferr / fmax
            );
            assert!(
                (e - e_ref).abs() <= 1e-12 * e_ref.abs(),
                "{name} {} np={ranks}: energy {e} vs {e_ref}",
                bending.name()
            );
            assert!(
                ferr <= 1e-12 * fmax,
                "{name} {} np={ranks}: force error {ferr} of {fmax}",
                bending.name()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn perturbed_cap_energy_and_forces_equal_dsm() {
    let mesh = spherical_cap(8, 1.0, 0.6);
    let x = perturb(&mesh.coordinates(), 0.01, 3);
    compare("cap", &mesh, &x, Koiter::new(1.0, 0.3, 0.02).unwrap());
}

#[test]
fn perturbed_lame_annulus_energy_and_forces_equal_dsm() {
    let (mesh, _, _) = annulus(0.5, 1.0, 6);
    let x = perturb(&mesh.coordinates(), 0.005, 5);
    compare("annulus", &mesh, &x, Koiter::new(1.0, 0.4, 0.01).unwrap());
}

/// `mesh` as an ABAQUS .inp (S3 elements), the input `dsm lammps-data` reads.
fn inp(mesh: &TriMesh) -> String {
    let mut s = String::from("*Heading\n*Node\n");
    for (i, p) in mesh.points.iter().enumerate() {
        s += &format!("{}, {:e}, {:e}, {:e}\n", i + 1, p[0], p[1], p[2]);
    }
    s += "*Element, type=S3\n";
    for (k, t) in mesh.triangles.iter().enumerate() {
        s += &format!("{}, {}, {}, {}\n", k + 1, t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

/// The user's route: .inp mesh -> `dsm lammps-data --shell` -> LAMMPS with the
/// plugin. Without LAMMPS, only the files and the CLI's errors are checked.
/// Oracle at the rest shape: zero energy and zero force (the rest state of
/// every Koiter model); the counts follow from the mesh (triangles, hinges,
/// interior triangles).
#[test]
fn cli_lammps_data_from_inp_runs_in_lammps() {
    let dir = std::env::temp_dir().join(format!("dsm-lammps-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = spherical_cap(4, 1.0, 0.6);
    std::fs::write(dir.join("cap.inp"), inp(&mesh)).unwrap();
    let plugin = lammps().map(|l| l.plugin.to_string_lossy().into_owned());
    let plugin = plugin.unwrap_or_else(|| "dsmplugin.so".into());
    let dsm = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_dsm"))
            .args(args)
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    for bending in ["hinge", "quadfit"] {
        let o = dsm(&[
            "lammps-data",
            "cap.inp",
            "--shell",
            bending,
            "--E",
            "2",
            "--nu",
            "0.3",
            "--t",
            "0.01",
            "--plugin",
            &plugin,
            "-o",
            "cap.data",
            "--script",
            "in.cap",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let data = std::fs::read_to_string(dir.join("cap.data")).unwrap();
        let ntri = mesh.triangles.len();
        let nint = dsm::shell::stencil::stencils(&mesh.coordinates(), &mesh.triangles)
            .unwrap()
            .len();
        let nh = dsm::topology::Topology::new(mesh.nnode(), &mesh.triangles)
            .unwrap()
            .hinges
            .len();
        if bending == "hinge" {
            assert!(data.contains(&format!("{ntri} angles\n1 angle types")));
            assert!(data.contains(&format!("{nh} dihedrals\n1 dihedral types")));
        } else {
            assert!(data.contains(&format!("{} angles\n2 angle types", ntri + nint)));
            assert!(data.contains("\nStencils\n"));
        }
        let Some(l) = lammps() else { continue };
        let res = Command::new(&l.mpiexec)
            .args(["-np", "2"])
            .arg(&l.lmp)
            .args(["-in", "in.cap", "-log", "none", "-nocite"])
            .current_dir(&dir)
            .env("LD_LIBRARY_PATH", &l.libdir)
            .env("OMP_NUM_THREADS", "1")
            .output()
            .unwrap();
        let out = String::from_utf8_lossy(&res.stdout);
        assert!(
            res.status.success(),
            "{out}{}",
            String::from_utf8_lossy(&res.stderr)
        );
        // thermo line of step 0: step pe eangle edihed fnorm fmax, all zero at rest
        let row = out
            .lines()
            .skip_while(|l| !l.trim_start().starts_with("Step"))
            .nth(1)
            .unwrap();
        let v: Vec<f64> = row.split_whitespace().map(|t| t.parse().unwrap()).collect();
        assert!(v[1..].iter().all(|x| x.abs() < 1e-12), "{bending}: {row}");
    }
    // errors: no material, an unknown model, a mesh without interior triangle
    let o = dsm(&["lammps-data", "cap.inp", "--shell", "hinge", "-o", "x.data"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shell needs --E, --nu and --t"));
    let o = dsm(&[
        "lammps-data",
        "cap.inp",
        "--shell",
        "bogus",
        "--E",
        "1",
        "--nu",
        "0",
        "--t",
        "1",
        "-o",
        "x.data",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("hinge, averaged, quadfit or none")
            && err.contains("bogus"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A LAMMPS minimisation (`min_style hftn`, clamped rim, point load at the apex) reaches the
/// energy of dsm's Newton on the same problem (`dsm::problem::Problem`, exact
/// Hessian, converged to max |g| <= 1e-13): elastic energy to 1e-8 relative,
/// apex deflection to 1e-6 relative. Both sides start from the rest shape.
#[test]
fn lammps_minimisation_reaches_dsm_newton_energy() {
    use dsm::problem::{boundary_nodes, Problem};
    use dsm::solve::newton::{minimize, NewtonOptions};
    use std::sync::Arc;
    let Some(l) = lammps() else { return };
    let mesh = spherical_cap(6, 1.0, 0.6);
    let mat = Koiter::new(1.0, 0.3, 0.05).unwrap();
    let rest = mesh.coordinates();
    let rim = boundary_nodes(&mesh.triangles);
    // the apex: the node on the axis
    let apex = (0..mesh.nnode())
        .find(|&i| rest[3 * i].abs() < 1e-12 && rest[3 * i + 1].abs() < 1e-12)
        .unwrap();
    let load = 1e-4;
    for bending in [Bending::Hinge, Bending::Averaged, Bending::QuadFit] {
        let model = Arc::new(shell_model(&mesh, mat, bending).unwrap());
        let mut p = Problem::new(model, rest.clone()).unwrap();
        for &n in &rim {
            p.fix_node(n).unwrap();
        }
        p.add_point_force(apex, [0.0, 0.0, -load]).unwrap();
        let mut opt = NewtonOptions::default();
        opt.stop.grad_max = 1e-13;
        let r = minimize(&p, &p.reference_free(), &opt).unwrap();
        let x = p.expand(&r.x).unwrap();
        let e_ref = p.elastic_energy(&r.x).unwrap();
        let w_ref = rest[3 * apex + 2] - x[3 * apex + 2];

        let dir = std::env::temp_dir().join(format!(
            "dsm-lammps-min-{}-{}",
            std::process::id(),
            bending.name()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let opts = ShellLammpsOptions {
            data_file: "shell.data".into(),
            plugin: l.plugin.to_string_lossy().into(),
            ..Default::default()
        };
        let out = shell_lammps(&mesh, mat, bending, &opts).unwrap();
        std::fs::write(dir.join("shell.data"), &out.data).unwrap();
        let ids: Vec<String> = rim.iter().map(|n| (n + 1).to_string()).collect();
        let script = out.script.replace("run            0\n", "")
            + &format!(
                "group rim id {}\ngroup apex id {}\nfix clamp rim setforce 0.0 0.0 0.0\n\
                 fix load apex addforce 0.0 0.0 {:e}\nfix_modify load energy yes\n\
                 min_style hftn\nminimize 0.0 1e-14 2000 20000\n\
                 variable el equal eangle+edihed\nvariable elf format el %.17e\n\
                 variable z equal z[{}]\nvariable zf format z %.17e\n\
                 print \"DSM_ELASTIC ${{elf}} DSM_APEXZ ${{zf}}\"\n",
                ids.join(" "),
                apex + 1,
                -load,
                apex + 1
            );
        std::fs::write(dir.join("in.min"), script).unwrap();
        let res = Command::new(&l.mpiexec)
            .args(["-np", "2"])
            .arg(&l.lmp)
            .args(["-in", "in.min", "-log", "log.lammps", "-nocite"])
            .current_dir(&dir)
            .env("LD_LIBRARY_PATH", &l.libdir)
            .env("OMP_NUM_THREADS", "1")
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&res.stdout);
        assert!(
            res.status.success(),
            "{stdout}{}",
            String::from_utf8_lossy(&res.stderr)
        );
        let line = stdout
            .lines()
            .find(|l| l.starts_with("DSM_ELASTIC "))
            .unwrap();
        let t: Vec<&str> = line.split_whitespace().collect();
        let (e, z): (f64, f64) = (t[1].parse().unwrap(), t[3].parse().unwrap());
        let w = rest[3 * apex + 2] - z;
        println!(
            "minimise {}: elastic lammps {e:.12e} dsm newton {e_ref:.12e} rel {:.2e}; apex deflection {w:.10e} vs {w_ref:.10e} rel {:.2e} ({} Newton iterations)",
            bending.name(),
            (e - e_ref).abs() / e_ref,
            (w - w_ref).abs() / w_ref,
            r.iterations
        );
        assert!(
            (e - e_ref).abs() <= 1e-8 * e_ref,
            "{}: {e} vs {e_ref}",
            bending.name()
        );
        assert!(
            (w - w_ref).abs() <= 1e-6 * w_ref,
            "{}: {w} vs {w_ref}",
            bending.name()
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// NEB of the default cap (thesis §3.3, α = 0.2, λ_d = 5; membrane + hinge)
/// in LAMMPS, one partition per replica, from dsm's initial band: the barrier
/// agrees with dsm's own NEB (Newton image steps, converged) within 1 %.
/// Oracle: dsm's barrier, itself checked by the string method and a saddle
/// check (docs/README-solvers.md). Slow (7 ranks, a few minutes on 2 cores):
/// ignored by default; `make lammps-test-neb` runs it.
#[test]
#[ignore = "slow (minutes, 7 MPI ranks): make lammps-test-neb"]
fn lammps_neb_barrier_of_the_default_cap_within_one_percent() {
    use dsm::io::lammps_shell::{neb_input, neb_progress, NebOptions};
    use dsm::scenes::cap::{self, CapScene};
    let Some(l) = lammps() else { return };
    let scene = CapScene {
        images: 6,
        string: false,
        ..CapScene::default()
    };
    let (cap, report) = cap::run(&scene, &dsm::progress::Silent).unwrap();
    let ours = report.transition.as_ref().unwrap().barrier().unwrap();
    let band = cap::initial_band(
        &cap,
        &report.samples,
        &report.release.state,
        &dsm::progress::Silent,
    )
    .unwrap();
    let full: Vec<Vec<f64>> = band
        .iter()
        .map(|y| cap.problem.expand(y).unwrap())
        .collect();
    let mat = Koiter::new(scene.young, scene.poisson, cap.thickness).unwrap();
    let opts = ShellLammpsOptions {
        data_file: "cap.data".into(),
        plugin: l.plugin.to_string_lossy().into(),
        ..Default::default()
    };
    let shell = shell_lammps(&cap.mesh, mat, Bending::Hinge, &opts).unwrap();
    let neb = NebOptions {
        ftol: 0.0245,
        steps: [250, 250],
        every: 50,
        ..Default::default()
    };
    let (script, coords) = neb_input(&shell, &full, &cap.constraints, &neb).unwrap();
    let dir = std::env::temp_dir().join(format!("dsm-lammps-neb-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("cap.data"), &shell.data).unwrap();
    std::fs::write(dir.join("in.neb"), script).unwrap();
    for (k, c) in coords.iter().enumerate() {
        std::fs::write(dir.join(format!("coords.{}", k + 1)), c).unwrap();
    }
    let r = band.len().to_string();
    let res = Command::new(&l.mpiexec)
        .args(["-np", &r])
        .arg(&l.lmp)
        .args(["-partition", &format!("{r}x1"), "-in", "in.neb", "-nocite"])
        .current_dir(&dir)
        .env("LD_LIBRARY_PATH", &l.libdir)
        .env("OMP_NUM_THREADS", "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&res.stdout);
    assert!(
        res.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let (steps, fmax, ebf) = neb_progress(&stdout).expect("NEB progress lines");
    println!(
        "NEB default cap: LAMMPS EBF {ebf:.6} after {steps} steps (max replica force {fmax:.3e}), dsm {ours:.6}, rel {:.2e}",
        (ebf - ours).abs() / ours
    );
    assert!((ebf - ours).abs() <= 1e-2 * ours, "{ebf} vs {ours}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 23 item 15: a Stencils row naming an atom id outside the system
/// (2000000000, −7, 99999 on a 61-atom cap) is refused before LAMMPS maps it:
/// LAMMPS stops with an error naming the style, the row (its atom and slot)
/// and the id, instead of a segfault (the id went to `atom->map` unchecked) or
/// a "singular stencil" from garbage coordinates. Oracle: the data file's own
/// atom count (ids run 1..=nnode).
#[test]
fn a_stencil_row_naming_a_bad_atom_id_stops_lammps_with_the_row_and_the_id() {
    let Some(l) = lammps() else { return };
    let mesh = spherical_cap(4, 1.0, 0.6);
    let mat = Koiter::new(1.0, 0.3, 0.02).unwrap();
    let base = std::env::temp_dir().join(format!("dsm-lammps-badid-{}", std::process::id()));
    for bending in [Bending::Averaged, Bending::QuadFit] {
        let opts = ShellLammpsOptions {
            data_file: "shell.data".into(),
            plugin: l.plugin.to_string_lossy().into(),
            ..Default::default()
        };
        let out = shell_lammps(&mesh, mat, bending, &opts).unwrap();
        // the first Stencils row with a used slot 1: "id c1 o0 o1 o2 ... weights"
        let (head, rows) = out.data.split_once("\nStencils\n\n").unwrap();
        let mut lines: Vec<String> = rows.lines().map(String::from).collect();
        let k = lines
            .iter()
            .position(|r| r.split_whitespace().nth(1) != Some("0"))
            .unwrap();
        let owner: usize = lines[k].split_whitespace().next().unwrap().parse().unwrap();
        for bad in ["2000000000", "-7", "99999"] {
            let dir = base.join(format!("{}-{}", bending.name(), bad));
            std::fs::create_dir_all(&dir).unwrap();
            let mut t: Vec<&str> = lines[k].split_whitespace().collect();
            let good = t[2].to_string();
            t[2] = bad;
            let row = t.join(" ");
            let saved = std::mem::replace(&mut lines[k], row);
            let data = format!("{head}\nStencils\n\n{}\n", lines.join("\n"));
            lines[k] = saved;
            assert_ne!(good, bad);
            std::fs::write(dir.join("shell.data"), data).unwrap();
            std::fs::write(dir.join("in.shell"), &out.script).unwrap();
            let res = Command::new(&l.mpiexec)
                .args(["-np", "1"])
                .arg(&l.lmp)
                .args(["-in", "in.shell", "-log", "none", "-nocite"])
                .current_dir(&dir)
                .env("LD_LIBRARY_PATH", &l.libdir)
                .env("OMP_NUM_THREADS", "1")
                .output()
                .unwrap();
            let text = format!(
                "{}{}",
                String::from_utf8_lossy(&res.stdout),
                String::from_utf8_lossy(&res.stderr)
            );
            let expected = format!(
                "angle style dsm/{}: the Stencils row of atom {owner} (slot 1, outer atom o0) \
                 names atom id {bad}, but atom ids run from 1 to {}",
                bending.name(),
                mesh.nnode()
            );
            println!("{} id {bad}: {:?}", bending.name(), res.status);
            assert!(
                !res.status.success(),
                "{}: id {bad} accepted:\n{text}",
                bending.name()
            );
            assert!(
                text.contains(&expected),
                "{}: id {bad}:\n{text}",
                bending.name()
            );
            assert!(
                !text.contains("signal 11") && !text.contains("Segmentation"),
                "{}: id {bad}: a crash:\n{text}",
                bending.name()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&base);
}
