//! Linear buckling analysis of the prestressed flat state.
//!
//! At the flat state `z = 0` every term is even in `z`, so the Hessian splits
//! exactly into an in-plane and an out-of-plane (`z`) block. The `z` block is
//!
//! `H_zz = A + G`, `A` = bending + substrate (at the prestressed geometry),
//! `G` = the membrane's `z` block = the geometric stiffness `∫ σ : ∇δζ ⊗ ∇δζ`
//! of the prestress (the membrane has no other `z`–`z` term at `z = 0`).
//!
//! Scaling both edge tensions by `λ` at fixed `τ` scales the (linear) prestress
//! and so `G` by `λ`: the classical linear buckling problem is
//! `(A + λ G) φ = 0`, and the critical load factor `λ_c` is its smallest
//! positive root. With `f(λ) = λ_min(A + λ G)`, concave in `λ` (a minimum of
//! linear functions) and `f(0) > 0` (`A` is positive definite for `K > 0`),
//! the pencil Rayleigh quotient `λ' = −φᵀAφ / φᵀGφ` of the lowest mode `φ` at
//! `λ` is the Newton step for `f(λ) = 0` (`f'(λ) = φᵀGφ`). From any `λ` with
//! `φᵀGφ < 0` it lands at or beyond `λ_c` (tangent of a concave function), and
//! from there decreases monotonically onto `λ_c`. Each `f` evaluation is
//! [`crate::path::saddle::lowest_modes`] (shift-invert Lanczos on the sparse
//! `z` block). When the lowest mode is stabilised by the load (`φᵀGφ >= 0`),
//! `λ` is doubled; beyond `max_factor` the sheet is reported stable
//! (e.g. `τ <= 2`, where `G` is positive semi-definite).
//!
//! **Which load is scaled** ([`Scaling`]). `Both` scales `γ_in` and `γ_out`
//! together (the classical reading above). `Inner` holds `γ_out` and scales
//! `γ_in` alone: the prestress is `σ_out + λσ_in`, so the pencil is
//! `(A + G_out) + λ G_in`, with `G_out` the geometric stiffness of the flat
//! state under `γ_out` alone and `G_in = G − G_out` (so `λ = 1` is still
//! exactly the actual load). `A + G_out` is positive definite (the outer
//! tension alone is tensile everywhere), and the same Newton iteration on
//! `λ_min` applies; the critical inner tension is `λ_c γ_in`. This is what
//! a buckling step with `γ_out` in the base state and `γ_in` as the
//! perturbation load computes.
//!
//! The nonlinearity of the prestress in the load is `O(γ/Y)`; the report's
//! [`BucklingReport::check_at_critical`] measures it by re-solving the flat
//! state at `λ_c` times the loads and taking the lowest eigenvalue of its
//! exact `z` block there (≈ 0).

use std::time::Instant;

use faer::sparse::SparseColMat;

use super::spectrum::{amplitudes, dominant};
use super::{FlatState, Lame};
use crate::cholesky;
use crate::error::{DsmError, Result, Status};
use crate::path::saddle::{lowest_modes, Mode, SaddleOptions};
use crate::progress::Progress;
use crate::solve::{dot, Objective};

/// Which edge tensions the load factor `λ` multiplies (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Scaling {
    /// `λγ_in` and `λγ_out` (fixed `τ`): the default.
    #[default]
    Both,
    /// `λγ_in` at fixed `γ_out` (`τ` grows with `λ`).
    Inner,
}

impl Scaling {
    /// Short name (`"both"`, `"inner"`).
    pub fn name(self) -> &'static str {
        match self {
            Scaling::Both => "both",
            Scaling::Inner => "inner",
        }
    }
    /// The edge tensions `(γ_in, γ_out)` at load factor `lambda` from the actual ones.
    pub fn tensions(self, gamma_in: f64, gamma_out: f64, lambda: f64) -> (f64, f64) {
        match self {
            Scaling::Both => (lambda * gamma_in, lambda * gamma_out),
            Scaling::Inner => (lambda * gamma_in, gamma_out),
        }
    }
}

impl std::str::FromStr for Scaling {
    type Err = DsmError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "both" => Ok(Scaling::Both),
            "inner" => Ok(Scaling::Inner),
            other => Err(DsmError::invalid(format!(
                "the load scaling must be both or inner (got {other})"
            ))),
        }
    }
}

/// Peak memory per node of [`analyse`] (the `z` block's Cholesky factor and
/// the Lanczos vectors): 12.6–14.8 kB measured (`docs/README-lame.md`).
pub const BYTES_PER_NODE: f64 = 16.0 * 1024.0;

