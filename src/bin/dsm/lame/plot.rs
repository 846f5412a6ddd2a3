//! Charts of `dsm lame --relax`: the top view of ζ (thesis Fig. 4.11 style)
//! and a ring profile with its spectrum (Fig. 4.10 style).

use std::path::Path;

use plotters::prelude::*;

use dsm::scenes::lame::pattern::RingSpectrum;
use dsm::scenes::lame::Lame;
use dsm::{DsmError, Result};

fn err(e: impl std::fmt::Display) -> DsmError {
    DsmError::invalid(format!("plot: {e}"))
}

/// Diverging blue–white–red colour of `v` in `[-1, 1]`.
fn diverging(v: f64) -> RGBColor {
    let v = v.clamp(-1.0, 1.0);
    let (r, g, b) = if v >= 0.0 {
        (1.0, 1.0 - v, 1.0 - v)
    } else {
        (1.0 + v, 1.0 + v, 1.0)
    };
    RGBColor((255.0 * r) as u8, (255.0 * g) as u8, (255.0 * b) as u8)
}

/// ζ over the sheet seen from above, within `|x|, |y| <= view` (rest coordinates).
pub fn top_view(path: &Path, lame: &Lame, zeta: &[f64], view: f64) -> Result<()> {
    let root = BitMapBackend::new(path, (900, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let s = &lame.scene;
    let zmax = lame
        .mesh
        .points
        .iter()
        .zip(zeta)
        .filter(|(p, _)| p[0].hypot(p[1]) <= view)
        .fold(0.0f64, |m, (_, z)| m.max(z.abs()))
        .max(1e-300);
    let caption = format!(
        "ζ (top view), τ = {:.2}, ρg = {}, B = {}; colour ±{:.2e}",
        s.tau(),
        s.substrate,
        s.bending,
        zmax
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(-view..view, -view..view)
        .map_err(err)?;
    chart.configure_mesh().disable_mesh().draw().map_err(err)?;
    let p = &lame.mesh.points;
    let lim = view * 1.05;
    let polys = lame.mesh.triangles.iter().filter_map(|t| {
        let c = [0, 1].map(|d| (p[t[0]][d] + p[t[1]][d] + p[t[2]][d]) / 3.0);
        if c[0].abs() > lim || c[1].abs() > lim {
            return None;
        }
        let z = (zeta[t[0]] + zeta[t[1]] + zeta[t[2]]) / 3.0;
        Some(Polygon::new(
            t.iter().map(|&i| (p[i][0], p[i][1])).collect::<Vec<_>>(),
            diverging(z / zmax).filled(),
        ))
    });
    chart.draw_series(polys).map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// ζ(θ) on ring `k` and its amplitude spectrum.
pub fn profile(path: &Path, lame: &Lame, k: usize, spec: &RingSpectrum) -> Result<()> {
    let root = BitMapBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (top, bottom) = root.split_vertically(350);
    let ring = lame.rings[k];
    let zmax = spec
        .profile
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1e-300);
    let mut c1 = ChartBuilder::on(&top)
        .caption(
            format!(
                "ζ(θ) − mean at r = {:.2} (r/R_in = {:.3})",
                ring.radius,
                ring.radius / lame.scene.r_in
            ),
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..360.0, -1.1 * zmax..1.1 * zmax)
        .map_err(err)?;
    c1.configure_mesh()
        .x_desc("θ (degrees)")
        .y_desc("ζ")
        .draw()
        .map_err(err)?;
    c1.draw_series(LineSeries::new(
        spec.profile
            .iter()
            .enumerate()
            .map(|(i, &z)| (ring.azimuth(i).to_degrees(), z)),
        &BLUE,
    ))
    .map_err(err)?;
    let kmax = (3 * spec.wrinkle_number).clamp(10, spec.spectrum.len().saturating_sub(1).max(10));
    let amax = spec
        .spectrum
        .iter()
        .skip(1)
        .fold(0.0f64, |m, &v| m.max(v))
        .max(1e-300);
    let mut c2 = ChartBuilder::on(&bottom)
        .caption(
            match spec.two_peaks {
                Some(t) => format!(
                    "amplitude spectrum: peak m = {}; two peaks k1 = {}, k2 = {} → l∥/λ = {:.2}",
                    spec.wrinkle_number, t.k1, t.k2, t.l_par_over_lambda
                ),
                None => format!("amplitude spectrum: peak m = {}", spec.wrinkle_number),
            },
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..kmax as f64, 0.0..1.1 * amax)
        .map_err(err)?;
    c2.configure_mesh()
        .x_desc("k (wrinkle number)")
        .y_desc("amplitude")
        .draw()
        .map_err(err)?;
    c2.draw_series(
        spec.spectrum
            .iter()
            .enumerate()
            .skip(1)
            .take(kmax)
            .map(|(k, &a)| {
                Rectangle::new([(k as f64 - 0.4, 0.0), (k as f64 + 0.4, a)], RED.filled())
            }),
    )
    .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}
