//! Memory-lean Newton–Krylov pieces for large Lamé scenes: exact
//! Hessian-vector products, a block preconditioner, the shifted Newton
//! direction by PCG, and the stability check by preconditioned Lanczos.
//!
//! **Products.** The exact Hessian of the whole model is assembled into
//! dsm's own sparse form ([`crate::sparse::SparseHessian`]: values plus a
//! node-blocked pattern, about 2–3 kB per node) and every product is a sparse
//! matrix–vector product with it. No factor of the full Hessian is formed:
//! its Cholesky fill (13–31 kB per node of peak memory with the direct
//! solver, `docs/README-lame.md`) is what limits [`super::relax`]'s direct
//! Newton to about 1 M nodes.
//!
//! **Preconditioner** `P = diag(K_in, H_zz + τI)`: the two diagonal blocks
//! of the Hessian with the membrane–wrinkle coupling dropped.
//! - `K_in`, the in-plane block at the flat state (membrane only: bending
//!   and substrate have no in-plane second derivatives at `z = 0`), factored
//!   once. It carries the stiff in-plane scale (`Y`, 10³–10⁵ times the
//!   out-of-plane one) that makes the full Hessian so badly conditioned, and
//!   changes by `O(γ/Y)` between the flat and the wrinkled states.
//! - `H_zz + τI`, the out-of-plane block at the current state (bending,
//!   substrate and the geometric stiffness of the current stresses:
//!   one degree of freedom per node, so its factor is about a ninth of the
//!   full one), shifted by the smallest value of the ×4 ladder that makes it
//!   factor, as the direct method shifts the full Hessian.
//!
//! **Direction.** `(H + τI) p = −g` by PCG ([`crate::linalg::pcg`]) with
//! relative tolerance `η = clamp(√max|g|, 1e-8, 0.1)` (an inexact Newton
//! forcing term: loose far away, superlinear convergence at the end). When
//! PCG meets negative curvature, `H + τI` is not positive definite (the
//! coupling can make it so although `H_zz + τI` is), and `τ` is raised ×4.
//! As in the direct method, the shift amplifies the unstable wrinkle modes
//! by `1/(λ + τ)`.
//!
//! **Stability check.** The lowest Ritz pairs of `H x = θ P x` by
//! preconditioned Lanczos ([`crate::linalg::pencil`], `P` from `H_zz` at the
//! state, unshifted when it factors): by Sylvester's law the number of
//! negative `θ` is the number of negative eigenvalues of `H`.
//!
//! **Flat state** ([`flat_state`]): the same in-plane Newton as
//! [`Lame::flat_state`], but each step factors only the in-plane block of
//! the Hessian assembled in the form above, not the free-DOF Hessian of the
//! full model with its own pattern (which made the flat state the memory
//! peak of a lean run: 13 kB per node).
//!
//! Everything runs on one thread in a fixed order, so the same inputs give
//! the same bits (the sparse factorisations use dsm's solver threads).

// `!(a < b)` deliberately treats NaN as failing the test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use faer::sparse::{SparseColMat, SymbolicSparseColMat};

use super::{FlatState, Lame};
use crate::cholesky::{self, Factor, Shifts, SymbolicCache};
use crate::error::{DsmError, Result, Status};
use crate::linalg::pcg::{pcg, PcgEnd, PcgOptions};
use crate::linalg::pencil::{lowest_pencil_pairs, PencilPair};
use crate::progress::Progress;
use crate::solve::linesearch::{strong_wolfe, WolfeParams};
use crate::solve::{dot, norms, Counter};
use crate::sparse::SparseHessian;

/// Not a free DOF.
const NONE: usize = usize::MAX;

/// A block of the full Hessian on a subset of the free DOFs: its pattern and,
/// per stored entry, the position in the full Hessian's values.
struct SubBlock {
    symbolic: SymbolicSparseColMat<usize>,
    gather: Vec<usize>,
}