/// Options of [`analyse`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BucklingOptions {
    /// Which tensions `λ` scales (default both).
    pub scaling: Scaling,
    /// Modes reported at the actual load (default 6).
    pub modes: usize,
    /// Lanczos steps per eigen-solve (default 120).
    pub lanczos_steps: usize,
    /// Largest load factor tried before the sheet counts as stable (default 1e3).
    pub max_factor: f64,
    /// Relative tolerance on `λ_c` (default 1e-6).
    pub tol: f64,
    /// Largest number of eigen-solves for `λ_c` (default 40).
    pub max_solves: usize,
    /// Re-solve the flat state at `λ_c` and check the lowest eigenvalue there (default true).
    pub check_at_critical: bool,
}

impl Default for BucklingOptions {
    fn default() -> Self {
        Self {
            scaling: Scaling::Both,
            modes: 6,
            lanczos_steps: 120,
            max_factor: 1e3,
            tol: 1e-6,
            max_solves: 40,
            check_at_critical: true,
        }
    }
}

/// Wrinkle content of an out-of-plane field (one value per node).
#[derive(Clone, Debug, PartialEq)]
pub struct ModeShape {
    /// Eigenvalue (of `A + λG` at the λ it was computed at; energy per length²).
    pub eigenvalue: f64,
    /// Dominant Fourier index (wrinkle number) on the ring of largest RMS amplitude.
    pub wrinkle_number: usize,
    /// Radius of that ring.
    pub radius: f64,
    /// `(ring radius, dominant index, RMS amplitude)` for every ring whose RMS
    /// amplitude is at least 30 % of the largest.
    pub by_ring: Vec<(f64, usize, f64)>,
}

/// The result of [`analyse`].
#[derive(Clone, Debug, PartialEq)]
pub struct BucklingReport {
    /// Nodes of the mesh.
    pub nodes: usize,
    /// Out-of-plane DOFs of the eigenproblem.
    pub dofs: usize,
    /// Which tensions `λ` scales.
    pub scaling: Scaling,
    /// Smallest positive `λ` with `A + λG` singular (`None`: stable up to `max_factor`).
    pub critical_load_factor: Option<f64>,
    /// The edge tensions `(γ_in, γ_out)` at `λ_c`.
    pub critical_tensions: Option<(f64, f64)>,
    /// The critical mode (at `λ_c`).
    pub critical_mode: Option<ModeShape>,
    /// The lowest modes of the exact `z` block at the actual load (`λ = 1`).
    pub modes_at_load: Vec<ModeShape>,
    /// `(λ, f(λ))` of every eigen-solve of the `λ_c` iteration.
    pub history: Vec<(f64, f64)>,
    /// Relative correction `δλ/λ_c` to the critical load factor from the
    /// nonlinearity of the prestress: the lowest eigenvalue `v` of the exact
    /// `z` block of the flat state re-solved at `λ_c` times the loads, over the
    /// slope `λ_c φᵀGφ` of the critical mode (`−v/(λ_c φᵀGφ)`; 0 when the
    /// prestress is linear in the load).
    pub check_at_critical: Option<f64>,
    /// Nonzeros of the `z`-block Hessian (one triangle).
    pub hessian_nnz: usize,
    /// Seconds: assembling `A` and `G`, eigen-solves, the check at `λ_c`.
    pub seconds: [f64; 3],
    /// Numeric Cholesky factorisations of the shift search (the eigen-solves add one each).
    pub factorizations: usize,
}

/// `A + λ G` on the `z` DOFs, as an [`Objective`] (the quadratic `½ yᵀ(A+λG)y`).
struct Pencil {
    sum: SparseColMat<usize, f64>,
    /// For every stored entry of `sum`: its value in `A` and in `G`.
    parts: Vec<(f64, f64)>,
    /// Index of every diagonal entry in `sum`'s values.
    diag: Vec<usize>,
    symbolic: cholesky::SymbolicCache,
    /// Numeric Cholesky attempts so far.
    factorizations: usize,
}

