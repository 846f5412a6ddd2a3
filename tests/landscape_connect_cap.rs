//! The connection engine on a shell: a coarse bistable spherical cap
//! (thesis §3.3; λ_d = 6, 5 rings), two minima (natural and inverted) and
//! the snap-through saddle. A `System` for the cap is written here from the
//! scene's public API. Oracles: the transition state has index 1 by a dense
//! eigen-decomposition of the exact Hessian, and its energy equals the
//! barrier of the scene's own transition pipeline (`cap::run`: NEB and the
//! string method with a climbing image, an independent computation).

mod connect_common;
use connect_common::{dense_index, tmp_db};

use dsm::landscape::connect::{
    Analytic, BandMethod, ConnectOptions, Connector, Relaxed, Stop, System, Tolerances,
};
use dsm::landscape::{Database, Minimum, StateKind};
use dsm::linalg::precond::{Preconditioner, ShiftedCholesky};
use dsm::path::hybrid::{index_check_with, HybridOptions, IndexOptions};
use dsm::path::string::StringOptions;
use dsm::path::{linear_path, PathOptimizer, RollbackOptions};
use dsm::progress::Silent;
use dsm::scenes::cap::{self, Cap, CapScene};
use dsm::solve::Objective;

struct CapSystem<'a> {
    cap: &'a Cap,
    /// Energy unit of `energy_r`: E t³.
    scale: f64,
}

impl System for CapSystem<'_> {
    fn objective(&self) -> &dyn Objective {
        &self.cap.problem
    }
    fn relax(&self, x: &[f64]) -> dsm::Result<Relaxed> {
        let r = self.cap.minimise(x)?;
        let minimum = r.converged() && {
            let t = ShiftedCholesky::new(&self.cap.problem, &r.x)?;
            let c = index_check_with(
                &self.cap.problem,
                &r.x,
                None,
                &IndexOptions::default(),
                Some(&t),
            )?;
            c.index == 0 && c.resolved
        };
        Ok(Relaxed {
            x: r.x,
            energy: r.energy,
            minimum,
        })
    }
    fn align(&self, reference: &[f64], x: &[f64]) -> dsm::Result<(f64, Vec<f64>)> {
        Analytic::new(&self.cap.problem).align(reference, x)
    }
    fn describe(&self, x: &[f64], energy: f64) -> dsm::Result<Minimum> {
        let label = if self.cap.apex_z(x)? > 0.0 {
            "natural"
        } else {
            "inverted"
        };
        Ok(Minimum::new(energy / self.scale, energy, label))
    }
    fn energy_r(&self, energy: f64) -> f64 {
        energy / self.scale
    }
    fn tolerances(&self) -> Tolerances {
        Tolerances {
            energy_r: 1e-6,
            distance: 1e-3 * self.cap.thickness,
        }
    }
    fn band_images(&self) -> usize {
        9
    }
    fn initial_band(&self, a: &[f64], b: &[f64], images: usize) -> dsm::Result<Vec<Vec<f64>>> {
        let mut band = linear_path(a, b, images - 1)?;
        self.cap.break_symmetry(&mut band);
        Ok(band)
    }
    fn push_off(&self) -> f64 {
        0.5 * self.cap.thickness
    }
    fn preconditioner(&self, x: &[f64]) -> dsm::Result<Option<Box<dyn Preconditioner + '_>>> {
        Ok(Some(Box::new(ShiftedCholesky::new(&self.cap.problem, x)?)))
    }
}

#[test]
fn connects_the_natural_and_inverted_cap_through_the_snap_through_saddle() {
    let scene = CapScene {
        rings: 5,
        steps: 20,
        images: 8,
        lambda_d: 6.0,
        ..CapScene::default()
    };
    let (cap, report) = cap::run(&scene, &Silent).unwrap();
    let pipeline_barrier = report.transition.as_ref().unwrap().barrier().unwrap();
    let t = cap.thickness;
    let sys = CapSystem {
        cap: &cap,
        scale: cap.scene.young * t.powi(3),
    };
    let tol = 100.0 * cap.gtol();
    let opt = ConnectOptions {
        band: BandMethod::String(StringOptions {
            tol: 20.0 * cap.gtol(),
            climbing: false,
            max_iterations: 3000,
            optimizer: PathOptimizer::Newton {
                max_step: t,
                refresh: 1,
            },
            progress: false,
            rollback: RollbackOptions {
                patience: 300,
                ..Default::default()
            },
            ..Default::default()
        }),
        saddle: HybridOptions {
            tol,
            max_uphill: 0.5 * t,
            min_uphill: 1e-4 * t,
            tangent_max_step: 0.5 * t,
            ..Default::default()
        },
        ..Default::default()
    };
    let dir = tmp_db("cap");
    let mut db = Database::open_or_create(&dir).unwrap();
    let mut c = Connector::new(&sys, &mut db, opt, &Silent).unwrap();
    let (a, _) = c.add_minimum(&cap.natural()).unwrap().unwrap();
    let (b, _) = c.add_minimum(&report.release.state).unwrap().unwrap();
    assert_ne!(a, b);
    let rep = c.connect(a, b).unwrap();
    assert_eq!(rep.stop, Stop::Connected, "{:?}", rep.attempts);
    drop(c);
    assert_eq!(db.minima()[a].label, "natural");
    assert_eq!(db.minima()[b].label, "inverted");
    let e_natural = db.minima()[a].energy;
    for ts in db.transition_states() {
        let x = db
            .load_coordinates(StateKind::TransitionState, ts.id)
            .unwrap();
        let h = cap.problem.hessian(&x).unwrap().to_dense();
        let n = h.nrows();
        let hd = nalgebra::DMatrix::from_fn(n, n, |i, j| 0.5 * (h[(i, j)] + h[(j, i)]));
        assert_eq!(dense_index(&hd).0, 1, "TS {}", ts.id);
        let barrier = ts.energy - e_natural;
        assert!(
            (barrier - pipeline_barrier).abs() < 1e-4 * pipeline_barrier,
            "TS {}: barrier {barrier} vs the pipeline's {pipeline_barrier}",
            ts.id
        );
    }
    assert!(!db.transition_states().is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}
