//! The macro's expansion is the generated crate: same fingerprints, and
//! bit-identical init and step results on a run of 2,000 periods for C1,
//! C2 and the coupled valve.

use hydrac_core::arc::{ArcMeasurement, ArcReference};

macro_rules! same {
    ($module:ident) => {{
        assert_eq!(
            hydrac_example_planar2::$module::FINGERPRINT,
            hydrac_planar2::$module::FINGERPRINT
        );
        let rest = hydrac_planar2::$module::REST_POSITION;
        let mut m = ArcMeasurement {
            q: rest,
            p_head: [4e6; 2],
            p_rod: [5e6; 2],
        };
        let mut a = hydrac_example_planar2::$module::init(&m);
        let mut b = hydrac_planar2::$module::init(&m);
        assert_eq!(a, b);
        for k in 0..2000 {
            let t = k as f64 / 300.0;
            let r = ArcReference {
                q: [rest[0] + 0.1 * t.sin(), rest[1] - 0.05 * t.sin()],
                qd: [0.1 * t.cos(), -0.05 * t.cos()],
                qdd: [-0.1 * t.sin(), 0.05 * t.sin()],
                qddd: [-0.1 * t.cos(), 0.05 * t.cos()],
            };
            m.q = [r.q[0] + 1e-3 * (7.0 * t).sin(), r.q[1]];
            m.p_head = [4e6 + 1e6 * (3.0 * t).sin(), 5e6];
            let oa = hydrac_example_planar2::$module::step(&a, &m, &r);
            let ob = hydrac_planar2::$module::step(&b, &m, &r);
            assert_eq!(oa, ob, "{} period {k}", stringify!($module));
            a = oa.state;
            b = ob.state;
        }
    }};
}

#[test]
fn macro_expansion_equals_the_committed_generated_crate() {
    same!(c1);
    same!(c2);
    same!(coupled);
}
