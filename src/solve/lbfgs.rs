//! Limited-memory BFGS (thesis Box 3.2; Nocedal & Wright Algorithm 7.5): the
//! two-loop recursion with `H_k^0 = (s·y / y·y) I`, memory `m`, and a
//! strong-Wolfe line search (`c2 = 0.9`).

// `!(a > b)` deliberately rejects NaN; index loops mirror the formulas.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use std::collections::VecDeque;

use super::linesearch::{strong_wolfe, WolfeParams};
use super::{
    check_start, dot, Counter, MinResult, Objective, Stagnation, StopCriteria, StopReason,
};
use crate::error::{DsmError, Result};

/// Correction pairs `(s, y, 1 / s·y)` of an L-BFGS memory, oldest first.
pub(crate) type Pairs = VecDeque<(Vec<f64>, Vec<f64>, f64)>;

/// `H g` by the two-loop recursion (Nocedal & Wright Algorithm 7.4) over
/// `pairs` with the initial inverse Hessian `H_0 = gamma I`.
pub(crate) fn two_loop(pairs: &Pairs, g: &[f64], gamma: f64) -> Vec<f64> {
    two_loop_with(pairs, g, &mut |q| q.iter_mut().for_each(|v| *v *= gamma))
}

/// `H g` by the two-loop recursion with the initial inverse Hessian `H_0`
/// applied in place by `h0` (e.g. a preconditioner).
pub(crate) fn two_loop_with(pairs: &Pairs, g: &[f64], h0: &mut dyn FnMut(&mut [f64])) -> Vec<f64> {
    let mut q = g.to_vec();
    let mut alphas = Vec::with_capacity(pairs.len());
    for (s, y, rho) in pairs.iter().rev() {
        let a = rho * dot(s, &q);
        q.iter_mut().zip(y).for_each(|(qi, yi)| *qi -= a * yi);
        alphas.push(a);
    }
    h0(&mut q);
    for ((s, y, rho), a) in pairs.iter().zip(alphas.iter().rev()) {
        let b = rho * dot(y, &q);
        q.iter_mut().zip(s).for_each(|(qi, si)| *qi += (a - b) * si);
    }
    q
}

/// Options of [`minimize`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LbfgsOptions {
    /// Number of stored correction pairs `m` (default 10, at least 1).
    pub memory: usize,
    /// Largest allowed change of any variable in one step (default `inf`);
    /// caps the line search's step length like LAMMPS `dmax`.
    pub max_step: f64,
    /// Line-search parameters (default `c1 = 1e-4`, `c2 = 0.9`).
    pub wolfe: WolfeParams,
    /// Stop criteria.
    pub stop: StopCriteria,
}

impl Default for LbfgsOptions {
    fn default() -> Self {
        Self {
            memory: 10,
            max_step: f64::INFINITY,
            wolfe: WolfeParams::new(0.9),
            stop: StopCriteria::default(),
        }
    }
}

/// Minimises `obj` from `x0` with L-BFGS. `x0` is not modified.
pub fn minimize(obj: &dyn Objective, x0: &[f64], opt: &LbfgsOptions) -> Result<MinResult> {
    check_start(obj, x0)?;
    opt.stop.validate()?;
    if opt.memory == 0 || !(opt.max_step > 0.0) {
        return Err(DsmError::invalid(format!(
            "L-BFGS needs memory >= 1 and max_step > 0 (got {}, {})",
            opt.memory, opt.max_step
        )));
    }
    let n = obj.dim();
    let mut c = Counter {
        obj,
        evaluations: 0,
    };
    let mut x = x0.to_vec();
    let mut g = vec![0.0; n];
    let mut f = c.eval(&x, &mut g)?;
    let mut stagnation = Stagnation::new(f, &g);
    let mut pairs: VecDeque<(Vec<f64>, Vec<f64>, f64)> = VecDeque::new();
    let mut iterations = 0;
    let finish = |x, f, g, it, ev, reason| MinResult {
        x,
        energy: f,
        gradient: g,
        iterations: it,
        evaluations: ev,
        reason,
    };
    loop {
        if let Some(r) = opt.stop.before_step(&g, iterations, c.evaluations) {
            return Ok(finish(x, f, g, iterations, c.evaluations, r));
        }
        // two-loop recursion: p = -H g
        let gamma = match pairs.back() {
            Some((s, y, _)) => dot(s, y) / dot(y, y),
            None => 1.0 / super::norms(&g).1.max(1e-300),
        };
        let mut p: Vec<f64> = two_loop(&pairs, &g, gamma).iter().map(|v| -v).collect();
        let mut d0 = dot(&g, &p);
        if !(d0 < 0.0) {
            pairs.clear();
            p = g
                .iter()
                .map(|v| -v / super::norms(&g).1.max(1e-300))
                .collect();
            d0 = dot(&g, &p);
        }
        let pmax = super::norms(&p).0;
        let alpha_max = (opt.max_step / pmax).min(1e20);
        let ls = strong_wolfe(&mut c, &x, f, d0, &p, 1.0, alpha_max, &opt.wolfe)?;
        iterations += 1;
        let Some(out) = ls else {
            if !pairs.is_empty() {
                pairs.clear(); // retry once along steepest descent
                continue;
            }
            return Ok(finish(
                x,
                f,
                g,
                iterations,
                c.evaluations,
                StopReason::LineSearchFailed,
            ));
        };
        let t = out.trial;
        let s: Vec<f64> = t.x.iter().zip(&x).map(|(a, b)| a - b).collect();
        let y: Vec<f64> = t.g.iter().zip(&g).map(|(a, b)| a - b).collect();
        let sy = dot(&s, &y);
        if sy > 1e-12 * super::norms(&s).1 * super::norms(&y).1 && sy > 0.0 {
            if pairs.len() == opt.memory {
                pairs.pop_front();
            }
            pairs.push_back((s, y, 1.0 / sy));
        }
        let f_old = f;
        (x, f, g) = (t.x, t.f, t.g);
        if opt.stop.energy_met(f_old, f) {
            return Ok(finish(
                x,
                f,
                g,
                iterations,
                c.evaluations,
                StopReason::EnergyChange,
            ));
        }
        if stagnation.stalled(f, &g) {
            return Ok(finish(
                x,
                f,
                g,
                iterations,
                c.evaluations,
                StopReason::Stagnated,
            ));
        }
    }
}

