//! The columns of `ticks.csv`, listed once: name, unit, meaning and the
//! value written. The header, the row writer, `hil columns`, the schema
//! file beside each `ticks.csv` (`ticks.schema.csv`) and the readers'
//! column names ([`Col`], [`LegCol`]) all come from these lists.
//!
//! Every row is the plant's state at `t_k = k / f_sc` (before the tick's
//! command is applied), the command the controller sent on the bus for tick
//! `k`, and the planned reference at `t_k` (computed by the host from the
//! same planner the firmware runs, so every transport logs the same row).

use crate::bus::LegCommand;
use controller::trajectory::{LegPlan, Phase};
use plant::{Energy, LegOutputs};

/// What one leg's columns are written from.
pub struct LegRow<'a> {
    /// The plant's outputs of the leg.
    pub o: &'a LegOutputs,
    /// The planned reference.
    pub p: &'a LegPlan,
    /// The joint reference from inverse kinematics of the plan [rad].
    pub r: [f32; 2],
    /// The command the leg sent.
    pub c: &'a LegCommand,
}

/// What the body and energy columns are written from.
pub struct BodyRow<'a> {
    /// Time t_k [s].
    pub t: f64,
    /// The body's centre: the mean of the hips (x, y) [m].
    pub body: [f64; 2],
    /// The energy ledger.
    pub energy: &'a Energy,
}

/// How a column's cells are written (and read back).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    /// An f64, shortest round-trip text.
    F64,
    /// An f32 (the controller's arithmetic), shortest round-trip text.
    F32,
    /// A non-negative integer.
    Int,
    /// 0 or 1.
    Flag,
    /// A code with names (the state and fault codes).
    Code,
}

/// One column's description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ColumnInfo {
    /// The name (per-leg columns: without the `legN_` prefix).
    pub name: &'static str,
    /// SI unit ("" for flags, codes and counts).
    pub unit: &'static str,
    /// What it is.
    pub meaning: &'static str,
    /// How its cells are written.
    pub cell: Cell,
}

