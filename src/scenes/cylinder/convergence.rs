//! Mesh convergence of the cylinder's landscape figures.
//!
//! At each resolution (element edges per classical wavelength) the scene
//! gets a database of its own, `DIR/r<R>/`: the unbuckled state and the
//! one-row ring states `1xn` relaxed from pattern seeds (a minima-only
//! [`survey`]), then the unbuckled state and the lowest `1x1` joined by the
//! connection engine. [`table`] reads every figure back from those
//! databases: the `0 → 1x1` barrier as the lowest route in the graph
//! ([`lowest_route`]), never a band's maximum, and the energies of the ring
//! states relative to the unbuckled one. [`richardson`] estimates each
//! figure's limit from the three finest meshes, with the mesh size taken
//! from the node count, `h = nodes^{-1/2}` (the mesh generator rounds the
//! node counts around and along, so `1/R` is not proportional to the edge
//! length at low resolutions: 2755 nodes at R = 3, 3162 at R = 4).
//!
//! Restartable: a resolution whose database is complete is not worked on
//! again; `DIR/r<R>/cost.txt` keeps the nodes, free DOFs and the seconds
//! spent over the runs that added to its database (the cost axis of the
//! speed-against-accuracy chart; a resume that adds nothing adds no time).

// `!(a > b)` deliberately rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::connect::{engine_options, root, ConnectSettings};
use super::survey::{connect_database, survey, SurveyOptions};
use super::CylinderScene;
use crate::error::{DsmError, Result};
use crate::landscape::barriers::lowest_route;
use crate::landscape::Database;
use crate::progress::Progress;

/// Options of [`run`].
#[derive(Clone, Debug, PartialEq)]
pub struct ConvergenceOptions {
    /// Resolutions (edges per classical wavelength), increasing (default 3, 4, 5, 6).
    pub resolutions: Vec<f64>,
    /// Dimples of the one-row ring states followed (default 1, 8, 9; 1 is
    /// always included: it is the end of the barrier).
    pub rings: Vec<usize>,
    /// Depth of the pattern seeds' dimples, in thicknesses (default 3).
    pub seed_depth: f64,
    /// The engine's settings for the `0 → 1x1` connection (time limit per resolution).
    pub connect: ConnectSettings,
}

impl Default for ConvergenceOptions {
    fn default() -> Self {
        Self {
            resolutions: vec![3.0, 4.0, 5.0, 6.0],
            rings: vec![1, 8, 9],
            seed_depth: 3.0,
            connect: ConnectSettings::default(),
        }
    }
}

impl ConvergenceOptions {
    /// Rejects bad options before any work: at least one resolution, each
    /// finite and > 0, strictly increasing; ring counts >= 1; a finite
    /// positive seed depth; a connection time limit finite and >= 0.
    pub fn validate(&self) -> Result<()> {
        if self.resolutions.is_empty() {
            return Err(DsmError::invalid("resolutions: give at least one"));
        }
        if let Some(r) = self
            .resolutions
            .iter()
            .find(|r| !(**r > 0.0 && r.is_finite()))
        {
            return Err(DsmError::invalid(format!(
                "resolution {r}: must be finite and > 0"
            )));
        }
        if self.resolutions.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(DsmError::invalid(format!(
                "resolutions {:?}: must increase strictly",
                self.resolutions
            )));
        }
        if self.rings.contains(&0) {
            return Err(DsmError::invalid("rings: dimple counts must be >= 1"));
        }
        if !(self.seed_depth > 0.0 && self.seed_depth.is_finite()) {
            return Err(DsmError::invalid(format!(
                "seed_depth {}: must be finite and > 0 thicknesses",
                self.seed_depth
            )));
        }
        if let Some(t) = self.connect.time_limit {
            if !(t >= 0.0 && t.is_finite()) {
                return Err(DsmError::invalid(format!(
                    "time_limit {t}: must be finite and >= 0 seconds"
                )));
            }
        }
        Ok(())
    }

    /// The ring counts followed, 1 first, each once.
    fn ring_counts(&self) -> Vec<usize> {
        let mut r = vec![1];
        for &n in &self.rings {
            if !r.contains(&n) {
                r.push(n);
            }
        }
        r
    }
}

/// The database directory of resolution `r` inside `dir`.
pub fn resolution_dir(dir: &Path, r: f64) -> PathBuf {
    dir.join(format!("r{r}"))
}

const COST_FILE: &str = "cost.txt";