/// L-BFGS on a force field without a line search (the scheme of ASE's `LBFGS`
/// optimizer, used for NEB and string relaxations where the force is not a
/// gradient): the two-loop recursion on `g = −F` with `H_0 = (s·y / y·y) I`,
/// pairs with `s·y <= 0` skipped, memory cleared when the step would go against
/// the force or the largest force component grew more than fourfold, and every
/// step scaled so its largest component is `<= max_step`. After a memory clear
/// the last curvature scale `s·y / y·y` sets the first step (a full `max_step`
/// steepest-descent step near convergence would undo it).
#[derive(Clone, Debug)]
pub struct ForceLbfgs {
    memory: usize,
    max_step: f64,
    pairs: VecDeque<(Vec<f64>, Vec<f64>, f64)>,
    prev: Option<(Vec<f64>, Vec<f64>)>,
    /// Last curvature scale `s·y / y·y`, kept across memory resets so a restart
    /// takes a step of the right size instead of a full `max_step`.
    gamma0: Option<f64>,
}

impl ForceLbfgs {
    /// A fresh optimizer with `memory >= 1` pairs and step cap `max_step > 0`.
    pub fn new(memory: usize, max_step: f64) -> Result<Self> {
        if memory == 0 || !(max_step > 0.0 && max_step.is_finite()) {
            return Err(DsmError::invalid(format!(
                "force L-BFGS needs memory >= 1 and finite max_step > 0 (got {memory}, {max_step})"
            )));
        }
        Ok(Self {
            memory,
            max_step,
            pairs: VecDeque::new(),
            prev: None,
            gamma0: None,
        })
    }

    /// Forgets the curvature pairs (e.g. after the variables were remapped).
    pub fn reset(&mut self) {
        self.pairs.clear();
        self.prev = None;
    }

    /// Multiplies the step cap and the remembered curvature scale by `factor`
    /// (> 0), e.g. 0.5 after a rollback.
    pub fn scale_max_step(&mut self, factor: f64) {
        if factor > 0.0 && factor.is_finite() {
            self.max_step *= factor;
            if let Some(g) = self.gamma0.as_mut() {
                *g *= factor;
            }
        }
    }

    /// Current step cap (length units).
    pub fn max_step(&self) -> f64 {
        self.max_step
    }

    /// Keeps the stored pairs but skips the pair spanning the next step (call
    /// after the variables were moved by something other than [`ForceLbfgs::step`]).
    pub fn forget_last(&mut self) {
        self.prev = None;
    }

    /// One step: updates the memory from the previous `(x, f)` and moves `x` along `H F`.
    pub fn step(&mut self, x: &mut [f64], f: &[f64]) {
        if let Some((_, fp)) = &self.prev {
            // the last step overshot badly: forget the curvature model
            if super::norms(f).0 > 4.0 * super::norms(fp).0 {
                self.pairs.clear();
                self.prev = None;
            }
        }
        if let Some((xp, fp)) = self.prev.take() {
            let s: Vec<f64> = x.iter().zip(&xp).map(|(a, b)| a - b).collect();
            let y: Vec<f64> = fp.iter().zip(f).map(|(a, b)| a - b).collect();
            let sy = dot(&s, &y);
            if sy > 0.0 {
                if self.pairs.len() == self.memory {
                    self.pairs.pop_front();
                }
                self.pairs.push_back((s, y, 1.0 / sy));
            }
        }
        let gamma = match (self.pairs.back(), self.gamma0) {
            (Some((s, y, _)), _) => {
                let g = dot(s, y) / dot(y, y);
                self.gamma0 = Some(g);
                g
            }
            (None, Some(g)) => g,
            (None, None) => {
                let fmax = super::norms(f).0;
                if fmax > 0.0 {
                    self.max_step / fmax
                } else {
                    0.0
                }
            }
        };
        let g: Vec<f64> = f.iter().map(|v| -v).collect();
        let mut p: Vec<f64> = two_loop(&self.pairs, &g, gamma)
            .iter()
            .map(|v| -v)
            .collect();
        if !(dot(&p, f) > 0.0) {
            self.pairs.clear();
            let fmax = super::norms(f).0.max(1e-300);
            let scale = self.gamma0.unwrap_or(self.max_step / fmax);
            p = f.iter().map(|v| v * scale).collect();
        }
        let pmax = super::norms(&p).0;
        let scale = if pmax > self.max_step {
            self.max_step / pmax
        } else {
            1.0
        };
        self.prev = Some((x.to_vec(), f.to_vec()));
        for (xi, pi) in x.iter_mut().zip(&p) {
            *xi += scale * pi;
        }
    }
}
