//! Dihedral (hinge) bending of the legacy module: `E = kb (1 + cos(phi - phi0))`.
//!
//! This is LAMMPS's `dihedral_charmm` kernel with multiplicity 1 and a real
//! phase, exactly as the thesis's Appendix B computes it. Nodes `(1, 2, 3, 4)`:
//! `(2, 3)` is the shared edge, 1 and 4 are the wings. With
//! `vb1 = x1 - x2`, `vb2 = x3 - x2`, `vb3 = x4 - x3`, `a = vb1 x (-vb2)`,
//! `b = vb3 x (-vb2)`:
//!
//! `cos(phi) = a.b / (|a||b|)` (clamped to `[-1, 1]`),
//! `sin(phi) = |vb2| (a.vb3) / (|a||b|)`,
//!
//! and `E = kb (1 + cos(phi) cos(phi0) + sin(phi) sin(phi0))`. No `acos` is
//! taken, so flat (`phi = 0`) and folded (`phi = ±pi`) hinges are smooth.
//! A flat rest hinge has `phi0 = 0` for zero energy at rest; in general
//! `phi0 = phi_rest - pi`.
//!
//! Local DOF order: `[x1, y1, z1, x2, y2, z2, x3, y3, z3, x4, y4, z4]`.
//!
//! Degenerate guard (as the thesis and LAMMPS): when `|vb2|`, `|a|` or `|b|` is
//! zero (or so small that its inverse square overflows) the hinge has no
//! defined angle; its energy is `kb` and its gradient and Hessian are zero.

use nalgebra::{SMatrix, SVector, Vector3};
use num_dual::{hessian, Dual2SVec64, DualNum};

/// Local gradient of one hinge (12 entries, node-major).
pub type HingeGradient = SVector<f64, 12>;
/// Local Hessian of one hinge (12 x 12).
pub type HingeHessian = SMatrix<f64, 12, 12>;

/// Bending constant of a dihedral type from the legacy parameter `B` (bending
/// rigidity): `kb = B 2/sqrt(3)` (thesis Appendix B, Seung–Nelson network).
pub fn bending_constant(b: f64) -> f64 {
    b * 2.0 / 3f64.sqrt()
}

/// The four node positions of a hinge, in element order.
pub type HingeNodes = [Vector3<f64>; 4];

/// Intermediate quantities of the legacy kernel.
struct Geometry {
    vb1: Vector3<f64>,
    vb2m: Vector3<f64>,
    vb3: Vector3<f64>,
    a: Vector3<f64>,
    b: Vector3<f64>,
    rg: f64,
    rginv: f64,
    ra2inv: f64,
    rb2inv: f64,
    c: f64,
    s: f64,
}

/// Inverse with the legacy degenerate guard: 0 when `v` is not positive or its
/// inverse is not finite. The one guard of every dihedral kernel (this file,
/// [`super::dihedral_fast`], [`super::dihedral_hessian`]).
#[inline(always)]
pub(crate) fn guarded_inverse(v: f64) -> f64 {
    let inv = 1.0 / v;
    if v > 0.0 && inv.is_finite() {
        inv
    } else {
        0.0
    }
}

#[inline]
fn geometry(x: &HingeNodes) -> Geometry {
    let vb1 = x[0] - x[1];
    let vb2m = x[1] - x[2];
    let vb3 = x[3] - x[2];
    let a = vb1.cross(&vb2m);
    let b = vb3.cross(&vb2m);
    let rg = vb2m.norm();
    let rginv = guarded_inverse(rg);
    let ra2inv = guarded_inverse(a.norm_squared());
    let rb2inv = guarded_inverse(b.norm_squared());
    let rabinv = (ra2inv * rb2inv).sqrt();
    let c = (a.dot(&b) * rabinv).clamp(-1.0, 1.0);
    let s = rg * rabinv * a.dot(&vb3);
    Geometry {
        vb1,
        vb2m,
        vb3,
        a,
        b,
        rg,
        rginv,
        ra2inv,
        rb2inv,
        c,
        s,
    }
}

/// True when the hinge hits the degenerate guard (zero shared edge or collinear wing).
pub fn is_degenerate(x: &HingeNodes) -> bool {
    let g = geometry(x);
    g.rginv == 0.0 || g.ra2inv == 0.0 || g.rb2inv == 0.0
}

/// `(cos(phi), sin(phi))` of the hinge as the legacy kernel defines them
/// (both 0 for a degenerate hinge).
pub fn cos_sin_phi(x: &HingeNodes) -> (f64, f64) {
    let g = geometry(x);
    (g.c, g.s)
}