/// Nodes, free DOFs and the seconds spent on one resolution (over all runs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cost {
    /// Mesh nodes.
    pub nodes: usize,
    /// Free DOFs.
    pub free_dofs: usize,
    /// Wall seconds, summed over the runs that worked on it.
    pub seconds: f64,
}

fn read_cost(dir: &Path) -> Result<Option<Cost>> {
    let path = dir.join(COST_FILE);
    if !crate::io::exists(&path) {
        return Ok(None);
    }
    crate::io::check_regular_file(&path, Some(dir))?;
    let text = crate::io::read_text(&path)?;
    let f: Vec<&str> = text.split_whitespace().collect();
    let bad = || {
        DsmError::invalid(format!(
            "{}: expected 'nodes free_dofs seconds'",
            path.display()
        ))
    };
    if f.len() != 3 {
        return Err(bad());
    }
    let cost = Cost {
        nodes: f[0].parse().map_err(|_| bad())?,
        free_dofs: f[1].parse().map_err(|_| bad())?,
        seconds: f[2].parse().map_err(|_| bad())?,
    };
    if !(cost.seconds >= 0.0 && cost.seconds.is_finite()) {
        return Err(bad());
    }
    Ok(Some(cost))
}

fn write_cost(dir: &Path, c: &Cost) -> Result<()> {
    crate::io::write_text(
        &dir.join(COST_FILE),
        &format!("{} {} {:.3}\n", c.nodes, c.free_dofs, c.seconds),
    )
}

/// Runs (or resumes) the convergence study of `base` (its resolution is
/// replaced by each of `opt.resolutions`) into `dir` (see the module docs).
pub fn run(
    base: &CylinderScene,
    dir: &Path,
    opt: &ConvergenceOptions,
    progress: &dyn Progress,
) -> Result<()> {
    opt.validate()?;
    let rings = opt.ring_counts();
    for &r in &opt.resolutions {
        let start = Instant::now();
        let scene = CylinderScene {
            resolution: r,
            ..base.clone()
        };
        scene.validate()?;
        let rdir = resolution_dir(dir, r);
        let mut cyl = scene.build()?;
        let mut db = Database::open_or_create_for(&rdir, &scene.record()?)?;
        progress.note(&format!(
            "resolution {r}: {} nodes, {} free DOFs",
            cyl.nnode(),
            cyl.problem().free_dofs().len()
        ));
        let size = |db: &Database| {
            (
                db.minima().len(),
                db.transition_states().len(),
                db.attempts().len(),
            )
        };
        let before = size(&db);
        let minima = SurveyOptions {
            probe_z: Vec::new(),
            chain: 0,
            modes: 0,
            random: 0,
            patterns: rings.iter().map(|&n| (1, n)).collect(),
            pattern_depth: opt.seed_depth,
            paths: false,
            ..Default::default()
        };
        survey(&mut cyl, &mut db, &minima, progress)?;
        let u = root(&db)?;
        if let Some(single) = lowest_labelled(&db, "1x1") {
            if !db.connected(u, single) {
                let (system, copt) = engine_options(&cyl, &opt.connect);
                connect_database(&cyl, &mut db, system, copt, &[(u, single)], false, progress)?;
            }
        } else {
            progress.note(&format!(
                "resolution {r}: no 1x1 minimum from the seed (depth {} t): no barrier",
                opt.seed_depth
            ));
        }
        let known = read_cost(&rdir)?;
        if known.is_some() && size(&db) == before {
            // a resumed resolution with nothing left to do: its cost stands
            continue;
        }
        let mut cost = known.unwrap_or_default();
        cost.nodes = cyl.nnode();
        cost.free_dofs = cyl.problem().free_dofs().len();
        cost.seconds += start.elapsed().as_secs_f64();
        write_cost(&rdir, &cost)?;
    }
    Ok(())
}

/// The lowest minimum labelled `label`.
fn lowest_labelled(db: &Database, label: &str) -> Option<usize> {
    db.minima()
        .iter()
        .filter(|m| m.label == label)
        .min_by(|a, b| a.energy_r.total_cmp(&b.energy_r).then(a.id.cmp(&b.id)))
        .map(|m| m.id)
}

/// One resolution's figures, read from its database (energies in `E_r`).
#[derive(Clone, Debug, PartialEq)]
pub struct ConvergenceRow {
    /// Edges per classical wavelength.
    pub resolution: f64,
    /// Nodes, free DOFs and seconds spent.
    pub cost: Cost,
    /// `E_r` of the unbuckled state.
    pub unbuckled: f64,
    /// The `0 → 1x1` barrier: the top of the lowest route from the unbuckled
    /// state to any `1x1` minimum, minus the unbuckled energy (`None`: not connected).
    pub barrier: Option<f64>,
    /// `(n, E_r(1xn) − E_r(0))` for each ring count, the lowest `1xn`
    /// minimum (`None`: no such minimum).
    pub rings: Vec<(usize, Option<f64>)>,
}

