use dsm::scenes::cylinder::CylinderScene;
fn load(p: &str) -> Vec<f64> {
    std::fs::read_to_string(p).unwrap().lines().map(|l| l.parse().unwrap()).collect()
}
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let scene = CylinderScene { aspect: 0.8, resolution: 4.0, lambda: 0.998, ..Default::default() };
    let cyl = scene.build().unwrap();
    let x = load(&a[1]);
    let d = load(&a[2]);
    let opt = dsm::scenes::cylinder::saddles::follow_options(&cyl, 100);
    let t = std::time::Instant::now();
    let f = dsm::path::follow::follow(cyl.problem(), &x, &d, &opt).unwrap();
    eprintln!("converged {} it {} gmax {:.2e} neg {} E_r {:.6} ({:.1} s)", f.converged, f.iterations, f.grad_max, f.saddle.negative, cyl.energy_r(f.energy), t.elapsed().as_secs_f64());
}
