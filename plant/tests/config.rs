//! The model's parameters by key: the typed API (`Model::set`, `get`,
//! `validate`), the soils, the key table. (The TOML front end's tests are
//! hil-engine's, tests/plant_config.rs.)

use plant::{Model, Param};

#[test]
fn soil_selection_and_eq_13() {
    let mut m = Model::paper_default();
    m.set("plant.soil", "sand").unwrap();
    m.set("plant.ground_model", "linear").unwrap();
    let g = m.ground_params();
    assert_eq!(g.stiffness, [6944811.0, 9094395.0]);
    assert_eq!(g.damping, [7906.0, 9047.0]);
    m.set("plant.ground_model", "nonlinear").unwrap();
    let g = m.ground_params();
    let delta = m.plant.conversion_penetration_m;
    assert!((g.damping[0] * delta - 7906.0).abs() < 1e-9 * 7906.0);
    assert!((g.damping[1] * delta.powf(0.9) - 9047.0).abs() < 1e-9 * 9047.0);
    // Table I's B' of compact clay is Table II's B over 1.4474 mm for both axes (eq. 13 with v = 1).
    assert!((2706233.0 * delta - 3917.0).abs() < 1e-3 * 3917.0);
    // No soil: [ground]'s numbers as given.
    let d = Model::paper_default().ground_params();
    assert_eq!(d.damping, [2364932.0, 2706233.0]);
    // A custom soil by its numbers.
    let mut m = Model::paper_default();
    m.put_soil(plant::Soil {
        name: "mud".into(),
        young_kn_m2: [0.0; 2],
        stiffness: [1.0e4, 2.0e4],
        damping: [100.0, 200.0],
    });
    m.set("plant.soil", "mud").unwrap();
    m.set("plant.ground_model", "linear").unwrap();
    assert_eq!(m.ground_params().stiffness, [1.0e4, 2.0e4]);
    assert_eq!(m.ground_params().damping, [100.0, 200.0]);
    assert!(m.set("plant.soil", "lava").is_err());
}

#[test]
fn set_overrides_and_keeps_the_model_valid() {
    let mut m = Model::paper_default();
    m.set("robot.legs", 8_i64).unwrap();
    assert_eq!(m.n_legs(), 8);
    m.set("plant.coulomb_friction", 0.6).unwrap();
    assert_eq!(m.plant.coulomb_friction, Some(0.6));
    m.set("plant.coulomb_friction", "none").unwrap();
    assert_eq!(m.plant.coulomb_friction, None);
    let before = m.clone();
    assert!(m.set("joint.restitution", 2.0).is_err());
    assert!(m.set("nosuchkey", 2.0).is_err());
    assert_eq!(m, before, "a rejected set leaves the model unchanged");
}

/// The key table: every key once, each key's value read back as it was
/// set, and each key's range refusing a value just outside it.
#[test]
fn the_key_table_drives_setting_reading_and_validation() {
    use plant::config::{Field, KEYS, SECTIONS};
    let m = Model::paper_default();
    let mut seen = std::collections::HashSet::new();
    for k in KEYS {
        assert!(seen.insert(k.path()), "{} listed twice", k.path());
        assert!(SECTIONS.contains(&k.section), "{}", k.path());
        assert!(!k.meaning.is_empty(), "{} has no meaning", k.path());
    }
    let mut changed = m.clone();
    for (key, v) in [
        ("robot.legs", Param::Integer(8)),
        ("joint.backlash_rad", Param::Number(0.002)),
        ("plant.integrator", Param::Word("rk4".into())),
        ("plant.soil", Param::Word("sand".into())),
        ("plant.coulomb_friction", Param::Number(0.6)),
        ("ground.damping_y", Param::Number(1234.0)),
    ] {
        changed.set(key, v).unwrap();
    }
    // The typed API: every key's value read back is what was set, and a
    // value refused leaves the model as it was.
    for k in KEYS {
        let v = changed.get(&k.path()).unwrap();
        let mut again = Model::paper_default();
        again.set(&k.path(), v.clone()).unwrap();
        assert_eq!(again.get(&k.path()).unwrap(), v, "{}", k.path());
    }
    assert_eq!(changed.get("plant.integrator").unwrap(), Param::from("rk4"));
    let before = changed.clone();
    let e = changed.set("joint.restitution", [0.5, 1.5]).unwrap_err();
    assert!(e.to_string().contains("joint.restitution[1]"), "{e}");
    let e = changed.set("robot.legs", 6.0).unwrap_err();
    assert!(e.to_string().contains("an even integer"), "{e}");
    assert!(changed.get("robot.wheels").is_err());
    assert_eq!(changed, before);
    // One linear damping given: the other stays eq. (13), not zero.
    assert_eq!(changed.ground.damping_lin, [None, Some(1234.0)]);
    // Each numeric range refuses the value just outside it.
    for k in KEYS {
        let r = match k.field {
            Field::Number(_, r) | Field::Pair(_, r) | Field::NoneOrNumber(_, r) => r,
            Field::Eq13OrNumber(_, r) => r,
            _ => continue,
        };
        let bad = if r.lo_open { r.lo } else { r.lo - 1.0 };
        let e = m
            .clone()
            .set(&k.path(), Param::Number(bad))
            .expect_err(&k.path());
        assert!(e.to_string().contains(k.name), "{}: {e}", k.path());
        let e = m
            .clone()
            .set(&k.path(), Param::Number(r.hi * 2.0 + 1.0))
            .expect_err(&k.path());
        assert!(e.to_string().contains(k.name), "{}: {e}", k.path());
    }
    // Words: the allowed list is the enum's.
    let e = m.clone().set("plant.integrator", "euler").unwrap_err();
    assert!(e.to_string().contains("\"rk2\", \"rk4\""), "{e}");
}