/// Energy `kb (1 + cos(phi - phi0))`.
#[inline]
pub fn energy(x: &HingeNodes, kb: f64, phi0: f64) -> f64 {
    let g = geometry(x);
    let (sin0, cos0) = phi0.sin_cos();
    kb * (1.0 + g.c * cos0 + g.s * sin0)
}

/// Energy and closed-form gradient (the thesis's / LAMMPS's force expressions).
#[inline]
pub fn energy_gradient(x: &HingeNodes, kb: f64, phi0: f64) -> (f64, HingeGradient) {
    let g = geometry(x);
    let (sin0, cos0) = phi0.sin_cos();
    let e = kb * (1.0 + g.c * cos0 + g.s * sin0);
    // df = -dE/dphi = kb sin(phi - phi0)
    let df = kb * (g.s * cos0 - g.c * sin0);
    let fga = g.vb1.dot(&g.vb2m) * g.ra2inv * g.rginv;
    let hgb = g.vb3.dot(&g.vb2m) * g.rb2inv * g.rginv;
    let gaa = -g.ra2inv * g.rg;
    let gbb = g.rb2inv * g.rg;
    let dtf = g.a * gaa;
    let dtg = g.a * fga - g.b * hgb;
    let dth = g.b * gbb;
    let f1 = dtf * df;
    let s2 = dtg * df;
    let f2 = s2 - f1;
    let f4 = dth * df;
    let f3 = -s2 - f4;
    let mut grad = HingeGradient::zeros();
    for (k, f) in [f1, f2, f3, f4].iter().enumerate() {
        for d in 0..3 {
            grad[3 * k + d] = -f[d];
        }
    }
    (e, grad)
}

/// Energy, gradient and exact Hessian by hyper-dual numbers (`num-dual`),
/// one evaluation of the element energy for all 78 distinct entries.
pub fn energy_gradient_hessian_dual(
    x: &HingeNodes,
    kb: f64,
    phi0: f64,
) -> (f64, HingeGradient, HingeHessian) {
    let flat = HingeGradient::from_iterator(x.iter().flat_map(|p| p.iter().copied()));
    let (e, g, h) = hessian(
        |v: SVector<Dual2SVec64<12>, 12>| {
            let arr: [Dual2SVec64<12>; 12] = std::array::from_fn(|i| v[i]);
            energy_generic(&arr, kb, phi0)
        },
        &flat,
    );
    (e, g, h)
}

fn sub3<T: DualNum<Primitive = f64>>(p: &[T; 12], i: usize, j: usize) -> [T; 3] {
    std::array::from_fn(|d| p[3 * i + d].clone() - p[3 * j + d].clone())
}

fn cross3<T: DualNum<Primitive = f64>>(u: &[T; 3], v: &[T; 3]) -> [T; 3] {
    [
        u[1].clone() * v[2].clone() - u[2].clone() * v[1].clone(),
        u[2].clone() * v[0].clone() - u[0].clone() * v[2].clone(),
        u[0].clone() * v[1].clone() - u[1].clone() * v[0].clone(),
    ]
}

fn dot3<T: DualNum<Primitive = f64>>(u: &[T; 3], v: &[T; 3]) -> T {
    u[0].clone() * v[0].clone() + u[1].clone() * v[1].clone() + u[2].clone() * v[2].clone()
}

/// The energy as a function of the 12 local coordinates, generic over dual numbers.
///
/// Same formula and guards as [`energy`]; the clamp of `cos(phi)` moves only the
/// real part, so derivatives stay those of the smooth function at flat hinges.
pub fn energy_generic<T: DualNum<Primitive = f64>>(x: &[T; 12], kb: f64, phi0: f64) -> T {
    let vb1 = sub3(x, 0, 1);
    let vb2m = sub3(x, 1, 2);
    let vb3 = sub3(x, 3, 2);
    let a = cross3(&vb1, &vb2m);
    let b = cross3(&vb3, &vb2m);
    let rasq = dot3(&a, &a);
    let rbsq = dot3(&b, &b);
    let rgsq = dot3(&vb2m, &vb2m);
    let degenerate = [rasq.re(), rbsq.re(), rgsq.re().sqrt()]
        .iter()
        .any(|&v| guarded_inverse(v) == 0.0);
    if degenerate {
        return T::from(kb);
    }
    let rabinv = (rasq * rbsq).sqrt().recip();
    let mut c = dot3(&a, &b) * rabinv.clone();
    let c_re = c.re();
    c -= c_re - c_re.clamp(-1.0, 1.0);
    let s = rgsq.sqrt() * rabinv * dot3(&a, &vb3);
    let (sin0, cos0) = phi0.sin_cos();
    (c * cos0 + s * sin0 + 1.0) * kb
}