impl Pencil {
    fn new(a: &SparseColMat<usize, f64>, g: &SparseColMat<usize, f64>) -> Result<Self> {
        let n = a.nrows();
        let (sa, sg) = (a.symbolic(), g.symbolic());
        let mut col_ptr = vec![0usize];
        let mut row_idx = Vec::new();
        let mut parts = Vec::new();
        for j in 0..n {
            let (ra, va) = (
                &sa.row_idx()[sa.col_ptr()[j]..sa.col_ptr()[j + 1]],
                &a.val()[sa.col_ptr()[j]..sa.col_ptr()[j + 1]],
            );
            let (rg, vg) = (
                &sg.row_idx()[sg.col_ptr()[j]..sg.col_ptr()[j + 1]],
                &g.val()[sg.col_ptr()[j]..sg.col_ptr()[j + 1]],
            );
            let (mut p, mut q) = (0, 0);
            while p < ra.len() || q < rg.len() {
                let (r, x, y) = match (ra.get(p), rg.get(q)) {
                    (Some(&i), Some(&k)) if i == k => {
                        p += 1;
                        q += 1;
                        (i, va[p - 1], vg[q - 1])
                    }
                    (Some(&i), Some(&k)) if i < k => {
                        p += 1;
                        (i, va[p - 1], 0.0)
                    }
                    (Some(&i), None) => {
                        p += 1;
                        (i, va[p - 1], 0.0)
                    }
                    (_, Some(&k)) => {
                        q += 1;
                        (k, 0.0, vg[q - 1])
                    }
                    (None, None) => unreachable!("loop condition"),
                };
                row_idx.push(r);
                parts.push((x, y));
            }
            col_ptr.push(row_idx.len());
        }
        let sym = faer::sparse::SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let diag = (0..n)
            .map(|j| {
                let (cp, ri) = (sym.col_ptr(), sym.row_idx());
                ri[cp[j]..cp[j + 1]]
                    .binary_search(&j)
                    .map(|k| cp[j] + k)
                    .map_err(|_| {
                        DsmError::new(Status::Internal, "z block without a diagonal entry")
                    })
            })
            .collect::<Result<Vec<_>>>()?;
        let sum = SparseColMat::new(sym, vec![0.0; parts.len()]);
        Ok(Self {
            sum,
            parts,
            diag,
            symbolic: cholesky::SymbolicCache::default(),
            factorizations: 0,
        })
    }

    /// The pencil `(A + G_out) + λ(G − G_out)` of [`Scaling::Inner`]; `g_out`
    /// must have `g`'s pattern (both are membrane `z` blocks of one mesh).
    fn inner(
        a: &SparseColMat<usize, f64>,
        g: &SparseColMat<usize, f64>,
        g_out: &SparseColMat<usize, f64>,
    ) -> Result<Self> {
        let mut p = Self::new(a, g)?;
        let q = Self::new(a, g_out)?;
        let (sp, sq) = (p.sum.symbolic(), q.sum.symbolic());
        if sp.col_ptr() != sq.col_ptr() || sp.row_idx() != sq.row_idx() {
            return Err(DsmError::new(
                Status::Internal,
                "the outer-tension geometric stiffness has another pattern",
            ));
        }
        for (pk, qk) in p.parts.iter_mut().zip(&q.parts) {
            *pk = (pk.0 + qk.1, pk.1 - qk.1);
        }
        Ok(p)
    }

    /// Sets the matrix to `A + λG + shift·I`.
    fn set(&mut self, lambda: f64, shift: f64) {
        for (v, (a, g)) in self.sum.val_mut().iter_mut().zip(&self.parts) {
            *v = a + lambda * g;
        }
        let vals = self.sum.val_mut();
        for &k in &self.diag {
            vals[k] += shift;
        }
    }

    /// True when `A + λG + shift·I` has a Cholesky factor.
    fn factors(&mut self, lambda: f64, shift: f64) -> Result<bool> {
        self.set(lambda, shift);
        // a pattern the symbolic step rejects is an error, not an indefinite matrix
        self.symbolic.get(&self.sum)?;
        self.factorizations += 1;
        Ok(cholesky::factor(&self.sum, 0.0, Some(&self.symbolic)).is_some())
    }

    /// `(yᵀAy, yᵀGy)`.
    fn split_quadratic(&self, y: &[f64]) -> (f64, f64) {
        let sym = self.sum.symbolic();
        let (mut qa, mut qg) = (0.0, 0.0);
        for j in 0..self.sum.ncols() {
            for k in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
                let i = sym.row_idx()[k];
                qa += y[i] * self.parts[k].0 * y[j];
                qg += y[i] * self.parts[k].1 * y[j];
            }
        }
        (qa, qg)
    }

    fn mul(&self, v: &[f64], out: &mut [f64]) {
        let sym = self.sum.symbolic();
        out.iter_mut().for_each(|o| *o = 0.0);
        for (j, &vj) in v.iter().enumerate().take(self.sum.ncols()) {
            for k in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
                out[sym.row_idx()[k]] += self.sum.val()[k] * vj;
            }
        }
    }
}

