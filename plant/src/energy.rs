//! Energy bookkeeping: stored, dissipated per damper kind, and actuator work.

/// Energy dissipated since t = 0, by kind [J].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Dissipated {
    /// Body dampers B_xH, B_yH, eq. (10).
    pub body_dampers: f64,
    /// Motor viscous friction B_m, eq. (8, 9a).
    pub motor_friction: f64,
    /// Transmission dampers B_T.
    pub transmission_dampers: f64,
    /// Ground dampers B or B', eq. (11, 12).
    pub ground_dampers: f64,
    /// Backlash impacts (1 - epsilon^2 share) and gap projections, eq. (9b, 9c).
    pub backlash_impacts: f64,
    /// Ground spring energy dropped at lift-off minus that latched at touchdown.
    pub ground_events: f64,
    /// Spring energy released by Coulomb slip (optional friction limit).
    pub coulomb_slip: f64,
}

impl Dissipated {
    /// Sum of all kinds [J].
    pub fn total(&self) -> f64 {
        self.body_dampers
            + self.motor_friction
            + self.transmission_dampers
            + self.ground_dampers
            + self.backlash_impacts
            + self.ground_events
            + self.coulomb_slip
    }
}

/// Energy of the whole robot at the end of the last step [J].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Energy {
    /// Kinetic energy of segments, links, feet, motors and transmission outputs.
    pub kinetic: f64,
    /// Gravitational potential, zero at y = 0.
    pub gravity: f64,
    /// Body spring potential, eq. (10).
    pub body_springs: f64,
    /// Transmission spring potential (levels 2, 3).
    pub transmissions: f64,
    /// Ground spring potential (feet in contact).
    pub ground_springs: f64,
    /// Dissipated since t = 0.
    pub dissipated: Dissipated,
    /// Work done by the actuators since t = 0 (tau_m times the motor speed).
    pub actuator_work: f64,
}

impl Energy {
    /// All potential energies [J].
    pub fn potential(&self) -> f64 {
        self.gravity + self.body_springs + self.transmissions + self.ground_springs
    }

    /// Kinetic plus potential [J].
    pub fn mechanical(&self) -> f64 {
        self.kinetic + self.potential()
    }

    /// Kinetic + potential + dissipated - actuator work: constant for an exact solution [J].
    pub fn balance(&self) -> f64 {
        self.mechanical() + self.dissipated.total() - self.actuator_work
    }
}
