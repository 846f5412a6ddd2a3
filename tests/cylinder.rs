//! The cylinder scene of thesis §3.4 (`dsm::scenes::cylinder`): linear
//! buckling against the classical strain, the dimple labeller on synthetic
//! fields, and the symmetry-reduced shape distance.

use std::f64::consts::PI;

use dsm::progress::Silent;
use dsm::scenes::cylinder::label::{label, shape_distance, LabelOptions, Lattice, Symmetry};
use dsm::scenes::cylinder::{buckling, classical_lambda, CylinderScene, EndRings};

/// Linear buckling of a short coarse cylinder (A0 = 0.3, 3 edges per
/// classical wavelength) against the classical strain
/// `t / (R0 √(3 (1 − ν²)))` (theory, not a previous run), with both end-ring
/// conditions.
///
/// - `ends = "membrane"` (end rings held at the Poisson-expanded radius): the
///   unbuckled state is the uniform membrane state the classical analysis
///   assumes, so the ratio must be 0.96–1.02. Below 1: the discrete bending
///   stiffness of the long-wave modes on Koiter's circle (which the lowest
///   mode picks) is a few per cent soft at this mesh; above 1: the finite
///   length quantises the axial wavenumber (< 2 % at 5 half-waves).
/// - `ends = "pinned"` (one end ring held at R0, free slope): the ends
///   cannot expand, the nonlinear pre-buckling state has a bending boundary
///   layer, and such cylinders bifurcate at 0.84–0.92 of the classical
///   strain (Almroth 1966; Yamaki 1984). Window 0.85–0.95, which excludes the
///   membrane value: the two conditions must differ by the boundary layer.
/// - `ends = "clamped"` (two rings held at each end: the slope is held too):
///   a further constraint on the same boundary layer, so the strain must lie
///   above the pinned one (a constrained system buckles later) and, being
///   still a boundary-layer condition, below the membrane one.
///
/// A wrong constant (S, kb or ν) moves the ratio by √2 or more for a factor 2
/// (the strain scales as √(B/S)/R), far outside both windows.
#[test]
fn linear_buckling_near_classical_strain() {
    let mut ratios = Vec::new();
    for (ends, lo, hi) in [
        (EndRings::Membrane, 0.96, 1.02),
        (EndRings::Pinned, 0.85, 0.95),
        (EndRings::Clamped, 0.85, 1.02),
    ] {
        let scene = CylinderScene {
            aspect: 0.3,
            resolution: 3.0,
            ends,
            ..Default::default()
        };
        let opt = buckling::BucklingOptions {
            rel_tol: 2e-3,
            eigenvalues: false,
        };
        let r = buckling::critical_lambda(&scene, &opt, &Silent).unwrap();
        assert_eq!(r.classical_lambda, classical_lambda(247.0));
        let ratio = r.strain_ratio();
        assert!(
            ratio > lo && ratio < hi,
            "{ends:?}: buckling strain / classical = {ratio} (lambda_c = {}, classical {})",
            r.critical_lambda,
            r.classical_lambda
        );
        // below the bracket the state is stable, above it unstable (bisection consistency)
        for s in &r.samples {
            if s.lambda > r.critical_lambda + r.bracket {
                assert!(s.stable, "lambda = {} should be stable", s.lambda);
            }
            if s.lambda < r.critical_lambda - r.bracket {
                assert!(!s.stable, "lambda = {} should be unstable", s.lambda);
            }
        }
        ratios.push(ratio);
    }
    let (membrane, pinned, clamped) = (ratios[0], ratios[1], ratios[2]);
    assert!(
        pinned < clamped && clamped < membrane,
        "pinned {pinned} < clamped {clamped} < membrane {membrane}"
    );
}

