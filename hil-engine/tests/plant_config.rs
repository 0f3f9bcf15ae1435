//! The plant's sections of the TOML configuration, read through the
//! plant's typed parameter API (`hil_engine::config::plant`): the paper's
//! tables, defaults, presets, validation messages and the resolved
//! configuration's round trip.

use hil_engine::config::model::{read, resolved};
use hil_engine::config::ConfigError;
use plant::{GroundModel, Integrator, JointLevel, Model};

fn reference_text() -> String {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../reference/paper-tables.toml"
    );
    std::fs::read_to_string(path).expect("in-repo reference/paper-tables.toml")
}

/// The model the plant sections of TOML `text` give.
fn from_toml(text: &str) -> Result<Model, ConfigError> {
    read(&text.parse().expect("TOML"))
}

#[test]
fn the_paper_tables_parse_to_the_paper_default() {
    let m = from_toml(&reference_text()).unwrap();
    assert_eq!(m, Model::paper_default());
    assert_eq!(m.n_legs(), 6);
    assert!((m.dt() - 5e-5).abs() < 1e-18);
    assert_eq!(m.plant.joint_level, JointLevel::Backlash);
    assert_eq!(m.plant.ground_model, GroundModel::NonLinear);
    assert_eq!(m.plant.integrator, Integrator::Rk2);
    // An empty document is the same model.
    assert_eq!(from_toml("").unwrap(), m);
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
fn a_soil_of_ones_own_by_its_numbers() {
    let m = from_toml(
        "[plant]\nsoil = \"mud\"\nground_model = \"linear\"\n[[soil]]\nname = \"mud\"\nk_x = 1.0e4\nb_x = 100.0\nk_y = 2.0e4\nb_y = 200.0\n",
    )
    .unwrap();
    assert_eq!(m.ground_params().stiffness, [1.0e4, 2.0e4]);
    assert_eq!(m.ground_params().damping, [100.0, 200.0]);
    let e = from_toml("[[soil]]\nname = \"mud\"\nk_x = 1.0\n").unwrap_err();
    assert!(e.to_string().contains("soil[0].b_x"), "{e}");
}

fn err(text: &str) -> ConfigError {
    from_toml(text).expect_err(text)
}

fn invalid(text: &str, key: &str, value: &str, allowed: &str) {
    match err(text) {
        ConfigError::Value {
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
            let msg = ConfigError::Value {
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
fn unknown_names_are_rejected_with_the_closest() {
    match err("[robot]\nleg = 6") {
        ConfigError::UnknownKey {
            section,
            key,
            suggestion,
            ..
        } => {
            assert_eq!((section.as_str(), key.as_str()), ("robot", "leg"));
            assert_eq!(suggestion.as_deref(), Some("legs"));
        }
        other => panic!("{other:?}"),
    }
    let e = err("[plant]\nsoil = \"lava\"");
    let msg = e.to_string();
    assert!(
        msg.contains("plant.soil") && msg.contains("lava") && msg.contains("peat"),
        "{msg}"
    );
    assert!(matches!(err("robot = 1"), ConfigError::NotASection { .. }));
}

/// The resolved configuration of a model builds that model again: the
/// default, and a model with every kind of field changed.
#[test]
fn the_resolved_configuration_builds_the_same_model() {
    let m = Model::paper_default();
    let text = toml::to_string(&resolved(&m)).unwrap();
    assert_eq!(from_toml(&text).unwrap(), m, "{text}");
    let mut changed = m.clone();
    changed.set("robot.legs", 8_i64).unwrap();
    changed.set("joint.backlash_rad", 0.002).unwrap();
    changed.set("plant.integrator", "rk4").unwrap();
    changed.set("plant.soil", "sand").unwrap();
    changed.set("plant.coulomb_friction", 0.6).unwrap();
    changed.set("ground.damping_y", 1234.0).unwrap();
    let text = toml::to_string(&resolved(&changed)).unwrap();
    // With a soil, [ground] holds the soil's numbers (the values the run
    // uses): the same ground, and the model differs only in the [ground]
    // numbers the soil overrides.
    let back = from_toml(&text).unwrap();
    assert_eq!(back.ground_params(), changed.ground_params(), "{text}");
    assert_ne!(back.ground, changed.ground, "[ground] shows sand's numbers");
    let mut same = back.clone();
    same.ground = changed.ground.clone();
    assert_eq!(same, changed, "{text}");
}
