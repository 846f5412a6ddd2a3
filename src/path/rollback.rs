//! Divergence guard for path relaxations.
//!
//! A force-driven L-BFGS or FIRE stepper on a non-conservative NEB or string
//! force can run away on stiff shells: the largest force component grows by
//! orders of magnitude, or an image is crushed until its energy overflows.
//! `Rollback` remembers the state with the smallest force seen so far. The
//! run has diverged when
//! - the highest image energy rises above the initial band's highest energy by
//!   more than `energy_margin ×` the initial barrier (a relaxation lowers the
//!   band; climbing raises the top image only to the saddle, which lies below
//!   a band that crosses the ridge),
//! - the largest force component exceeds `growth ×` the best so far (off by
//!   default: a nearly converged band has harmless force jumps of 100× when
//!   the climbing image or a tangent switches, a band leaving an unstable
//!   symmetric path sees its force grow for a while, and a force L-BFGS band
//!   on a shell bounces by 1000× and still converges — halving its step at
//!   each bounce froze it),
//! - an evaluation gives a non-finite value (an image was crushed), or
//! - no new best force appeared for `patience` iterations (stagnation; off by
//!   default).
//!
//! Then the variables go back to the best state, the stepper forgets its
//! history and its step cap is multiplied by `shrink`. After `max_rollbacks`
//! rollbacks the relaxation gives up (and reports "not converged").

use super::Stepper;

/// Options of the divergence guard (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollbackOptions {
    /// Roll back when the largest image energy exceeds the initial one by more
    /// than this many initial barriers (> 0; default 1). `f64::INFINITY`
    /// disables the energy test.
    pub energy_margin: f64,
    /// Roll back when the largest force component exceeds `growth ×` the best
    /// seen so far (> 1; default `f64::INFINITY`: off).
    pub growth: f64,
    /// Roll back when no new best force appeared for this many iterations
    /// (default `usize::MAX`: off. A noisy force L-BFGS band can go thousands
    /// of iterations without a new best force and still converge, and halving
    /// its step at every such rollback freezes it).
    pub patience: usize,
    /// Give up after this many rollbacks (default 20; 0 disables the guard's
    /// rollbacks, so the first divergence ends the run).
    pub max_rollbacks: usize,
    /// Factor applied to the step cap at every rollback (in (0, 1]; default 0.5).
    pub shrink: f64,
}

impl Default for RollbackOptions {
    fn default() -> Self {
        Self {
            energy_margin: 1.0,
            growth: f64::INFINITY,
            patience: usize::MAX,
            max_rollbacks: 20,
            shrink: 0.5,
        }
    }
}

impl RollbackOptions {
    /// True when the options are usable (energy_margin > 0, growth > 1, shrink in (0, 1]).
    pub fn is_valid(&self) -> bool {
        self.energy_margin > 0.0 && self.growth > 1.0 && self.shrink > 0.0 && self.shrink <= 1.0
    }

    /// No rollbacks at all: the driver runs to its iteration limit, or stops
    /// at the first non-finite evaluation (and reports the best band).
    pub fn disabled() -> Self {
        Self {
            energy_margin: f64::INFINITY,
            growth: f64::INFINITY,
            patience: usize::MAX,
            max_rollbacks: 0,
            shrink: 1.0,
        }
    }
}

/// What the driver should do after [`Rollback::check`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// Keep stepping from the current state.
    Continue,
    /// The variables were reset to the best state: re-evaluate before stepping.
    RolledBack,
    /// Too many rollbacks: stop, not converged.
    GiveUp,
}

/// The guard's state (best variables and force, counters).
pub(crate) struct Rollback {
    opt: RollbackOptions,
    best_x: Vec<f64>,
    best_f: f64,
    since_best: usize,
    rollbacks: usize,
    ceiling: f64,
}

impl Rollback {
    pub(crate) fn new(x: &[f64], opt: RollbackOptions) -> Self {
        Self {
            opt,
            best_x: x.to_vec(),
            best_f: f64::INFINITY,
            since_best: 0,
            rollbacks: 0,
            ceiling: f64::INFINITY,
        }
    }

    /// Sets the energy ceiling from the first band: `e_top` is its highest
    /// energy, `e_end` the lower end state's energy.
    pub(crate) fn set_ceiling(&mut self, e_top: f64, e_end: f64) {
        let barrier = (e_top - e_end).abs().max(f64::MIN_POSITIVE);
        self.ceiling = e_top + self.opt.energy_margin * barrier;
    }

    /// True once [`Rollback::set_ceiling`] was called.
    pub(crate) fn has_ceiling(&self) -> bool {
        self.ceiling < f64::INFINITY || self.opt.energy_margin.is_infinite()
    }

    /// Number of rollbacks so far.
    pub(crate) fn rollbacks(&self) -> usize {
        self.rollbacks
    }

    /// Forgets the best force (the force law changed, e.g. the climbing image
    /// switched on); the current `x` becomes the fallback state.
    pub(crate) fn restart(&mut self, x: &[f64]) {
        self.best_x.copy_from_slice(x);
        self.best_f = f64::INFINITY;
        self.since_best = 0;
    }

    /// True when a band whose highest energy is `emax` is above the ceiling.
    pub(crate) fn above_ceiling(&self, emax: f64) -> bool {
        !(emax <= self.ceiling)
    }

    /// Overwrites `x` with the best state seen (the initial one if none was finite).
    pub(crate) fn restore_best(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.best_x);
    }

    /// Judges the state `x` with largest force component and highest image
    /// energy `(fmax, emax)` (`None` when the evaluation produced a non-finite
    /// value). On a rollback `x` is overwritten with the best state and
    /// `stepper` is reset with a smaller step cap.
    pub(crate) fn check(
        &mut self,
        x: &mut [f64],
        state: Option<(f64, f64)>,
        stepper: &mut Stepper,
    ) -> Verdict {
        let diverged = match state {
            Some((_, e)) if e > self.ceiling => true,
            Some((f, _)) if f.is_finite() => {
                if f < self.best_f {
                    self.best_f = f;
                    self.best_x.copy_from_slice(x);
                    self.since_best = 0;
                    false
                } else {
                    self.since_best += 1;
                    f > self.opt.growth * self.best_f || self.since_best > self.opt.patience
                }
            }
            _ => true,
        };
        if !diverged {
            return Verdict::Continue;
        }
        if self.rollbacks >= self.opt.max_rollbacks || !self.best_f.is_finite() {
            return Verdict::GiveUp;
        }
        self.rollbacks += 1;
        self.since_best = 0;
        x.copy_from_slice(&self.best_x);
        stepper.reset();
        stepper.scale_max_step(self.opt.shrink);
        Verdict::RolledBack
    }
}
