//! The DBC of the protocol with the controller's names for the codes it
//! carries (gaits, trajectories, time origins): `protocol/hexapod.dbc` is this text for a
//! hexapod (`hil dbc` prints it; a test keeps the file equal to it).
//! For a bus whose Sensor forces go at another FORCE_LSB, [`text_for`]
//! writes FX and FY with that factor (`hil dbc --set controller.force_lsb_n=2`).

use controller::config::{Gait, TimeOrigin, Trajectory};
use protocol::ForceLsb;

/// The DBC text for a robot with `legs` legs (FX and FY at the default 1 N per count).
pub fn text(legs: u8) -> String {
    text_for(legs, ForceLsb::default())
}

/// The DBC text for a robot with `legs` legs whose Sensor forces go at
/// `force_lsb` N per count (the factor and range of FX and FY).
pub fn text_for(legs: u8, force_lsb: ForceLsb) -> String {
    let upper = |names: &[&str]| -> Vec<String> {
        // DBC value names as identifiers: `sine-printed` is SINE_PRINTED.
        names
            .iter()
            .map(|n| n.to_ascii_uppercase().replace('-', "_"))
            .collect()
    };
    let gait = upper(&Gait::NAMES);
    let trajectory = upper(&Trajectory::NAMES);
    let gait: Vec<&str> = gait.iter().map(String::as_str).collect();
    let trajectory: Vec<&str> = trajectory.iter().map(String::as_str).collect();
    let time_origin = upper(&TimeOrigin::NAMES);
    let time_origin: Vec<&str> = time_origin.iter().map(String::as_str).collect();
    let law = upper(controller::config::Law::NAMES);
    let law: Vec<&str> = law.iter().map(String::as_str).collect();
    protocol::dbc::dbc(
        legs,
        protocol::dbc::Names {
            gait: &gait,
            trajectory: &trajectory,
            time_origin: &time_origin,
            law: &law,
        },
    )
    .with_force_lsb(force_lsb)
    .to_string()
}

/// The DBC of `bus.profile = "mit"` for `joints` actuators with the
/// settings `s` (docs/ACTUATORS.md): a command message per joint on its
/// identifier (`bus.mit_ids`), and the replies on `bus.mit_master_id`. The enter, exit and set-zero frames share
/// the command's identifier; they decode as a command of all-ones fields.
pub fn mit_text(joints: u8, s: &crate::bus::Settings) -> String {
    let (r, master, ids) = (&s.mit_ranges, s.mit_master_id, s.mit_ids);
    use std::fmt::Write as _;
    // (name, start bit of the MSB in DBC's Motorola numbering, bits, min, max, unit)
    let signal = |out: &mut String,
                  name: &str,
                  start: u32,
                  bits: u32,
                  lo: f32,
                  hi: f32,
                  unit: &str,
                  to: &str| {
        let top = ((1u32 << bits) - 1) as f64;
        let (lo, hi) = (f64::from(lo), f64::from(hi));
        let scale = (hi - lo) / top;
        let _ = writeln!(
            out,
            " SG_ {name} : {start}|{bits}@0+ ({scale},{lo}) [{lo}|{hi}] \"{unit}\" {to}"
        );
    };
    let mut out =
        String::from("VERSION \"hexapod-hil mit\"\n\n\nNS_ :\n\tCM_\n\nBS_:\n\nBU_: MASTER");
    for j in 1..=joints {
        let _ = write!(out, " JOINT{j}");
    }
    out.push_str("\n\n");
    for j in 1..=joints {
        let id = ids.id(usize::from(j) - 1);
        let _ = writeln!(out, "BO_ {id} MIT_COMMAND_JOINT{j}: 8 MASTER");
        let to = format!("JOINT{j}");
        signal(&mut out, "P_DES", 7, 16, -r.p_max, r.p_max, "rad", &to);
        signal(&mut out, "V_DES", 23, 12, -r.v_max, r.v_max, "rad/s", &to);
        signal(&mut out, "KP", 27, 12, 0.0, r.kp_max, "N m/rad", &to);
        signal(&mut out, "KD", 47, 12, 0.0, r.kd_max, "N m s/rad", &to);
        signal(&mut out, "T_FF", 51, 12, -r.t_max, r.t_max, "N m", &to);
        out.push('\n');
    }
    let _ = writeln!(out, "BO_ {master} MIT_REPLY: 6 JOINT1");
    let _ = writeln!(out, " SG_ ID : 7|8@0+ (1,0) [0|255] \"\" MASTER");
    signal(&mut out, "P", 15, 16, -r.p_max, r.p_max, "rad", "MASTER");
    signal(&mut out, "V", 31, 12, -r.v_max, r.v_max, "rad/s", "MASTER");
    signal(&mut out, "T", 35, 12, -r.t_max, r.t_max, "N m", "MASTER");
    out.push('\n');
    let _ = writeln!(out, "CM_ BO_ {master} \"Every actuator's reply to each 8-byte frame: its node id, position, speed, torque (protocol/src/mit.rs).\";");
    out
}
