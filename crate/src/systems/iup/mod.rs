//! The IUP system (§2.6): floor plans ([`plan`], [`svg`]), the wall index ([`walls`]), the
//! map-constrained particle filter ([`particles`], [`particle_settings`]) and its clustering ([`clustering`],
//! [`coords`]), and the run over a walk's steps ([`run`]).
pub mod clustering;
pub mod coords;
pub mod particle_settings;
pub mod particles;
pub mod plan;
pub mod run;
pub mod svg;
pub mod walls;

pub use plan::*;
