//! `dsm cylinder survey`: the landscape survey at one λ (library:
//! `dsm::scenes::cylinder::survey`).
//!
//! Writes into DIR: `minima.csv`, `transition_states.csv`, `attempts.csv`,
//! `states/` (the database, resumable), `seeds_done.txt`, `paths.csv`
//! (`a,b,image,s,energy_r,attempt` per band image) and `probes.csv`
//! (`name,from,to,step,s,energy_r,force`), all written by the library as
//! each band or probe is done; here `graph.png` (disconnectivity graph),
//! `energy_vs_s.png` (band and probe profiles against the eq. 3.4
//! coordinate s) and `vtk/min_<id>.vtu`, `vtk/ts_<id>.vtu` (point data
//! `radial_displacement`). Progress goes to stderr.

use std::path::{Path, PathBuf};

use clap::Args;
use dsm::io::vtk::VtuWriter;
use dsm::landscape::{Database, StateKind};
use dsm::scenes::cylinder::survey::{self, PathProfile, ProbeProfile, SurveyOptions};
use dsm::scenes::cylinder::{Cylinder, CylinderScene};
use dsm::Result;
use plotters::prelude::*;

use super::args::{io_err, parse_pattern, EngineArgs, SceneArgs};
use super::graph::draw_graph;
use crate::chart::PlotResult;
use crate::progress::CliProgress;

/// Options of `dsm cylinder survey`.
#[derive(Args, Debug)]
pub(super) struct SurveyArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Shortening ratio λ = L / L0.
    #[arg(long)]
    lambda: f64,
    /// Output and database directory.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Heights of the probes of the unbuckled state (fractions of L0, comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "0.5,0.3")]
    probe_z: Vec<f64>,
    /// Dimple-adding probes after each probe of the unbuckled state.
    #[arg(long, default_value_t = 8)]
    chain: usize,
    /// Low buckling modes used as seeds (each with both signs).
    #[arg(long, default_value_t = 3)]
    modes: usize,
    /// Random dimple-field seeds.
    #[arg(long, default_value_t = 4)]
    random: usize,
    /// Regular dimple-pattern seeds, ROWSxPER_ROW (comma-separated, e.g. 1x8,2x9).
    #[arg(long, value_delimiter = ',', value_parser = parse_pattern)]
    patterns: Vec<(usize, usize)>,
    /// Depth of the pattern seeds' dimples (thicknesses).
    #[arg(long, default_value_t = 3.0)]
    pattern_depth: f64,
    #[command(flatten)]
    engine: EngineArgs,
    /// Skip the .vtu files.
    #[arg(long)]
    no_vtk: bool,
    /// Wall-clock limit of the whole run: no connection attempt starts
    /// after it, and no new seed once the time left is less than the mean
    /// cost of a seed plus a connection so far (resume later with the same --out).
    #[arg(long, value_name = "SECONDS")]
    time_limit: Option<f64>,
}

/// Runs `dsm cylinder survey`.
pub(super) fn run(a: SurveyArgs) -> Result<()> {
    let mut sc = a.scene.scene()?;
    sc.lambda = a.lambda;
    let e = &a.engine;
    let opt = SurveyOptions {
        probe_z: a.probe_z,
        chain: a.chain,
        modes: a.modes,
        random: a.random,
        patterns: a.patterns,
        pattern_depth: a.pattern_depth,
        images: e.images,
        path_iterations: e.path_iterations,
        band_refresh: e.band_refresh,
        method: e.method,
        max_tries: e.max_tries,
        max_attempts: e.max_attempts,
        band_minima: e.band_minima,
        search_minima: e.search_minima,
        escape_modes: e.escape_modes,
        escape_iterations: e.escape_iterations,
        band_joins: !e.no_band_joins,
        time_limit: a.time_limit,
        ..Default::default()
    };
    run_survey(&sc, &opt, &a.out, !a.no_vtk)
}