#[test]
fn scene_rejects_bad_values_by_key() {
    for (scene, key) in [
        (
            CylinderScene {
                aspect: -1.0,
                ..Default::default()
            },
            "aspect",
        ),
        (
            CylinderScene {
                rt: 0.5,
                ..Default::default()
            },
            "rt",
        ),
        (
            CylinderScene {
                lambda: 1.2,
                ..Default::default()
            },
            "lambda",
        ),
        (
            CylinderScene {
                resolution: 1.0,
                ..Default::default()
            },
            "resolution",
        ),
        (
            CylinderScene {
                radius: f64::NAN,
                ..Default::default()
            },
            "radius",
        ),
    ] {
        let e = scene.validate().unwrap_err();
        assert!(e.message.contains(key), "{key}: {}", e.message);
    }
    let e = dsm::scenes::from_toml_str::<CylinderScene>("aspekt = 1.0", "t").unwrap_err();
    assert!(e.message.contains("aspekt"), "{}", e.message);
    let s = dsm::scenes::from_toml_str::<CylinderScene>("ends = \"membrane\"", "t").unwrap();
    assert_eq!(s.ends, EndRings::Membrane);
    let e = dsm::scenes::from_toml_str::<CylinderScene>("ends = \"free\"", "t").unwrap_err();
    assert!(e.message.contains("free"), "{}", e.message);
}

fn lattice() -> Lattice {
    Lattice {
        n_around: 60,
        n_along: 21,
        length: 100.0,
    }
}

/// Inward Gaussian dimples of depth `depth` and width `width` at `(θ, z)`.
fn dimples(lat: &Lattice, radius: f64, at: &[(f64, f64)], depth: f64, width: f64) -> Vec<f64> {
    (0..lat.nnode())
        .map(|n| {
            let (th, z) = (lat.theta(n), lat.z(n));
            at.iter()
                .map(|&(tc, zc)| {
                    let dth = (th - tc + PI).rem_euclid(2.0 * PI) - PI;
                    let d2 = (radius * dth).powi(2) + (z - zc).powi(2);
                    -depth * (-d2 / (2.0 * width * width)).exp()
                })
                .sum::<f64>()
                + 0.1 // a uniform outward Poisson bulge, below the threshold
        })
        .collect()
}

#[test]
fn labeller_counts_rings_of_dimples() {
    let lat = lattice();
    let r = 30.0;
    let opt = LabelOptions::default();
    // unbuckled
    let w = vec![0.1; lat.nnode()];
    let l = label(&lat, &w, &opt);
    assert_eq!((l.text.as_str(), l.dimples, l.rows), ("0", 0, 0));
    // one dimple at mid-height
    let l = label(&lat, &dimples(&lat, r, &[(1.0, 50.0)], 3.0, 6.0), &opt);
    assert_eq!((l.text.as_str(), l.dimples, l.rows), ("1x1", 1, 1));
    assert!((l.found[0].z - 50.0).abs() < 1.0 && (l.found[0].theta - 1.0).abs() < 0.05);
    // a ring of 9, one across the seam θ = 0
    let ring: Vec<(f64, f64)> = (0..9).map(|k| (2.0 * PI * k as f64 / 9.0, 50.0)).collect();
    let l = label(&lat, &dimples(&lat, r, &ring, 3.0, 4.0), &opt);
    assert_eq!((l.text.as_str(), l.dimples, l.rows), ("1x9", 9, 1));
    // two staggered rings of 6 (Yoshimura-like)
    let two: Vec<(f64, f64)> = (0..12)
        .map(|k| {
            let row = k % 2;
            (PI * k as f64 / 6.0, 35.0 + 30.0 * row as f64)
        })
        .collect();
    let l = label(&lat, &dimples(&lat, r, &two, 3.0, 4.0), &opt);
    assert_eq!((l.text.as_str(), l.per_row.clone()), ("2x6", vec![6, 6]));
    // unequal rows: 4 below, 5 above
    let mut mixed: Vec<(f64, f64)> = (0..4).map(|k| (2.0 * PI * k as f64 / 4.0, 35.0)).collect();
    mixed.extend((0..5).map(|k| (0.3 + 2.0 * PI * k as f64 / 5.0, 65.0)));
    let l = label(&lat, &dimples(&lat, r, &mixed, 3.0, 4.0), &opt);
    assert_eq!((l.text.as_str(), l.dimples, l.rows), ("4+5", 9, 2));
    // a shallow ripple (0.3 < abs threshold 0.5) is not a dimple
    let l = label(&lat, &dimples(&lat, r, &ring, 0.3, 4.0), &opt);
    assert_eq!(l.text, "0");
}

