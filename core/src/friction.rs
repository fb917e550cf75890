//! Friction: the LuGre model with Stribeck effect and micro-damping shaping,
//! and smooth Coulomb + viscous friction, acting at the joint (joint space, as
//! in the paper) or at the joint's cylinder ([`FrictionSite`]).
//!
//! At the cylinder the element moves with the piston, `ẏ = J_h(q)·q̇`, its
//! parameters are in cylinder units (N, N/m, N·s/m, m/s, bristle state in m)
//! and its force reaches the joint as `T_f = J_h(q)·F_f(ẏ, z)`
//! ([`FrictionLever`]): the one mapping the plant, the controller's model
//! and its adaptation use.
//!
//! LuGre (DESIGN §5): `ż = q̇ − |q̇|·z/g(q̇)`,
//! `g(v) = α_c + (α_s − α_c)·exp(−(v/v_s)²)`, `h(v) = exp(−(v/v_d)²)` (h ≡ 1
//! without micro-damping), `T_f = σ0·z + σ1·h(q̇)·ż + σ2·q̇`. The static
//! (breakaway) torque is `σ0·α_s` and the Coulomb torque `σ0·α_c`. Torques in
//! N·m (or N for prismatic joints), velocities in rad/s (or m/s).

use crate::scalar::Scalar;

/// LuGre parameters of one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lugre {
    /// Bristle stiffness σ0 (N·m/rad or N/m).
    pub sigma0: f64,
    /// Bristle damping σ1 (N·m·s/rad or N·s/m).
    pub sigma1: f64,
    /// Viscous coefficient σ2 (N·m·s/rad or N·s/m).
    pub sigma2: f64,
    /// Static bristle deflection α_s = static torque / σ0 (rad or m).
    pub alpha_s: f64,
    /// Coulomb bristle deflection α_c = Coulomb torque / σ0 (rad or m).
    pub alpha_c: f64,
    /// Stribeck velocity v_s.
    pub stribeck: f64,
    /// Micro-damping velocity v_d of `h(v) = exp(−(v/v_d)²)`; `None` for h ≡ 1.
    pub micro_damping: Option<f64>,
}

impl Lugre {
    /// Parameters from the torques a datasheet or identification gives:
    /// static (breakaway) torque `σ0·α_s` and Coulomb torque `σ0·α_c`.
    pub fn from_torques(
        sigma0: f64,
        sigma1: f64,
        sigma2: f64,
        static_torque: f64,
        coulomb_torque: f64,
        stribeck: f64,
        micro_damping: Option<f64>,
    ) -> Self {
        Lugre {
            sigma0,
            sigma1,
            sigma2,
            alpha_s: static_torque / sigma0,
            alpha_c: coulomb_torque / sigma0,
            stribeck,
            micro_damping,
        }
    }

    /// Stribeck curve `g(v) = α_c + (α_s − α_c)·exp(−(v/v_s)²)` (a bristle
    /// deflection, rad or m).
    #[inline]
    pub fn g<S: Scalar>(&self, v: S) -> S {
        let r = v / S::from_f64(self.stribeck);
        S::from_f64(self.alpha_s - self.alpha_c)
            .mul_add((-(r * r)).exp(), S::from_f64(self.alpha_c))
    }

    /// Micro-damping shaping `h(v) = exp(−(v/v_d)²)`, or 1.
    #[inline]
    pub fn h<S: Scalar>(&self, v: S) -> S {
        match self.micro_damping {
            Some(vd) => {
                let r = v / S::from_f64(vd);
                (-(r * r)).exp()
            }
            None => S::one(),
        }
    }

    /// Bristle dynamics `ż = v − |v|·z/g(v)`.
    #[inline]
    pub fn z_rate<S: Scalar>(&self, v: S, z: S) -> S {
        v - v.abs() * z / self.g(v)
    }

    /// Friction torque `σ0·z + σ1·h(v)·ż + σ2·v`.
    #[inline]
    pub fn torque<S: Scalar>(&self, v: S, z: S) -> S {
        self.torque_with(
            [
                S::from_f64(self.sigma0),
                S::from_f64(self.sigma1),
                S::from_f64(self.sigma2),
            ],
            v,
            z,
        )
    }

    /// [`torque`](Self::torque) with the coefficients `[σ0, σ1, σ2]` given
    /// (a simulated plant's, which a sweep draws); the bristle dynamics keep
    /// this element's `α_s`, `α_c` and velocities.
    #[inline]
    pub fn torque_with<S: Scalar>(&self, sigma: [S; 3], v: S, z: S) -> S {
        let zd = self.z_rate(v, z);
        sigma[0] * z + sigma[1] * self.h(v) * zd + sigma[2] * v
    }

