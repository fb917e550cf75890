//! Geometry of one double-acting hydraulic cylinder: ram areas, piston position
//! and the chamber volumes that set its hydraulic stiffness.
//!
//! Conventions: SI units; the piston position `y` is 0 fully retracted and
//! `stroke` fully extended; "head" is the cap-end chamber (area `A_i`), "rod" the
//! annulus chamber (area `A_o`), as in the paper's equations (1)–(2).

use crate::scalar::Scalar;
use core::f64::consts::PI;

/// Fixed dimensions of one cylinder (all SI: metres, cubic metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CylinderGeometry {
    /// Piston (bore) diameter, m.
    pub bore: f64,
    /// Rod diameter, m (must be smaller than `bore`).
    pub rod: f64,
    /// Usable stroke, m.
    pub stroke: f64,
    /// Head-side volume at `y = 0` (fully retracted), incl. hoses, m³.
    pub dead_volume_head: f64,
    /// Rod-side volume at `y = stroke` (fully extended), incl. hoses, m³.
    pub dead_volume_rod: f64,
    /// Pin-to-pin length when fully retracted, m.
    pub retracted_length: f64,
}

impl CylinderGeometry {
    /// Head-side ram area `A_i = π·bore²/4`, m².
    pub fn head_area(&self) -> f64 {
        PI * self.bore * self.bore / 4.0
    }

    /// Rod-side (annulus) ram area `A_o = π·(bore² − rod²)/4`, m².
    pub fn rod_side_area(&self) -> f64 {
        PI * (self.bore * self.bore - self.rod * self.rod) / 4.0
    }

    /// Area ratio `α = A_o / A_i` (≤ 1 for a single-rod cylinder).
    pub fn area_ratio(&self) -> f64 {
        self.rod_side_area() / self.head_area()
    }

    /// Piston position `y = x − retracted_length` from the pin-to-pin length `x`.
    pub fn piston_position<S: Scalar>(&self, length: S) -> S {
        length - S::from_f64(self.retracted_length)
    }

    /// Head-chamber volume `V_i = V_i0 + A_i·y`, m³.
    pub fn head_volume<S: Scalar>(&self, y: S) -> S {
        S::from_f64(self.head_area()).mul_add(y, S::from_f64(self.dead_volume_head))
    }

    /// Rod-chamber volume `V_o = V_o0 + A_o·(stroke − y)`, m³.
    pub fn rod_volume<S: Scalar>(&self, y: S) -> S {
        S::from_f64(self.rod_side_area()).mul_add(
            S::from_f64(self.stroke) - y,
            S::from_f64(self.dead_volume_rod),
        )
    }

    /// Pin-to-pin length when fully extended, `retracted_length + stroke`, m.
    pub fn extended_length(&self) -> f64 {
        self.retracted_length + self.stroke
    }
}
