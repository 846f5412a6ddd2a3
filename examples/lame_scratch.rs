use dsm::scenes::lame::{buckling, radial::RadialProblem, Lame, LameScene};
use std::time::Instant;
fn main() -> dsm::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let mut sc = LameScene::default();
    if args.len() > 1 { sc.mesh.h_inner = args[1].parse().unwrap(); }
    if args.len() > 2 { sc.gamma_in = args[2].parse().unwrap(); }
    if args.len() > 3 { sc.substrate = args[3].parse().unwrap(); }
    let t = Instant::now();
    let lame = Lame::build(&sc)?;
    println!("nodes {} est {:.0} build {:.2}s", lame.nnode(), sc.estimated_nodes(), t.elapsed().as_secs_f64());
    let q = dsm::mesh::quality(&lame.mesh);
    println!("quality min {:.1} max {:.1} v6 {:.2}", q.min_angle, q.max_angle, q.valence6_fraction());
    let flat = lame.flat_state(&dsm::progress::Silent)?;
    println!("flat {} its {:.2}s gmax {:.2e}", flat.iterations, flat.seconds, flat.grad_max);
    let c = lame.lame_check(&flat);
    println!("{c:?}");
    let t = Instant::now();
    let rp = RadialProblem::new(sc.bending, sc.bending_model.effective_poisson(sc.poisson), sc.substrate, sc.lame());
    let s = rp.scan(2, 200, 8)?;
    println!("radial (nu_eff) {:?} {:.2}s", s.as_ref().map(|s| (s.wrinkle_number, s.critical_load_factor)), t.elapsed().as_secs_f64());
    let rp2 = RadialProblem::new(sc.bending, sc.poisson, sc.substrate, sc.lame());
    let s2 = rp2.scan(2, 200, 8)?;
    println!("radial (nu) {:?}", s2.as_ref().map(|s| (s.wrinkle_number, s.critical_load_factor)));
    let t = Instant::now();
    let b = buckling::analyse(&lame, &flat, &buckling::BucklingOptions::default(), &dsm::progress::Silent)?;
    println!("buckling {:.2}s lc {:?} m {:?} check {:?} secs {:?} fact {}", t.elapsed().as_secs_f64(), b.critical_load_factor, b.critical_mode.as_ref().map(|m| (m.wrinkle_number, m.radius)), b.check_at_critical, b.seconds, b.factorizations);
    println!("history {:?}", b.history);
    for m in &b.modes_at_load { println!("  at load: {:.4e} m {} r {:.1}", m.eigenvalue, m.wrinkle_number, m.radius); }
    if let Some(cm) = &b.critical_mode { println!("  by ring {:?}", &cm.by_ring[..cm.by_ring.len().min(8)]); }
    Ok(())
}