macro_rules! columns {
    (
        body { $($bv:ident : $bname:literal, $bunit:literal, $bcell:ident, $bmeaning:literal => |$b:ident| $bexpr:expr;)* }
        leg { $($lv:ident : $lname:literal, $lunit:literal, $lcell:ident, $lmeaning:literal => |$l:ident| $lexpr:expr;)* }
        tail { $($tv:ident : $tname:literal, $tunit:literal, $tcell:ident, $tmeaning:literal => |$t:ident| $texpr:expr;)* }
    ) => {
        /// A column of the body or the energy ledger (not per leg).
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Col { $( #[doc = $bmeaning] $bv, )* $( #[doc = $tmeaning] $tv, )* }

        /// A per-leg column (`leg{i}_{name}`).
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum LegCol { $( #[doc = $lmeaning] $lv, )* }

        /// The body columns before the legs', in file order.
        pub const BODY: &[ColumnInfo] = &[ $( ColumnInfo { name: $bname, unit: $bunit, meaning: $bmeaning, cell: Cell::$bcell }, )* ];
        /// The per-leg columns, in file order.
        pub const LEG: &[ColumnInfo] = &[ $( ColumnInfo { name: $lname, unit: $lunit, meaning: $lmeaning, cell: Cell::$lcell }, )* ];
        /// The columns after the legs', in file order.
        pub const TAIL: &[ColumnInfo] = &[ $( ColumnInfo { name: $tname, unit: $tunit, meaning: $tmeaning, cell: Cell::$tcell }, )* ];

        impl Col {
            /// The column's name.
            pub const fn name(self) -> &'static str {
                match self { $( Col::$bv => $bname, )* $( Col::$tv => $tname, )* }
            }
        }

        impl LegCol {
            /// Every per-leg column, in file order.
            pub const ALL: &'static [LegCol] = &[ $( LegCol::$lv, )* ];

            /// The name without the `legN_` prefix.
            pub const fn name(self) -> &'static str {
                match self { $( LegCol::$lv => $lname, )* }
            }
        }

        /// Writes the body columns.
        fn write_body(csv: &mut impl CellSink, row: &BodyRow<'_>) {
            $( { let $b = row; write_cell!(csv, $bcell, $bexpr); } )*
        }

        /// Writes one leg's columns.
        fn write_leg(csv: &mut impl CellSink, row: &LegRow<'_>) {
            $( { let $l = row; write_cell!(csv, $lcell, $lexpr); } )*
        }

        /// Writes the columns after the legs'.
        fn write_tail(csv: &mut impl CellSink, row: &BodyRow<'_>) {
            $( { let $t = row; write_cell!(csv, $tcell, $texpr); } )*
        }
    };
}

/// Where a row's cells go, in column order (the run's logs, `log::rows`).
pub trait CellSink {
    /// An f64 cell.
    fn f64(&mut self, x: f64);
    /// An f32 cell.
    fn f32(&mut self, x: f32);
    /// An integer cell.
    fn int(&mut self, x: u64);
}

macro_rules! write_cell {
    ($csv:ident, F64, $e:expr) => {
        $csv.f64($e)
    };
    ($csv:ident, F32, $e:expr) => {
        $csv.f32($e)
    };
    ($csv:ident, Int, $e:expr) => {
        $csv.int($e)
    };
    ($csv:ident, Flag, $e:expr) => {
        $csv.int(u64::from($e))
    };
    ($csv:ident, Code, $e:expr) => {
        $csv.int(u64::from($e))
    };
}

columns! {
    body {
        T: "t", "s", F64, "time t_k = k / f_sc of the row" => |b| b.t;
        BodyX: "body_x", "m", F64, "body centre x: the mean of the hips (forward)" => |b| b.body[0];
        BodyY: "body_y", "m", F64, "body centre y: the mean of the hips (up)" => |b| b.body[1];
    }
    leg {
        Theta1: "theta1", "rad", F64, "hip angle theta_1 from the downward vertical" => |l| l.o.theta[0];
        Theta2: "theta2", "rad", F64, "knee angle theta_2 relative to link 1" => |l| l.o.theta[1];
        Theta1Dot: "theta1_dot", "rad/s", F64, "hip angular rate" => |l| l.o.theta_dot[0];
        Theta2Dot: "theta2_dot", "rad/s", F64, "knee angular rate" => |l| l.o.theta_dot[1];
        Theta1Ddot: "theta1_ddot", "rad/s^2", F64, "hip angular acceleration" => |l| l.o.theta_ddot[0];
        Theta2Ddot: "theta2_ddot", "rad/s^2", F64, "knee angular acceleration" => |l| l.o.theta_ddot[1];
        Theta1D: "theta1_d", "rad", F32, "hip reference: inverse kinematics of the planned foot (eq. 4)" => |l| l.r[0];
        Theta2D: "theta2_d", "rad", F32, "knee reference: inverse kinematics of the planned foot (eq. 4)" => |l| l.r[1];
        Motor1: "motor1", "rad", F64, "hip motor angle (after the gear, before the transmission)" => |l| l.o.motor[0];
        Motor2: "motor2", "rad", F64, "knee motor angle (after the gear, before the transmission)" => |l| l.o.motor[1];
        HipX: "hip_x", "m", F64, "hip x" => |l| l.o.hip[0];
        HipY: "hip_y", "m", F64, "hip y" => |l| l.o.hip[1];
        HipXD: "hip_x_d", "m", F32, "planned hip x (eq. 3)" => |l| l.p.hip.p[0];
        HipYD: "hip_y_d", "m", F32, "planned hip y (eq. 3)" => |l| l.p.hip.p[1];
        FootX: "foot_x", "m", F64, "foot x" => |l| l.o.foot[0];
        FootY: "foot_y", "m", F64, "foot y" => |l| l.o.foot[1];
        FootXD: "foot_x_d", "m", F32, "planned foot x (eq. 1-2)" => |l| l.p.foot.p[0];
        FootYD: "foot_y_d", "m", F32, "planned foot y (eq. 1-2)" => |l| l.p.foot.p[1];
        Fx: "fx", "N", F64, "ground force on the foot, x (eq. 11-13)" => |l| l.o.ground_force[0];
        Fy: "fy", "N", F64, "ground force on the foot, y (eq. 11-13)" => |l| l.o.ground_force[1];
        Contact: "contact", "", Flag, "1 while the foot touches the ground" => |l| l.o.contact;
        SupportD: "support_d", "", Flag, "1 while the plan has the leg in support" => |l| matches!(l.p.phase, Phase::Support);
        Tau1: "tau1", "N m", F64, "hip torque command as received on the bus" => |l| l.c.tau[0];
        Tau2: "tau2", "N m", F64, "knee torque command as received on the bus" => |l| l.c.tau[1];
        TauM1: "tau_m1", "N m", F64, "hip torque the actuator applies (saturated, eq. 7)" => |l| l.o.tau_motor[0];
        TauM2: "tau_m2", "N m", F64, "knee torque the actuator applies (saturated, eq. 7)" => |l| l.o.tau_motor[1];
        TauI1: "tau_i1", "N m", F64, "hip inertial torque H(theta) theta_ddot (eq. 5)" => |l| l.o.tau_inertial[0];
        TauI2: "tau_i2", "N m", F64, "knee inertial torque H(theta) theta_ddot (eq. 5)" => |l| l.o.tau_inertial[1];
        TauC1: "tau_c1", "N m", F64, "hip Coriolis and centrifugal torque c(theta, theta_dot) (eq. 5)" => |l| l.o.tau_coriolis[0];
        TauC2: "tau_c2", "N m", F64, "knee Coriolis and centrifugal torque c(theta, theta_dot) (eq. 5)" => |l| l.o.tau_coriolis[1];
        TauG1: "tau_g1", "N m", F64, "hip gravity torque g(theta) (eq. 5)" => |l| l.o.tau_gravity[0];
        TauG2: "tau_g2", "N m", F64, "knee gravity torque g(theta) (eq. 5)" => |l| l.o.tau_gravity[1];
        Sat1: "sat1", "", Flag, "1 when the controller clamped the hip demand to +-tau_max" => |l| l.c.saturated[0];
        Sat2: "sat2", "", Flag, "1 when the controller clamped the knee demand to +-tau_max" => |l| l.c.saturated[1];
        Impacts1: "impacts1", "", Int, "hip gear impacts so far (backlash, eq. 9)" => |l| l.o.backlash_impacts[0];
        Impacts2: "impacts2", "", Int, "knee gear impacts so far (backlash, eq. 9)" => |l| l.o.backlash_impacts[1];
        State: "state", "", Code, "the controller's state code (see the schema's codes) as its frames carried it; while the leg was unheard, the last heard, except after a fault the leg dated on being heard again (from summary.json's faults[].tick; seen_tick is when the plant heard it)" => |l| l.c.state;
        Fault: "fault", "", Code, "the controller's fault code (see the schema's codes) from the tick the controller faulted (summary.json's faults[].tick), also while the plant could not hear the leg (a silenced leg; seen_tick is when the plant heard it); otherwise as its frames carried it" => |l| l.c.fault;
        Missing: "missing", "", Flag, "1 when the leg's command for this tick did not arrive" => |l| l.c.missing;
    }
    tail {
        EnergyKinetic: "energy_kinetic", "J", F64, "kinetic energy of the robot" => |b| b.energy.kinetic;
        EnergyPotential: "energy_potential", "J", F64, "potential energy (gravity and springs)" => |b| b.energy.potential();
        EnergyDissipated: "energy_dissipated", "J", F64, "energy dissipated so far (dampers, friction, impacts)" => |b| b.energy.dissipated.total();
        ActuatorWork: "actuator_work", "J", F64, "work done by the actuators so far" => |b| b.energy.actuator_work;
    }
}

/// The name of per-leg column `c` of leg `leg` (1-based): `leg3_fy`.
pub fn leg_name(leg: usize, c: LegCol) -> String {
    format!("leg{leg}_{}", c.name())
}

/// The index in a row of leg `leg`'s (0-based) column `c`.
pub fn leg_index(leg: usize, c: LegCol) -> usize {
    BODY.len() + leg * LEG.len() + c as usize
}

/// The description of a column by its full name (`t`, `leg3_fy`).
pub fn info_of(name: &str) -> Option<ColumnInfo> {
    let leg_part = name
        .strip_prefix("leg")
        .and_then(|r| r.split_once('_'))
        .filter(|(i, _)| !i.is_empty() && i.bytes().all(|b| b.is_ascii_digit()));
    match leg_part {
        Some((_, c)) => LEG.iter().find(|l| l.name == c).copied(),
        None => BODY.iter().chain(TAIL).find(|l| l.name == name).copied(),
    }
}

/// Each column's kind for `n` legs, in file order.
pub fn kinds(n: usize) -> Vec<Cell> {
    let legs = (0..n).flat_map(|_| LEG.iter());
    BODY.iter()
        .chain(legs)
        .chain(TAIL)
        .map(|c| c.cell)
        .collect()
}

/// The column names of `ticks.csv` for `n` legs, in file order.
pub fn header(n: usize) -> Vec<String> {
    let mut h: Vec<String> = BODY.iter().map(|c| c.name.to_string()).collect();
    for i in 1..=n {
        h.extend(LEG.iter().map(|c| format!("leg{i}_{}", c.name)));
    }
    h.extend(TAIL.iter().map(|c| c.name.to_string()));
    h
}

/// Every column of a run with `n` legs, with its full name, in file order.
pub fn all(n: usize) -> Vec<(String, ColumnInfo)> {
    let mut v: Vec<(String, ColumnInfo)> = BODY.iter().map(|c| (c.name.to_string(), *c)).collect();
    for i in 1..=n {
        v.extend(LEG.iter().map(|c| (format!("leg{i}_{}", c.name), *c)));
    }
    v.extend(TAIL.iter().map(|c| (c.name.to_string(), *c)));
    v
}

impl Cell {
    /// The type's name in the schema.
    pub const fn name(self) -> &'static str {
        match self {
            Cell::F64 => "f64",
            Cell::F32 => "f32",
            Cell::Int => "int",
            Cell::Flag => "flag",
            Cell::Code => "code",
        }
    }
}

/// `ticks.schema.json`: every column of a run with `n` legs (name, unit,
/// type, meaning, in file order) and the names of the state and fault
/// codes, for tools that read `ticks.csv` without this project's code.
pub fn schema_json(n: usize) -> serde_json::Value {
    let cols: Vec<serde_json::Value> = all(n)
        .into_iter()
        .map(|(name, c)| {
            serde_json::json!({"name": name, "unit": c.unit, "type": c.cell.name(), "meaning": c.meaning})
        })
        .collect();
    let states: serde_json::Map<String, serde_json::Value> = protocol::NodeState::ALL
        .iter()
        .map(|s| ((*s as u8).to_string(), s.name().into()))
        .collect();
    let faults: serde_json::Map<String, serde_json::Value> = protocol::FaultCode::ALL
        .iter()
        .map(|f| ((*f as u8).to_string(), f.name().into()))
        .collect();
    serde_json::json!({
        "file": "ticks.csv",
        "rows": "one per control tick k, at t_k = k / f_sc; the plant's state before tick k's command is applied, the command received for tick k, the plan at t_k",
        "columns": cols,
        "codes": {"state": states, "fault": faults},
    })
}

/// Writes one row: the body, each leg, the energy ledger.
pub fn write_row<'a>(
    csv: &mut impl CellSink,
    body: &BodyRow<'_>,
    legs: impl Iterator<Item = LegRow<'a>>,
) {
    write_body(csv, body);
    for l in legs {
        write_leg(csv, &l);
    }
    write_tail(csv, body);
}
