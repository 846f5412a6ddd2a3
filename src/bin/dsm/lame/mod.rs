//! `dsm lame`: the Lamé setup of thesis Chapter 4 (floating annulus under
//! edge tension): linear buckling analysis (`--buckling`, CSV on stdout) and
//! relaxed wrinkle patterns (`--relax --out DIR`: wrinkles.csv, summary.csv
//! (with the defect classification and l_∥), m_of_r.csv, zeta_top.png,
//! profile.png, state.vtu, checkpoint.txt). A thin driver over
//! `dsm::scenes::lame`; the CSV text comes from `dsm::scenes::lame::report`,
//! the charts from `plot`.

mod plot;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use dsm::io::{vtk, write_text};
use dsm::progress::Progress;
use dsm::scenes::lame::{buckling, pattern, relax, report, Lame, LameScene};
use dsm::shell::substrate::AreaWeight;
use dsm::{DsmError, Result};

/// Arguments of `dsm lame`. Flags override the scene file, which overrides the
/// defaults (thesis Table 4.1, first row).
#[derive(clap::Args, Debug)]
pub struct LameArgs {
    /// Scene description (TOML, keys of `dsm::scenes::lame::LameScene`).
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// Inner radius R_in.
    #[arg(long)]
    r_in: Option<f64>,
    /// Outer radius R_out.
    #[arg(long)]
    r_out: Option<f64>,
    /// Bending modulus B = E t^3 / (12 (1 - nu^2)).
    #[arg(long)]
    bending: Option<f64>,
    /// Stretching modulus Y = E t.
    #[arg(long)]
    stretching: Option<f64>,
    /// Inner edge tension gamma_in (force per length).
    #[arg(long)]
    gamma_in: Option<f64>,
    /// Outer edge tension gamma_out (force per length).
    #[arg(long)]
    gamma_out: Option<f64>,
    /// Substrate stiffness K = rho g.
    #[arg(long)]
    substrate: Option<f64>,
    /// Poisson ratio nu.
    #[arg(long, allow_negative_numbers = true)]
    poisson: Option<f64>,
    /// Element size in the fine (wrinkled) zone.
    #[arg(long)]
    h_inner: Option<f64>,
    /// Start from a row of thesis Table 4.4 (id `tau<τ>_t<t>`, e.g. tau3.1_t0.1191;
    /// see dsm::scenes::lame::table4_4), before the flags above are applied.
    #[arg(long, value_name = "ID")]
    table4_4_row: Option<String>,
    /// Start from a scene of thesis Table 4.3 (the perturbation test; its ids
    /// 4EHJBD, 7ZBKYN, DHPGRO, IH8VZW; see dsm::scenes::lame::table4_3).
    #[arg(long, value_name = "ID")]
    table4_3_row: Option<String>,
    /// With --table4-4-row or --table4-3-row: fine-zone elements per substrate
    /// wavelength 2π(B/K)^(1/4).
    #[arg(long, default_value_t = 10.0)]
    per_wavelength: f64,
    /// Bending model: hinge or quadfit.
    #[arg(long, value_name = "MODEL")]
    bending_model: Option<String>,
    /// Substrate area weight: lumped or consistent.
    #[arg(long, value_name = "WEIGHT")]
    area_weight: Option<String>,
    /// Linear buckling analysis: CSV with the critical load factor and wrinkle number on stdout.
    #[arg(long)]
    buckling: bool,
    /// Relax a perturbed flat state to a stable wrinkled state (needs --out).
    #[arg(long)]
    relax: bool,
    /// Output directory of --relax.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Perturbation of the flat state: random or uniform.
    #[arg(long, default_value = "random")]
    perturbation: String,
    /// Perturbation amplitude (length).
    #[arg(long, default_value_t = 1e-3)]
    amplitude: f64,
    /// Seed of the random perturbation.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Relaxation method: auto (newton up to --lean-above-nodes nodes, lbfgs
    /// above), newton (shifted Newton, sparse Cholesky of the full Hessian),
    /// krylov (shifted Newton by PCG on exact Hessian products; memory-lean),
    /// lbfgs (L-BFGS with the same block preconditioner; memory-lean) or fire
    /// (for comparison).
    #[arg(long, default_value = "auto")]
    method: String,
    /// --method auto takes the memory-lean lbfgs method above this many nodes.
    #[arg(long, default_value_t = 10_000)]
    lean_above_nodes: usize,
    /// Iteration limit of --relax (default 400 Newton or Krylov steps,
    /// 40000 L-BFGS steps, 400 FIRE steps).
    #[arg(long)]
    max_iterations: Option<usize>,
    /// Continue --relax from DIR/checkpoint.txt (written every 10 iterations).
    #[arg(long)]
    resume: bool,
    /// Which tensions the buckling load factor scales: both (gamma_in and
    /// gamma_out, fixed tau) or inner (gamma_in alone, gamma_out fixed).
    #[arg(long, default_value = "both")]
    scale: String,
    /// Skip the re-solve at the critical load (the nonlinearity check) in --buckling.
    #[arg(long)]
    no_check: bool,
    /// Omit the CSV header line (for concatenating runs).
    #[arg(long)]
    no_header: bool,
}

