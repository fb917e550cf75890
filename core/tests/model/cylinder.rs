//! Known answers for cylinder areas, volumes and force capacity
//! (bore 63 mm, rod 35 mm, as on the paper's rig).

use hydrac_core::hydraulics::{
    chamber_stiffness, max_extend_force, max_retract_force, orifice_coefficient,
};
use hydrac_core::{CylinderGeometry, Dual, derivative};

fn rig_cylinder() -> CylinderGeometry {
    CylinderGeometry {
        bore: 0.063,
        rod: 0.035,
        stroke: 0.35,
        dead_volume_head: 0.12e-3,
        dead_volume_rod: 0.10e-3,
        retracted_length: 0.60,
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn areas() {
    let g = rig_cylinder();
    // π·0.063²/4 = 3.1172453105244723e-3 m²
    assert!(close(g.head_area(), 3.117_245_310_524_472e-3, 1e-14));
    // π·(0.063² − 0.035²)/4 = π·0.002744/4 = 2.155132560362598e-3 m²
    assert!(close(g.rod_side_area(), 2.155_132_560_362_598e-3, 1e-14));
    // (63² − 35²)/63² = 2744/3969
    assert!(close(g.area_ratio(), 2744.0 / 3969.0, 1e-14));
    assert!(close(g.extended_length(), 0.95, 1e-15));
}

#[test]
fn volumes_and_position() {
    let g = rig_cylinder();
    assert!(close(g.piston_position(0.75), 0.15, 1e-12));
    // fully retracted: head = dead volume, rod = dead + A_o·stroke
    assert_eq!(g.head_volume(0.0), 0.12e-3);
    assert!(close(
        g.rod_volume(0.0),
        0.10e-3 + 2.155_132_560_362_598e-3 * 0.35,
        1e-14
    ));
    // fully extended
    assert!(close(
        g.head_volume(0.35),
        0.12e-3 + 3.117_245_310_524_472e-3 * 0.35,
        1e-14
    ));
    assert!(close(g.rod_volume(0.35), 0.10e-3, 1e-12));
    // mid-stroke, numbers worked by hand: V_i = 0.12e-3 + 3.1172453e-3·0.1
    assert!(close(g.head_volume(0.1), 4.317_245_310_524_472e-4, 1e-13));
    // volumes are generic: dV_i/dy = A_i, dV_o/dy = −A_o
    let (_, dvi) = derivative(|y: Dual<f64>| g.head_volume(y), 0.2);
    let (_, dvo) = derivative(|y: Dual<f64>| g.rod_volume(y), 0.2);
    assert!(close(dvi, g.head_area(), 1e-15));
    assert!(close(dvo, -g.rod_side_area(), 1e-15));
}

#[test]
fn forces_and_orifice() {
    let g = rig_cylinder();
    let (ps, pt) = (10e6, 0.1e6);
    // A_i·P_s − A_o·P_t = 31172.453 − 215.513 = 30956.940 N
    assert!(close(
        max_extend_force(&g, ps, pt),
        30_956.939_849_208_466,
        1e-12
    ));
    // A_o·P_s − A_i·P_t = 21551.326 − 311.725 = 21239.601 N
    assert!(close(
        max_retract_force(&g, ps, pt),
        21_239.601_072_573_532,
        1e-12
    ));
    // 40 L/min at 35 bar: (40e-3/60)/√3.5e6
    let k = orifice_coefficient(40e-3 / 60.0, 35e5);
    assert!(close(k, 3.563_483_225_498_992e-7, 1e-12));
    assert!(close(k * (35e5f64).sqrt(), 40e-3 / 60.0, 1e-14));
}

#[test]
fn stiffness() {
    let g = rig_cylinder();
    let beta = 0.9e9;
    let y = 0.1;
    let vi = 0.12e-3 + g.head_area() * y;
    let vo = 0.10e-3 + g.rod_side_area() * (0.35 - y);
    let want = beta * (g.head_area().powi(2) / vi + g.rod_side_area().powi(2) / vo);
    let got = chamber_stiffness(&g, beta, y);
    assert!(close(got, want, 1e-14));
    // about 2.03e7 + 6.54e6 N/m for these numbers
    assert!(close(
        got,
        2.025_712_199_413_033e7 + 6.543_905_834_565_923e6,
        1e-9
    ));
    // stiffness is smallest near mid-stroke and grows toward the ends
    assert!(chamber_stiffness(&g, beta, 0.0) > got);
    assert!(chamber_stiffness(&g, beta, 0.35) > got);
}
