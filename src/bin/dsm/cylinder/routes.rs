//! `dsm cylinder routes`: energy against path length along the lowest
//! routes of a connected database (thesis Fig. 3.12B; library:
//! `dsm::scenes::cylinder::routes`).
//!
//! ```text
//! dsm cylinder routes --db DIR [--from ID] [--to ID] [--count 3]
//! ```
//!
//! Writes `DIR/routes.csv` (header `route,kind,id,label,s,energy_r`) and
//! `DIR/routes.png`: up to `--count` routes from `--from` (default: the
//! unbuckled state) to `--to` (default: the lowest minimum) that share no
//! transition state, lowest first, each point marked and each minimum
//! labelled by its dimple pattern.

use std::path::{Path, PathBuf};

use clap::Args;
use dsm::landscape::{Database, StateKind};
use dsm::scenes::cylinder::routes::{route_profiles, routes_csv, RoutePoint};
use dsm::{DsmError, Result};
use plotters::prelude::*;

use super::args::io_err;
use crate::chart::PlotResult;

/// Options of `dsm cylinder routes`.
#[derive(Args, Debug)]
pub(super) struct RoutesArgs {
    /// The database directory (a survey's or a connect run's).
    #[arg(long, value_name = "DIR")]
    db: PathBuf,
    /// First minimum (database id; default: the unbuckled state).
    #[arg(long)]
    from: Option<usize>,
    /// Last minimum (database id; default: the lowest minimum).
    #[arg(long)]
    to: Option<usize>,
    /// Routes wanted (each shares no transition state with the ones before).
    #[arg(long, default_value_t = 3)]
    count: usize,
}

/// Runs `dsm cylinder routes`.
pub(super) fn run(a: RoutesArgs) -> Result<()> {
    use dsm::scenes::cylinder::connect;
    if !a.db.join("minima.csv").exists() {
        return Err(DsmError::invalid(format!(
            "{}: no minima.csv (not a landscape database)",
            a.db.display()
        )));
    }
    if a.count == 0 {
        return Err(DsmError::invalid("--count must be at least 1"));
    }
    let db = Database::open_or_create(&a.db)?;
    let sc = connect::scene_of(&db, 1)?;
    let cyl = sc.build()?;
    let from = match a.from {
        Some(id) => id,
        None => connect::root(&db)?,
    };
    let to = match a.to {
        Some(id) => id,
        None => db
            .minima()
            .iter()
            .min_by(|x, y| x.energy_r.total_cmp(&y.energy_r).then(x.id.cmp(&y.id)))
            .map(|m| m.id)
            .ok_or_else(|| DsmError::invalid("the database holds no minimum"))?,
    };
    let profiles = route_profiles(&cyl, &db, from, to, a.count)?;
    if profiles.is_empty() {
        return Err(DsmError::invalid(format!(
            "minima {from} and {to} are not connected in {}",
            a.db.display()
        )));
    }
    let csv = a.db.join("routes.csv");
    dsm::io::write_text(&csv, &routes_csv(&profiles))?;
    let png = a.db.join("routes.png");
    plot_routes(&png, &profiles).map_err(|e| io_err(&png, e))?;
    for p in &profiles {
        let labels: Vec<&str> = p
            .iter()
            .filter(|q| q.kind == StateKind::Minimum)
            .map(|q| q.label.as_str())
            .collect();
        let top = p
            .iter()
            .map(|q| q.energy_r)
            .fold(f64::NEG_INFINITY, f64::max);
        eprintln!(
            "dsm: route {}: {} (highest E_r {top:.5}, s = {:.3})",
            p[0].route,
            labels.join(" -> "),
            p.last().map_or(0.0, |q| q.s)
        );
    }
    eprintln!("dsm: wrote {} and {}", csv.display(), png.display());
    Ok(())
}

fn plot_routes(path: &Path, profiles: &[Vec<RoutePoint>]) -> PlotResult {
    let root = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE)?;
    let pts = || profiles.iter().flatten();
    let x1 = pts().map(|p| p.s).fold(1e-9f64, f64::max);
    let y0 = pts().map(|p| p.energy_r).fold(f64::INFINITY, f64::min);
    let y1 = pts().map(|p| p.energy_r).fold(f64::NEG_INFINITY, f64::max);
    let pad = 0.08 * (y1 - y0).max(1e-6);
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "E_r along the lowest routes of the database (stationary points)",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x1 * 1.03, (y0 - pad)..(y1 + pad))?;
    ch.configure_mesh()
        .x_desc("s = sum_i |a_i - a_i^0| along the route (eq. 3.4)")
        .y_desc("E_r")
        .draw()?;
    for (k, p) in profiles.iter().enumerate() {
        let c = Palette99::pick(k).to_rgba();
        ch.draw_series(LineSeries::new(
            p.iter().map(|q| (q.s, q.energy_r)),
            c.stroke_width(2),
        ))?
        .label(format!("route {}", (b'A' + (k % 26) as u8) as char))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        ch.draw_series(p.iter().map(|q| match q.kind {
            StateKind::Minimum => Circle::new((q.s, q.energy_r), 4, c.filled()).into_dyn(),
            StateKind::TransitionState => {
                TriangleMarker::new((q.s, q.energy_r), 5, c.filled()).into_dyn()
            }
        }))?;
        if k == 0 {
            // the dimple pattern at each minimum of the first route, as the thesis labels path A
            ch.draw_series(p.iter().filter(|q| q.kind == StateKind::Minimum).map(|q| {
                Text::new(
                    q.label.clone(),
                    (q.s, q.energy_r - 0.4 * pad),
                    ("sans-serif", 13),
                )
            }))?;
        }
    }
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}