    /// Steady-state bristle deflection at constant velocity, `sgn(v)·g(v)`
    /// (0 at v = 0).
    #[inline]
    pub fn steady_state_z<S: Scalar>(&self, v: S) -> S {
        let g = self.g(v);
        S::select_ge(v, S::zero(), S::select_ge(-v, S::zero(), S::zero(), g), -g)
    }

    /// Steady-state friction torque at constant velocity,
    /// `σ0·sgn(v)·g(v) + σ2·v` (the Stribeck curve).
    #[inline]
    pub fn steady_state_torque<S: Scalar>(&self, v: S) -> S {
        S::from_f64(self.sigma0) * self.steady_state_z(v) + S::from_f64(self.sigma2) * v
    }
}

/// Smooth Coulomb + viscous friction `T = coulomb·tanh(v/ε) + viscous·v`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoulombViscous {
    /// Coulomb torque (N·m or N).
    pub coulomb: f64,
    /// Viscous coefficient (N·m·s/rad or N·s/m).
    pub viscous: f64,
    /// Smoothing velocity ε.
    pub smoothing: f64,
}

impl CoulombViscous {
    /// `coulomb·tanh(v/ε) + viscous·v`.
    #[inline]
    pub fn torque<S: Scalar>(&self, v: S) -> S {
        self.torque_with([S::from_f64(self.coulomb), S::from_f64(self.viscous)], v)
    }

    /// [`torque`](Self::torque) with `[coulomb, viscous]` given (the
    /// smoothing ε stays this element's).
    #[inline]
    pub fn torque_with<S: Scalar>(&self, c: [S; 2], v: S) -> S {
        c[0] * (v / S::from_f64(self.smoothing)).tanh() + c[1] * v
    }
}

/// Where a joint's friction element sits, which sets its units and the
/// velocity it sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FrictionSite {
    /// At the joint: the element moves at `q̇`, its torque is the joint's.
    #[default]
    Joint,
    /// At the joint's cylinder (seals and guides): the element moves at
    /// `J_h(q)·q̇` and its force `F` gives the joint torque `J_h(q)·F`.
    Cylinder,
}

/// The lever from a joint to its friction element at one pose: none at the
/// joint, `J_h(q)` at the cylinder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionLever<S>(Option<S>);

impl<S: Scalar> FrictionLever<S> {
    /// Friction at the joint itself.
    pub const fn joint() -> Self {
        FrictionLever(None)
    }

    /// Friction at a cylinder with Jacobian `jh = J_h(q)`.
    pub const fn cylinder(jh: S) -> Self {
        FrictionLever(Some(jh))
    }

    /// The element's velocity (or velocity error) for a joint one: `q̇`
    /// or `J_h·q̇`.
    #[inline]
    pub fn velocity(self, qd: S) -> S {
        self.0.map_or(qd, |jh| jh * qd)
    }

    /// The joint torque of the element's force (or a regressor of it): `F`
    /// or `J_h·F`.
    #[inline]
    pub fn torque(self, force: S) -> S {
        self.0.map_or(force, |jh| jh * force)
    }

    /// The element's stiffness seen at the joint, `σ0` or `J_h²·σ0`
    /// (for the gain design).
    #[inline]
    pub fn stiffness(self, sigma0: S) -> S {
        self.0.map_or(sigma0, |jh| jh * jh * sigma0)
    }
}

/// The friction model of one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Friction {
    /// Frictionless.
    None,
    /// LuGre with bristle state z.
    Lugre(Lugre),
    /// Smooth Coulomb + viscous (stateless).
    CoulombViscous(CoulombViscous),
}

impl Friction {
    /// Friction torque at velocity `v` and bristle state `z` (`z` is ignored
    /// by the stateless models).
    #[inline]
    pub fn torque<S: Scalar>(&self, v: S, z: S) -> S {
        match self {
            Friction::None => S::zero(),
            Friction::Lugre(l) => l.torque(v, z),
            Friction::CoulombViscous(c) => c.torque(v),
        }
    }

