//! TOML schema, defaults, presets and validation messages.

use plant::Param;
use plant::{ConfigError, GroundModel, Integrator, JointLevel, Model};

fn reference_text() -> String {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../reference/paper-tables.toml"
    );
    std::fs::read_to_string(path).expect("in-repo reference/paper-tables.toml")
}

const FOREIGN: &[&str] = &["locomotion", "pade", "controller"];

#[test]
fn the_paper_tables_parse_to_the_paper_default() {
    let m = Model::from_toml_str(&reference_text(), FOREIGN).unwrap();
    assert_eq!(m, Model::paper_default());
    assert_eq!(m.n_legs(), 6);
    assert!((m.dt() - 5e-5).abs() < 1e-18);
    assert_eq!(m.plant.joint_level, JointLevel::Backlash);
    assert_eq!(m.plant.ground_model, GroundModel::NonLinear);
    assert_eq!(m.plant.integrator, Integrator::Rk2);
    // An empty document is the same model.
    assert_eq!(Model::from_toml_str("", &[]).unwrap(), m);
}

#[test]
fn defaults_are_tables_i_and_ii_read_independently() {
    let doc: toml::Table = reference_text().parse().unwrap();
    let m = Model::paper_default();
    let num = |sec: &str, key: &str| doc[sec][key].as_float().unwrap();
    let pair = |sec: &str, key: &str| {
        let a = doc[sec][key].as_array().unwrap();
        [a[0].as_float().unwrap(), a[1].as_float().unwrap()]
    };
    assert_eq!(
        m.robot.legs as i64,
        doc["robot"]["legs"].as_integer().unwrap()
    );
    assert_eq!(m.robot.body_mass_kg, num("robot", "body_mass_kg"));
    assert_eq!(m.robot.link_length_m, [num("robot", "link_length_m"); 2]);
    assert_eq!(
        m.robot.body_stiffness,
        [
            num("robot", "body_stiffness_x"),
            num("robot", "body_stiffness_y")
        ]
    );
    assert_eq!(
        m.robot.body_damping,
        [
            num("robot", "body_damping_x"),
            num("robot", "body_damping_y")
        ]
    );
    assert_eq!(m.joint.motor_inertia, pair("joint", "motor_inertia"));
    assert_eq!(
        m.joint.transmission_inertia,
        pair("joint", "transmission_inertia")
    );
    assert_eq!(m.joint.backlash_rad, pair("joint", "backlash_rad"));
    assert_eq!(m.joint.restitution, pair("joint", "restitution"));
    assert_eq!(
        m.ground.damping_nl,
        [num("ground", "damping_nl_x"), num("ground", "damping_nl_y")]
    );
    assert_eq!(
        m.ground.exponent,
        [num("ground", "exponent_x"), num("ground", "exponent_y")]
    );
    // Table II presets by name.
    let soils = doc["soil"].as_array().unwrap();
    assert_eq!(soils.len(), plant::TABLE_II.len());
    for s in soils {
        let name = s["name"].as_str().unwrap();
        let p = m.soil(name).unwrap_or_else(|| panic!("preset {name}"));
        let f = |k: &str| s[k].as_float().unwrap();
        assert_eq!(p.stiffness, [f("k_x"), f("k_y")], "{name}");
        assert_eq!(p.damping, [f("b_x"), f("b_y")], "{name}");
        let e = s["young_kn_m2"].as_array().unwrap();
        assert_eq!(
            p.young_kn_m2,
            [e[0].as_float().unwrap(), e[1].as_float().unwrap()],
            "{name}"
        );
    }
}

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
    let m = Model::from_toml_str(
        "[plant]\nsoil = \"mud\"\nground_model = \"linear\"\n[[soil]]\nname = \"mud\"\nk_x = 1.0e4\nb_x = 100.0\nk_y = 2.0e4\nb_y = 200.0\n",
        &[],
    )
    .unwrap();
    assert_eq!(m.ground_params().stiffness, [1.0e4, 2.0e4]);
    assert_eq!(m.ground_params().damping, [100.0, 200.0]);
}

fn err(text: &str) -> ConfigError {
    Model::from_toml_str(text, FOREIGN).expect_err(text)
}

fn invalid(text: &str, key: &str, value: &str, allowed: &str) {
    match err(text) {
        ConfigError::Invalid {
            key: k,
            value: v,
            allowed: a,
        } => {
            assert_eq!(k, key, "{text}");
            assert_eq!(v, value, "{text}");
            assert!(
                a.contains(allowed),
                "{text}: allowed {a:?} should mention {allowed:?}"
            );
            let msg = ConfigError::Invalid {
                key: k,
                value: v,
                allowed: a,
            }
            .to_string();
            assert!(msg.contains(key) && msg.contains(value), "{msg}");
        }
        other => panic!("{text}: {other:?}"),
    }
}