/// Progress as plain lines on stderr, at most one `update` line every 2 s.
struct Lines {
    last: Mutex<Option<Instant>>,
    start: Instant,
}

impl Lines {
    fn new() -> Self {
        Self {
            last: Mutex::new(None),
            start: Instant::now(),
        }
    }
    fn line(&self, text: &str) {
        eprintln!("[{:7.1} s] {text}", self.start.elapsed().as_secs_f64());
    }
}

impl Progress for Lines {
    fn start(&self, stage: &str, _total: Option<u64>) {
        self.line(stage);
    }
    fn update(&self, done: u64, message: &str) {
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        if last.is_none_or(|t| t.elapsed().as_secs_f64() >= 2.0) {
            *last = Some(Instant::now());
            drop(last);
            self.line(&format!("  {done}: {message}"));
        }
    }
    fn note(&self, message: &str) {
        self.line(message);
    }
}

fn scene(a: &LameArgs) -> Result<LameScene> {
    let given = [
        a.scene.is_some(),
        a.table4_4_row.is_some(),
        a.table4_3_row.is_some(),
    ];
    if given.iter().filter(|g| **g).count() > 1 {
        return Err(DsmError::invalid(
            "give one of --scene, --table4-4-row and --table4-3-row",
        ));
    }
    let mut s: LameScene = if let Some(p) = &a.scene {
        dsm::scenes::from_toml_file(p)?
    } else if let Some(id) = &a.table4_4_row {
        dsm::scenes::lame::table4_4::scene_of(id, a.per_wavelength)
            .map_err(|e| e.prefixed("--table4-4-row"))?
    } else if let Some(id) = &a.table4_3_row {
        dsm::scenes::lame::table4_3::scene_of(id, a.per_wavelength)
            .map_err(|e| e.prefixed("--table4-3-row"))?
    } else {
        LameScene::default()
    };
    let set = |dst: &mut f64, v: Option<f64>| {
        if let Some(v) = v {
            *dst = v;
        }
    };
    set(&mut s.r_in, a.r_in);
    set(&mut s.r_out, a.r_out);
    set(&mut s.bending, a.bending);
    set(&mut s.stretching, a.stretching);
    set(&mut s.gamma_in, a.gamma_in);
    set(&mut s.gamma_out, a.gamma_out);
    set(&mut s.substrate, a.substrate);
    set(&mut s.poisson, a.poisson);
    set(&mut s.mesh.h_inner, a.h_inner);
    if let Some(m) = &a.bending_model {
        s.bending_model = m.parse()?;
    }
    if let Some(w) = &a.area_weight {
        s.area_weight = match w.as_str() {
            "lumped" => AreaWeight::Lumped,
            "consistent" => AreaWeight::Consistent,
            other => {
                return Err(DsmError::invalid(format!(
                    "--area-weight must be lumped or consistent (got {other})"
                )))
            }
        };
    }
    s.validate()?;
    Ok(s)
}