impl Objective for Pencil {
    fn dim(&self) -> usize {
        self.sum.nrows()
    }
    fn value_gradient(&self, y: &[f64], g: &mut [f64]) -> Result<f64> {
        self.mul(y, g);
        Ok(0.5 * dot(y, g))
    }
    fn hvp(&self, _y: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
        self.mul(v, out);
        Ok(())
    }
    fn hessian(&self, _y: &[f64]) -> Result<SparseColMat<usize, f64>> {
        Ok(self.sum.clone())
    }
}

/// Wrinkle content of a nodal out-of-plane field `z` (one value per node).
pub fn mode_shape(lame: &Lame, z: &[f64], eigenvalue: f64) -> ModeShape {
    let rms: Vec<f64> = lame
        .rings
        .iter()
        .map(|ring| {
            let s: f64 = ring.nodes().map(|i| z[i] * z[i]).sum();
            (s / ring.count as f64).sqrt()
        })
        .collect();
    let top = rms.iter().copied().fold(0.0f64, f64::max);
    let peak_of = |k: usize| {
        let prof: Vec<f64> = lame.rings[k].nodes().map(|i| z[i]).collect();
        dominant(&amplitudes(&prof), 1).map_or(0, |p| p.k)
    };
    let kmax = rms
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(k, _)| k);
    let by_ring = rms
        .iter()
        .enumerate()
        .filter(|(_, &a)| a >= 0.3 * top && top > 0.0)
        .map(|(k, &a)| (lame.rings[k].radius, peak_of(k), a))
        .collect();
    ModeShape {
        eigenvalue,
        wrinkle_number: peak_of(kmax),
        radius: lame.rings[kmax].radius,
        by_ring,
    }
}

