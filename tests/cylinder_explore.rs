use dsm::landscape::Database;
use dsm::progress::Progress;
use dsm::scenes::cylinder::{survey, CylinderScene};
struct P(std::time::Instant);
impl Progress for P { fn update(&self, d: u64, m: &str) { eprintln!("[{:.1}]   {d}: {m}", self.0.elapsed().as_secs_f64()); } fn note(&self, m: &str) { eprintln!("[{:.1}] {m}", self.0.elapsed().as_secs_f64()); } }
fn env(k: &str, d: f64) -> f64 { std::env::var(k).map(|s| s.parse().unwrap()).unwrap_or(d) }
#[test]
#[ignore]
fn explore_survey() {
    let sc = CylinderScene { aspect: env("A0", 0.4), resolution: env("RES", 3.0), lambda: env("LAM", 0.9986), ..Default::default() };
    println!("mesh {:?}", sc.mesh_size());
    let mut cyl = sc.build().unwrap();
    let dir = std::env::var("DIR").unwrap_or("/work/scratch-cyl12/s1".into());
    let mut db = Database::open_or_create(&dir).unwrap();
    let opt = survey::SurveyOptions { probe_z: vec![0.5], chain: env("CHAIN", 1.0) as usize, modes: env("MODES", 0.0) as usize, random: env("RANDOM", 0.0) as usize, images: env("IMAGES", 10.0) as usize, neb_check: env("NEB", 0.0) > 0.5, ..Default::default() };
    let r = survey::survey(&mut cyl, &mut db, &opt, &P(std::time::Instant::now())).unwrap();
    for m in db.minima() { println!("min {} E_r {:.5} {} neg {}", m.id, m.energy_r, m.label, m.negative_eigenvalues); }
    for t in db.transition_states() { println!("ts {} {}-{} E_r {:.5} neg {} s {:.2}", t.id, t.min_a, t.min_b, t.energy_r, t.negative_eigenvalues, t.path_length); }
    for p in &r.paths { println!("path {}->{} {} string {:.5} neb {:?} {:.1}s", p.a, p.b, p.outcome, p.string_barrier, p.neb_barrier, p.seconds); }
    println!("seeds {:.1}s paths {:.1}s total {:.1}s", r.seconds_seeds, r.seconds_paths, r.seconds_total);
}
