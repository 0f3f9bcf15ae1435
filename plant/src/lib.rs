//! Plant simulator: the planar multi-legged robot of Silva, Machado and Lopes (2005).
//!
//! Model (constant, validated, [`Model`]) and data (evolving, [`Plant`]) are separate.
//! Per leg the 4-DoF chain of eq. (5-6) in closed form, joints of eq. (7-9), body
//! springs of eq. (10), ground of eq. (11-13), RK2/RK4 at a fixed step with hybrid
//! events at step boundaries. The crate knows nothing of the controller or the bus.

mod block;
mod blocks;
pub mod body;
mod boundary;
pub mod config;
mod dispatch;
pub mod dynamics;
pub mod energy;
pub mod fastmath;
pub mod ground;
pub mod guard;
mod integrate;
pub mod joint;
mod kernels;
mod lanes;
pub mod leg;
pub mod model;
mod plant;
mod simd;
pub mod stability;
pub mod state;

pub use config::{ConfigError, Param};
pub use dispatch::Dispatch;
pub use energy::{Dissipated, Energy};
pub use ground::{Soil, TABLE_II};
pub use guard::{Divergence, Quantity};
pub use leg::LegOutputs;
pub use model::{
    ContactSolver, EncoderSide, GroundModel, GroundParams, ImpactInertia, Integrator, JointLevel,
    Model,
};
pub use plant::{InitError, Plant};
pub use stability::{stable_rate_estimate, RateEstimate};
pub use state::{Gear, LegInit};