#[test]
fn lattice_symmetries_map_geometry_exactly() {
    let lat = lattice();
    let dt = 2.0 * PI / lat.n_around as f64;
    for g in lat.symmetries() {
        for n in 0..lat.nnode() {
            let m = lat.image(n, g);
            let mut th = lat.theta(n) + g.shift as f64 * dt;
            if g.flip_theta {
                th = -th;
            }
            let z = if g.flip_z {
                lat.length - lat.z(n)
            } else {
                lat.z(n)
            };
            let dth = (lat.theta(m) - th).rem_euclid(2.0 * PI);
            assert!(dth.min(2.0 * PI - dth) < 1e-9, "{g:?}: node {n} -> {m}");
            assert!((lat.z(m) - z).abs() < 1e-9);
        }
    }
    // neighbours are the mesh's edges: 6 in the interior, symmetric relation
    let mesh = dsm::mesh::cylinder(lat.n_around, lat.n_along, 30.0, lat.length);
    let mut edges = std::collections::BTreeSet::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let mut from_lattice = std::collections::BTreeSet::new();
    for n in 0..lat.nnode() {
        for m in lat.neighbours(n) {
            from_lattice.insert((n.min(m), n.max(m)));
        }
    }
    assert_eq!(edges, from_lattice);
}

#[test]
fn shape_distance_is_zero_under_rotation_and_reflection_only() {
    let lat = lattice();
    let r = 30.0;
    // an asymmetric pattern: 3 dimples at irregular azimuths, off mid-height
    let a = dimples(&lat, r, &[(0.4, 30.0), (1.9, 42.0), (4.0, 60.0)], 3.0, 4.0);
    for g in [
        Symmetry {
            shift: 17,
            flip_theta: false,
            flip_z: false,
        },
        Symmetry {
            shift: 5,
            flip_theta: true,
            flip_z: false,
        },
        Symmetry {
            shift: 41,
            flip_theta: true,
            flip_z: true,
        },
        Symmetry {
            shift: 0,
            flip_theta: false,
            flip_z: true,
        },
    ] {
        let mut b = vec![0.0; a.len()];
        for (i, &v) in a.iter().enumerate() {
            b[lat.image(i, g)] = v;
        }
        let (d, found) = shape_distance(&lat, &a, &b);
        assert!(d < 1e-12, "{g:?}: distance {d}");
        for (i, &v) in a.iter().enumerate() {
            assert_eq!(b[lat.image(i, found)], v);
        }
    }
    // a different pattern (one dimple moved) stays apart
    let c = dimples(&lat, r, &[(0.4, 30.0), (1.9, 42.0), (3.2, 60.0)], 3.0, 4.0);
    assert!(shape_distance(&lat, &a, &c).0 > 0.1);
}

/// The CLI's choice-valued flags parse in the library (`FromStr` and
/// `label::parse_pattern`), with the message naming what was expected.
#[test]
fn choice_values_parse_in_the_library() {
    use dsm::scenes::cylinder::connect::ConnectMethod;
    use dsm::scenes::cylinder::label::parse_pattern;
    assert_eq!(
        "newton".parse::<ConnectMethod>().unwrap(),
        ConnectMethod::Newton
    );
    assert_eq!("hvp".parse::<ConnectMethod>().unwrap(), ConnectMethod::Hvp);
    let e = "lbfgs".parse::<ConnectMethod>().unwrap_err();
    assert_eq!(e.status, dsm::Status::InvalidArgument);
    assert_eq!(e.message, "expected newton or hvp, got \"lbfgs\"");
    assert_eq!("pinned".parse::<EndRings>().unwrap(), EndRings::Pinned);
    assert_eq!(parse_pattern("1x8").unwrap(), (1, 8));
    assert_eq!(parse_pattern(" 2 x 9 ").unwrap(), (2, 9));
    for bad in ["", "1x", "x8", "0x8", "1x0", "1y8", "-1x8", "1x8x2"] {
        let e = parse_pattern(bad).unwrap_err();
        assert_eq!(
            e.message,
            format!("expected ROWSxPER_ROW such as 1x8, got {bad:?}")
        );
    }
}