/// Runs `dsm lame`.
pub fn run(a: LameArgs) -> Result<()> {
    if !a.buckling && !a.relax {
        return Err(DsmError::invalid(
            "dsm lame: give --buckling and/or --relax",
        ));
    }
    if a.relax && a.out.is_none() {
        return Err(DsmError::invalid("dsm lame --relax needs --out DIR"));
    }
    let s = scene(&a)?;
    let progress = Lines::new();
    progress.note(&format!(
        "scene: tau = {:.4}, 1/eps = {:.4e}, B_o = {:.4e}, about {:.0} nodes",
        s.tau(),
        s.bendability(),
        s.bond_number(),
        s.estimated_nodes()
    ));
    let method: relax::RelaxMethod = a.method.parse()?;
    // refuse a run that cannot fit before building the mesh (the estimate
    // is within a few % of the mesh's node count)
    let nodes = s.estimated_nodes();
    let (what, per_node) = if a.relax {
        let m = method.resolve(nodes.round() as usize, a.lean_above_nodes);
        let per = if a.buckling {
            m.bytes_per_node().max(buckling::BYTES_PER_NODE)
        } else {
            m.bytes_per_node()
        };
        (
            format!("relaxing about {nodes:.0} nodes by {}", m.name()),
            per,
        )
    } else {
        (
            format!("the buckling analysis of about {nodes:.0} nodes"),
            buckling::BYTES_PER_NODE,
        )
    };
    dsm::limits::check_memory(&what, per_node * nodes)?;
    let lame = Lame::build(&s)?;
    let lean = method.resolve(lame.nnode(), a.lean_above_nodes).is_lean();
    // the lean flat state keeps the memory peak of a lean relaxation down
    let flat = if a.relax && lean && !a.buckling {
        dsm::scenes::lame::krylov::flat_state(&lame, &progress)?
    } else {
        lame.flat_state(&progress)?
    };
    progress.note(&format!(
        "flat state: {} nodes, {} Newton iterations, {:.1} s, total energy {:.6e}",
        lame.nnode(),
        flat.iterations,
        flat.seconds,
        flat.total_energy
    ));
    if a.buckling {
        let opt = buckling::BucklingOptions {
            scaling: a.scale.parse()?,
            check_at_critical: !a.no_check,
            ..Default::default()
        };
        let rep = buckling::analyse(&lame, &flat, &opt, &progress)?;
        for m in &rep.modes_at_load {
            progress.note(&format!(
                "mode at the actual load: eigenvalue {:.4e}, m = {} (ring r = {:.2})",
                m.eigenvalue, m.wrinkle_number, m.radius
            ));
        }
        progress.note(&format!(
            "buckling: {} z DOFs, nnz {}, {} factorisations, seconds assembly/eigen/check {:.1}/{:.1}/{:.1}, nonlinearity dλ/λ {:?}",
            rep.dofs, rep.hessian_nnz, rep.factorizations, rep.seconds[0], rep.seconds[1], rep.seconds[2], rep.check_at_critical
        ));
        let mut out = std::io::stdout().lock();
        let w = |e: std::io::Error| DsmError::invalid(format!("cannot write stdout: {e}"));
        if !a.no_header {
            writeln!(out, "{}", report::BUCKLING_HEADER).map_err(w)?;
        }
        writeln!(out, "{}", report::buckling_row(&s, &rep)).map_err(w)?;
    }
    if a.relax {
        let dir = a.out.clone().unwrap_or_default();
        std::fs::create_dir_all(&dir).map_err(|e| DsmError::io("create", &dir, e))?;
        run_relax(&a, &lame, &flat.x, flat.total_energy, &dir, &progress)?;
    }
    Ok(())
}

