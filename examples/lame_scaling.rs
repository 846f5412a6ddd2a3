//! Scaling of the critical wrinkle number with the 1-D radial reference
//! (`dsm::scenes::lame::radial`, validated against the 3-D buckling analysis
//! in `tests/lame.rs` and `docs/README-lame.md`), CSV on stdout:
//!
//! - `substrate`: Table 4.1's sheet (R_in = 50, B = 0.4, Y = 1000, τ = 2.5)
//!   with K = 1e-4 … 1 and R_in = 25 … 100 at K = 0.1: m_c against the
//!   substrate-dominated law m ~ R_in (K/B)^{1/4} (thesis Fig. 4.8);
//! - `tension`: K = 1e-6, B = 0.01 … 10 at fixed τ: the threshold bendability
//!   ε_c⁻¹ = λ_c γ_in R_in²/B and m_c.
//!
//!     cargo run --release --example lame_scaling > docs/lame_scaling.csv
use dsm::scenes::lame::{radial::RadialProblem, LameScene};

fn row(tag: &str, s: &LameScene) -> dsm::Result<()> {
    let nu = s.bending_model.effective_poisson(s.poisson);
    let mut p = RadialProblem::new(s.bending, nu, s.substrate, s.lame());
    p.first = 0.2f64.min(p.first);
    if let Some(r) = p.scan(2, 400, 6)? {
        let lc = r.critical_load_factor;
        println!(
            "{tag},{},{},{},{},{},{},{:.6},{:.4e},{:.4}",
            s.r_in,
            s.bending,
            s.substrate,
            s.gamma_in,
            r.wrinkle_number,
            s.tau(),
            lc,
            lc * s.bendability(),
            s.r_in * (s.substrate / s.bending).powf(0.25)
        );
    }
    Ok(())
}

fn main() -> dsm::Result<()> {
    println!("series,r_in,bending,substrate,gamma_in,m_c,tau,critical_load_factor,bendability_at_threshold,r_in_k_over_b_quarter");
    let base = LameScene {
        gamma_in: 2.5,
        ..LameScene::default()
    };
    for k in [1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0] {
        row(
            "substrate",
            &LameScene {
                substrate: k,
                ..base.clone()
            },
        )?;
    }
    for r_in in [25.0, 50.0, 100.0] {
        row(
            "substrate_r",
            &LameScene {
                r_in,
                r_out: 10.0 * r_in,
                substrate: 0.1,
                ..base.clone()
            },
        )?;
    }
    for b in [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0] {
        row(
            "tension",
            &LameScene {
                bending: b,
                substrate: 1e-6,
                ..base.clone()
            },
        )?;
    }
    Ok(())
}
