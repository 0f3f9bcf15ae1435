//! Foot-ground interaction: linear (11) and non-linear (12) laws, Table II soils, conversion (13).

/// Foot-ground contact law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroundModel {
    /// Linear spring-dashpot, eq. (11).
    Linear,
    /// Linear spring, penetration-weighted damper, eq. (12).
    NonLinear,
}

impl GroundModel {
    /// Every variant, in the order of the config's word list.
    pub const ALL: [Self; 2] = [Self::Linear, Self::NonLinear];

    /// The config words, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 2] = [Self::Linear.name(), Self::NonLinear.name()];

    /// The config word (`linear | nonlinear`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::NonLinear => "nonlinear",
        }
    }

    /// Parses `linear | nonlinear`.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == s)
    }
}

/// The ground numbers actually used by a run, after soil selection and eq. (13).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundParams {
    /// Contact law.
    pub model: GroundModel,
    /// Stiffness K_xF, K_yF [N/m].
    pub stiffness: [f64; 2],
    /// Damping: B (linear, eq. 11) or B' (non-linear, eq. 12).
    pub damping: [f64; 2],
    /// Exponents v_x, v_y (used by the non-linear law).
    pub exponent: [f64; 2],
    /// Coulomb limit mu, `None` = off.
    pub coulomb: Option<f64>,
}

/// A soil: Young's modulus range and linear-model parameters (Table II).
#[derive(Debug, Clone, PartialEq)]
pub struct Soil {
    /// Preset or custom name (`compact-clay`, ...).
    pub name: String,
    /// Young's modulus range [kN/m^2].
    pub young_kn_m2: [f64; 2],
    /// Stiffness K_xF, K_yF [N/m].
    pub stiffness: [f64; 2],
    /// Linear damping B_xF, B_yF [N s/m], eq. (11).
    pub damping: [f64; 2],
}

/// One row of Table II as constants.
#[derive(Debug, Clone, Copy)]
pub struct SoilRow {
    /// Name.
    pub name: &'static str,
    /// Young's modulus range [kN/m^2].
    pub young_kn_m2: [f64; 2],
    /// K_xF [N/m].
    pub k_x: f64,
    /// B_xF [N s/m].
    pub b_x: f64,
    /// K_yF [N/m].
    pub k_y: f64,
    /// B_yF [N s/m].
    pub b_y: f64,
}

impl SoilRow {
    /// The row as an owned [`Soil`].
    pub fn to_soil(&self) -> Soil {
        Soil {
            name: self.name.to_string(),
            young_kn_m2: self.young_kn_m2,
            stiffness: [self.k_x, self.k_y],
            damping: [self.b_x, self.b_y],
        }
    }
}

const fn row(name: &'static str, e: [f64; 2], k_x: f64, b_x: f64, k_y: f64, b_y: f64) -> SoilRow {
    SoilRow {
        name,
        young_kn_m2: e,
        k_x,
        b_x,
        k_y,
        b_y,
    }
}

/// Table II of the paper, soil presets by name.
pub const TABLE_II: [SoilRow; 7] = [
    row(
        "concrete",
        [3.0e7, 3.0e7],
        2604304130.0,
        153097.0,
        3410398265.0,
        175196.0,
    ),
    row(
        "wood",
        [1.3e7, 1.3e7],
        1128531790.0,
        100781.0,
        1477839248.0,
        115328.0,
    ),
    row(
        "gravel",
        [1.0e5, 2.0e5],
        17362028.0,
        12500.0,
        22735988.0,
        14305.0,
    ),
    row("sand", [1.0e4, 8.0e4], 6944811.0, 7906.0, 9094395.0, 9047.0),
    row(
        "compact-clay",
        [3.0e3, 1.5e4],
        1302152.0,
        3423.0,
        1705199.0,
        3917.0,
    ),
    row(
        "loose-clay",
        [5.0e2, 3.0e3],
        260430.0,
        1531.0,
        341040.0,
        1752.0,
    ),
    row("peat", [1.0e2, 5.0e2], 43405.0, 625.0, 56840.0, 715.0),
];

/// Eq. (13): B = B' Delta^v, with Delta the maximum penetration [m].
pub fn linear_from_nonlinear(b_nl: f64, delta_max: f64, v: f64) -> f64 {
    b_nl * delta_max.powf(v)
}

/// Eq. (13) inverted: B' = B / Delta^v.
pub fn nonlinear_from_linear(b_lin: f64, delta_max: f64, v: f64) -> f64 {
    b_lin / delta_max.powf(v)
}

/// Penetration depth raised to v, with the v = 1 case exact and cheap.
#[inline(always)]
fn depth_pow(depth: f64, v: f64) -> f64 {
    if v == 1.0 {
        depth
    } else {
        crate::fastmath::pow_pos(depth, v)
    }
}

/// Contact force of eq. (11) or (12) on a foot at `p`, velocity `v`, touchdown point `p0`.
///
/// Returns (total force, spring part); the difference is the dissipative part.
#[inline(always)]
pub fn contact_force(
    g: &GroundParams,
    p: [f64; 2],
    v: [f64; 2],
    p0: [f64; 2],
) -> ([f64; 2], [f64; 2]) {
    let dx = p[0] - p0[0];
    let dy = p[1] - p0[1];
    let spring = [-g.stiffness[0] * dx, -g.stiffness[1] * dy];
    let (bx, by) = match g.model {
        GroundModel::Linear => (g.damping[0], g.damping[1]),
        GroundModel::NonLinear => {
            let depth = (-dy).max(0.0);
            (
                g.damping[0] * depth_pow(depth, g.exponent[0]),
                g.damping[1] * depth_pow(depth, g.exponent[1]),
            )
        }
    };
    let mut f = [spring[0] - bx * v[0], spring[1] - by * v[1]];
    if let Some(mu) = g.coulomb {
        let limit = mu * f[1].max(0.0);
        f[0] = f[0].clamp(-limit, limit);
    }
    (f, spring)
}

/// Ground spring potential 0.5 K (p - p0)^2 [J].
#[inline(always)]
pub fn spring_energy(g: &GroundParams, p: [f64; 2], p0: [f64; 2]) -> f64 {
    let dx = p[0] - p0[0];
    let dy = p[1] - p0[1];
    0.5 * (g.stiffness[0] * dx * dx + g.stiffness[1] * dy * dy)
}
