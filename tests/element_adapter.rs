//! The element adapter (`dsm::element::ElementTerm`, issue 25): every element
//! type's paths through it against the hyper-dual reference, and the shell
//! hinge's new vectorised energy/gradient loop (shared with the network's
//! dihedral) against the element-by-element path it replaced.
//!
//! Oracles:
//! - hyper-dual numbers (`HessianMethod::HyperDual`: `num-dual` on each
//!   element's one energy formula), an independent derivative of the energy:
//!   closed-form gradients and Hessians and the batch loops must agree to
//!   rounding (1e-12 relative to the largest entry);
//! - for the hinge's energy, the element-by-element sum of `Term::energy`
//!   (the path `HingeTerm` used before it shared the dihedral's loop): the
//!   lane loop must give it bit for bit (same operations in the same order);
//! - for the hinge's gradient, the element-by-element scatter of
//!   `Term::energy_gradient` (the earlier path): agreement to 1e-13 relative
//!   (the lane kernel associates one product differently, so the last bits
//!   may differ; the test prints the largest difference).

mod shell_common;
use shell_common::perturb;

use dsm::mesh::rectangle_equilateral;
use dsm::network::{BondTerm, DihedralTerm};
use dsm::shell::averaged::AveragedTerm;
use dsm::shell::hinge::HingeTerm;
use dsm::shell::membrane::MembraneTerm;
use dsm::shell::quadfit::QuadFitTerm;
use dsm::shell::substrate::{AreaWeight, SubstrateTerm};
use dsm::shell::Koiter;
use dsm::topology::{hinge_angle, Topology};
use dsm::{HessianMethod, Term};

/// A gently curved equilateral sheet (18 x 18 nodes, more hinges than one
/// lane chunk of 32) and a perturbed evaluation point.
fn sheet() -> (Vec<f64>, Vec<[usize; 3]>, Vec<f64>) {
    let mesh = rectangle_equilateral(18, 18, 1.0)
        .map_points(|[x, y, _]| [x, y, 0.3 * (0.4 * x).sin() * (0.3 * y).cos()]);
    let rest = mesh.coordinates();
    let x = perturb(&rest, 0.2, 11);
    (rest, mesh.triangles, x)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, a| m.max(a.abs()))
}

/// The gradient of all elements of `term`, scattered element by element from
/// `f(e, local_gradient) -> energy`.
fn scatter(
    term: &dyn Term,
    nnode: usize,
    mut f: impl FnMut(usize, &mut [f64]) -> f64,
) -> (f64, Vec<f64>) {
    let k = 3 * term.nodes_per_element();
    let mut g = vec![0.0; 3 * nnode];
    let mut local = vec![0.0; k];
    let mut energy = 0.0;
    for e in 0..term.len() {
        energy += f(e, &mut local);
        for (a, &n) in term.nodes(e).iter().enumerate() {
            for d in 0..3 {
                g[3 * n + d] += local[3 * a + d];
            }
        }
    }
    (energy, g)
}

/// Checks every path of `term` at `x` against hyper-dual numbers: per element
/// the energy, the closed-form (or dual) gradient and the `Fastest` Hessian,
/// and the batch energy and gradient loops summed over all elements. Scales
/// are the term's largest hyper-dual energy, gradient and Hessian entries
/// (an element near its rest state has a tiny gradient made of terms of the
/// term's full size, so its rounding is that of the full size).
fn check_against_hyper_dual(term: &dyn Term, nnode: usize, x: &[f64]) {
    let name = term.name();
    let k = 3 * term.nodes_per_element();
    assert!(term.len() > 32, "{name}: too few elements");
    let reference: Vec<(f64, Vec<f64>, Vec<f64>)> = (0..term.len())
        .map(|e| {
            let (mut g, mut h) = (vec![0.0; k], vec![0.0; k * k]);
            let en = term.energy_gradient_hessian(e, x, HessianMethod::HyperDual, &mut g, &mut h);
            (en, g, h)
        })
        .collect();
    let es = reference.iter().fold(0.0f64, |m, r| m.max(r.0.abs()));
    let gs = reference.iter().fold(0.0f64, |m, r| m.max(max_abs(&r.1)));
    let hs = reference.iter().fold(0.0f64, |m, r| m.max(max_abs(&r.2)));
    let (mut gf, mut hf, mut g1) = (vec![0.0; k], vec![0.0; k * k], vec![0.0; k]);
    for (e, (ed, gd, hd)) in reference.iter().enumerate() {
        let ef = term.energy_gradient_hessian(e, x, HessianMethod::Fastest, &mut gf, &mut hf);
        let e1 = term.energy_gradient(e, x, &mut g1);
        let e0 = term.energy(e, x);
        for (what, v) in [("energy", e0), ("energy_gradient", e1), ("Fastest", ef)] {
            assert!(
                (v - ed).abs() <= 1e-12 * es,
                "{name} {e} {what}: {v} vs {ed}"
            );
        }
        for i in 0..k {
            let (f, c, d) = (gf[i], g1[i], gd[i]);
            assert!(
                (f - d).abs() <= 1e-12 * gs,
                "{name} {e} g[{i}] Fastest: {f} vs {d}"
            );
            assert!((c - d).abs() <= 1e-12 * gs, "{name} {e} g[{i}]: {c} vs {d}");
        }
        for i in 0..k * k {
            let (f, d) = (hf[i], hd[i]);
            assert!((f - d).abs() <= 1e-12 * hs, "{name} {e} h[{i}]: {f} vs {d}");
        }
    }
    let mut hd = vec![0.0; k * k];
    let (e_ref, g_ref) = scatter(term, nnode, |e, gl| {
        term.energy_gradient_hessian(e, x, HessianMethod::HyperDual, gl, &mut hd)
    });
    let mut g = vec![0.0; 3 * nnode];
    let e_batch = term.add_energy_gradient(0..term.len(), x, &mut g);
    let e_sum = term.sum_energy(0..term.len(), x);
    let scale = max_abs(&g_ref);
    for (what, v) in [("add_energy_gradient", e_batch), ("sum_energy", e_sum)] {
        assert!(
            (v - e_ref).abs() <= 1e-12 * e_ref.abs(),
            "{name} {what}: {v} vs {e_ref}"
        );
    }
    for (i, (a, b)) in g.iter().zip(&g_ref).enumerate() {
        assert!(
            (a - b).abs() <= 1e-12 * scale,
            "{name} batch g[{i}]: {a} vs {b}"
        );
    }
}

