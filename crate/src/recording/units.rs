//! Physical units recognised in headers (`Name (unit)`) and column maps.
use serde::{Deserialize, Serialize};

/// Standard gravity, m/s^2, used to convert g to m/s^2.
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

/// What a column measures, which fixes the units it may carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Time or timestamp.
    Time,
    /// Specific force.
    Acceleration,
    /// Angular rate.
    AngularRate,
    /// Distance (proximity ranges).
    Length,
}

/// A unit and its factor to SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    /// Multiply a value in this unit by this to get SI (s, m/s^2, rad/s, m).
    pub to_si: f64,
}

/// A header split into its name and the unit in brackets, if any: `Time (s)` -> (`Time`, `s`).
pub fn split_unit(header: &str) -> (&str, Option<&str>) {
    let h = header.trim();
    if let (Some(open), true) = (h.rfind('('), h.ends_with(')')) {
        (h[..open].trim(), Some(h[open + 1..h.len() - 1].trim()))
    } else if let (Some(open), true) = (h.rfind('['), h.ends_with(']')) {
        (h[..open].trim(), Some(h[open + 1..h.len() - 1].trim()))
    } else {
        (h, None)
    }
}

/// Parse a unit string for a quantity. Accepts the common spellings (`g`, `m/s^2`, `m/s²`, `deg/s`, `°/s`,
/// `dps`, `rad/s`, `s`, `ms`, `us`, `µs`, `m`, `cm`, `mm`).
pub fn parse_unit(quantity: Quantity, text: &str) -> Option<Unit> {
    let t: String = text
        .trim()
        .to_ascii_lowercase()
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    let to_si = match quantity {
        Quantity::Time => match t.as_str() {
            "s" | "sec" | "seconds" => 1.0,
            "ms" | "msec" => 1e-3,
            "us" | "µs" | "μs" | "usec" => 1e-6,
            "ns" => 1e-9,
            _ => return None,
        },
        // Counts are kept as read (factor 1); the calibration carries their scale.
        Quantity::Acceleration | Quantity::AngularRate if is_counts(&t) => 1.0,
        Quantity::Acceleration => match t.as_str() {
            "g" => STANDARD_GRAVITY_MPS2,
            "m/s^2" | "m/s²" | "m/s2" | "mps2" | "ms^-2" | "ms-2" | "m*s^-2" => 1.0,
            "mg" => STANDARD_GRAVITY_MPS2 * 1e-3,
            _ => return None,
        },
        Quantity::AngularRate => match t.as_str() {
            "deg/s" | "°/s" | "dps" | "degree/s" | "degrees/s" => std::f64::consts::PI / 180.0,
            "rad/s" | "rps" | "radps" => 1.0,
            _ => return None,
        },
        Quantity::Length => match t.as_str() {
            "m" => 1.0,
            "cm" => 1e-2,
            "mm" => 1e-3,
            _ => return None,
        },
    };
    Some(Unit { to_si })
}

/// True for a unit that names raw ADC counts (`counts`, `lsb`, `raw`): values with no fixed SI factor, turned into
/// m/s² and rad/s by a calibration solved from a session in counts (`footpath calibrate`, docs/CALIBRATION.md).
pub fn is_counts(text: &str) -> bool {
    matches!(
        text.trim().to_ascii_lowercase().as_str(),
        "counts" | "count" | "lsb" | "raw" | "adc"
    )
}

/// Units accepted for a quantity, for error messages.
pub fn accepted_units(quantity: Quantity) -> &'static str {
    match quantity {
        Quantity::Time => "s, ms, us (µs)",
        Quantity::Acceleration => "g, mg, m/s^2, counts",
        Quantity::AngularRate => "deg/s, rad/s, counts",
        Quantity::Length => "m, cm, mm",
    }
}
