//! Energy, gradient and closed-form Hessian of the legacy edge spring on plain
//! arrays, for the sparse-Hessian hot loop: the same formulas and degenerate
//! guard as [`super::bond::energy_gradient_hessian`], written straight into
//! caller slices with no `nalgebra` temporaries.
//!
//! Local DOF order `[x_i, y_i, z_i, x_j, y_j, z_j]`; the Hessian is `6 x 6`
//! column-major, `[B, -B; -B, B]` with
//! `B = 2 ks [(1 - r0/r) I + (r0/r) n nᵀ]`, `n = (xi - xj)/r`
//! (`B = 2 ks I` at `r = 0`, where the gradient is zero).

/// Energy `ks (r - r0)²`; writes the local gradient into `g` (6 entries) and
/// the local Hessian into `h` (36 entries, column-major).
///
/// # Panics
/// If `g` or `h` do not have 6 / 36 entries (a caller bug, not bad input).
#[inline]
pub fn energy_gradient_hessian_into(
    xi: &[f64; 3],
    xj: &[f64; 3],
    ks: f64,
    r0: f64,
    g: &mut [f64],
    h: &mut [f64],
) -> f64 {
    let g: &mut [f64; 6] = g.try_into().expect("bond gradient has 6 entries");
    let h: &mut [f64; 36] = h.try_into().expect("bond Hessian has 36 entries");
    let del = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
    let r = (del[0] * del[0] + del[1] * del[1] + del[2] * del[2]).sqrt();
    let dr = r - r0;
    let two_ks = 2.0 * ks;
    let mut block = [[0.0; 3]; 3];
    if r > 0.0 {
        let f = 2.0 * ks * dr / r;
        for k in 0..3 {
            g[k] = f * del[k];
            g[3 + k] = -f * del[k];
        }
        let n = [del[0] / r, del[1] / r, del[2] / r];
        let (diag, rank) = (1.0 - r0 / r, r0 / r);
        for (i, row) in block.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                let id = if i == j { diag } else { 0.0 };
                *v = (id + n[i] * n[j] * rank) * two_ks;
            }
        }
    } else {
        g.fill(0.0);
        for (i, row) in block.iter_mut().enumerate() {
            row[i] = two_ks;
        }
    }
    for (j, col) in h.chunks_exact_mut(6).enumerate() {
        let (bj, sj) = (j % 3, if j < 3 { 1.0 } else { -1.0 });
        for i in 0..3 {
            let v = block[i][bj];
            col[i] = sj * v;
            col[3 + i] = -sj * v;
        }
    }
    ks * dr * dr
}
