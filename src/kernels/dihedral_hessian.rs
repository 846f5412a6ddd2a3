//! Closed-form exact Hessian of the legacy hinge energy `E = kb (1 + cos(phi - phi0))`.
//!
//! Same kernel, node order and degenerate guard as [`super::dihedral`]; this
//! file only adds a faster exact second derivative. The reference it is tested
//! against is the hyper-dual one, [`super::dihedral::energy_gradient_hessian_dual`].
//!
//! Local DOF order: `[x1, y1, z1, x2, y2, z2, x3, y3, z3, x4, y4, z4]`.
//!
//! ## Derivation (chain rule through phi)
//!
//! `H = E'(phi) ∇²phi + E''(phi) ∇phi ∇phiᵀ`, with
//! `E' = -kb sin(phi - phi0)` and `E'' = -kb cos(phi - phi0)`, both evaluated
//! from the kernel's `cos(phi)`, `sin(phi)` without any `acos`.
//!
//! With `F = x1 - x2`, `G = x2 - x3`, `H = x4 - x3` (the kernel's `vb1`,
//! `vb2m`, `vb3`), `A = F × G`, `B = H × G`, `g = |G|`, the gradient of phi is
//! (Blondel & Karplus, J. Comput. Chem. 17 (1996) 1132, which is also the
//! LAMMPS/thesis force):
//!
//! - `d1 = ∂phi/∂x1 = -g A/|A|²`, `d4 = ∂phi/∂x4 = g B/|B|²`,
//! - `d2 = -(1 + α) d1 - β d4`, `d3 = α d1 + (β - 1) d4`, with
//!   `α = F·G/g²`, `β = H·G/g²`.
//!
//! Differentiating once more (derived here, checked against hyper-duals in
//! the tests): for `w(A) = A/|A|²`, `dw = M_A dA` with
//! `M_A = (I - 2 Â Âᵀ)/|A|²`; `dA = -[G]× dF + [F]× dG`, `dB = -[G]× dH + [H]× dG`,
//! `dg = Gᵀ dG / g`. Hence
//!
//! - `∂d1/∂F = g M_A [G]×`, `∂d1/∂G = -(A/|A|²) Gᵀ/g - g M_A [F]×`,
//! - `∂d4/∂H = -g M_B [G]×`, `∂d4/∂G = (B/|B|²) Gᵀ/g + g M_B [H]×`,
//! - `∂α/∂F = G/g²`, `∂α/∂G = F/g² - 2 (F·G) G/g⁴` (and `β` likewise with `H`),
//!
//! mapped to nodes by `∂/∂x1 = ∂F`, `∂/∂x2 = -∂F + ∂G`, `∂/∂x3 = -∂G - ∂H`,
//! `∂/∂x4 = ∂H`. Rows 2 and 3 of `∇²phi` follow from the product rule on
//! `d2`, `d3`. The matrix is symmetric in exact arithmetic; we compute the
//! blocks on and above the block diagonal only, mirror them, and symmetrise
//! the diagonal blocks, so the result is bit-for-bit symmetric.
//!
//! Degenerate guard: exactly the kernel's — when `|G|`, `|A|²` or `|B|²` is zero
//! or its inverse overflows, the energy is `kb` and gradient and Hessian are zero.

use nalgebra::Vector3;

use super::dihedral::{guarded_inverse, HingeGradient, HingeHessian, HingeNodes};

/// A 3 x 3 matrix, row-major (`m[row][col]`).
type M3 = [[f64; 3]; 3];

/// `s [v]× + t u wᵀ`, where `[v]× u = v × u`.
#[inline(always)]
fn skew_rank(v: &Vector3<f64>, s: f64, u: &Vector3<f64>, w: &Vector3<f64>, t: f64) -> M3 {
    let sk = [[0.0, -v.z, v.y], [v.z, 0.0, -v.x], [-v.y, v.x, 0.0]];
    std::array::from_fn(|i| std::array::from_fn(|j| s * sk[i][j] + t * u[i] * w[j]))
}

/// `m + t u wᵀ`.
#[inline(always)]
fn add_rank(m: &M3, u: &Vector3<f64>, w: &Vector3<f64>, t: f64) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| m[i][j] + t * u[i] * w[j]))
}

