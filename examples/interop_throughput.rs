//! Throughput of the interop pipeline on equilateral sheets of growing size:
//! write an ABAQUS .inp, parse it, build the legacy topology, write the LAMMPS
//! data file and the .vtu. Prints one table (times in ms, measured in one run).
//!
//! Run: `cargo run --release --example interop_throughput`

use std::fmt::Write as _;
use std::time::Instant;

use dsm::io::abaqus::{parse_inp, InpOptions};
use dsm::io::{lammps, vtk};
use dsm::mesh::rectangle_equilateral;
use dsm::topology::{build_legacy, BuildOptions};

fn inp_text(mesh: &dsm::mesh::TriMesh) -> String {
    let mut s = String::from("*Heading\n*Node\n");
    for (i, p) in mesh.points.iter().enumerate() {
        let _ = writeln!(s, "{}, {}, {}, {}", i + 1, p[0], p[1], p[2]);
    }
    s.push_str("*Element, type=S3\n");
    for (k, t) in mesh.triangles.iter().enumerate() {
        let _ = writeln!(s, "{}, {}, {}, {}", k + 1, t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("| triangles | .inp MB | parse .inp | build topology | LAMMPS data | .vtu | bonds | dihedrals |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
    for n in [50usize, 160, 500] {
        let mesh = rectangle_equilateral(n, n, 1.0).map_points(|[x, y, _]| [x, y, 1e-3 * x * y]);
        let text = inp_text(&mesh);
        let t = Instant::now();
        let m = parse_inp(&text, InpOptions::default())?;
        let t_parse = ms(t);
        let t = Instant::now();
        let opts = BuildOptions {
            degenerate_tolerance: 1e-12,
            ..Default::default()
        };
        let legacy = build_legacy(&m.points, &m.triangles, 1.0, 0.01, &opts)?;
        let t_build = ms(t);
        let t = Instant::now();
        let data = lammps::to_data_string(&legacy);
        let t_data = ms(t);
        let t = Instant::now();
        let vtu = vtk::VtuWriter::new(&m.points, &m.triangles).to_xml()?;
        let t_vtu = ms(t);
        assert!(!data.is_empty() && !vtu.is_empty());
        println!(
            "| {} | {:.1} | {t_parse:.1} | {t_build:.1} | {t_data:.1} | {t_vtu:.1} | {} | {} |",
            m.triangles.len(),
            text.len() as f64 / 1e6,
            legacy.arrays.blist_rows,
            legacy.arrays.dlist_rows
        );
    }
    Ok(())
}
