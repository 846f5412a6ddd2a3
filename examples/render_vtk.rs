//! Writes a `.vtu` of a dimpled spherical cap (bending energy density per
//! triangle), reads the file back and renders it to PNG with a small software
//! rasteriser (orthographic projection, painter's algorithm, Lambert shading,
//! colour = the chosen cell scalar on the viridis map).
//!
//! Run: `cargo run --release --example render_vtk -- [out.png] [field] [in.vtu]`
//! (default `docs/interop_render.png`, field `bending`); the `.vtu` is written
//! next to the PNG's directory as `target/render_vtk/cap.vtu`. With `in.vtu`
//! that file is rendered instead (e.g. the snap-through states of
//! `examples/snap_through.rs`); `field` may then be a cell array or a point
//! array (averaged over each triangle's nodes).

use dsm::io::vtk::{energy_density_by_term, read_vtu, VtuWriter};
use dsm::mesh::spherical_cap;
use dsm::topology::{build_legacy, BuildOptions, ShellMaterial};
use nalgebra::{Rotation3, Vector3};
use plotters::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let png = args
        .get(1)
        .cloned()
        .unwrap_or_else(|| "docs/interop_render.png".into());
    let field = args.get(2).cloned().unwrap_or_else(|| "bending".into());
    let input = args.get(3).map(std::path::PathBuf::from);

    // 1. A shell, its legacy model, and a deformed shape (a Gaussian dimple at the apex).
    let mesh = spherical_cap(14, 10.0, 0.5);
    let mat = ShellMaterial::new(1.0, 1.0 / 3.0, 0.05)?;
    let (s, b) = mat.legacy_parameters();
    let legacy = build_legacy(
        &mesh.points,
        &mesh.triangles,
        s,
        b,
        &BuildOptions::default(),
    )?;
    let model = legacy.to_model()?;
    let rest = legacy.coordinates.clone();
    let mut x = rest.clone();
    for p in x.chunks_mut(3) {
        let r2 = p[0] * p[0] + p[1] * p[1];
        p[2] -= 0.8 * (-r2 / 2.0).exp();
    }
    let u: Vec<f64> = x.iter().zip(&rest).map(|(a, b)| a - b).collect();
    let dens = energy_density_by_term(&model, &legacy.triangles, &rest, &x)?;
    let pts: Vec<[f64; 3]> = x.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
    let dir = std::path::Path::new("target/render_vtk");
    std::fs::create_dir_all(dir)?;
    let vtu = dir.join("cap.vtu");
    VtuWriter::new(&pts, &legacy.triangles)
        .point_vector("displacement", &u)
        .cell_scalar("membrane", &dens[0].1)
        .cell_scalar("bending", &dens[1].1)
        .write(&vtu)?;

    // 2. Read the file back (or the given one) and render it.
    let vtu = input.unwrap_or(vtu);
    let data = read_vtu(&std::fs::read_to_string(&vtu)?)?;
    let values: Vec<f64> = match (data.cell(&field), data.point(&field)) {
        (Some(c), _) => c.values.clone(),
        (None, Some(p)) => data
            .triangles
            .iter()
            .map(|t| t.iter().map(|&v| p.values[v]).sum::<f64>() / 3.0)
            .collect(),
        _ => return Err(format!("no cell or point array '{field}' in {}", vtu.display()).into()),
    };
    let values = &values;
    let (vmin, vmax) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let view = Rotation3::from_euler_angles(-1.0, 0.0, 0.4); // tilt to see the dimple
    let q: Vec<Vector3<f64>> = data
        .points
        .iter()
        .map(|p| view * Vector3::from(*p))
        .collect();
    let (lo, hi) = q.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p.x), lo[1].min(p.y)],
                [hi[0].max(p.x), hi[1].max(p.y)],
            )
        },
    );
    let (w, h, pad, bar) = (800u32, 640u32, 40.0, 60.0);
    let scale = ((w as f64 - 2.0 * pad - bar) / (hi[0] - lo[0]))
        .min((h as f64 - 2.0 * pad - 30.0) / (hi[1] - lo[1]));
    let to_px = |p: &Vector3<f64>| {
        (
            (pad + (p.x - lo[0]) * scale) as i32,
            (h as f64 - pad - (p.y - lo[1]) * scale) as i32,
        )
    };
    let root = BitMapBackend::new(&png, (w, h)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut order: Vec<usize> = (0..data.triangles.len()).collect();
    let depth = |t: usize| data.triangles[t].iter().map(|&v| q[v].z).sum::<f64>();
    order.sort_by(|&a, &b| depth(a).total_cmp(&depth(b))); // far (low z) first
    let light = Vector3::new(0.3, 0.5, 1.0).normalize();
    for t in order {
        let [a, b, c] = data.triangles[t];
        let n = (q[b] - q[a]).cross(&(q[c] - q[a])).normalize();
        let shade = 0.35 + 0.65 * n.dot(&light).abs();
        let base = ViridisRGB::get_color_normalized(values[t], vmin, vmax.max(vmin + 1e-300));
        let col = RGBColor(
            (base.0 as f64 * shade) as u8,
            (base.1 as f64 * shade) as u8,
            (base.2 as f64 * shade) as u8,
        );
        root.draw(&Polygon::new(
            vec![to_px(&q[a]), to_px(&q[b]), to_px(&q[c])],
            col.filled(),
        ))?;
    }
    // colour bar and labels
    let (bx, by0, by1) = (w as i32 - 50, 60, h as i32 - 60);
    for yy in by0..by1 {
        let f = (by1 - yy) as f64 / (by1 - by0) as f64;
        root.draw(&Rectangle::new(
            [(bx, yy), (bx + 18, yy + 1)],
            ViridisRGB::get_color(f).filled(),
        ))?;
    }
    let font = ("sans-serif", 16).into_font();
    root.draw(&Text::new(
        format!("{vmax:.2e}"),
        (bx - 40, by0 - 22),
        font.clone(),
    ))?;
    root.draw(&Text::new(
        format!("{vmin:.2e}"),
        (bx - 40, by1 + 6),
        font.clone(),
    ))?;
    root.draw(&Text::new(
        format!(
            "{}: '{field}', {} triangles",
            vtu.display(),
            data.triangles.len()
        ),
        (10, 10),
        font,
    ))?;
    root.present()?;
    println!(
        "wrote {} and {} ({field} in [{vmin:.3e}, {vmax:.3e}])",
        vtu.display(),
        png
    );
    Ok(())
}
