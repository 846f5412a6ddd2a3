//! A spherical indenter like LAMMPS `fix indent ... sphere`: every node at
//! distance `r < r0` from the centre `c` is pushed outward with a force of
//! magnitude `K (r − r0)²`, i.e. the node energy is `E = K (r0 − r)³ / 3`
//! (thesis eq. 3.41). Units: `K` is energy per length³, `r0` and `c` lengths.
//!
//! Derivatives (closed form, `d = x − c`, `r = |d|`, `n = d / r`, `δ = r0 − r > 0`):
//! `∇E = −K δ² n`, `∇²E = 2 K δ n nᵀ − (K δ² / r)(I − n nᵀ)`. At `r = 0` the
//! direction is undefined: the node gets `E = K r0³ / 3` and no force.

// `!(a > b)` deliberately rejects NaN; index loops mirror the formulas.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use nalgebra::{Matrix3, Vector3};
use num_dual::DualNum;

use crate::error::{check_finite, DsmError, Result};

/// A spherical indenter acting on every node of a problem (or on a subset).
#[derive(Clone, Debug, PartialEq)]
pub struct Indenter {
    /// Centre of the sphere (length units).
    pub centre: [f64; 3],
    /// Sphere radius `r0` (> 0).
    pub radius: f64,
    /// Force constant `K` (> 0), energy per length³.
    pub k: f64,
}

impl Indenter {
    /// An indenter of radius `radius` and constant `k` centred at `centre`.
    pub fn new(centre: [f64; 3], radius: f64, k: f64) -> Result<Self> {
        check_finite("indenter centre", &centre)?;
        if !(radius > 0.0 && radius.is_finite() && k > 0.0 && k.is_finite()) {
            return Err(DsmError::invalid(format!(
                "indenter needs radius > 0 and K > 0 (got r0 = {radius}, K = {k})"
            )));
        }
        Ok(Self { centre, radius, k })
    }

    /// Moves the centre to `centre`.
    pub fn move_to(&mut self, centre: [f64; 3]) {
        self.centre = centre;
    }

    /// Energy of one node at `x`.
    pub fn node_energy(&self, x: &Vector3<f64>) -> f64 {
        let r = (x - Vector3::from(self.centre)).norm();
        let delta = self.radius - r;
        if delta > 0.0 {
            self.k * delta * delta * delta / 3.0
        } else {
            0.0
        }
    }

    /// Energy, gradient and Hessian (closed form) of one node at `x`.
    pub fn node_energy_gradient_hessian(
        &self,
        x: &Vector3<f64>,
    ) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let d = x - Vector3::from(self.centre);
        let r = d.norm();
        let delta = self.radius - r;
        if delta <= 0.0 {
            return (0.0, Vector3::zeros(), Matrix3::zeros());
        }
        let e = self.k * delta * delta * delta / 3.0;
        if r == 0.0 {
            return (e, Vector3::zeros(), Matrix3::zeros());
        }
        let n = d / r;
        let nn = n * n.transpose();
        let g = -self.k * delta * delta * n;
        let h =
            2.0 * self.k * delta * nn - (self.k * delta * delta / r) * (Matrix3::identity() - nn);
        (e, g, h)
    }

    /// The node energy generic over dual numbers (for hyper-dual tests).
    pub fn node_energy_generic<T: DualNum<Primitive = f64>>(&self, x: &[T; 3]) -> T {
        let d: [T; 3] = std::array::from_fn(|i| x[i].clone() - self.centre[i]);
        let rsq =
            d[0].clone() * d[0].clone() + d[1].clone() * d[1].clone() + d[2].clone() * d[2].clone();
        let delta = -rsq.sqrt() + self.radius;
        if delta.re() > 0.0 {
            delta.clone() * delta.clone() * delta * (self.k / 3.0)
        } else {
            T::zero()
        }
    }

    /// Total force the indenter exerts on the nodes of `x` (node-major, length `3 nnode`):
    /// `Σ −∇E` over nodes. The force on the indenter is its negative.
    pub fn total_force(&self, x: &[f64]) -> [f64; 3] {
        let mut f = [0.0; 3];
        for p in x.chunks_exact(3) {
            let (_, g, _) = self.node_energy_gradient_hessian(&Vector3::new(p[0], p[1], p[2]));
            for d in 0..3 {
                f[d] -= g[d];
            }
        }
        f
    }
}