#[test]
fn every_element_type_matches_hyper_dual_through_the_adapter() {
    let (rest, tris, x) = sheet();
    let nnode = rest.len() / 3;
    let m = Koiter::new(1.0e4, 0.3, 0.3).unwrap();
    let topo = Topology::new(nnode, &tris).unwrap();
    let nb = topo.edges.len();
    let r0 = topo.edge_lengths(&rest);
    let bonds = BondTerm::new(topo.edges.clone(), (0..nb).collect(), vec![2.5; nb], r0);
    let nh = topo.hinges.len();
    let phi0 = topo
        .hinges
        .iter()
        .map(|h| hinge_angle(&rest, h) - 3.0)
        .collect();
    let dihedrals = DihedralTerm::new(topo.hinges.clone(), (0..nh).collect(), vec![1.5; nh], phi0);
    let terms: Vec<Box<dyn Term>> = vec![
        Box::new(bonds),
        Box::new(dihedrals),
        Box::new(HingeTerm::new(&rest, &tris, m).unwrap()),
        Box::new(MembraneTerm::new(&rest, &tris, m).unwrap()),
        Box::new(AveragedTerm::new(&rest, &tris, m).unwrap()),
        Box::new(QuadFitTerm::new(&rest, &tris, m).unwrap()),
        Box::new(SubstrateTerm::new(&rest, &tris, 0.37, 0.05, AreaWeight::Lumped).unwrap()),
        Box::new(SubstrateTerm::new(&rest, &tris, 0.37, 0.05, AreaWeight::Consistent).unwrap()),
    ];
    let names: Vec<&str> = terms.iter().map(|t| t.name()).collect();
    assert_eq!(
        names,
        [
            "bond",
            "dihedral",
            "hinge",
            "membrane",
            "averaged",
            "quadfit",
            "substrate",
            "substrate"
        ]
    );
    for t in &terms {
        check_against_hyper_dual(t.as_ref(), nnode, &x);
    }
}

#[test]
fn hinge_lane_loop_keeps_energies_and_gradients() {
    let (rest, tris, x) = sheet();
    let nnode = rest.len() / 3;
    let term = HingeTerm::new(&rest, &tris, Koiter::new(1.0e4, 0.3, 0.3).unwrap()).unwrap();
    let n = term.len();
    // the earlier path: Term::energy / Term::energy_gradient element by element
    let e_old = (0..n).fold(0.0, |s, e| s + term.energy(e, &x));
    let (eg_old, g_old) = scatter(&term, nnode, |e, gl| term.energy_gradient(e, &x, gl));
    assert_eq!(
        term.sum_energy(0..n, &x).to_bits(),
        e_old.to_bits(),
        "sum_energy"
    );
    let mut g = vec![0.0; 3 * nnode];
    let eg = term.add_energy_gradient(0..n, &x, &mut g);
    assert_eq!(eg.to_bits(), eg_old.to_bits(), "add_energy_gradient energy");
    let scale = max_abs(&g_old);
    let (mut worst, mut differing) = (0.0f64, 0);
    for (a, b) in g.iter().zip(&g_old) {
        worst = worst.max((a - b).abs() / scale);
        differing += usize::from(a.to_bits() != b.to_bits());
    }
    println!(
        "hinge gradient, lane loop vs element by element: {differing} of {} entries differ, \
         largest difference {worst:.2e} of max |g|",
        g.len()
    );
    assert!(worst <= 1e-13, "largest difference {worst:e}");
}

#[test]
fn degenerate_hinge_has_energy_k_and_no_force_in_the_lane_loop() {
    // two triangles, then a collinear wing: node 3 on the line of the edge
    let rest = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.8, 0.0, 0.5, -0.8, 0.0];
    let term = HingeTerm::from_hinges(
        &rest,
        vec![[2, 0, 1, 3]],
        Koiter::new(1.0e4, 0.3, 0.3).unwrap(),
    )
    .unwrap();
    let mut x = rest;
    x[9..12].copy_from_slice(&[2.0, 0.0, 0.0]);
    assert!(term.is_degenerate(0, &x));
    let mut g = [0.0; 12];
    let e = term.add_energy_gradient(0..1, &x, &mut g);
    assert_eq!(e, term.stiffness(0), "guard energy is k");
    assert!(g.iter().all(|&v| v == 0.0), "{g:?}");
}