/// The 3 x 3 zero matrix.
#[inline(always)]
fn z3() -> M3 {
    [[0.0; 3]; 3]
}

/// `s m + t n + o`.
#[inline(always)]
fn lin3(m: &M3, s: f64, n: &M3, t: f64, o: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| s * m[i][j] + t * n[i][j] + o[i][j]))
}

/// `s m + t n`.
#[inline(always)]
fn lin(m: &M3, s: f64, n: &M3, t: f64) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| s * m[i][j] + t * n[i][j]))
}

/// Energy, gradient and exact Hessian of one hinge in closed form.
///
/// `x` are the four node positions in element order, `kb` the bending
/// constant (energy units), `phi0` the phase (radians). The gradient is the
/// kernel's; the Hessian agrees with the hyper-dual one to rounding.
#[inline]
pub fn energy_gradient_hessian(
    x: &HingeNodes,
    kb: f64,
    phi0: f64,
) -> (f64, HingeGradient, HingeHessian) {
    let mut g = HingeGradient::zeros();
    let mut h = HingeHessian::zeros();
    let e = energy_gradient_hessian_into(x, kb, phi0, g.as_mut_slice(), h.as_mut_slice());
    (e, g, h)
}

/// As [`energy_gradient_hessian`], writing the gradient into `g` (12 entries)
/// and the Hessian into `h` (144 entries, column-major) without temporaries.
/// Every entry of `g` and `h` is overwritten.
///
/// # Panics
/// If `g` or `h` has the wrong length.
#[inline]
pub fn energy_gradient_hessian_into(
    x: &HingeNodes,
    kb: f64,
    phi0: f64,
    g: &mut [f64],
    h: &mut [f64],
) -> f64 {
    let (sin0, cos0) = phi0.sin_cos();
    energy_gradient_hessian_into_sc(x, kb, sin0, cos0, g, h)
}

