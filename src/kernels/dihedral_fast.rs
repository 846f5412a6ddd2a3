//! Energy and gradient of the legacy hinge on plain arrays, for the assembly's
//! hot loop: the same formulas and guard as [`super::dihedral::energy_gradient`]
//! (LAMMPS `dihedral_charmm`, thesis `compev`), but with `cos(phi0)`,
//! `sin(phi0)` precomputed per type and no `nalgebra` temporaries.
//!
//! Node order `(1, 2, 3, 4)` as in [`super::dihedral`]; the gradient is
//! returned per node, `grad[k][d] = dE/dx_{k,d}`.

use super::dihedral::guarded_inverse;

/// Energy `kb (1 + cos(phi - phi0))` and its gradient, given `sin0 = sin(phi0)`
/// and `cos0 = cos(phi0)`. `x[k]` is node `k`'s position.
#[inline(always)]
pub fn energy_gradient(x: &[[f64; 3]; 4], kb: f64, sin0: f64, cos0: f64) -> (f64, [[f64; 3]; 4]) {
    let sub = |p: &[f64; 3], q: &[f64; 3]| [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    let cross = |u: &[f64; 3], v: &[f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let dot = |u: &[f64; 3], v: &[f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let vb1 = sub(&x[0], &x[1]);
    let vb2m = sub(&x[1], &x[2]);
    let vb3 = sub(&x[3], &x[2]);
    let a = cross(&vb1, &vb2m);
    let b = cross(&vb3, &vb2m);
    let rasq = dot(&a, &a);
    let rbsq = dot(&b, &b);
    let rgsq = dot(&vb2m, &vb2m);
    let rg = rgsq.sqrt();
    let rginv = guarded_inverse(rg);
    let ra2inv = guarded_inverse(rasq);
    let rb2inv = guarded_inverse(rbsq);
    let rabinv = (ra2inv * rb2inv).sqrt();
    let c = (dot(&a, &b) * rabinv).clamp(-1.0, 1.0);
    let s = rg * rabinv * dot(&a, &vb3);
    let e = kb * (1.0 + c * cos0 + s * sin0);
    // df = -dE/dphi = kb sin(phi - phi0)
    let df = kb * (s * cos0 - c * sin0);
    let fga = dot(&vb1, &vb2m) * ra2inv * rginv;
    let hgb = dot(&vb3, &vb2m) * rb2inv * rginv;
    let gaa = -ra2inv * rg * df;
    let gbb = rb2inv * rg * df;
    let mut grad = [[0.0; 3]; 4];
    for d in 0..3 {
        let f1 = gaa * a[d];
        let s2 = (fga * a[d] - hgb * b[d]) * df;
        let f4 = gbb * b[d];
        grad[0][d] = -f1;
        grad[1][d] = f1 - s2;
        grad[2][d] = s2 + f4;
        grad[3][d] = -f4;
    }
    (e, grad)
}

/// Hinges per chunk of the structure-of-arrays loop ([`energy_gradient_lanes`]).
pub const LANES: usize = 32;

/// `LANES` hinges side by side (structure of arrays): `x[k][d][l]` is
/// coordinate `d` of node `k` of hinge `l`; `kb`, `sin0 = sin(phi0)`,
/// `cos0 = cos(phi0)` per hinge. Unused lanes may hold anything finite.
#[derive(Clone, Copy, Debug, Default)]
pub struct HingeLanes {
    /// Node coordinates, `x[node][component][lane]`.
    pub x: [[[f64; LANES]; 3]; 4],
    /// Bending constant per lane.
    pub kb: [f64; LANES],
    /// `sin(phi0)` per lane.
    pub sin0: [f64; LANES],
    /// `cos(phi0)` per lane.
    pub cos0: [f64; LANES],
}

/// [`energy_gradient`] of `LANES` hinges at once: writes lane `l`'s energy to
/// `e[l]` and its gradient to `grad[k][d][l]`. Each lane runs exactly the
/// operations of [`energy_gradient`] (no reassociation, no fused multiply-add),
/// so the results are the scalar kernel's bit for bit; the loop over lanes is
/// written so that the compiler vectorises it (SSE2, or AVX2/AVX-512 when the
/// caller is compiled for them, e.g. under `pulp` runtime dispatch).
#[inline(always)]
pub fn energy_gradient_lanes(
    h: &HingeLanes,
    e: &mut [f64; LANES],
    grad: &mut [[[f64; LANES]; 3]; 4],
) {
    for l in 0..LANES {
        let xs: [[f64; 3]; 4] = std::array::from_fn(|k| std::array::from_fn(|d| h.x[k][d][l]));
        let (en, gl) = energy_gradient(&xs, h.kb[l], h.sin0[l], h.cos0[l]);
        e[l] = en;
        for k in 0..4 {
            for d in 0..3 {
                grad[k][d][l] = gl[k][d];
            }
        }
    }
}
