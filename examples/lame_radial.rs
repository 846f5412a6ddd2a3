//! The 1-D radial reference (`dsm::scenes::lame::radial`) for the rows of
//! thesis Table 4.1: critical wrinkle number and load factor, CSV on stdout,
//! with the hinge model's effective bending Poisson ratio (−1/3) and with the
//! material's (0.3); and, as a second reading of "eigenvalue analysis",
//! scaling `γ_in` alone at fixed `γ_out` (`inner_only` columns: the critical
//! `γ_in` and its `m`).
//!
//!     cargo run --release --example lame_radial
use dsm::scenes::lame::{buckling::Scaling, radial::RadialProblem, LameScene};

fn main() -> dsm::Result<()> {
    println!("gamma_in,substrate,radial_m,radial_load_factor,radial_m_nu0.3,radial_load_factor_nu0.3,inner_only_m,inner_only_gamma_in_c");
    for (g, k) in [(2.84, 0.1), (2.56, 0.01), (2.5, 0.001), (2.5, 0.0001)] {
        let s = LameScene {
            gamma_in: g,
            substrate: k,
            ..LameScene::default()
        };
        let mut out = format!("{g},{k}");
        for nu in [s.bending_model.effective_poisson(s.poisson), s.poisson] {
            let r = RadialProblem::new(s.bending, nu, s.substrate, s.lame()).scan(2, 300, 8)?;
            match r {
                Some(r) => out.push_str(&format!(
                    ",{},{:.6}",
                    r.wrinkle_number, r.critical_load_factor
                )),
                None => out.push_str(",0,inf"),
            }
        }
        let p = RadialProblem::for_scaling(
            s.bending,
            s.bending_model.effective_poisson(s.poisson),
            s.substrate,
            s.lame(),
            Scaling::Inner,
        );
        match p.scan(2, 300, 8)? {
            Some(r) => out.push_str(&format!(
                ",{},{:.6}",
                r.wrinkle_number,
                r.critical_load_factor * g
            )),
            None => out.push_str(",0,inf"),
        }
        println!("{out}");
    }
    Ok(())
}