/// As [`energy_gradient_hessian_into`], given `sin0 = sin(phi0)` and
/// `cos0 = cos(phi0)` (precomputed per type by the assembly's fast path).
/// Same results bit for bit as passing `phi0`.
#[inline]
pub fn energy_gradient_hessian_into_sc(
    x: &HingeNodes,
    kb: f64,
    sin0: f64,
    cos0: f64,
    g: &mut [f64],
    h: &mut [f64],
) -> f64 {
    assert!(
        g.len() == 12 && h.len() == 144,
        "hinge gradient/Hessian slices must have 12/144 entries"
    );
    let f = x[0] - x[1];
    let gv = x[1] - x[2];
    let hv = x[3] - x[2];
    let a = f.cross(&gv);
    let b = hv.cross(&gv);
    let rasq = a.norm_squared();
    let rbsq = b.norm_squared();
    let rgsq = gv.norm_squared();
    let rg = rgsq.sqrt();
    let ra2inv = guarded_inverse(rasq);
    let rb2inv = guarded_inverse(rbsq);
    let rginv = guarded_inverse(rg);
    if ra2inv == 0.0 || rb2inv == 0.0 || rginv == 0.0 {
        g.fill(0.0);
        h.fill(0.0);
        return kb;
    }
    let rabinv = (ra2inv * rb2inv).sqrt();
    let c = (a.dot(&b) * rabinv).clamp(-1.0, 1.0);
    let s = rg * rabinv * a.dot(&hv);
    let energy = kb * (1.0 + c * cos0 + s * sin0);
    // E'(phi) = -kb sin(phi - phi0), E''(phi) = -kb cos(phi - phi0)
    let de = -kb * (s * cos0 - c * sin0);
    let dde = -kb * (c * cos0 + s * sin0);

    let g2inv = rginv * rginv;
    let fg = f.dot(&gv);
    let hg = hv.dot(&gv);
    let alpha = fg * g2inv;
    let beta = hg * g2inv;
    let d1 = a * (-rg * ra2inv);
    let d4 = b * (rg * rb2inv);
    let d2 = d1 * (-(1.0 + alpha)) - d4 * beta;
    let d3 = d1 * alpha + d4 * (beta - 1.0);

    // Partial derivatives of d1 (w.r.t. F, G) and d4 (w.r.t. H, G), using
    // M_A [V]× = (|A|² [V]× - 2 A (A × V)ᵀ)/|A|⁴ (skew plus rank one):
    let (ca, cb) = (rg * ra2inv, rg * rb2inv);
    let (ca2, cb2) = (2.0 * ca * ra2inv, 2.0 * cb * rb2inv);
    let p = skew_rank(&gv, ca, &a, &a.cross(&gv), -ca2); // ∂d1/∂F
    let q = add_rank(
        &skew_rank(&f, -ca, &a, &a.cross(&f), ca2),
        &a,
        &gv,
        -ra2inv * rginv,
    ); // ∂d1/∂G
    let sm = skew_rank(&gv, -cb, &b, &b.cross(&gv), cb2); // ∂d4/∂H
    let rm = add_rank(
        &skew_rank(&hv, cb, &b, &b.cross(&hv), -cb2),
        &b,
        &gv,
        rb2inv * rginv,
    ); // ∂d4/∂G
       // Gradients of alpha and beta w.r.t. F, G, H.
    let al_f = gv * g2inv;
    let al_g = f * g2inv - gv * (2.0 * fg * g2inv * g2inv);
    let be_h = gv * g2inv;
    let be_g = hv * g2inv - gv * (2.0 * hg * g2inv * g2inv);

    // Blocks (r, k) of ∇²phi on and above the block diagonal. With
    // J1 = ∂d1/∂x = [P, Q - P, -Q, 0], J4 = ∂d4/∂x = [0, R, -(S + R), S],
    // ∇α = [α_F, α_G - α_F, -α_G, 0], ∇β = [0, β_G, -β_H - β_G, β_H] and
    // d2 = -(1 + α) d1 - β d4, d3 = α d1 + (β - 1) d4:
    let ga1 = al_g - al_f;
    let gb2 = -be_h - be_g;
    let (ap, bm) = (1.0 + alpha, beta - 1.0);
    let outer2 = |u: &Vector3<f64>, w: &Vector3<f64>, sign: f64| -> M3 {
        // sign (d1 uᵀ + d4 wᵀ)
        std::array::from_fn(|i| std::array::from_fn(|j| sign * (d1[i] * u[j] + d4[i] * w[j])))
    };
    let b00 = p;
    let b01 = lin(&q, 1.0, &p, -1.0);
    let b02 = lin(&q, -1.0, &q, 0.0);
    let b11 = lin3(&b01, -ap, &rm, -beta, &outer2(&ga1, &be_g, -1.0));
    let spr = lin(&sm, 1.0, &rm, 1.0);
    let b12 = lin3(&q, ap, &spr, beta, &outer2(&(-al_g), &gb2, -1.0));
    let b13 = lin3(
        &sm,
        -beta,
        &z3(),
        0.0,
        &outer2(&Vector3::zeros(), &be_h, -1.0),
    );
    let b22 = lin3(&q, -alpha, &spr, -bm, &outer2(&(-al_g), &gb2, 1.0));
    let b23 = lin3(&sm, bm, &z3(), 0.0, &outer2(&Vector3::zeros(), &be_h, 1.0));
    let b33 = sm;

    let grad_phi = [d1, d2, d3, d4];
    let h: &mut [f64; 144] = h.try_into().expect("144 entries");
    #[allow(clippy::needless_range_loop)] // (i, j) index two transposed entries
    let mut put = |r: usize, k: usize, blk: &M3| {
        let (gr, gk) = (&grad_phi[r], &grad_phi[k]);
        let full: M3 =
            std::array::from_fn(|i| std::array::from_fn(|j| blk[i][j] * de + gr[i] * gk[j] * dde));
        for i in 0..3 {
            for j in 0..3 {
                let (row, col) = (3 * r + i, 3 * k + j);
                let v = if r == k {
                    0.5 * (full[i][j] + full[j][i])
                } else {
                    full[i][j]
                };
                h[row + 12 * col] = v;
                h[col + 12 * row] = v;
            }
        }
    };
    put(0, 0, &b00);
    put(0, 1, &b01);
    put(0, 2, &b02);
    put(0, 3, &z3());
    put(1, 1, &b11);
    put(1, 2, &b12);
    put(1, 3, &b13);
    put(2, 2, &b22);
    put(2, 3, &b23);
    put(3, 3, &b33);

    for (k, d) in grad_phi.iter().enumerate() {
        for c in 0..3 {
            g[3 * k + c] = d[c] * de;
        }
    }
    energy
}