#[test]
fn non_physical_values_are_rejected_with_key_value_and_range() {
    invalid(
        "[robot]\nbody_mass_kg = -1.0",
        "robot.body_mass_kg",
        "-1",
        "(0,",
    );
    invalid(
        "[robot]\nfoot_mass_kg = 0.0",
        "robot.foot_mass_kg",
        "0",
        "(0,",
    );
    invalid(
        "[robot]\nlink_length_m = [0.5, 0.0]",
        "robot.link_length_m[1]",
        "0",
        "(0,",
    );
    invalid(
        "[robot]\nbody_stiffness_y = 0",
        "robot.body_stiffness_y",
        "0",
        "(0,",
    );
    invalid("[robot]\nlegs = 5", "robot.legs", "5", "even");
    invalid("[robot]\nlegs = 2", "robot.legs", "2", "even");
    invalid(
        "[joint]\nrestitution = [0.8, 1.2]",
        "joint.restitution[1]",
        "1.2",
        "[0, 1]",
    );
    invalid(
        "[joint]\ntransmission_stiffness = -5.0",
        "joint.transmission_stiffness[0]",
        "-5",
        "(0,",
    );
    invalid(
        "[joint]\ntorque_max_nm = 0",
        "joint.torque_max_nm",
        "0",
        "(0,",
    );
    invalid(
        "[ground]\nstiffness_x = -1",
        "ground.stiffness_x",
        "-1",
        "(0,",
    );
    invalid("[plant]\nrate_hz = 0", "plant.rate_hz", "0", "[1,");
    invalid(
        "[plant]\nintegrator = \"euler\"",
        "plant.integrator",
        "\"euler\"",
        "rk2",
    );
    invalid(
        "[plant]\njoint_level = \"rigid\"",
        "plant.joint_level",
        "\"rigid\"",
        "backlash",
    );
    invalid(
        "[plant]\ncoulomb_friction = -0.5",
        "plant.coulomb_friction",
        "-0.5",
        "(0,",
    );
    invalid(
        "[robot]\nbody_mass_kg = \"heavy\"",
        "robot.body_mass_kg",
        "\"heavy\"",
        "number",
    );
}

#[test]
fn unknown_names_are_rejected() {
    assert_eq!(
        err("[robot]\nwings = 2"),
        ConfigError::UnknownKey {
            key: "robot.wings".into()
        }
    );
    assert_eq!(
        err("[weather]\nrain = 1"),
        ConfigError::UnknownSection {
            section: "weather".into()
        }
    );
    // Foreign sections are only skipped when the caller says so.
    assert!(matches!(
        Model::from_toml_str(&reference_text(), &[]),
        Err(ConfigError::UnknownSection { .. })
    ));
    match err("[plant]\nsoil = \"lava\"") {
        ConfigError::UnknownSoil { name, known } => {
            assert_eq!(name, "lava");
            assert!(known.iter().any(|k| k == "compact-clay") && known.len() == 7);
            let msg = ConfigError::UnknownSoil { name, known }.to_string();
            assert!(msg.contains("lava") && msg.contains("peat"), "{msg}");
        }
        other => panic!("{other:?}"),
    }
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

/// The key table: every key's default is inside its own range, the resolved
/// configuration of a model builds that model again, and each key's range
/// refuses a value just outside it.
#[test]
fn the_key_table_drives_reading_validation_and_the_resolved_configuration() {
    use plant::config::{resolved, Field, KEYS, SECTIONS};
    let m = Model::paper_default();
    let mut seen = std::collections::HashSet::new();
    for k in KEYS {
        assert!(seen.insert(k.path()), "{} listed twice", k.path());
        assert!(SECTIONS.contains(&k.section), "{}", k.path());
        assert!(!k.meaning.is_empty(), "{} has no meaning", k.path());
    }
    // Round trip: the default, and a model with every kind of field changed.
    let text = toml::to_string(&resolved(&m)).unwrap();
    assert_eq!(Model::from_toml_str(&text, &[]).unwrap(), m, "{text}");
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
    let text = toml::to_string(&resolved(&changed)).unwrap();
    assert_eq!(Model::from_toml_str(&text, &[]).unwrap(), changed, "{text}");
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
