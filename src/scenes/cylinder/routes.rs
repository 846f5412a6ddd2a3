//! Energy against path length along routes of a cylinder database (thesis
//! Fig. 3.12B: "three example minimum energy paths connecting the unbuckled
//! and 9-dimple state", the dimple count labelled at each minimum).
//!
//! The routes come from the transition-state graph
//! ([`crate::landscape::barriers::distinct_routes`]: the lowest route, then
//! the lowest that reuses none of its transition states, …). Along a route
//! `m0 – t0 – m1 – t1 – …`, `s` (eq. 3.4, the summed node displacement
//! lengths) grows by `s(m_k, t_k)` and then `s(t_k, m_{k+1})`, each minimum
//! aligned onto the transition state by the lattice's symmetries first
//! (states are stored in whichever symmetry image a search found them).
//! Between stored points the profile is not resolved: a route profile is
//! the sequence of its stationary points, as the thesis's figure marks them.

use super::system::{CylinderSystem, SystemOptions};
use super::Cylinder;
use crate::error::{DsmError, Result};
use crate::landscape::barriers::{distinct_routes, Route};
use crate::landscape::connect::System;
use crate::landscape::{Database, StateKind};

/// One stationary point along a route.
#[derive(Clone, Debug, PartialEq)]
pub struct RoutePoint {
    /// Which route (0-based, lowest first).
    pub route: usize,
    /// A minimum or a transition state.
    pub kind: StateKind,
    /// Its database id.
    pub id: usize,
    /// The minimum's dimple label (empty for a transition state).
    pub label: String,
    /// Path length from the route's first minimum (eq. 3.4, length units).
    pub s: f64,
    /// Dimensionless energy `E_r`.
    pub energy_r: f64,
}

/// The points of `route` (numbered `index`) of the database `db` of `cyl`'s
/// scene, with `s` accumulated as the module doc says.
pub fn route_profile(
    cyl: &Cylinder,
    db: &Database,
    route: &Route,
    index: usize,
) -> Result<Vec<RoutePoint>> {
    let sys = CylinderSystem::new(cyl, SystemOptions::default())?;
    let minimum = |id: usize| -> Result<RoutePoint> {
        let m = db
            .minima()
            .get(id)
            .ok_or_else(|| DsmError::invalid(format!("route: no minimum {id}")))?;
        Ok(RoutePoint {
            route: index,
            kind: StateKind::Minimum,
            id,
            label: m.label.clone(),
            s: 0.0,
            energy_r: m.energy_r,
        })
    };
    let first = *route
        .minima
        .first()
        .ok_or_else(|| DsmError::invalid("route: no minima"))?;
    let mut out = vec![minimum(first)?];
    let mut s = 0.0;
    for (k, &t) in route.transition_states.iter().enumerate() {
        let ts = db
            .transition_states()
            .get(t)
            .ok_or_else(|| DsmError::invalid(format!("route: no transition state {t}")))?;
        let x = db.load_coordinates(StateKind::TransitionState, t)?;
        let (a, b) = (route.minima[k], route.minima[k + 1]);
        let leg = |m: usize| -> Result<f64> {
            let y = db.load_coordinates(StateKind::Minimum, m)?;
            let (_, aligned) = sys.align(&x, &y)?;
            cyl.path_s(&x, &aligned)
        };
        s += leg(a)?;
        out.push(RoutePoint {
            route: index,
            kind: StateKind::TransitionState,
            id: t,
            label: String::new(),
            s,
            energy_r: ts.energy_r,
        });
        s += leg(b)?;
        let mut p = minimum(b)?;
        p.s = s;
        out.push(p);
    }
    Ok(out)
}

/// The profiles of up to `count` routes from minimum `from` to minimum `to`
/// that share no transition state ([`distinct_routes`]), lowest first.
/// Empty when the two are not connected.
pub fn route_profiles(
    cyl: &Cylinder,
    db: &Database,
    from: usize,
    to: usize,
    count: usize,
) -> Result<Vec<Vec<RoutePoint>>> {
    let n = db.minima().len();
    if from >= n || to >= n {
        return Err(DsmError::invalid(format!(
            "routes {from} to {to}: the database has minima 0 to {}",
            n.saturating_sub(1)
        )));
    }
    distinct_routes(db, &[from], &[to], count)
        .iter()
        .enumerate()
        .map(|(k, r)| route_profile(cyl, db, r, k))
        .collect()
}

/// Header of [`routes_csv`].
pub const ROUTES_HEADER: &str = "route,kind,id,label,s,energy_r";

/// `routes.csv`: one row per point (`kind` is `min` or `ts`; `s` in length
/// units, 9 significant digits; `energy_r` to 8 decimals).
pub fn routes_csv(profiles: &[Vec<RoutePoint>]) -> String {
    let mut t = format!("{ROUTES_HEADER}\n");
    for p in profiles.iter().flatten() {
        let kind = match p.kind {
            StateKind::Minimum => "min",
            StateKind::TransitionState => "ts",
        };
        t.push_str(&format!(
            "{},{kind},{},{},{:.8e},{:.8}\n",
            p.route, p.id, p.label, p.s, p.energy_r
        ));
    }
    t
}