fn run_relax(
    a: &LameArgs,
    lame: &Lame,
    flat: &[f64],
    flat_energy: f64,
    dir: &Path,
    progress: &Lines,
) -> Result<()> {
    let s = &lame.scene;
    let opt = relax::RelaxOptions {
        perturbation: a
            .perturbation
            .parse()
            .map_err(|e: DsmError| DsmError::invalid(format!("--{}", e.message)))?,
        amplitude: a.amplitude,
        seed: a.seed,
        method: a.method.parse()?,
        lean_above_nodes: a.lean_above_nodes,
        ..Default::default()
    };
    let ck = dir.join("checkpoint.txt");
    let (done, start) = if a.resume && ck.exists() {
        let (it, x) = dsm::io::checkpoint::read(&ck, lame.nnode())?;
        progress.note(&format!("resuming from {} (iteration {it})", ck.display()));
        (it, x)
    } else {
        (0, relax::perturbed(flat, &opt))
    };
    let defaults = relax::RelaxOptions::default();
    let opt = relax::RelaxOptions {
        max_iterations: a
            .max_iterations
            .unwrap_or(defaults.max_iterations)
            .saturating_sub(done),
        lbfgs_max_iterations: a
            .max_iterations
            .unwrap_or(defaults.lbfgs_max_iterations)
            .saturating_sub(done),
        ..opt
    };
    let mut save = |it: usize, x: &[f64]| dsm::io::checkpoint::write(&ck, done + it, x);
    let rep = relax::relax(lame, flat, &start, &opt, progress, &mut save)?;
    progress.note(&format!(
        "relax ({}): {} iterations (+{done} before), {} factorisations, {} Hessian products, converged {}, max|g| {:.2e}, negative eigenvalues {:?} ({}), pushes {}, {:.1} s + {:.1} s check",
        rep.method.name(), rep.iterations, rep.factorizations, rep.products, rep.converged, rep.grad_max, rep.negative_eigenvalues, rep.check_method, rep.pushes, rep.seconds[0], rep.seconds[1]
    ));
    let pat = pattern::analyse(lame, &rep.x, &pattern::PatternOptions::default());
    write_text(&dir.join("wrinkles.csv"), &report::wrinkles_csv(s, &pat))?;
    let defects = dsm::scenes::lame::defects::classify(lame, &rep.x, None, &Default::default());
    if let Some(d) = &defects {
        let lambda_bar = dsm::scenes::lame::theory::substrate_wavelength(s.bending, s.substrate);
        write_text(&dir.join("m_of_r.csv"), &report::m_of_r_csv(d, lambda_bar))?;
    }
    let run = report::RelaxedRun {
        scene: s,
        nodes: lame.nnode(),
        perturbation: opt.perturbation,
        report: &rep,
        iterations_before: done,
        flat_energy,
        pattern: &pat,
        defects: defects.as_ref(),
    };
    write_text(&dir.join("summary.csv"), &report::summary_csv(&run))?;
    let zeta: Vec<f64> = rep.x.chunks(3).map(|p| p[2]).collect();
    let ur = lame.radial_displacement(&rep.x);
    vtk::VtuWriter::from_coordinates(&lame.rest(), &lame.mesh.triangles)
        .point_scalar("zeta", &zeta)
        .point_scalar("radial_displacement", &ur)
        .write(&dir.join("state.vtu"))?;
    let view = (1.6 * pat.extent_theory.max(pat.extent_amplitude)).min(s.r_out);
    plot::top_view(&dir.join("zeta_top.png"), lame, &zeta, view)?;
    let k = pat
        .rings
        .iter()
        .max_by(|x, y| x.rms.total_cmp(&y.rms))
        .map(|r| lame.ring_near(r.radius))
        .unwrap_or(0);
    let spec = pattern::ring_spectrum(lame, &rep.x, k, 0.5);
    plot::profile(&dir.join("profile.png"), lame, k, &spec)?;
    progress.note(&format!("wrote {}", dir.display()));
    Ok(())
}
