//! The charts of `dsm cap` (thesis Figs. 3.6–3.9), drawn with `plotters`
//! from the typed reports of `dsm::scenes::cap`.

use std::path::Path;

use dsm::path::PathResult;
use dsm::scenes::cap::{Cap, CapReport};
use plotters::prelude::*;

use crate::chart::PlotResult;

/// Largest perpendicular force (the smallest value so far) against
/// (estimated) wall-clock seconds, one
/// curve per optimizer and method, with the tolerance as a dashed line.
pub fn optimizers(
    path: &Path,
    curves: &[(String, Vec<(f64, f64)>)],
    tol: f64,
    title: &str,
) -> PlotResult {
    let root = BitMapBackend::new(path, (800, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let all = curves.iter().flat_map(|c| c.1.iter());
    let (xmax, ymin, ymax) = all.fold((1.0f64, tol, tol), |(a, b, c), p| {
        (a.max(p.0), b.min(p.1), c.max(p.1))
    });
    let xmin = curves
        .iter()
        .filter_map(|c| c.1.first().map(|p| p.0))
        .fold(xmax, f64::min);
    let mut ch = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (0.5 * xmin..2.0 * xmax).log_scale(),
            (0.5 * ymin..2.0 * ymax).log_scale(),
        )?;
    ch.configure_mesh()
        .x_desc("wall-clock seconds (mean time per iteration × iterations)")
        .y_desc("largest perpendicular force (smallest so far)")
        .draw()?;
    let colours = [RED, RED, BLUE, BLUE, GREEN, GREEN];
    for (k, (label, pts)) in curves.iter().enumerate() {
        let c = colours[k % colours.len()];
        if label.ends_with("string") {
            ch.draw_series(DashedLineSeries::new(pts.clone(), 6, 4, c.into()))?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        } else {
            ch.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
    }
    ch.draw_series(DashedLineSeries::new(
        vec![(0.5 * xmin, tol), (2.0 * xmax, tol)],
        3,
        3,
        BLACK.into(),
    ))?
    .label("tolerance")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Fig. 3.8: elastic energy vs apex position, probing (integrated force) and MEPs.
pub fn energy_apex(path: &Path, cap: &Cap, o: &CapReport) -> PlotResult {
    let Some(t) = &o.transition else {
        return Ok(());
    };
    // probing energy: trapezoidal integral of force dz over indenter travel
    let mut probe = vec![(cap.height, 0.0)];
    let mut w = 0.0;
    for s in o.samples.windows(2) {
        w += 0.5 * (s[0].force + s[1].force) * (s[1].travel - s[0].travel);
        probe.push((s[1].apex_z, w));
    }
    let mep = |p: &PathResult| -> dsm::Result<Vec<(f64, f64)>> {
        p.images
            .iter()
            .zip(&p.energies)
            .map(|(y, e)| Ok((cap.apex_z(y)?, *e)))
            .collect()
    };
    let elastic: Vec<(f64, f64)> = o
        .samples
        .iter()
        .take_while(|s| s.force > 0.0 || s.travel == 0.0)
        .map(|s| (s.apex_z, s.energy))
        .collect();
    let neb = t
        .neb
        .as_ref()
        .map(|m| mep(&m.path))
        .transpose()?
        .unwrap_or_default();
    let st = t
        .string
        .as_ref()
        .map(|m| mep(&m.path))
        .transpose()?
        .unwrap_or_default();
    let emax = probe
        .iter()
        .chain(&neb)
        .chain(&st)
        .map(|p| p.1)
        .fold(0.0, f64::max)
        * 1.1;
    let root = BitMapBackend::new(path, (800, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut ch = ChartBuilder::on(&root)
        .caption(
            format!(
                "Spherical cap α = {}, λ_d = {}: energy vs apex position",
                o.scene.alpha, o.scene.lambda_d
            ),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(-1.1 * cap.height..1.1 * cap.height, 0.0..emax)?;
    ch.configure_mesh()
        .x_desc("apex z")
        .y_desc("energy")
        .draw()?;
    ch.draw_series(LineSeries::new(probe.clone(), &BLUE))?
        .label("probing (∫F dz)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    ch.draw_series(elastic.iter().map(|&p| TriangleMarker::new(p, 4, BLUE)))?
        .label("probing (elastic energy)")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 4, BLUE));
    ch.draw_series(LineSeries::new(neb.clone(), &RED))?
        .label("MEP (NEB)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    ch.draw_series(neb.iter().map(|&p| Circle::new(p, 3, RED.filled())))?;
    ch.draw_series(st.iter().map(|&p| Cross::new(p, 4, BLACK)))?
        .label("MEP (string)")
        .legend(|(x, y)| Cross::new((x + 10, y), 4, BLACK));
    ch.configure_series_labels()
        .background_style(WHITE)
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Fig. 3.6: indenter force vs displacement, one panel per α.
pub fn force_displacement(path: &Path, results: &[CapReport]) -> PlotResult {
    let root = BitMapBackend::new(path, (1200, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    for (panel, alpha) in panels.iter().zip([0.2, 0.6]) {
        let sel: Vec<&CapReport> = results.iter().filter(|r| r.scene.alpha == alpha).collect();
        let fmax = sel.iter().map(|r| r.max_force).fold(0.0, f64::max) * 1.1;
        let dmax = sel
            .iter()
            .flat_map(|r| r.samples.iter().map(|s| s.travel))
            .fold(0.0, f64::max)
            .max(1e-12);
        let mut ch = ChartBuilder::on(panel)
            .caption(format!("α = {alpha}"), ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..dmax, 0.0..fmax.max(1e-12))?;
        ch.configure_mesh()
            .x_desc("indenter displacement")
            .y_desc("indenter force")
            .draw()?;
        for (k, r) in sel.iter().enumerate() {
            let c = Palette99::pick(k).to_rgba();
            ch.draw_series(LineSeries::new(
                r.samples.iter().map(|s| (s.travel, s.force)),
                c,
            ))?
            .label(format!("λ_d = {}", r.scene.lambda_d))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        }
        ch.configure_series_labels()
            .background_style(WHITE)
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// Fig. 3.7: regime diagram in (α, λ_d), with the experimental threshold λ_d ≈ 4.6.
pub fn regimes(path: &Path, results: &[CapReport]) -> PlotResult {
    let root = BitMapBackend::new(path, (640, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut ch = ChartBuilder::on(&root)
        .caption("Monostable (o) / bistable (x)", ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..0.8, 3.5..6.5)?;
    ch.configure_mesh().x_desc("α").y_desc("λ_d").draw()?;
    ch.draw_series(
        results
            .iter()
            .filter(|r| !r.release.bistable)
            .map(|r| Circle::new((r.scene.alpha, r.scene.lambda_d), 6, BLUE)),
    )?;
    ch.draw_series(
        results
            .iter()
            .filter(|r| r.release.bistable)
            .map(|r| Cross::new((r.scene.alpha, r.scene.lambda_d), 6, RED.stroke_width(2))),
    )?;
    ch.draw_series(DashedLineSeries::new(
        vec![(0.0, 4.6), (0.8, 4.6)],
        5,
        5,
        BLACK.into(),
    ))?;
    root.present()?;
    Ok(())
}

/// Fig. 3.9: top views of states coloured by radial displacement, with their
/// x–z profiles (nodes near y = 0), rendered from the same data as the `.vtu` files.
pub fn states(path: &Path, cap: &Cap, states: &[(&str, Vec<f64>)]) -> PlotResult {
    let (r_sphere, alpha) = (cap.scene.radius, cap.scene.alpha);
    let zc = -r_sphere * alpha.cos();
    let xs: Vec<Vec<f64>> = states
        .iter()
        .map(|(_, y)| cap.problem.expand(y))
        .collect::<dsm::Result<_>>()?;
    let radial = |x: &[f64], i: usize| {
        (x[3 * i].powi(2) + x[3 * i + 1].powi(2) + (x[3 * i + 2] - zc).powi(2)).sqrt() - r_sphere
    };
    let n = cap.mesh.nnode();
    let umin = xs
        .iter()
        .flat_map(|x| (0..n).map(move |i| radial(x, i)))
        .fold(0.0, f64::min);
    let umax = xs
        .iter()
        .flat_map(|x| (0..n).map(move |i| radial(x, i)))
        .fold(0.0, f64::max);
    let root = BitMapBackend::new(path, (1200, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(420);
    let a = r_sphere * alpha.sin() * 1.05;
    for ((panel, (name, _)), x) in top.split_evenly((1, 3)).iter().zip(states).zip(&xs) {
        let mut ch = ChartBuilder::on(panel)
            .caption(
                format!("{name}: radial displacement [{umin:.2}, {umax:.2}]"),
                ("sans-serif", 15),
            )
            .margin(8)
            .build_cartesian_2d(-a..a, -a..a)?;
        ch.draw_series(cap.mesh.triangles.iter().map(|t| {
            let u = t.iter().map(|&i| radial(x, i)).sum::<f64>() / 3.0;
            let c = ViridisRGB::get_color_normalized(u, umin, umax.max(umin + 1e-12));
            Polygon::new(
                t.iter()
                    .map(|&i| (x[3 * i], x[3 * i + 1]))
                    .collect::<Vec<_>>(),
                c.filled(),
            )
        }))?;
    }
    let h = cap.height * 1.2;
    let mut ch = ChartBuilder::on(&bottom)
        .caption(
            "profiles (nodes with |y| < element size)",
            ("sans-serif", 15),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(-a..a, -h..h)?;
    ch.configure_mesh().x_desc("x").y_desc("z").draw()?;
    let hy = r_sphere * alpha / 14.0;
    for (k, ((name, _), x)) in states.iter().zip(&xs).enumerate() {
        let c = Palette99::pick(k).to_rgba();
        let mut pts: Vec<(f64, f64)> = (0..n)
            .filter(|&i| x[3 * i + 1].abs() < 0.5 * hy)
            .map(|i| (x[3 * i], x[3 * i + 2]))
            .collect();
        pts.sort_by(|p, q| p.0.total_cmp(&q.0));
        ch.draw_series(LineSeries::new(pts, c))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
    }
    ch.configure_series_labels()
        .background_style(WHITE)
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
