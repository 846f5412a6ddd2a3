//! The model choices parse from the same names the scene files use: every
//! `FromStr` name is checked against serde's (derive-generated) name of the
//! same variant, and a bad name is an error that lists the choices.

use dsm::scenes::cap::{CapModel, PathOptimizerKind};
use dsm::scenes::cylinder::EndRings;
use dsm::scenes::lame::relax::Perturbation;
use dsm::scenes::lame::BendingModel;
use dsm::shell::Bending;
use serde::Deserialize;

#[derive(Deserialize)]
struct One<T> {
    v: T,
}

/// `T` deserialised from `v = "name"` (the scene files' encoding).
fn from_toml<T: serde::de::DeserializeOwned>(name: &str) -> T {
    toml::from_str::<One<T>>(&format!("v = {name:?}"))
        .unwrap()
        .v
}

#[test]
fn cap_models_parse_as_the_scene_file_names_them() {
    for m in CapModel::ALL {
        assert_eq!(m.name().parse::<CapModel>().unwrap(), m);
        assert_eq!(from_toml::<CapModel>(m.name()), m, "{}", m.name());
    }
    let e = "koiter".parse::<CapModel>().unwrap_err();
    assert!(
        e.message.contains("koiter-hinge") && e.message.contains("\"koiter\""),
        "{}",
        e.message
    );
    for k in [
        PathOptimizerKind::Newton,
        PathOptimizerKind::Lbfgs,
        PathOptimizerKind::Fire,
    ] {
        assert_eq!(k.name().parse::<PathOptimizerKind>().unwrap(), k);
        assert_eq!(from_toml::<PathOptimizerKind>(k.name()), k);
    }
    assert!("bfgs".parse::<PathOptimizerKind>().is_err());
}

#[test]
fn lame_bending_models_parse_as_the_scene_file_names_them() {
    for b in [BendingModel::Hinge, BendingModel::Quadfit] {
        assert_eq!(b.name().parse::<BendingModel>().unwrap(), b);
        assert_eq!(from_toml::<BendingModel>(b.name()), b);
    }
    let e = "averaged".parse::<BendingModel>().unwrap_err();
    assert!(e.message.contains("hinge or quadfit"), "{}", e.message);
}

#[test]
fn shell_bending_models_parse_by_name() {
    for b in [
        Bending::None,
        Bending::Hinge,
        Bending::Averaged,
        Bending::QuadFit,
    ] {
        assert_eq!(b.name().parse::<Bending>().unwrap(), b);
    }
    // names are exact (no case folding, no aliases)
    for bad in ["Hinge", "quad-fit", "", "hinge "] {
        assert!(bad.parse::<Bending>().is_err(), "{bad:?}");
    }
}

#[test]
fn cylinder_end_rings_parse_as_the_scene_file_names_them() {
    for e in [EndRings::Clamped, EndRings::Pinned, EndRings::Membrane] {
        assert_eq!(e.name().parse::<EndRings>().unwrap(), e);
        assert_eq!(from_toml::<EndRings>(e.name()), e, "{}", e.name());
    }
    let e = "free".parse::<EndRings>().unwrap_err();
    assert_eq!(
        e.message,
        "expected clamped, pinned or membrane, got \"free\""
    );
}

#[test]
fn lame_perturbations_parse_as_the_scene_file_names_them() {
    for p in [Perturbation::Uniform, Perturbation::Random] {
        assert_eq!(p.name().parse::<Perturbation>().unwrap(), p);
        assert_eq!(from_toml::<Perturbation>(p.name()), p, "{}", p.name());
    }
}
