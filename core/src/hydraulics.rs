//! Static hydraulic quantities of one cylinder and its valves: orifice
//! coefficients, force capacity and chamber stiffness.
//!
//! Pressures in Pa, flows in m³/s, forces in N, bulk modulus in Pa.

use crate::cylinder::CylinderGeometry;
use crate::scalar::Scalar;

/// Turbulent-orifice coefficient `k = Q_rated / √Δp_rated` of one metering edge,
/// so that `Q = k·u·√Δp`; in m³/(s·√Pa).
pub fn orifice_coefficient(rated_flow: f64, rated_drop: f64) -> f64 {
    rated_flow / libm::sqrt(rated_drop)
}

/// Largest pushing force `A_i·P_s − A_o·P_t` (head side at supply, rod side at
/// tank), N.
pub fn max_extend_force(g: &CylinderGeometry, supply: f64, tank: f64) -> f64 {
    g.head_area() * supply - g.rod_side_area() * tank
}

/// Largest pulling force, as a positive magnitude: `A_o·P_s − A_i·P_t` (rod side
/// at supply, head side at tank), N.
pub fn max_retract_force(g: &CylinderGeometry, supply: f64, tank: f64) -> f64 {
    g.rod_side_area() * supply - g.head_area() * tank
}

/// Hydraulic stiffness of the two trapped chambers at piston position `y`,
/// `β·(A_i²/V_i + A_o²/V_o)`, N/m. It sets the hydraulic natural frequency
/// with the reflected load mass.
pub fn chamber_stiffness<S: Scalar>(g: &CylinderGeometry, bulk_modulus: S, y: S) -> S {
    let ai = S::from_f64(g.head_area());
    let ao = S::from_f64(g.rod_side_area());
    bulk_modulus * (ai * ai / g.head_volume(y) + ao * ao / g.rod_volume(y))
}
