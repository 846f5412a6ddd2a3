//! Sparse LU solves of (possibly indefinite) Hessians: the Newton steps of
//! saddle refinement and eigenvector following, where a Cholesky factor
//! does not exist. The symbolic factorisation is reused while the pattern
//! stays the same.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, NumericLu, SymbolicLu};
use faer::sparse::SparseColMat;
use faer::Conj;

/// Sparse LU solves of Hessians that share a sparsity pattern: the symbolic
/// factorisation is kept and reused while the pattern stays.
#[derive(Default)]
pub(crate) struct LuSolver {
    symbolic: Option<(Vec<usize>, Vec<usize>, SymbolicLu<usize>)>,
}

/// `h⁻¹ rhs` through the numeric LU of `h` with `symbolic` (the crate's solver
/// parallelism, [`crate::cholesky::solver_par`]); `None` on failure.
fn lu_solve(
    symbolic: &SymbolicLu<usize>,
    h: &SparseColMat<usize, f64>,
    rhs: &[f64],
) -> Option<Vec<f64>> {
    let par = crate::cholesky::solver_par();
    let mut numeric = NumericLu::<usize, f64>::new();
    let req = symbolic.factorize_numeric_lu_scratch::<f64>(par, Default::default());
    let mut buf = MemBuffer::try_new(req).ok()?;
    let lu = symbolic
        .factorize_numeric_lu(
            &mut numeric,
            h.as_ref(),
            par,
            MemStack::new(&mut buf),
            Default::default(),
        )
        .ok()?;
    let mut y = faer::Mat::<f64>::from_fn(rhs.len(), 1, |i, _| rhs[i]);
    let req = symbolic.solve_in_place_scratch::<f64>(1, par);
    let mut buf = MemBuffer::try_new(req).ok()?;
    lu.solve_in_place_with_conj(Conj::No, y.as_mut(), par, MemStack::new(&mut buf));
    let y: Vec<f64> = (0..rhs.len()).map(|i| y[(i, 0)]).collect();
    y.iter().all(|v| v.is_finite()).then_some(y)
}

impl LuSolver {
    /// `h⁻¹ rhs` (`h` square, `rhs` of its size); `None` when the
    /// factorisation fails or the solution is not finite.
    pub(crate) fn solve(&mut self, h: &SparseColMat<usize, f64>, rhs: &[f64]) -> Option<Vec<f64>> {
        let sym = h.symbolic();
        let same = self.symbolic.as_ref().is_some_and(|(cp, ri, _)| {
            cp.as_slice() == sym.col_ptr() && ri.as_slice() == sym.row_idx()
        });
        if !same {
            let s = factorize_symbolic_lu(sym, Default::default()).ok()?;
            self.symbolic = Some((sym.col_ptr().to_vec(), sym.row_idx().to_vec(), s));
        }
        let (_, _, s) = self.symbolic.as_ref()?;
        lu_solve(s, h, rhs)
    }
}
