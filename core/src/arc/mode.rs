//! Working-mode selection of one independent-metering cylinder (DESIGN §6.4),
//! branch-free.
//!
//! The mode is a number: `+1` head working (rod chamber regulated to `p_c`),
//! `−1` rod working (head regulated), `0` none yet. With
//! `F0 = (A_i − A_o)·p_c` (the force the cylinder exerts with both chambers
//! at `p_c`):
//!
//! - `F_Ld ≥ F0 + ΔF` asks for head working, `F_Ld ≤ F0 − ΔF` for rod
//!   working; inside the band the mode is kept (hysteresis);
//! - a switch is allowed only when at least `dwell` has passed since the last
//!   one (the timer counts periods of length `T` and is compared with
//!   `dwell − T/2`, so the dwell is `round(dwell/T)` periods, robust to
//!   rounding); the timer saturates at `dwell`, so it stays bounded;
//! - from mode `0` the first choice is `F_Ld ≥ F0` → head, else rod, without
//!   waiting (the initial state allows a switch).

use crate::scalar::Scalar;

/// Mode and timer after one control period: returns `(mode, timer)`.
///
/// `mode`, `timer`: the stored mode and the time since the last switch
/// (s); `force`: the desired load force `F_Ld` (N); `f0`: `(A_i − A_o)·p_c`;
/// `hysteresis`: ΔF (N); `dwell`: minimum time between switches (s);
/// `period`: T (s). The returned timer is the time since the last switch at
/// the *next* period.
pub fn select_mode<S: Scalar>(
    mode: S,
    timer: S,
    force: S,
    f0: f64,
    hysteresis: f64,
    dwell: f64,
    period: f64,
) -> (S, S) {
    let one = S::one();
    let hi = S::from_f64(f0 + hysteresis);
    let lo = S::from_f64(f0 - hysteresis);
    let kept = S::select_ge(force, hi, one, S::select_ge(lo, force, -one, mode));
    let first = S::select_ge(force, S::from_f64(f0), one, -one);
    let wanted = S::select_ge(mode.abs(), S::from_f64(0.5), kept, first);
    let allowed = S::select_ge(timer, S::from_f64(dwell - 0.5 * period), one, S::zero());
    let next = S::select_ge(allowed, S::from_f64(0.5), wanted, mode);
    let switched = (next - mode).abs();
    let t = S::select_ge(switched, S::from_f64(0.5), S::zero(), timer) + S::from_f64(period);
    (next, t.min(S::from_f64(dwell.max(period))))
}
