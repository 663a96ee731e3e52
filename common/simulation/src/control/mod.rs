//! Controllers acting on the simulated system: reaction jets ([`jets`]), reaction wheels
//! ([`wheels`]) and the arm's computed-torque tracking ([`arm`]). Each is evaluated once per
//! step from the state at the step's start and held over the step (a digital controller at
//! the step rate).

pub(crate) mod arm;
pub mod jets;
pub mod wheels;
