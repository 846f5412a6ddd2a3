//! Benchmark table: dsm (Rust API) against a plain Fortran implementation of
//! the thesis's algorithm (`benches/baseline/thesis_dsm.f90`, built here with
//! `gfortran -O2`), on one machine in one run.
//!
//! ```text
//! nice cargo bench --bench dsm_bench              # all sizes (a few minutes)
//! nice cargo bench --bench dsm_bench -- --quick   # small sizes only
//! ```
//!
//! Every figure is the minimum over a few repetitions. Times per element are
//! the total time divided by the number of elements (bonds + hinges) unless a
//! column says otherwise. The baseline runs as a separate process that reads
//! the same mesh from a binary file; its energy is compared with ours as a
//! sanity check.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use dsm::kernels::{bond, dihedral};
use dsm::mesh::{self, TriMesh};
use dsm::network::{BondTerm, DihedralTerm};
use dsm::sparse::SparseHessian;
use dsm::topology::{hinge_angle, Topology};
use dsm::{HessianMethod, Model};

/// Which element families a benchmark model contains.
#[derive(Clone, Copy, PartialEq)]
enum Parts {
    All,
    Bonds,
    Hinges,
}

/// A legacy network on a mesh, as lists (for the baseline) and as a model.
struct Scene {
    name: String,
    nnode: usize,
    x: Vec<f64>,
    bonds: Vec<[usize; 2]>,
    hinges: Vec<[usize; 4]>,
    r0: Vec<f64>,
    phi0: Vec<f64>,
    s: f64,
    b: f64,
}

