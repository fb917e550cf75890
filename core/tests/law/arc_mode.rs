//! Working-mode selection (DESIGN §6.4): switches only beyond the
//! hysteresis band, never sooner than the dwell after the previous switch,
//! and always when a switch is wanted and allowed.

// Joint-indexed checks read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use hydrac_core::arc::mode::select_mode;
use proptest::prelude::*;

const T: f64 = 1.0 / 300.0;
const F0: f64 = 570.0;
const DF: f64 = 300.0;

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn hysteresis_and_dwell(
        // Piecewise-constant force levels held for random numbers of periods.
        segments in prop::collection::vec((-2000.0f64..3000.0, 1usize..40), 1..60),
        dwell in 0.0f64..0.2,
        start in prop_oneof![Just(-1.0), Just(0.0), Just(1.0)],
    ) {
        let dwell_periods = (dwell / T).round() as usize;
        let mut mode = start;
        let mut timer = dwell;
        let mut since_switch = usize::MAX / 2;
        let mut switched_once = false;
        for (force, hold) in segments {
            for _ in 0..hold {
                let (next, t) = select_mode(mode, timer, force, F0, DF, dwell, T);
                prop_assert!(next == 1.0 || next == -1.0, "mode {next}");
                prop_assert!((0.0..=dwell.max(T) + 1e-12).contains(&t));
                let allowed = !switched_once || since_switch >= dwell_periods;
                if next != mode {
                    if mode != 0.0 {
                        // Hysteresis: only beyond the band, towards the side asked for.
                        if next > 0.0 {
                            prop_assert!(force >= F0 + DF, "to head at {force}");
                        } else {
                            prop_assert!(force <= F0 - DF, "to rod at {force}");
                        }
                        // Dwell: not sooner than round(dwell/T) periods.
                        prop_assert!(allowed, "switched after {since_switch} < {dwell_periods}");
                        switched_once = true;
                    } else {
                        // The first choice is by the sign of F_Ld − F0.
                        prop_assert_eq!(next, if force >= F0 { 1.0 } else { -1.0 });
                        switched_once = true;
                    }
                    since_switch = 1;
                    prop_assert_eq!(t, T.min(dwell.max(T)));
                } else {
                    // Liveness: a wanted and allowed switch is never withheld.
                    let wants_head = force >= F0 + DF && mode < 0.0;
                    let wants_rod = force <= F0 - DF && mode > 0.0;
                    prop_assert!(!(allowed && (wants_head || wants_rod)), "withheld at {force}");
                    since_switch += 1;
                }
                mode = next;
                timer = t;
            }
        }
    }
}

#[test]
fn inside_the_band_the_mode_is_kept() {
    for mode in [-1.0, 1.0] {
        for f in [F0 - DF + 1.0, F0, F0 + DF - 1.0] {
            assert_eq!(select_mode(mode, 1.0, f, F0, DF, 0.05, T).0, mode);
        }
    }
    // Beyond the band it switches once allowed, not before.
    assert_eq!(select_mode(-1.0, 0.0, F0 + DF, F0, DF, 0.05, T).0, -1.0);
    assert_eq!(select_mode(-1.0, 0.05, F0 + DF, F0, DF, 0.05, T).0, 1.0);
    assert_eq!(select_mode(1.0, 0.05, F0 - DF, F0, DF, 0.05, T).0, -1.0);
}