impl ConvergenceRow {
    /// The figures in a fixed order with their names: the barrier, then
    /// `e_1xn` for each ring count.
    pub fn figures(&self) -> Vec<(String, Option<f64>)> {
        let mut f = vec![("barrier_0_1x1".to_string(), self.barrier)];
        f.extend(self.rings.iter().map(|&(n, e)| (format!("e_1x{n}"), e)));
        f
    }
}

/// Reads the figures of every resolution of `opt` that has a database in `dir`.
pub fn table(dir: &Path, opt: &ConvergenceOptions) -> Result<Vec<ConvergenceRow>> {
    opt.validate()?;
    let mut rows = Vec::new();
    for &r in &opt.resolutions {
        let rdir = resolution_dir(dir, r);
        let Some(cost) = read_cost(&rdir)? else {
            continue;
        };
        let db = Database::open_read_only(&rdir)?;
        let u = root(&db)?;
        let e0 = db.minima()[u].energy_r;
        let singles: Vec<usize> = db
            .minima()
            .iter()
            .filter(|m| m.label == "1x1")
            .map(|m| m.id)
            .collect();
        let barrier = lowest_route(&db, &[u], &singles).map(|route| route.energy - e0);
        let rings = opt
            .ring_counts()
            .into_iter()
            .map(|n| {
                let e =
                    lowest_labelled(&db, &format!("1x{n}")).map(|k| db.minima()[k].energy_r - e0);
                (n, e)
            })
            .collect();
        rows.push(ConvergenceRow {
            resolution: r,
            cost,
            unbuckled: e0,
            barrier,
            rings,
        });
    }
    Ok(rows)
}

/// A Richardson estimate: `v(h) ≈ limit + C h^order`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extrapolation {
    /// The estimated `h → 0` value.
    pub limit: f64,
    /// The observed order of convergence.
    pub order: f64,
}

/// Richardson extrapolation from three meshes `h[0] > h[1] > h[2] > 0` with
/// values `v`: the order `p` solves `(v0 − v1)/(v1 − v2) = (h0^p − h1^p)/(h1^p − h2^p)`
/// (bisection on `0.05 ≤ p ≤ 12`), then `limit = v2 − C h2^p`. `None` when
/// the differences change sign or vanish (no monotone convergence), or the
/// order falls outside that range.
pub fn richardson(h: [f64; 3], v: [f64; 3]) -> Option<Extrapolation> {
    if !(h[0] > h[1] && h[1] > h[2] && h[2] > 0.0) || v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let (d01, d12) = (v[0] - v[1], v[1] - v[2]);
    if !(d01 * d12 > 0.0) {
        return None;
    }
    let target = d01 / d12;
    let ratio = |p: f64| (h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p));
    // ratio(p) increases with p
    let (mut lo, mut hi) = (0.05, 12.0);
    if !(ratio(lo) <= target && target <= ratio(hi)) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let p = 0.5 * (lo + hi);
    let c = d01 / (h[0].powf(p) - h[1].powf(p));
    Some(Extrapolation {
        limit: v[2] - c * h[2].powf(p),
        order: p,
    })
}

/// Each figure's Richardson estimate from the three finest resolutions of
/// `rows` that have it (`h = nodes^{-1/2}`), in [`ConvergenceRow::figures`] order.
pub fn limits(rows: &[ConvergenceRow]) -> Vec<(String, Option<Extrapolation>)> {
    let Some(first) = rows.first() else {
        return Vec::new();
    };
    let names: Vec<String> = first.figures().into_iter().map(|(n, _)| n).collect();
    names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let have: Vec<(f64, f64)> = rows
                .iter()
                .filter_map(|row| {
                    let h = 1.0 / (row.cost.nodes.max(1) as f64).sqrt();
                    row.figures()[k].1.map(|v| (h, v))
                })
                .collect();
            let e = (have.len() >= 3).then(|| {
                let t = &have[have.len() - 3..];
                richardson([t[0].0, t[1].0, t[2].0], [t[0].1, t[1].1, t[2].1])
            });
            (name.clone(), e.flatten())
        })
        .collect()
}

