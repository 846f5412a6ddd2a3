//! Newton's line search against its trust region on a cylinder probe step
//! from a stored minimum (the case that made the cylinder switch; see
//! `dsm::solve::newton`'s module doc).
//!
//! `cargo run --release --example newton_globalisation -- DB ID` loads
//! minimum ID of the cylinder database DB (scene from DB/scene.toml), puts
//! the survey's probe indenter at the next probe site of that minimum
//! (`survey::next_probe_site`) pushed 0.25 t in, and minimises with both
//! globalisations, as `Cylinder::minimise` (300 iterations, first shift
//! 1e-8, steps at most t). Prints iterations, evaluations, stop reason,
//! energy, max|g| and seconds of each.

use std::time::Instant;

use dsm::landscape::{Database, StateKind};
use dsm::scenes::cylinder::{connect::scene_of, states, survey::next_probe_site};
use dsm::solve::{newton, MinResult, StopCriteria, StopReason};

fn main() -> dsm::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(dir), Some(id)) = (args.get(1), args.get(2).and_then(|a| a.parse().ok())) else {
        eprintln!("usage: newton_globalisation DB ID");
        std::process::exit(2);
    };
    let db = Database::open_read_only(dir)?;
    let mut cyl = scene_of(&db, 1)?.build()?;
    let x = db.load_coordinates(StateKind::Minimum, id)?;
    let start = MinResult {
        x: x.clone(),
        energy: 0.0,
        gradient: Vec::new(),
        iterations: 0,
        evaluations: 0,
        reason: StopReason::GradientMaxNorm,
    };
    let st = states::describe(&cyl, &start)?;
    let Some((theta, z)) = next_probe_site(&cyl, &st) else {
        eprintln!(
            "minimum {id} ({}) has no dimple to probe beside",
            st.label.text
        );
        std::process::exit(2);
    };
    // the indenter as `states::probe` places it, 0.25 t in
    let t = cyl.thickness;
    let r_ind = states::probe_radius(&cyl);
    let zc = cyl.lambda() * z;
    let (c, s) = (theta.cos(), theta.sin());
    let full = cyl.expand(&x)?;
    let dist = |n: usize| {
        let p = &full[3 * n..3 * n + 3];
        (p[0] - cyl.scene.radius * c).powi(2)
            + (p[1] - cyl.scene.radius * s).powi(2)
            + (p[2] - zc).powi(2)
    };
    let near = (0..cyl.nnode())
        .min_by(|&a, &b| dist(a).total_cmp(&dist(b)))
        .expect("nodes");
    let r_surface = full[3 * near].hypot(full[3 * near + 1]);
    let r = r_surface + r_ind - 0.25 * t;
    let k = 100.0 * cyl.scene.young;
    cyl.problem_mut()
        .set_indenter(Some(dsm::problem::Indenter::new(
            [r * c, r * s, zc],
            r_ind,
            k,
        )?));
    println!(
        "minimum {id} ({}), {} DOFs, probe at θ = {theta:.4}, z = {z:.2}",
        st.label.text,
        cyl.problem().free_dofs().len()
    );
    for globalisation in [
        newton::Globalisation::TrustRegion,
        newton::Globalisation::LineSearch,
    ] {
        let opt = newton::NewtonOptions {
            first_shift: 1e-8,
            max_step: t,
            globalisation,
            stop: StopCriteria {
                grad_max: cyl.gtol(),
                max_iterations: 300,
                ..Default::default()
            },
            ..Default::default()
        };
        let clock = Instant::now();
        let r = newton::minimize(cyl.problem(), &x, &opt)?;
        println!(
            "{globalisation:?}: {} iterations, {} evaluations, {:?}, E = {:.12e}, max|g| = {:.2e} (tolerance {:.2e}), {:.1} s",
            r.iterations,
            r.evaluations,
            r.reason,
            r.energy,
            r.grad_max(),
            cyl.gtol(),
            clock.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