/// The `count` lowest eigenpairs of `A + λG`. The matrix is first shifted by
/// `s`, at most `|λ_min|/2` above `−λ_min`, so that the shift-invert Lanczos of
/// [`lowest_modes`] sees the lowest eigenvalues well separated (its own ×10
/// shift ladder can land 10× beyond a dense cluster of unstable modes). `s`
/// is bracketed by a ladder of Cholesky attempts (×4 up, ×½ down) from
/// `guess` (an estimate of `−λ_min` from the previous solves) or from
/// `1e-6 max|diag|`, then refined by 3 bisections.
fn lowest(
    p: &mut Pencil,
    lambda: f64,
    count: usize,
    opt: &SaddleOptions,
    guess: Option<f64>,
) -> Result<Vec<Mode>> {
    p.set(lambda, 0.0);
    let dmax = crate::cholesky::max_diag(&p.sum).max(1e-300);
    let mut shift = 0.0;
    if !p.factors(lambda, 0.0)? {
        let start = guess.filter(|g| *g > 1e-8 * dmax).unwrap_or(1e-6 * dmax);
        let (mut lo, mut hi);
        hi = start;
        if p.factors(lambda, hi)? {
            // walk down to a failing shift
            loop {
                let down = 0.5 * hi;
                if down < 1e-8 * dmax || !p.factors(lambda, down)? {
                    lo = down;
                    break;
                }
                hi = down;
            }
        } else {
            lo = hi;
            hi *= 4.0;
            while !p.factors(lambda, hi)? {
                lo = hi;
                hi *= 4.0;
                if hi > 1e8 * dmax {
                    return Err(DsmError::new(
                        Status::NumericalFailure,
                        format!(
                            "no positive-definite shift of the z block at load factor {lambda}"
                        ),
                    ));
                }
            }
        }
        for _ in 0..3 {
            let mid = 0.5 * (lo + hi);
            if p.factors(lambda, mid)? {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        shift = hi;
    }
    p.set(lambda, shift);
    let y = vec![0.0; p.dim()];
    let mut modes = lowest_modes(p, &y, count, opt)?;
    modes.iter_mut().for_each(|m| m.value -= shift);
    if modes.is_empty() {
        return Err(DsmError::new(
            Status::NumericalFailure,
            format!("no converged eigenpair of the z block at load factor {lambda}; raise lanczos_steps"),
        ));
    }
    Ok(modes)
}

/// The `z` blocks `(A, G)` at the flat state `x0`: bending + substrate, and the membrane's.
pub fn z_blocks(
    lame: &Lame,
    x0: &[f64],
) -> Result<(SparseColMat<usize, f64>, SparseColMat<usize, f64>)> {
    Ok((
        z_block(lame, &lame.stabilizing, x0)?,
        z_block(lame, &lame.membrane, x0)?,
    ))
}

/// The `z` block of `model` at the flat state `x0`.
fn z_block(
    lame: &Lame,
    model: &std::sync::Arc<crate::model::Model>,
    x0: &[f64],
) -> Result<SparseColMat<usize, f64>> {
    let p = lame.loaded_problem(model.clone(), x0.to_vec(), true)?;
    p.hessian_free(&vec![0.0; p.dim()])
}

/// Linear buckling analysis of `lame` about its flat state `flat` (see the module docs).
pub fn analyse(
    lame: &Lame,
    flat: &FlatState,
    opt: &BucklingOptions,
    progress: &dyn Progress,
) -> Result<BucklingReport> {
    let t0 = Instant::now();
    let (a, g) = z_blocks(lame, &flat.x)?;
    let mut pencil = match opt.scaling {
        Scaling::Both => Pencil::new(&a, &g)?,
        Scaling::Inner => {
            progress.start("buckling: flat state under the outer tension alone", None);
            let outer = lame.edge_load(0.0, lame.scene.gamma_out);
            let flat_out = lame.flat_state_under(&outer, &crate::progress::Silent)?;
            progress.finish();
            Pencil::inner(&a, &g, &z_block(lame, &lame.membrane, &flat_out.x)?)?
        }
    };
    let hessian_nnz = pencil.sum.val().len();
    let t_assembly = t0.elapsed().as_secs_f64();
    let sopt = SaddleOptions {
        lanczos_steps: opt.lanczos_steps,
        ..SaddleOptions::default()
    };

    let t1 = Instant::now();
    progress.start("buckling: lowest modes at the actual load", None);
    let at_load = lowest(&mut pencil, 1.0, opt.modes, &sopt, None)?;
    let modes_at_load = at_load
        .iter()
        .map(|m| mode_shape(lame, &m.vector, m.value))
        .collect();
    progress.finish();

    progress.start(
        "buckling: critical load factor",
        Some(opt.max_solves as u64),
    );
    let mut history = vec![(1.0, at_load[0].value)];
    let mut lambda = 1.0;
    let mut mode = at_load[0].clone();
    let mut critical = None;
    for solve in 0..opt.max_solves {
        let (qa, qg) = pencil.split_quadratic(&mode.vector);
        let next = if qg < 0.0 { -qa / qg } else { 2.0 * lambda };
        if !next.is_finite() || next > opt.max_factor {
            break;
        }
        let done = qg < 0.0 && (next - lambda).abs() <= opt.tol * lambda;
        if done {
            critical = Some((next, mode.clone()));
            break;
        }
        // −f shrinks about quadratically along the iteration: guess the next
        // shift from the last two values
        let guess = match history.len() {
            0 | 1 => 0.1 * mode.value.abs(),
            k => mode.value.abs() * (history[k - 1].1 / history[k - 2].1).abs().min(1.0),
        };
        lambda = next;
        mode = lowest(&mut pencil, lambda, 2, &sopt, Some(guess))?.swap_remove(0);
        history.push((lambda, mode.value));
        progress.update(
            solve as u64 + 1,
            &format!("lambda = {lambda:.8}, lowest eigenvalue {:.3e}", mode.value),
        );
    }
    progress.finish();
    let t_eig = t1.elapsed().as_secs_f64();

    let t2 = Instant::now();
    let mut check = None;
    if let (Some((lc, _)), true) = (&critical, opt.check_at_critical) {
        progress.start("buckling: check at the critical load", None);
        // same mesh (with `Inner` the scene's fine zone would move with τ)
        let (gi, go) = opt
            .scaling
            .tensions(lame.scene.gamma_in, lame.scene.gamma_out, *lc);
        let flat_c = lame.flat_state_under(&lame.edge_load(gi, go), &crate::progress::Silent)?;
        let (ac, gc) = z_blocks(lame, &flat_c.x)?;
        let mut pc = Pencil::new(&ac, &gc)?;
        let m = lowest(&mut pc, 1.0, 1, &sopt, None)?;
        if let Some((_, mode)) = &critical {
            let (_, qg) = pencil.split_quadratic(&mode.vector);
            check = Some(-m[0].value / (lc * qg));
        }
        progress.finish();
    }
    Ok(BucklingReport {
        nodes: lame.nnode(),
        dofs: a.nrows(),
        scaling: opt.scaling,
        critical_load_factor: critical.as_ref().map(|c| c.0),
        critical_tensions: critical.as_ref().map(|c| {
            opt.scaling
                .tensions(lame.scene.gamma_in, lame.scene.gamma_out, c.0)
        }),
        critical_mode: critical
            .as_ref()
            .map(|(_, m)| mode_shape(lame, &m.vector, m.value)),
        modes_at_load,
        history,
        check_at_critical: check,
        hessian_nnz,
        seconds: [t_assembly, t_eig, t2.elapsed().as_secs_f64()],
        factorizations: pencil.factorizations,
    })
}