    /// The coefficients a simulated plant may vary, `[σ0, σ1, σ2]` (LuGre),
    /// `[coulomb, viscous, 0]` (Coulomb + viscous) or zeros: what
    /// [`torque_with`](Self::torque_with) takes.
    pub fn coefficients(&self) -> [f64; 3] {
        match self {
            Friction::None => [0.0; 3],
            Friction::Lugre(l) => [l.sigma0, l.sigma1, l.sigma2],
            Friction::CoulombViscous(c) => [c.coulomb, c.viscous, 0.0],
        }
    }

    /// [`torque`](Self::torque) with the [`coefficients`](Self::coefficients)
    /// `c` given.
    #[inline]
    pub fn torque_with<S: Scalar>(&self, c: &[S; 3], v: S, z: S) -> S {
        match self {
            Friction::None => S::zero(),
            Friction::Lugre(l) => l.torque_with(*c, v, z),
            Friction::CoulombViscous(cv) => cv.torque_with([c[0], c[1]], v),
        }
    }

    /// [`joint_torque`](Self::joint_torque) with the
    /// [`coefficients`](Self::coefficients) `c` given.
    #[inline]
    pub fn joint_torque_with<S: Scalar>(
        &self,
        c: &[S; 3],
        lever: FrictionLever<S>,
        qd: S,
        z: S,
    ) -> (S, S) {
        let v = lever.velocity(qd);
        (lever.torque(self.torque_with(c, v, z)), self.z_rate(v, z))
    }

    /// Rate of the bristle state (0 for the stateless models).
    #[inline]
    pub fn z_rate<S: Scalar>(&self, v: S, z: S) -> S {
        match self {
            Friction::Lugre(l) => l.z_rate(v, z),
            Friction::None | Friction::CoulombViscous(_) => S::zero(),
        }
    }

    /// The joint friction torque `T_f = lever·F_f(lever·q̇, z)` and the
    /// bristle rate `ż = g(lever·q̇, z)` of an element behind `lever`.
    #[inline]
    pub fn joint_torque<S: Scalar>(&self, lever: FrictionLever<S>, qd: S, z: S) -> (S, S) {
        let v = lever.velocity(qd);
        (lever.torque(self.torque(v, z)), self.z_rate(v, z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Lugre {
        Lugre::from_torques(4.0e4, 250.0, 60.0, 55.0, 40.0, 0.02, None)
    }

    #[test]
    fn stribeck_curve_limits() {
        let l = paper();
        // g(0) = α_s, g(∞) = α_c; torque at rest with z = α_s is the static torque.
        assert!((l.g(0.0) * l.sigma0 - 55.0).abs() < 1e-12);
        assert!((l.g(10.0) * l.sigma0 - 40.0).abs() < 1e-12);
        assert!((l.torque(0.0, l.alpha_s) - 55.0).abs() < 1e-12);
        // Steady state: ż = 0 at z = sgn(v)·g(v).
        for v in [-0.3, -0.01, 0.004, 0.5] {
            let z = l.steady_state_z(v);
            assert!(l.z_rate(v, z).abs() < 1e-15, "v = {v}");
            let t = l.torque(v, z);
            assert!((t - l.steady_state_torque(v)).abs() < 1e-9);
        }
        // At high speed: Coulomb + viscous.
        assert!((l.steady_state_torque(1.0) - (40.0 + 60.0)).abs() < 1e-9);
        assert!((l.steady_state_torque(-1.0) + (40.0 + 60.0)).abs() < 1e-9);
        assert_eq!(l.steady_state_z(0.0), 0.0);
    }

    #[test]
    fn micro_damping_shapes_sigma1() {
        let l = Lugre {
            micro_damping: Some(0.01),
            ..paper()
        };
        assert_eq!(l.h(0.0), 1.0);
        assert!((l.h(0.01) - libm::exp(-1.0)).abs() < 1e-15);
        assert_eq!(paper().h(3.0), 1.0);
    }

    #[test]
    fn coulomb_viscous_is_odd_and_saturates() {
        let c = CoulombViscous {
            coulomb: 30.0,
            viscous: 5.0,
            smoothing: 0.01,
        };
        assert_eq!(c.torque(0.0), 0.0);
        assert!((c.torque(1.0) - 35.0).abs() < 1e-9);
        assert!((c.torque(-0.2) + c.torque(0.2)).abs() < 1e-12);
        assert!((c.torque(0.01) - (30.0 * libm::tanh(1.0) + 0.05)).abs() < 1e-12);
        let f = Friction::CoulombViscous(c);
        assert_eq!(f.z_rate(1.0, 0.3), 0.0);
        assert_eq!(Friction::None.torque(1.0, 0.3), 0.0);
    }
}