fn run_survey(sc: &CylinderScene, opt: &SurveyOptions, out: &Path, vtk: bool) -> Result<()> {
    let start = std::time::Instant::now();
    let mut cyl = sc.build()?;
    let progress = CliProgress::new();
    eprintln!(
        "dsm: cylinder A0 = {}, R0/t = {}, lambda = {}: {} x {} nodes ({} free DOFs)",
        sc.aspect,
        sc.rt,
        sc.lambda,
        cyl.n_around,
        cyl.n_along,
        dsm::solve::Objective::dim(cyl.problem())
    );
    opt.validate(&cyl)?;
    let mut db = Database::open_or_create_for(out, &sc.record()?)?;
    let report = survey::survey(&mut cyl, &mut db, opt, &progress)?;
    write_outputs(&cyl, &db, out, vtk)?;
    eprintln!(
        "dsm: survey: {} minima, {} transition states, {} connected component(s), {} minima not \
         connected to the unbuckled state{}; this run: {} band attempts, {} probes, {} seeds skipped; \
         seeds {:.0} s, paths {:.0} s, total {:.0} s (with outputs {:.0} s)",
        db.minima().len(),
        db.transition_states().len(),
        db.component_count(),
        report.unconnected.len(),
        if report.unconnected.is_empty() {
            String::new()
        } else {
            format!(
                " ({})",
                report
                    .unconnected
                    .iter()
                    .map(|m| m.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            )
        },
        report.paths.len(),
        report.probes.len(),
        report.skipped_seeds,
        report.seconds_seeds,
        report.seconds_paths,
        report.seconds_total,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn write_outputs(cyl: &Cylinder, db: &Database, out: &Path, vtk: bool) -> Result<()> {
    draw_graph(cyl, db, out)?;
    let paths = survey::read_path_profiles(out)?;
    let probes = survey::read_probe_profiles(out)?;
    plot_profiles(&out.join("energy_vs_s.png"), &paths, &probes)
        .map_err(|e| io_err(&out.join("energy_vs_s.png"), e))?;
    if vtk {
        let dir = out.join("vtk");
        std::fs::create_dir_all(&dir).map_err(|e| io_err(&dir, e))?;
        let tris = &cyl.mesh.triangles;
        for (kind, n, tag) in [
            (StateKind::Minimum, db.minima().len(), "min"),
            (
                StateKind::TransitionState,
                db.transition_states().len(),
                "ts",
            ),
        ] {
            for id in 0..n {
                let y = db.load_coordinates(kind, id)?;
                let x = cyl.expand(&y)?;
                let w = cyl.radial_displacement(&y)?;
                VtuWriter::from_coordinates(&x, tris)
                    .point_scalar("radial_displacement", &w)
                    .write(&dir.join(format!("{tag}_{id}.vtu")))?;
            }
        }
    }
    Ok(())
}

/// E_r against s (eq. 3.4, from the unbuckled state) of every band and probe
/// the database directory holds: bands solid, probes dashed.
fn plot_profiles(path: &Path, paths: &[PathProfile], probes: &[ProbeProfile]) -> PlotResult {
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let pts = paths
        .iter()
        .flat_map(|p| p.s.iter().copied().zip(p.energy_r.iter().copied()))
        .chain(
            probes
                .iter()
                .flat_map(|p| p.s.iter().copied().zip(p.energy_r.iter().copied())),
        );
    let (mut x0, mut x1, mut y0, mut y1) = (0.0f64, 1.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for (s, e) in pts {
        x0 = x0.min(s);
        x1 = x1.max(s);
        y0 = y0.min(e);
        y1 = y1.max(e);
    }
    if !y0.is_finite() {
        (y0, y1) = (0.0, 1.0);
    }
    let pad = 0.05 * (y1 - y0).max(1e-6);
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "E_r along the bands (solid) and probes (dashed)",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1 * 1.02, (y0 - pad)..(y1 + pad))?;
    ch.configure_mesh()
        .x_desc("s = sum_i |a_i - a_i^0| (from the unbuckled state)")
        .y_desc("E_r")
        .draw()?;
    for (k, p) in paths.iter().enumerate() {
        let c = Palette99::pick(k).to_rgba();
        ch.draw_series(LineSeries::new(
            p.s.iter().copied().zip(p.energy_r.iter().copied()),
            c.stroke_width(2),
        ))?
        .label(format!("band {} -> {}", p.a, p.b))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
    }
    for p in probes {
        ch.draw_series(DashedLineSeries::new(
            p.s.iter().copied().zip(p.energy_r.iter().copied()),
            5,
            4,
            BLACK.into(),
        ))?
        .label(format!("probe {}", p.name))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    }
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}
