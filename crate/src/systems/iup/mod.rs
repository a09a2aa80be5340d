//! The IUP system (§2.6): floor plans ([`plan`], [`svg`]), the map-constrained particle filter with its
//! clustering ([`particles`]), and the run over a walk's steps ([`run`]).
pub mod particles;
pub mod plan;
pub mod run;
pub mod svg;

pub use plan::*;