impl Scene {
    /// Rest state = the mesh's shape; evaluation point = mesh + deterministic noise.
    fn new(name: &str, mesh: &TriMesh) -> Scene {
        let topo = Topology::new(mesh.nnode(), &mesh.triangles).expect("valid mesh");
        let rest = mesh.coordinates();
        let r0 = topo
            .edges
            .iter()
            .map(|&[i, j]| {
                (0..3)
                    .map(|d| (rest[3 * i + d] - rest[3 * j + d]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        let phi0 = topo
            .hinges
            .iter()
            .map(|h| hinge_angle(&rest, h) - std::f64::consts::PI)
            .collect();
        let x = rest
            .iter()
            .enumerate()
            .map(|(k, v)| v + 0.05 * ((k as f64 * 1.618).sin() * (k as f64 * 0.37).cos()))
            .collect();
        Scene {
            name: name.to_string(),
            nnode: mesh.nnode(),
            x,
            bonds: topo.edges,
            hinges: topo.hinges,
            r0,
            phi0,
            s: 2.0,
            b: 0.3,
        }
    }

    fn model(&self, parts: Parts) -> Model {
        let nb = if parts == Parts::Hinges {
            0
        } else {
            self.bonds.len()
        };
        let nh = if parts == Parts::Bonds {
            0
        } else {
            self.hinges.len()
        };
        Model::new(self.nnode)
            .with_term(BondTerm::new(
                self.bonds[..nb].to_vec(),
                (0..nb).collect(),
                vec![bond::spring_constant(self.s); nb],
                self.r0[..nb].to_vec(),
            ))
            .unwrap()
            .with_term(DihedralTerm::new(
                self.hinges[..nh].to_vec(),
                (0..nh).collect(),
                vec![dihedral::bending_constant(self.b); nh],
                self.phi0[..nh].to_vec(),
            ))
            .unwrap()
    }

    fn elements(&self, parts: Parts) -> usize {
        match parts {
            Parts::All => self.bonds.len() + self.hinges.len(),
            Parts::Bonds => self.bonds.len(),
            Parts::Hinges => self.hinges.len(),
        }
    }

    /// Writes the binary file the Fortran driver reads (see `driver.f90`).
    fn write_for_baseline(&self, path: &Path, parts: Parts) {
        let nb = if parts == Parts::Hinges {
            0
        } else {
            self.bonds.len()
        };
        let nh = if parts == Parts::Bonds {
            0
        } else {
            self.hinges.len()
        };
        let mut buf: Vec<u8> = Vec::new();
        for v in [self.nnode, nb, nh, nb.max(1), nh.max(1)] {
            buf.extend((v as i32).to_le_bytes());
        }
        for v in &self.x {
            buf.extend(v.to_le_bytes());
        }
        for c in 0..3 {
            for (e, p) in self.bonds[..nb].iter().enumerate() {
                let v = if c < 2 { p[c] + 1 } else { e + 1 };
                buf.extend((v as i32).to_le_bytes());
            }
        }
        for c in 0..5 {
            for (e, p) in self.hinges[..nh].iter().enumerate() {
                let v = if c < 4 { p[c] + 1 } else { e + 1 };
                buf.extend((v as i32).to_le_bytes());
            }
        }
        let pad = |v: &[f64], n: usize| {
            let mut out = v[..n].to_vec();
            if out.is_empty() {
                out.push(1.0);
            }
            out
        };
        let vals = [
            vec![self.s; nb.max(1)],
            pad(&self.r0, nb),
            vec![self.b; nh.max(1)],
            pad(&self.phi0, nh),
        ];
        for arr in vals {
            for v in arr {
                buf.extend(v.to_le_bytes());
            }
        }
        std::fs::File::create(path)
            .and_then(|mut f| f.write_all(&buf))
            .expect("write baseline input");
    }
}

fn cylinder(nodes: usize) -> Scene {
    // near-equilateral tube with unit edges, about as long as it is around
    let n = (nodes as f64).sqrt().round() as usize;
    let radius = n as f64 / (2.0 * std::f64::consts::PI);
    let length = (n - 1) as f64 * 3f64.sqrt() / 2.0;
    Scene::new(
        &format!("cylinder {n}x{n}"),
        &mesh::cylinder(n, n, radius, length),
    )
}

fn sheet(nodes: usize) -> Scene {
    let n = (nodes as f64).sqrt().round() as usize;
    Scene::new(
        &format!("sheet {n}x{n}"),
        &mesh::rectangle_equilateral(n - 1, n - 1, 1.0),
    )
}

/// Minimum wall time (seconds) of `f` over repetitions: at least `min_reps`,
/// and more while the total stays under `budget` seconds.
fn time_min(min_reps: usize, budget: f64, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    let mut best = f64::INFINITY;
    let mut reps = 0;
    while reps < min_reps || (start.elapsed().as_secs_f64() < budget && reps < 50) {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
        reps += 1;
    }
    best
}

/// A Fortran driver (`benches/baseline/driver.f90`), compiled once per run:
/// against the thesis-style baseline module, or against dsm's legacy Fortran
/// module (`fortran/dsm.f90` over the C ABI of `target/release/libdsm_capi.a`,
/// what `make` installs as libdsm.a).
/// `None` without gfortran (or, for the latter, without the static library:
/// run `make` or `cargo build --release --lib` first).
struct Baseline {
    exe: PathBuf,
    dir: PathBuf,
}

impl Baseline {
    fn build() -> Option<Baseline> {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/baseline");
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("thesis-baseline");
        std::fs::create_dir_all(&dir).ok()?;
        let exe = dir.join("driver");
        let status = Command::new("gfortran")
            .args(["-O2", "-J"])
            .arg(&dir)
            .arg(src.join("hdn.f90"))
            .arg(src.join("thesis_dsm.f90"))
            .arg(src.join("driver.f90"))
            .arg("-o")
            .arg(&exe)
            .status()
            .ok()?;
        status.success().then_some(Baseline { exe, dir })
    }

    fn build_legacy_module() -> Option<Baseline> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
        let lib = tmp.parent()?.join("release/libdsm_capi.a");
        if !lib.exists() {
            eprintln!(
                "{} missing: run `make` for the legacy-module column",
                lib.display()
            );
            return None;
        }
        let dir = tmp.join("dsm-module");
        std::fs::create_dir_all(&dir).ok()?;
        let driver = std::fs::read_to_string(root.join("benches/baseline/driver.f90")).ok()?;
        let driver_src = dir.join("driver_dsm.f90");
        std::fs::write(&driver_src, driver.replace("use thesis_dsm", "use dsm")).ok()?;
        // module dsm sits on the private glue module dsm_bind
        let compiled = ["dsm_bind", "dsm"].iter().all(|m| {
            Command::new("gfortran")
                .args(["-O2", "-c", "-J"])
                .arg(&dir)
                .arg(root.join(format!("fortran/{m}.f90")))
                .arg("-o")
                .arg(dir.join(format!("{m}.o")))
                .status()
                .is_ok_and(|s| s.success())
        });
        let exe = dir.join("driver");
        let linked = compiled
            && Command::new("gfortran")
                .args(["-O2", "-I"])
                .arg(&dir)
                .arg(&driver_src)
                .arg(dir.join("dsm_bind.o"))
                .arg(dir.join("dsm.o"))
                .arg(&lib)
                .args([
                    "-lgcc_s",
                    "-lutil",
                    "-lrt",
                    "-lpthread",
                    "-lm",
                    "-ldl",
                    "-lc",
                    "-o",
                ])
                .arg(&exe)
                .status()
                .ok()?
                .success();
        linked.then_some(Baseline { exe, dir })
    }

    /// Runs `mode` (`ev`, `h`, `hdiff`) `reps` times; returns (seconds, check value).
    fn run(&self, scene: &Scene, parts: Parts, mode: &str, reps: usize) -> Option<(f64, f64)> {
        self.run_threads(scene, parts, mode, reps, 1)
    }

    /// As [`Baseline::run`] with `DSM_NUM_THREADS=threads` in the driver's
    /// environment (read by dsm's `init`; the thesis's module ignores it).
    fn run_threads(
        &self,
        scene: &Scene,
        parts: Parts,
        mode: &str,
        reps: usize,
        threads: usize,
    ) -> Option<(f64, f64)> {
        let input = self.dir.join("scene.bin");
        scene.write_for_baseline(&input, parts);
        // the thesis's comphdiff keeps ndof-sized arrays on the stack
        let out = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "ulimit -s unlimited 2>/dev/null; exec '{}' '{}' {mode} {reps}",
                self.exe.display(),
                input.display()
            ))
            .env("DSM_NUM_THREADS", threads.to_string())
            .output()
            .ok()?;
        let text = String::from_utf8_lossy(&out.stdout);
        let field = |key: &str| -> Option<f64> {
            let rest = text.split(key).nth(1)?;
            rest.split_whitespace().next()?.parse().ok()
        };
        Some((field("seconds=")?, field("check=")?))
    }
}

/// As [`time_min`], timing thread CPU time (for 1-thread measurements on a
/// shared machine).
fn time_min_cpu(min_reps: usize, budget: f64, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    let mut best = f64::INFINITY;
    let mut reps = 0;
    while reps < min_reps || (start.elapsed().as_secs_f64() < budget && reps < 50) {
        let t = thread_cpu_seconds();
        f();
        best = best.min(thread_cpu_seconds() - t);
        reps += 1;
    }
    best
}

fn ns(seconds: f64, count: usize) -> f64 {
    seconds * 1e9 / count.max(1) as f64
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("n/a".into(), |v| format!("{v:.digits$}"))
}

/// The energy+gradient table; returns dsm's timings of the full scenes (for
/// the LAMMPS table).
fn energy_gradient_table(
    baseline: Option<&Baseline>,
    module: Option<&Baseline>,
    scenes: &[Scene],
) -> Vec<DsmTimes> {
    let mut all = Vec::new();
    println!("\n## Energy + gradient (compev), ns per element (bonds + hinges)\n");
    println!(
        "| mesh | nodes | elements | parts | Fortran baseline | dsm 1 thread | ratio | dsm 2 threads | ratio | dsm via Fortran module | ratio | Fortran module, DSM_NUM_THREADS=2 | ratio | rel. energy diff |"
    );
    println!("|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for scene in scenes {
        let part_list: &[Parts] = if scene.nnode >= 50_000 && scene.nnode <= 200_000 {
            &[Parts::All, Parts::Bonds, Parts::Hinges]
        } else {
            &[Parts::All]
        };
        for &parts in part_list {
            let model1 = scene.model(parts);
            let mut model2 = scene.model(parts);
            model2.set_threads(2).unwrap();
            let n = model1.ndof();
            let count = scene.elements(parts);
            let mut g = vec![0.0; n];
            let budget = 0.5;
            let reps = 3;
            let t1 = time_min(reps, budget, || {
                model1.energy_gradient(&scene.x, &mut g).unwrap();
            });
            let t2 = time_min(reps, budget, || {
                model2.energy_gradient(&scene.x, &mut g).unwrap();
            });
            let e = model1.energy_gradient(&scene.x, &mut g).unwrap();
            let nrep = ((budget / (t1 * 2.0).max(1e-6)) as usize).clamp(3, 50);
            let base = baseline.and_then(|b| b.run(scene, parts, "ev", nrep));
            let tb = base.map(|(t, _)| t);
            let tm = module
                .and_then(|b| b.run(scene, parts, "ev", nrep))
                .map(|(t, _)| t);
            let tm2 = module
                .and_then(|b| b.run_threads(scene, parts, "ev", nrep, 2))
                .map(|(t, _)| t);
            let ediff = base.map(|(_, eb)| (eb - e).abs() / e.abs().max(1e-300));
            if parts == Parts::All {
                all.push(DsmTimes {
                    one: t1,
                    two: t2,
                    module: tm,
                    module2: tm2,
                    energy: e,
                });
            }
            let label = match parts {
                Parts::All => "all",
                Parts::Bonds => "bonds only",
                Parts::Hinges => "hinges only",
            };
            let ratio = |t: Option<f64>| match (t, tb) {
                (Some(t), Some(b)) => Some(t / b),
                _ => None,
            };
            println!(
                "| {} | {} | {} | {} | {} | {:.2} | {} | {:.2} | {} | {} | {} | {} | {} | {} |",
                scene.name,
                scene.nnode,
                count,
                label,
                fmt_opt(tb.map(|t| ns(t, count)), 2),
                ns(t1, count),
                fmt_opt(ratio(Some(t1)), 3),
                ns(t2, count),
                fmt_opt(ratio(Some(t2)), 3),
                fmt_opt(tm.map(|t| ns(t, count)), 2),
                fmt_opt(ratio(tm), 3),
                fmt_opt(tm2.map(|t| ns(t, count)), 2),
                fmt_opt(ratio(tm2), 3),
                ediff.map_or("n/a".into(), |d| format!("{d:.1e}")),
            );
        }
    }
    all
}

/// The round-2 energy+gradient loops (scalar kernel per element, scattered
/// in element order), rebuilt here from the public scalar kernels so that the
/// lane loops can be timed against them in the same run. Returns the energy;
/// `g` is overwritten.
fn scalar_loops(scene: &Scene, parts: Parts, g: &mut [f64]) -> f64 {
    use dsm::kernels::dihedral_fast;
    g.fill(0.0);
    let x = &scene.x;
    let p = |i: usize| [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
    let (mut eb, mut eh) = (0.0, 0.0);
    if parts != Parts::Hinges {
        // one type per bond, as in the model: parameters through the type index
        let ks = vec![bond::spring_constant(scene.s); scene.bonds.len()];
        for (e, &[i, j]) in scene.bonds.iter().enumerate() {
            let t = std::hint::black_box(e);
            let (ks, r0) = (ks[t], scene.r0[t]);
            let (xi, xj) = (p(i), p(j));
            let del = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
            let r = (del[0] * del[0] + del[1] * del[1] + del[2] * del[2]).sqrt();
            let dr = r - r0;
            eb += ks * dr * dr;
            if r > 0.0 {
                let f = 2.0 * ks * dr / r;
                for d in 0..3 {
                    g[3 * i + d] += f * del[d];
                    g[3 * j + d] -= f * del[d];
                }
            }
        }
    }
    if parts != Parts::Bonds {
        let kb = vec![dihedral::bending_constant(scene.b); scene.hinges.len()];
        let sc: Vec<(f64, f64)> = scene.phi0.iter().map(|p| p.sin_cos()).collect();
        for (e, n) in scene.hinges.iter().enumerate() {
            let t = std::hint::black_box(e);
            let ((sin0, cos0), kb) = (sc[t], kb[t]);
            let xs = [p(n[0]), p(n[1]), p(n[2]), p(n[3])];
            let (en, gl) = dihedral_fast::energy_gradient(&xs, kb, sin0, cos0);
            eh += en;
            for (k, &nk) in n.iter().enumerate() {
                for d in 0..3 {
                    g[3 * nk + d] += gl[k][d];
                }
            }
        }
    }
    eb + eh
}

/// CPU time of the calling thread (seconds, `CLOCK_THREAD_CPUTIME_ID`):
/// unlike wall time it does not count the time other processes hold the
/// core, which on this shared machine is most of the noise (cache and memory
/// contention remain).
fn thread_cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return f64::NAN;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Energy+gradient, 1 thread: the round-2 scalar loops against the model's
/// lane loops, repetitions interleaved (A, B, A, B, …) so both see the same
/// machine state; minimum thread CPU time per side. Also checks that both give the same bits.
fn lanes_table(scenes: &[Scene]) {
    println!("\n## Energy + gradient, 1 thread: round-2 scalar loops vs lane loops (ns of thread CPU time per element)\n");
    println!("| mesh | parts | elements | scalar loops (round 2) | lane loops (Model) | ratio | same bits |");
    println!("|---|---|---:|---:|---:|---:|---|");
    for scene in scenes {
        for parts in [Parts::All, Parts::Bonds, Parts::Hinges] {
            let model = scene.model(parts);
            let n = model.ndof();
            let (mut ga, mut gb) = (vec![0.0; n], vec![0.0; n]);
            let (mut ta, mut tb) = (f64::INFINITY, f64::INFINITY);
            let (mut ea, mut eb) = (0.0, 0.0);
            for _ in 0..15 {
                let t = thread_cpu_seconds();
                ea = scalar_loops(scene, parts, &mut ga);
                ta = ta.min(thread_cpu_seconds() - t);
                let t = thread_cpu_seconds();
                eb = model.energy_gradient(&scene.x, &mut gb).unwrap();
                tb = tb.min(thread_cpu_seconds() - t);
            }
            let same = ea.to_bits() == eb.to_bits()
                && ga.iter().zip(&gb).all(|(a, b)| a.to_bits() == b.to_bits());
            let count = scene.elements(parts);
            println!(
                "| {} | {} | {} | {:.2} | {:.2} | {:.3} | {} |",
                scene.name,
                match parts {
                    Parts::All => "all",
                    Parts::Bonds => "bonds only",
                    Parts::Hinges => "hinges only",
                },
                count,
                ns(ta, count),
                ns(tb, count),
                tb / ta,
                if same { "yes" } else { "NO" }
            );
        }
    }
}

/// A LAMMPS executable for the LAMMPS column: the PyPI wheel in
/// `build/lammps-venv` (`make lammps-venv`; OPENMP, MPICH) or a `lmp` on the
/// `PATH` (Debian's `lammps` package: OpenMPI, no OPENMP). Found at run time;
/// when there is none the column is skipped with a message.
struct Lammps {
    label: String,
    exe: PathBuf,
    /// Extra library path (the wheel's `libmpi`).
    lib_dir: Option<PathBuf>,
    /// MPI launcher and its arguments before the rank count.
    mpi: Option<(PathBuf, Vec<String>)>,
    /// The build has the OPENMP package (`-sf omp -pk omp N`).
    omp: bool,
}

/// One LAMMPS measurement: seconds per step of the `Bond` section
/// (bond + dihedral styles; max over ranks), minimum over the repeated
/// `run`s (as dsm's figures are minima over repetitions), the CPU use LAMMPS
/// reports for that run, and the energy at step 0.
struct LammpsRun {
    bond_seconds_per_step: f64,
    cpu_use: f64,
    pe: f64,
}

impl Lammps {
    /// Every LAMMPS found: `DSM_BENCH_LMP` (a path to `lmp`), the wheel under
    /// `DSM_LAMMPS_VENV` or `<repo>/build/lammps-venv`, and `lmp` on the `PATH`.
    fn find() -> Vec<Lammps> {
        let mut out = Vec::new();
        let venv = std::env::var_os("DSM_LAMMPS_VENV")
            .map(PathBuf::from)
            .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("build/lammps-venv"));
        let wheel = std::fs::read_dir(venv.join("lib")).ok().and_then(|dir| {
            dir.flatten()
                .map(|e| e.path().join("site-packages/lammps/lmp"))
                .find(|p| p.exists())
        });
        let mut candidates: Vec<(String, PathBuf, Option<PathBuf>)> = Vec::new();
        if let Some(p) = std::env::var_os("DSM_BENCH_LMP") {
            candidates.push(("LAMMPS (DSM_BENCH_LMP)".into(), PathBuf::from(p), None));
        }
        if let Some(p) = wheel {
            candidates.push(("LAMMPS wheel".into(), p, Some(venv.join("lib"))));
        }
        candidates.push(("LAMMPS Debian".into(), PathBuf::from("lmp"), None));
        for (label, exe, lib_dir) in candidates {
            let mut cmd = Command::new(&exe);
            cmd.arg("-h");
            if let Some(d) = &lib_dir {
                cmd.env("LD_LIBRARY_PATH", d);
            }
            let Ok(help) = cmd.output() else { continue };
            if !help.status.success() {
                continue;
            }
            let text = String::from_utf8_lossy(&help.stdout);
            if !text.split_whitespace().any(|w| w == "fourier") {
                println!(
                    "\n({label} at {} has no `dihedral_style fourier` (package EXTRA-MOLECULE): skipped)",
                    exe.display()
                );
                continue;
            }
            let packages = text
                .split("Installed packages:")
                .nth(1)
                .and_then(|t| t.split("List of individual style").next())
                .unwrap_or("");
            let omp = packages.split_whitespace().any(|p| p == "OPENMP");
            let mpi = if lib_dir.is_some() {
                // the wheel's MPICH launcher sits next to its python
                let m = venv.join("bin/mpiexec");
                m.exists().then(|| (m, vec!["-n".to_string()]))
            } else {
                Some((
                    PathBuf::from("mpirun"),
                    ["--allow-run-as-root", "--oversubscribe", "-np"]
                        .map(String::from)
                        .to_vec(),
                ))
            };
            out.push(Lammps {
                label,
                exe,
                lib_dir,
                mpi,
                omp,
            });
        }
        out
    }

    /// Runs `repeats` times `run steps` of zero-timestep NVE on the scene's
    /// data file, with energy tallied every step (`fix ave/time 1 1 1
    /// c_thermo_pe`), serially (`threads = ranks = 1`), with OpenMP threads or
    /// with MPI ranks.
    fn run(
        &self,
        dir: &Path,
        steps: usize,
        repeats: usize,
        omp_threads: usize,
        ranks: usize,
    ) -> Option<LammpsRun> {
        let script = dir.join("in.bench");
        let mut text = dsm::io::lammps::input_script("scene.data");
        text = text.replace("run            0\n", "");
        text.push_str(&format!(
            "neigh_modify   every 100000 delay 0 check no\n\
             timestep       0.0\n\
             fix            nve all nve\n\
             fix            tally all ave/time 1 1 1 c_thermo_pe\n\
             thermo         {steps}\n"
        ));
        for _ in 0..repeats {
            text.push_str(&format!("run            {steps} pre no post yes\n"));
        }
        std::fs::write(&script, text).ok()?;
        let mut cmd = if ranks > 1 {
            let (launcher, args) = self.mpi.as_ref()?;
            let mut c = Command::new(launcher);
            c.args(args).arg(ranks.to_string()).arg(&self.exe);
            c
        } else {
            Command::new(&self.exe)
        };
        cmd.current_dir(dir)
            .args(["-in", "in.bench", "-log", "none", "-echo", "none"]);
        if omp_threads > 1 {
            cmd.args(["-sf", "omp", "-pk", "omp", &omp_threads.to_string()]);
        }
        cmd.env("OMP_NUM_THREADS", omp_threads.to_string());
        if let Some(d) = &self.lib_dir {
            cmd.env("LD_LIBRARY_PATH", d);
        }
        let out = cmd.output().ok()?;
        let text = String::from_utf8_lossy(&out.stdout);
        if !out.status.success() {
            eprintln!(
                "{} failed: {}",
                self.label,
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .chain(text.lines())
                    .filter(|l| l.contains("ERROR"))
                    .collect::<Vec<_>>()
                    .join("; ")
            );
            return None;
        }
        // per run: "NN% CPU use with ..." then the breakdown's "Bond | min | avg | max |"
        let (mut best, mut cpu_use, mut cpu) = (f64::INFINITY, f64::NAN, f64::NAN);
        for l in text.lines() {
            if l.contains("% CPU use") {
                cpu = l.split('%').next()?.trim().parse().ok()?;
            }
            if l.starts_with("Bond ") {
                let t: f64 = l.split('|').nth(3)?.trim().parse().ok()?;
                if t < best {
                    (best, cpu_use) = (t, cpu);
                }
            }
        }
        let mut lines = text.lines();
        lines.find(|l| l.trim_start().starts_with("Step"))?;
        let pe = lines.next()?.split_whitespace().nth(1)?.parse().ok()?;
        best.is_finite().then_some(LammpsRun {
            bond_seconds_per_step: best / steps as f64,
            cpu_use,
            pe,
        })
    }
}

/// Writes the scene (evaluation point, one type per element) as a LAMMPS
/// data file `dir/scene.data` through `dsm::io::lammps` (what `dsm lammps-data` writes).
fn write_lammps_data(scene: &Scene, dir: &Path) -> bool {
    let blist: Vec<[i32; 3]> = scene
        .bonds
        .iter()
        .enumerate()
        .map(|(e, &[i, j])| [i as i32 + 1, j as i32 + 1, e as i32 + 1])
        .collect();
    let dlist: Vec<[i32; 5]> = scene
        .hinges
        .iter()
        .enumerate()
        .map(|(e, h)| {
            [
                h[0] as i32 + 1,
                h[1] as i32 + 1,
                h[2] as i32 + 1,
                h[3] as i32 + 1,
                e as i32 + 1,
            ]
        })
        .collect();
    let arrays = dsm::network::LegacyArrays::from_rows(
        scene.nnode,
        &blist,
        &dlist,
        vec![scene.s; scene.bonds.len()],
        scene.r0.clone(),
        vec![scene.b; scene.hinges.len()],
        scene.phi0.clone(),
    );
    let model = dsm::topology::LegacyModel::new(arrays, scene.x.clone());
    std::fs::create_dir_all(dir).is_ok()
        && std::fs::write(
            dir.join("scene.data"),
            dsm::io::lammps::to_data_string(&model),
        )
        .is_ok()
}

/// dsm timings of one scene (all elements) for the LAMMPS table.
struct DsmTimes {
    one: f64,
    two: f64,
    module: Option<f64>,
    module2: Option<f64>,
    energy: f64,
}

/// Separate `run`s per LAMMPS measurement (the minimum is reported).
const LAMMPS_REPEATS: usize = 20;

/// LAMMPS (bond harmonic + dihedral fourier, the legacy energy exactly) on
/// the same scenes, right after dsm's own timings of them.
fn lammps_table(scenes: &[Scene], dsm: &[DsmTimes]) {
    let found = Lammps::find();
    if found.is_empty() {
        println!("\n(no LAMMPS found: set DSM_BENCH_LMP, run `make lammps-venv`, or install `lmp`; LAMMPS column skipped)");
        return;
    }
    println!("\n## LAMMPS, same scenes and run: Bond-section time per step (max over ranks; minimum over {LAMMPS_REPEATS} runs) per element, ns\n");
    println!("| mesh | LAMMPS | mode | steps x runs | LAMMPS ns/element | LAMMPS CPU use % | dsm 1 thread / LAMMPS | dsm 2 threads / LAMMPS | Fortran module / LAMMPS | module DSM_NUM_THREADS=2 / LAMMPS | rel. energy diff |");
    println!("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (scene, t) in scenes.iter().zip(dsm) {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("lammps-bench");
        if !write_lammps_data(scene, &dir) {
            eprintln!("cannot write the LAMMPS data file in {}", dir.display());
            return;
        }
        let count = scene.elements(Parts::All);
        // short runs, about as long as a few of dsm's timed calls, so that the
        // minimum over runs sees the same machine noise as dsm's minimum
        let steps = (1e6 / count as f64).clamp(3.0, 100.0) as usize;
        for l in &found {
            let mut modes = vec![("serial", 1, 1)];
            if l.omp {
                modes.push(("2 OpenMP threads", 2, 1));
            }
            if l.mpi.is_some() {
                modes.push(("2 MPI ranks", 1, 2));
            }
            for (mode, threads, ranks) in modes {
                let Some(r) = l.run(&dir, steps, LAMMPS_REPEATS, threads, ranks) else {
                    println!(
                        "| {} | {} | {mode} | {steps} x {LAMMPS_REPEATS} | failed | | | | | | |",
                        scene.name, l.label
                    );
                    continue;
                };
                let tl = r.bond_seconds_per_step;
                let ratio = |v: Option<f64>| fmt_opt(v.map(|v| v / tl), 3);
                println!(
                    "| {} | {} | {mode} | {steps} x {LAMMPS_REPEATS} | {:.2} | {:.0} | {} | {} | {} | {} | {:.1e} |",
                    scene.name,
                    l.label,
                    ns(tl, count),
                    r.cpu_use,
                    ratio(Some(t.one)),
                    ratio(Some(t.two)),
                    ratio(t.module),
                    ratio(t.module2),
                    (r.pe - t.energy).abs() / t.energy.abs(),
                );
            }
        }
    }
}

fn sparse_table(scenes: &[Scene], hyper_dual_max_nodes: usize) {
    println!("\n## Sparse exact Hessian (pattern built once, values refilled; 1 thread, thread CPU time)\n");
    println!(
        "| mesh | nodes | nnz | pattern build ms | refill ms | ns/bond | ns/hinge | hyper-dual ns/hinge | HVP ms | HVP ns/element |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for scene in scenes {
        let model = scene.model(Parts::All);
        let t_pat = time_min_cpu(1, 0.0, || {
            std::hint::black_box(model.sparse_pattern());
        });
        let mut sp = SparseHessian::new(model.sparse_pattern());
        let nnz = sp.values().len();
        let t_all = time_min_cpu(4, 0.5, || model.hessian_sparse(&scene.x, &mut sp).unwrap());
        let per = |parts: Parts, method: HessianMethod| {
            let mut m = scene.model(parts);
            m.set_hessian_method(method);
            let mut h = SparseHessian::new(m.sparse_pattern());
            let t = time_min_cpu(4, 0.5, || m.hessian_sparse(&scene.x, &mut h).unwrap());
            ns(t, scene.elements(parts))
        };
        let bond_ns = per(Parts::Bonds, HessianMethod::Fastest);
        let hinge_ns = per(Parts::Hinges, HessianMethod::Fastest);
        let hd = (scene.nnode <= hyper_dual_max_nodes)
            .then(|| per(Parts::Hinges, HessianMethod::HyperDual));
        let v: Vec<f64> = (0..model.ndof()).map(|k| (k as f64 * 0.77).cos()).collect();
        let mut hv = vec![0.0; model.ndof()];
        let t_hvp = time_min_cpu(2, 0.5, || {
            model.hessian_vector_product(&scene.x, &v, &mut hv).unwrap()
        });
        println!(
            "| {} | {} | {} | {:.1} | {:.2} | {:.1} | {:.1} | {} | {:.2} | {:.1} |",
            scene.name,
            scene.nnode,
            nnz,
            t_pat * 1e3,
            t_all * 1e3,
            bond_ns,
            hinge_ns,
            fmt_opt(hd, 0),
            t_hvp * 1e3,
            ns(t_hvp, scene.elements(Parts::All)),
        );
    }
}

/// Where the sparse refill spends its time: element kernels alone (no
/// scatter), zeroing an `nnz` array, the finiteness scan, and the whole refill.
fn sparse_breakdown(scenes: &[Scene]) {
    println!("\n## Sparse refill breakdown (1 thread), ms of thread CPU time (minimum over repetitions)\n");
    println!("| mesh | nodes | nnz | kernels only | zero nnz values | finiteness scan, round 2 | finiteness scan, round 3 | full refill | write bandwidth of the zeroing GB/s |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for scene in scenes {
        let model = scene.model(Parts::All);
        let mut sp = SparseHessian::new(model.sparse_pattern());
        let nnz = sp.values().len();
        let t_kernel = time_min_cpu(2, 0.5, || {
            let mut g = [0.0; 12];
            let mut h = [0.0; 144];
            let mut acc = 0.0;
            for t in model.terms() {
                let k = t.nodes_per_element();
                for e in 0..t.len() {
                    acc += t.energy_gradient_hessian(
                        e,
                        &scene.x,
                        HessianMethod::Fastest,
                        &mut g[..3 * k],
                        &mut h[..9 * k * k],
                    );
                    acc += h[0];
                }
            }
            std::hint::black_box(acc);
        });
        let mut buf = vec![1.0f64; nnz];
        let t_zero = time_min_cpu(2, 0.5, || {
            buf.fill(0.0);
            std::hint::black_box(&buf);
        });
        let t_scan2 = time_min_cpu(2, 0.5, || {
            // round 2: stop at the first non-finite entry (`check_finite`)
            std::hint::black_box(buf.iter().position(|v| !v.is_finite()));
        });
        let t_scan = time_min_cpu(2, 0.5, || {
            // the refill's scan (`all_finite` in src/model.rs): branch-free blocks of 8
            let (blocks, _) = buf.as_chunks::<8>();
            std::hint::black_box(blocks.chunks(512).all(|run| {
                !run.iter().fold(false, |bad, b| {
                    b.iter().fold(bad, |bad, v| bad | !v.is_finite())
                })
            }));
        });
        let t_all = time_min_cpu(4, 0.5, || model.hessian_sparse(&scene.x, &mut sp).unwrap());
        println!(
            "| {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} |",
            scene.name,
            scene.nnode,
            nnz,
            t_kernel * 1e3,
            t_zero * 1e3,
            t_scan2 * 1e3,
            t_scan * 1e3,
            t_all * 1e3,
            nnz as f64 * 8.0 / t_zero * 1e-9,
        );
    }
}

fn dense_table(baseline: Option<&Baseline>, module: Option<&Baseline>, scenes: &[Scene]) {
    println!("\n## Dense Hessian (legacy comph / comphdiff), ms per call\n");
    println!(
        "| mesh | nodes | ndof | Fortran comph (hyper-dual per entry) | dsm comph (closed form) | speed-up | dsm comph via Fortran module | speed-up | Fortran comphdiff | dsm comphdiff | speed-up | rel. diff sum(h^2) |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for scene in scenes {
        let model = scene.model(Parts::All);
        let n = model.ndof();
        let mut h = vec![0.0; n * n];
        let t_dsm = time_min(2, 0.5, || model.hessian_dense(&scene.x, &mut h).unwrap());
        let sumsq: f64 = h.iter().map(|v| v * v).sum();
        let t_fd = time_min(1, 0.0, || {
            model
                .hessian_central_difference(&scene.x, 1e-5, &mut h)
                .unwrap()
        });
        drop(h);
        let base_h = baseline.and_then(|b| b.run(scene, Parts::All, "h", 2));
        let base_fd = baseline.and_then(|b| b.run(scene, Parts::All, "hdiff", 1));
        let mod_h = module.and_then(|b| b.run(scene, Parts::All, "h", 3));
        let speedup = |t: Option<f64>| match (base_h, t) {
            (Some((b, _)), Some(t)) => Some(b / t),
            _ => None,
        };
        let diff = base_h.map(|(_, s)| (s - sumsq).abs() / sumsq);
        println!(
            "| {} | {} | {} | {} | {:.2} | {} | {} | {} | {} | {:.1} | {} | {} |",
            scene.name,
            scene.nnode,
            n,
            fmt_opt(base_h.map(|(t, _)| t * 1e3), 1),
            t_dsm * 1e3,
            fmt_opt(speedup(Some(t_dsm)), 1),
            fmt_opt(mod_h.map(|(t, _)| t * 1e3), 2),
            fmt_opt(speedup(mod_h.map(|(t, _)| t)), 1),
            fmt_opt(base_fd.map(|(t, _)| t * 1e3), 1),
            t_fd * 1e3,
            fmt_opt(base_fd.map(|(t, _)| t / t_fd), 2),
            diff.map_or("n/a".into(), |d| format!("{d:.1e}")),
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let value = |key: &str| {
        args.iter()
            .position(|a| a == key)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    // --only eg|sparse|dense, --sizes 1000,100000 (energy+gradient / sparse sizes),
    // --hd-max N (largest mesh for the hyper-dual sparse column; default 100000),
    // --dense-sizes 100,400 (dense Hessian sizes), --only breakdown (sparse refill parts),
    // --only lanes (1-thread lane loops vs the round-2 scalar loops), --no-lammps
    // (skip the LAMMPS table of the eg section; see `Lammps::find` for where it looks)
    let only = value("--only");
    let run = |section: &str| only.as_deref().is_none_or(|o| o == section);
    let custom_sizes: Option<Vec<usize>> =
        value("--sizes").map(|s| s.split(',').map(|v| v.parse().expect("size")).collect());
    let baseline = Baseline::build();
    let module = Baseline::build_legacy_module();
    if baseline.is_none() {
        eprintln!("gfortran not found or baseline failed to build: baseline columns are n/a");
    }
    println!(
        "# dsm benchmarks ({} cores available; baseline: gfortran -O2 thesis-style module)",
        std::thread::available_parallelism().map_or(1, |c| c.get())
    );
    let eg_sizes: Vec<usize> = custom_sizes.clone().unwrap_or(if quick {
        vec![1_000, 10_000]
    } else {
        vec![1_000, 10_000, 100_000, 1_000_000]
    });
    if run("eg") {
        let mut scenes: Vec<Scene> = eg_sizes.iter().map(|&n| cylinder(n)).collect();
        scenes.extend(eg_sizes.iter().map(|&n| sheet(n)));
        let times = energy_gradient_table(baseline.as_ref(), module.as_ref(), &scenes);
        if !args.iter().any(|a| a == "--no-lammps") {
            lammps_table(&scenes, &times);
        }
    }
    if only.as_deref() == Some("lanes") {
        let mut scenes: Vec<Scene> = eg_sizes.iter().map(|&n| cylinder(n)).collect();
        scenes.extend(eg_sizes.iter().map(|&n| sheet(n)));
        lanes_table(&scenes);
    }
    if run("sparse") {
        let scenes: Vec<Scene> = eg_sizes.iter().map(|&n| cylinder(n)).collect();
        let hd_max = value("--hd-max").map_or(100_000, |v| v.parse().expect("--hd-max"));
        sparse_table(&scenes, hd_max);
    }
    if run("breakdown") {
        let scenes: Vec<Scene> = eg_sizes.iter().map(|&n| cylinder(n)).collect();
        sparse_breakdown(&scenes);
    }
    if run("dense") {
        let dense_sizes: Vec<usize> = value("--dense-sizes").map_or_else(
            || {
                if quick {
                    vec![100, 400]
                } else {
                    vec![100, 400, 1_000, 2_000]
                }
            },
            |s| s.split(',').map(|v| v.parse().expect("size")).collect(),
        );
        let dense: Vec<Scene> = dense_sizes.iter().map(|&n| cylinder(n)).collect();
        dense_table(baseline.as_ref(), module.as_ref(), &dense);
    }
}