impl SubBlock {
    /// The block of `hess` on the full DOFs `dofs` (increasing); `index[f]`
    /// is the block index of full DOF `f` or [`NONE`].
    fn new(hess: &SparseHessian, dofs: &[usize], index: &[usize]) -> Self {
        let p = hess.pattern();
        let (cp, ri) = (p.col_ptr(), p.row_idx());
        let mut col_ptr = Vec::with_capacity(dofs.len() + 1);
        col_ptr.push(0);
        let (mut row_idx, mut gather) = (Vec::new(), Vec::new());
        for &c in dofs {
            for k in cp[c]..cp[c + 1] {
                let r = index[ri[k]];
                if r != NONE {
                    row_idx.push(r);
                    gather.push(k);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let n = dofs.len();
        Self {
            symbolic: SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx),
            gather,
        }
    }

    /// The block's values taken from `hess`.
    fn matrix(&self, hess: &SparseHessian) -> SparseColMat<usize, f64> {
        let v = hess.values();
        SparseColMat::new(
            self.symbolic.clone(),
            self.gather.iter().map(|&k| v[k]).collect(),
        )
    }
}

/// The prestressed flat state (see the module docs): in-plane Newton with
/// every `z` fixed at 0, steps by the sparse Cholesky of the in-plane block,
/// a strong-Wolfe line search, and [`Lame::flat_state`]'s tolerance
/// (`max|g| <= 1e-10 max(γ_in, γ_out) h_inner`, at most 50 iterations).
pub fn flat_state(lame: &Lame, progress: &dyn Progress) -> Result<FlatState> {
    let t0 = std::time::Instant::now();
    progress.start("flat state (in-plane Newton, in-plane factor only)", None);
    let n = lame.nnode();
    let mut p = lame.loaded_problem(lame.model.clone(), lame.rest(), false)?;
    let all: Vec<usize> = (0..n).collect();
    p.fix_components(&all, &[2])?;
    let dofs = p.free_dofs().to_vec();
    let mut index = vec![NONE; 3 * n];
    for (b, &f) in dofs.iter().enumerate() {
        index[f] = b;
    }
    // the membrane alone: at z = 0 bending and substrate have no in-plane
    // second derivatives, and its pattern (1-ring) fills far less
    let mut hess = SparseHessian::try_new(lame.membrane.try_sparse_pattern()?)?;
    let block = SubBlock::new(&hess, &dofs, &index);
    drop(index);
    let symbolic = SymbolicCache::default();
    let sc = &lame.scene;
    let tol = 1e-10 * sc.gamma_in.max(sc.gamma_out) * sc.mesh.h_inner;
    let shifts = Shifts {
        zero_first: true,
        first: 1e-12,
        last: 1e-6,
    };
    let mut c = Counter {
        obj: &p,
        evaluations: 0,
    };
    let mut y = p.reference_free();
    let mut g = vec![0.0; y.len()];
    let mut f = c.eval(&y, &mut g)?;
    let mut iterations = 0;
    let wolfe = WolfeParams::new(0.9);
    while norms(&g).0 > tol && iterations < 50 {
        lame.membrane.hessian_sparse(&p.expand(&y)?, &mut hess)?;
        let k = block.matrix(&hess);
        let (llt, _) =
            cholesky::factor_shifted(&k, &shifts, Some(&symbolic), "the in-plane block")?;
        drop(k);
        let rhs: Vec<f64> = g.iter().map(|v| -v).collect();
        let dir = cholesky::solve(&llt, &rhs).ok_or_else(|| {
            DsmError::new(
                Status::NumericalFailure,
                "flat state: Newton step is not finite",
            )
        })?;
        drop(llt);
        let d0 = dot(&g, &dir);
        if !(d0 < 0.0) {
            break;
        }
        iterations += 1;
        match strong_wolfe(&mut c, &y, f, d0, &dir, 1.0, 1e20, &wolfe)? {
            Some(out) => {
                y = out.trial.x;
                f = out.trial.f;
                g = out.trial.g;
            }
            None => break,
        }
    }
    progress.finish();
    let grad_max = norms(&g).0;
    if grad_max > 1e4 * tol {
        return Err(DsmError::new(
            Status::NumericalFailure,
            format!(
                "flat state did not converge: max |g| = {grad_max:.3e} after {iterations} iterations"
            ),
        ));
    }
    let x = p.expand(&y)?;
    Ok(FlatState {
        total_energy: lame.total_energy(&x)?,
        x,
        iterations,
        grad_max,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Exact Hessian products and the block preconditioner of a Lamé scene's
/// [`Lame::problem`] (free DOFs), see the module docs.
pub struct LeanHessian<'a> {
    lame: &'a Lame,
    /// Full index of every free DOF.
    free: Vec<usize>,
    hess: SparseHessian,
    /// Free index of every in-plane free DOF (block order) and of every `z`.
    in_free: Vec<usize>,
    z_free: Vec<usize>,
    z_block: SubBlock,
    z_symbolic: SymbolicCache,
    k_in: Factor,
    z_factor: Option<Factor>,
    /// Shift of the current `z` factor.
    z_shift: f64,
    /// `1e-9 max|H_ii|` at the last assembly (smallest nonzero shift).
    tau_min: f64,
    /// Numeric Cholesky factorisations (all blocks).
    pub factorizations: usize,
    /// Hessian-vector products (PCG and Lanczos).
    products: std::cell::Cell<usize>,
    /// Symmetric block Gauss–Seidel instead of block Jacobi.
    pub coupled: bool,
}

impl<'a> LeanHessian<'a> {
    /// Builds the Hessian storage and factors `K_in` at the flat state `flat`
    /// (full coordinates, `z = 0`).
    pub fn new(lame: &'a Lame, flat: &[f64]) -> Result<Self> {
        let p = &lame.problem;
        let free = p.free_dofs().to_vec();
        let ndof = 3 * lame.nnode();
        let mut slot = vec![NONE; ndof];
        for (k, &f) in free.iter().enumerate() {
            slot[f] = k;
        }
        // in-plane free DOFs, in increasing full order; K_in from the
        // membrane alone (bending and substrate add nothing in-plane at z = 0)
        let in_full: Vec<usize> = free.iter().copied().filter(|f| f % 3 != 2).collect();
        let mut in_index = vec![NONE; ndof];
        for (b, &f) in in_full.iter().enumerate() {
            in_index[f] = b;
        }
        let in_free = in_full.iter().map(|&f| slot[f]).collect();
        let k_in_matrix = {
            let mut mh = SparseHessian::try_new(lame.membrane.try_sparse_pattern()?)?;
            lame.membrane.hessian_sparse(flat, &mut mh)?;
            SubBlock::new(&mh, &in_full, &in_index).matrix(&mh)
        };
        drop(in_index);
        let shifts = Shifts {
            zero_first: true,
            first: 1e-12,
            last: 1e-6,
        };
        let (k_in, _) =
            cholesky::factor_shifted(&k_in_matrix, &shifts, None, "the in-plane block")?;
        drop(k_in_matrix);
        let mut hess = SparseHessian::try_new(lame.model.try_sparse_pattern()?)?;
        lame.model.hessian_sparse(flat, &mut hess)?;
        let z_full: Vec<usize> = (0..lame.nnode()).map(|i| 3 * i + 2).collect();
        let mut z_index = vec![NONE; ndof];
        for (b, &f) in z_full.iter().enumerate() {
            z_index[f] = b;
        }
        let z_free = z_full
            .iter()
            .map(|&f| match slot[f] {
                NONE => Err(DsmError::new(
                    Status::Internal,
                    "lean relaxation: a z DOF is fixed",
                )),
                k => Ok(k),
            })
            .collect::<Result<Vec<_>>>()?;
        let z_block = SubBlock::new(&hess, &z_full, &z_index);
        Ok(Self {
            lame,
            free,
            hess,
            in_free,
            z_free,
            z_block,
            z_symbolic: SymbolicCache::default(),
            k_in,
            z_factor: None,
            z_shift: 0.0,
            tau_min: 0.0,
            factorizations: 1,
            products: std::cell::Cell::new(0),
            coupled: true,
        })
    }

    /// Hessian-vector products so far (PCG and Lanczos).
    pub fn products(&self) -> usize {
        self.products.get()
    }

    /// Number of free DOFs.
    pub fn dim(&self) -> usize {
        self.free.len()
    }

    /// Assembles the exact Hessian at free DOFs `y`.
    pub fn assemble(&mut self, y: &[f64]) -> Result<()> {
        let x = self.lame.problem.expand(y)?;
        self.lame.model.hessian_sparse(&x, &mut self.hess)?;
        let p = self.hess.pattern();
        let (cp, ri) = (p.col_ptr(), p.row_idx());
        let v = self.hess.values();
        let mut dmax = 0.0f64;
        for c in 0..cp.len() - 1 {
            for k in cp[c]..cp[c + 1] {
                if ri[k] == c {
                    dmax = dmax.max(v[k].abs());
                }
            }
        }
        self.tau_min = 1e-9 * dmax.max(1e-300);
        self.z_factor = None;
        Ok(())
    }

    /// `out = (H + shift I) v` on the free DOFs.
    pub fn apply(&self, v: &[f64], shift: f64, out: &mut [f64]) {
        let n = self.hess.pattern().ndof();
        let mut full = vec![0.0; n];
        for (k, &f) in self.free.iter().enumerate() {
            full[f] = v[k];
        }
        let mut hv = vec![0.0; n];
        self.hess.mul_vec(&full, &mut hv);
        for (k, &f) in self.free.iter().enumerate() {
            out[k] = hv[f] + shift * v[k];
        }
        self.products.set(self.products.get() + 1);
    }

    /// Factors `H_zz + shift I` (the current assembly); false when it is
    /// not positive definite.
    fn factor_z(&mut self, shift: f64) -> Result<bool> {
        let m = self.z_block.matrix(&self.hess);
        self.z_symbolic.get(&m)?;
        self.factorizations += 1;
        self.z_factor = cholesky::factor(&m, shift, Some(&self.z_symbolic));
        self.z_shift = shift;
        Ok(self.z_factor.is_some())
    }

    /// The smallest shift of the ladder `0, tau_min, ×4, …` from `start`
    /// (0 when below `tau_min`) with `H_zz + shift I` positive definite; the
    /// factor is kept.
    fn factor_z_ladder(&mut self, start: f64) -> Result<f64> {
        let mut trial = if start < self.tau_min { 0.0 } else { start };
        loop {
            if self.factor_z(trial)? {
                return Ok(trial);
            }
            trial = if trial == 0.0 {
                self.tau_min
            } else {
                4.0 * trial
            };
            if trial > 1e12 * self.tau_min {
                return Err(DsmError::new(
                    Status::NumericalFailure,
                    "lean relaxation: no positive-definite shift of the z block found",
                ));
            }
        }
    }

    /// `out = P⁻¹ r` with the current `z` factor: block Jacobi, or with
    /// `coupled` the symmetric block Gauss–Seidel sweep (in-plane, `z`,
    /// in-plane) that also carries the membrane coupling `H_uz`.
    fn precondition(&self, r: &[f64], out: &mut [f64]) -> Result<()> {
        let z_factor = self
            .z_factor
            .as_ref()
            .ok_or_else(|| DsmError::new(Status::Internal, "lean relaxation: no z factor"))?;
        let failed = || {
            DsmError::new(
                Status::NumericalFailure,
                "lean relaxation: preconditioner solve is not finite",
            )
        };
        let solve_in = |r: &[f64], out: &mut [f64]| -> Result<()> {
            let rin: Vec<f64> = self.in_free.iter().map(|&k| r[k]).collect();
            let sin = cholesky::solve(&self.k_in, &rin).ok_or_else(failed)?;
            for (&k, v) in self.in_free.iter().zip(sin) {
                out[k] = v;
            }
            Ok(())
        };
        let solve_z = |r: &[f64], out: &mut [f64]| -> Result<()> {
            let rz: Vec<f64> = self.z_free.iter().map(|&k| r[k]).collect();
            let sz = cholesky::solve(z_factor, &rz).ok_or_else(failed)?;
            for (&k, v) in self.z_free.iter().zip(sz) {
                out[k] = v;
            }
            Ok(())
        };
        if !self.coupled {
            solve_in(r, out)?;
            return solve_z(r, out);
        }
        let n = r.len();
        // forward: a = K⁻¹ r_u, b = Z⁻¹ (r_z − H_zu a)
        let mut a = vec![0.0; n];
        solve_in(r, &mut a)?;
        let mut t = vec![0.0; n];
        self.apply(&a, 0.0, &mut t);
        let mut rz = r.to_vec();
        for &k in &self.z_free {
            rz[k] -= t[k];
        }
        out.iter_mut().for_each(|o| *o = 0.0);
        solve_z(&rz, out)?;
        // backward: a = K⁻¹ (r_u − H_uz b)
        let mut b = vec![0.0; n];
        for &k in &self.z_free {
            b[k] = out[k];
        }
        self.apply(&b, 0.0, &mut t);
        let mut ru = r.to_vec();
        for &k in &self.in_free {
            ru[k] -= t[k];
        }
        solve_in(&ru, out)
    }

    /// The shifted Newton direction at the assembled state with gradient `g`:
    /// `(H + τI) p = −g` by PCG, `τ` from `previous / 4` up the ladder (see
    /// the module docs). Returns `(p, τ, PCG iterations)`.
    pub fn direction(
        &mut self,
        g: &[f64],
        previous: f64,
        max_pcg: usize,
    ) -> Result<(Vec<f64>, f64, usize)> {
        let gmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let opt = PcgOptions {
            rel_tol: gmax.sqrt().clamp(1e-8, 0.1),
            max_iterations: max_pcg,
        };
        let b: Vec<f64> = g.iter().map(|v| -v).collect();
        let mut tau = self.factor_z_ladder(previous / 4.0)?;
        let mut total = 0;
        loop {
            let this = &*self;
            let res = pcg(
                &b,
                |v, out| {
                    this.apply(v, tau, out);
                    Ok(())
                },
                |r, out| this.precondition(r, out),
                &opt,
            )?;
            total += res.iterations;
            if res.end != PcgEnd::NegativeCurvature {
                return Ok((res.x, tau, total));
            }
            let next = if tau == 0.0 { self.tau_min } else { 4.0 * tau };
            if next > 1e12 * self.tau_min {
                return Err(DsmError::new(
                    Status::NumericalFailure,
                    "lean relaxation: no positive-definite shift of the Hessian found",
                ));
            }
            tau = self.factor_z_ladder(next)?;
        }
    }

    /// The shifted Hessian's preconditioned step `P⁻¹(−g)` with the `z` block
    /// at the assembled state shifted from `previous / 4` up the ladder (the
    /// initial matrix of preconditioned L-BFGS). Returns the shift.
    pub fn refresh_preconditioner(&mut self, previous: f64) -> Result<f64> {
        self.factor_z_ladder(previous / 4.0)
    }

    /// `out = P⁻¹ r` (after [`LeanHessian::refresh_preconditioner`] or
    /// [`LeanHessian::direction`]).
    pub fn apply_preconditioner(&self, r: &[f64], out: &mut [f64]) -> Result<()> {
        self.precondition(r, out)
    }

    /// The `count` lowest Ritz pairs of `H x = θ P x` at free DOFs `y` after
    /// at most `steps` Lanczos steps (`P` from `H_zz` at `y`, shifted only
    /// if it does not factor).
    pub fn lowest_pairs(
        &mut self,
        y: &[f64],
        steps: usize,
        count: usize,
    ) -> Result<Vec<PencilPair>> {
        self.assemble(y)?;
        self.factor_z_ladder(0.0)?;
        let this = &*self;
        lowest_pencil_pairs(
            this.dim(),
            steps,
            count,
            1e-3,
            |v, out| {
                this.apply(v, 0.0, out);
                Ok(())
            },
            |r, out| this.precondition(r, out),
        )
    }
}
