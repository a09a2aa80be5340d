//! Evaluation, on top of the systems: [`metrics`] (§3), the walk [`simulator`] with the seed hardware's sensors,
//! the paper's [`experiments`] (Tables 1–3), and the [`bench`] inputs.
pub mod bench;
pub mod experiments;
pub mod metrics;
pub mod simulator;
