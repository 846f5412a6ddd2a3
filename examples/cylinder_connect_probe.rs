//! Diagnostic: one connection attempt on a cylinder database, printed step by
//! step (band profile, every saddle search's result). Not part of the docs.
//!
//! cargo run --release --example cylinder_connect_probe -- DIR A B

use dsm::landscape::connect::Connector;
use dsm::landscape::Database;
use dsm::progress::Silent;
use dsm::scenes::cylinder::connect::scene_of;
use dsm::scenes::cylinder::system::CylinderSystem;

fn main() -> dsm::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let dir = &args[1];
    let a: usize = args[2].parse().unwrap();
    let b: usize = args[3].parse().unwrap();
    let mut db = Database::open_or_create(dir)?;
    let cyl = scene_of(&db, 1)?.build()?;
    let hvp = args.get(4).is_some_and(|m| m == "hvp");
    let settings = dsm::scenes::cylinder::connect::ConnectSettings {
        method: if hvp {
            dsm::scenes::cylinder::connect::ConnectMethod::Hvp
        } else {
            dsm::scenes::cylinder::connect::ConnectMethod::Newton
        },
        ..Default::default()
    };
    let (sysopt, mut opt) = dsm::scenes::cylinder::connect::engine_options(&cyl, &settings);
    opt.max_attempts = 1;
    let sys = CylinderSystem::new(&cyl, sysopt)?;
    let mut c = Connector::new(&sys, &mut db, opt, &Silent)?;
    let mut show = |rep: &dsm::landscape::connect::AttemptReport, k: usize| {
        let e: Vec<String> = rep
            .band_energies
            .iter()
            .map(|v| format!("{:.5}", cyl.energy_r(*v)))
            .collect();
        println!(
            "attempt {k} pair {:?}: band converged {} ({} gradients): {}",
            rep.pair,
            rep.band_converged,
            rep.band_gradient_calls,
            e.join(" ")
        );
        for s in &rep.saddles {
            match &s.point {
                Some(p) => println!(
                    "  image {}: {:?}: E_r {:.6} gmax {:.2e} index {} lowest {:?} converged {} it {} grads {} hvps {}",
                    s.image, s.result, cyl.energy_r(p.energy), p.grad_max, p.index, p.lowest, p.converged, p.iterations, p.gradient_calls, p.hvps
                ),
                None => println!("  image {}: {:?}", s.image, s.result),
            }
        }
        println!("  outcome {} ({:.1} s)", rep.outcome, rep.seconds);
        Ok(())
    };
    c.on_attempt(&mut show);
    let r = c.connect(a, b)?;
    println!("stop {:?}", r.stop);
    Ok(())
}
