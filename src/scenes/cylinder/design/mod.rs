//! Landscape design by thickness (thesis §3.4.5–3.4.6, Figs. 3.14–3.15): a
//! per-triangle thickness field mapped onto the spring network, per-triangle
//! elastic energy densities, the two designs of the thesis and the barrier
//! between two minima of a (re-)modelled cylinder.
//!
//! **Thickness → network** ([`element_parameters`]): triangle `e` has
//! thickness `t_e`; a bond gets `t_bond` = mean of the thicknesses of the
//! (one or two) triangles containing it and `S = Y t_bond`; a dihedral gets
//! `t_hinge` = mean of its two triangles and `B = Y t_hinge³ / (12 (1 − ν²))`;
//! the kernels then use `ks = S √3/4`, `kb = 2B/√3` as for the uniform shell
//! ([`super::Cylinder::set_model`]). Mass ([`mass`]) is `Σ_e A_e t_e` (unit
//! density, rest areas `A_e`). Energies stay in units of the *uniform*
//! shell's `kb` ([`super::Cylinder::energy_r`]), so barriers of different
//! designs compare directly.
//!
//! **Energy density** ([`energy_density`]): each bond's energy at a state is
//! split equally among its triangles, each hinge's half to each of its two
//! triangles ([`crate::io::vtk::energy_density_by_term`]), divided by the
//! rest area: `Σ_e A_e w_e` is the elastic energy.
//!
//! **Buckling resistance** ([`buckling_field`], Fig. 3.14): with `Δw_e` the
//! density change from the unbuckled state to the single-dimple transition
//! state, averaged over θ in every row of triangles (binned by centroid
//! height, [`row_average`]), `t_e = t0 (1 + c Δw̄(z_e))` with `c > 0` fixed
//! by the mass `(1 + m) M0`. "Thickness proportional to the local energy
//! density change" is read as the *added* thickness being proportional to
//! it: a pure proportionality `t ∝ Δw̄` would make near-zero (and negative)
//! thickness where the change vanishes.
//!
//! **Stabilising a state** ([`stabilising_field`], Fig. 3.15): thickness
//! decreasing linearly in the state's energy density, mass unchanged:
//! `t_e = c (1 + β (1 − ŵ_e))`, `ŵ_e = (w_e − w_min)/(w_max − w_min)`, so
//! `t_max / t_min − 1 = β` (eq. 3.5) exactly and `c` fixed by `M = M0`. This
//! is our reading of "inversely proportional" (a literal `t ∝ 1/w` has no
//! bound on `t_max/t_min` where `w → 0` and no free amplitude β).
//!
//! **Barriers** ([`barrier`]): the survey's machinery without its database:
//! a band relaxed by the string method through [`crate::path::pipeline::run`]
//! (options of the survey's paths), its top image refined to a first-order
//! saddle ([`super::survey`]'s refinement), and a descent along ± the
//! unstable mode to see which minima the saddle joins.
//!
//! **Files**, one job each: `thickness` (triangle areas, mass, thickness →
//! network parameters), `density` (energy densities and their θ average),
//! `fields` (the thickness fields of the designs), `barrier` (the barrier
//! over a band and the barrier table's row), `buckling` (the
//! buckling-resistance study), `stabilise` (ring states and the stabilising
//! study), all re-exported here; [`report`] the CSV text of the studies
//! (`barriers.csv`, `thickness_rows.csv`, `rings.csv`).

mod barrier;
mod buckling;
mod density;
mod fields;
pub mod report;
mod stabilise;
mod thickness;

pub use barrier::{barrier, Barrier, BarrierOptions, DesignRow};
pub use buckling::{
    buckling_design, single_dimple_paths, BucklingDesignOptions, BucklingDesignReport, DimplePath,
};
pub use density::{energy_density, row_average, triangle_rows};
pub use fields::{biasing_amplitude, buckling_field, stabilising_field, uniform_field};
pub use stabilise::{
    ring_seed, ring_state, stabilising_design, RingState, StabiliseOptions, StabiliseReport,
};
pub use thickness::{apply_thickness, element_parameters, mass, triangle_areas};

use super::states::{self, State};
use super::Cylinder;
use crate::error::{DsmError, Result};

/// An invalid-argument error naming the option.
fn bad(key: &str, rule: &str, value: impl std::fmt::Display) -> DsmError {
    DsmError::invalid(format!("`{key}` must be {rule} (got {value})"))
}

/// Relaxes `y0` on the current model and requires a minimum (no negative eigenvalue).
fn minimum(cyl: &Cylinder, y0: &[f64], what: &str) -> Result<State> {
    let st = states::relax(cyl, y0)?;
    if st.negative != 0 || !st.converged {
        return Err(DsmError::invalid(format!(
            "{what}: relaxation ended on a state with {} negative eigenvalues (converged {})",
            st.negative, st.converged
        )));
    }
    Ok(st)
}
