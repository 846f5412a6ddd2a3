use dsm::scenes::lame::{buckling, pattern, relax, Lame, LameScene};
use std::time::Instant;
struct P;
impl dsm::progress::Progress for P {
    fn update(&self, d: u64, m: &str) { if d % 5 == 0 { eprintln!("{d}: {m}"); } }
    fn note(&self, m: &str) { eprintln!("note: {m}"); }
}
fn main() -> dsm::Result<()> {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let mut sc = LameScene::default();
    sc.r_in = a[0]; sc.r_out = a[1]; sc.bending = a[2]; sc.gamma_in = a[3]; sc.substrate = a[4]; sc.mesh.h_inner = a[5];
    let lame = Lame::build(&sc)?;
    println!("nodes {} tau {} eps^-1 {:.0} Bo {:.3}", lame.nnode(), sc.tau(), sc.bendability(), sc.bond_number());
    let flat = lame.flat_state(&dsm::progress::Silent)?;
    let b = buckling::analyse(&lame, &flat, &buckling::BucklingOptions { check_at_critical: false, ..Default::default() }, &dsm::progress::Silent)?;
    println!("lc {:?} m {:?}", b.critical_load_factor, b.critical_mode.as_ref().map(|m| m.wrinkle_number));
    let mut opt = relax::RelaxOptions::default();
    if a.len() > 6 { opt.max_step = a[6]; }
    if a.len() > 7 && a[7] > 0.5 { opt.method = relax::RelaxMethod::Fire; opt.max_iterations = 20000; }
    let start = relax::perturbed(&flat.x, &opt);
    let t = Instant::now();
    let r = relax::relax(&lame, &start, &opt, &P, &mut |_, _| Ok(()))?;
    println!("relax {:.1}s its {} fact {} conv {} gmax {:.2e} neg {:?} low {:?} pushes {} E {:.6} flatE {:.6} secs {:?}", t.elapsed().as_secs_f64(), r.iterations, r.factorizations, r.converged, r.grad_max, r.negative_eigenvalues, r.lowest_eigenvalues, r.pushes, r.total_energy, flat.total_energy, r.seconds);
    let pat = pattern::analyse(&lame, &r.x, &pattern::PatternOptions::default());
    println!("Lamp {:.2} Lstress {:?} Ltft {:.2} maxrms {:.3e} at {:.2}", pat.extent_amplitude, pat.extent_stress, pat.extent_theory, pat.max_rms, pat.max_rms_radius);
    for rs in &pat.rings { println!("  r {:.2} m {} amp {:.3e} rms {:.3e} 2p {:?}", rs.radius, rs.wrinkle_number, rs.amplitude, rs.rms, rs.two_peaks.map(|t| (t.k1, t.k2, t.ratio))); }
    Ok(())
}