/// `convergence.csv`: one row per resolution (cost, the unbuckled energy,
/// every figure), then one `limit` row (Richardson, empty where none) and
/// one `order` row.
pub fn write_csv(path: &Path, rows: &[ConvergenceRow]) -> Result<()> {
    let Some(first) = rows.first() else {
        return Err(DsmError::invalid(
            "convergence table: no resolution has a database yet",
        ));
    };
    let names: Vec<String> = first.figures().into_iter().map(|(n, _)| n).collect();
    let mut s = format!(
        "resolution,nodes,free_dofs,seconds,e_unbuckled,{}\n",
        names.join(",")
    );
    let cell = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6}"));
    for row in rows {
        let f: Vec<String> = row.figures().into_iter().map(|(_, v)| cell(v)).collect();
        s += &format!(
            "{},{},{},{:.1},{:.6},{}\n",
            row.resolution,
            row.cost.nodes,
            row.cost.free_dofs,
            row.cost.seconds,
            row.unbuckled,
            f.join(",")
        );
    }
    let lim = limits(rows);
    let l: Vec<String> = lim.iter().map(|(_, e)| cell(e.map(|e| e.limit))).collect();
    let o: Vec<String> = lim
        .iter()
        .map(|(_, e)| e.map_or(String::new(), |e| format!("{:.3}", e.order)))
        .collect();
    s += &format!("limit,,,,,{}\n", l.join(","));
    s += &format!("order,,,,,{}\n", o.join(","));
    crate::io::write_text(path, &s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn richardson_recovers_a_power_law() {
        // v = 2 + 3 h^1.7 on unequally spaced meshes
        let h = [1.0 / 3.0, 1.0 / 4.0, 1.0 / 6.0];
        let v = h.map(|h: f64| 2.0 + 3.0 * h.powf(1.7));
        let e = richardson(h, v).unwrap();
        assert!((e.limit - 2.0).abs() < 1e-9, "{e:?}");
        assert!((e.order - 1.7).abs() < 1e-7, "{e:?}");
        // decreasing towards the limit works alike
        let v = h.map(|h: f64| 5.0 - 0.5 * h.powf(2.0));
        let e = richardson(h, v).unwrap();
        assert!(
            (e.limit - 5.0).abs() < 1e-9 && (e.order - 2.0).abs() < 1e-7,
            "{e:?}"
        );
        // equal ratios: the textbook formula limit = v2 + (v2 − v1)/(2^p − 1)
        let h = [0.4, 0.2, 0.1];
        let v = [1.0, 1.5, 1.625];
        let e = richardson(h, v).unwrap();
        assert!((e.order - 2.0).abs() < 1e-9, "{e:?}");
        assert!((e.limit - (1.625 + 0.125 / 3.0)).abs() < 1e-9, "{e:?}");
    }

    #[test]
    fn richardson_refuses_what_does_not_converge_monotonically() {
        let h = [0.4, 0.2, 0.1];
        assert_eq!(richardson(h, [1.0, 1.5, 1.2]), None); // oscillates
        assert_eq!(richardson(h, [1.0, 1.0, 1.0]), None); // no differences
        assert_eq!(richardson(h, [1.0, 1.1, 1.3]), None); // diverging: order < 0
        assert_eq!(richardson([0.1, 0.2, 0.4], [1.0, 1.5, 1.625]), None); // h not decreasing
        assert_eq!(richardson(h, [1.0, f64::NAN, 1.0]), None);
    }

    #[test]
    fn options_are_validated() {
        let bad = [
            ConvergenceOptions {
                resolutions: vec![],
                ..Default::default()
            },
            ConvergenceOptions {
                resolutions: vec![4.0, 3.0],
                ..Default::default()
            },
            ConvergenceOptions {
                resolutions: vec![f64::NAN],
                ..Default::default()
            },
            ConvergenceOptions {
                rings: vec![0],
                ..Default::default()
            },
            ConvergenceOptions {
                seed_depth: -1.0,
                ..Default::default()
            },
            ConvergenceOptions {
                connect: ConnectSettings {
                    time_limit: Some(f64::NAN),
                    ..Default::default()
                },
                ..Default::default()
            },
        ];
        for o in bad {
            assert!(o.validate().is_err(), "{o:?}");
        }
        assert!(ConvergenceOptions::default().validate().is_ok());
        let o = ConvergenceOptions {
            rings: vec![8, 1, 9, 8],
            ..Default::default()
        };
        assert_eq!(o.ring_counts(), vec![1, 8, 9]);
    }
}
