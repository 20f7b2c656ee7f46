//! The planned feedrate of one section: g(u) = u̇^m as a clamped quintic B-spline, evaluated
//! through the chain rule ([`super::motion`]) as a [`crate::trajectory::Profile`].
//!
//! u̇ = g^(1/m), ü = ½ d(u̇²)/du, and each higher order is u̇·d/du of the previous one. The ends
//! are rest points (g = 0, g' > 0), so u̇ ∝ (u − u₀)^(1/m) there and the traverse time is finite.

use super::bspline::KnotVector;
use super::motion::ChainRule;
use crate::kinematics::UMotion;
use crate::trajectory::Profile;

/// A section's feedrate: a clamped quintic B-spline in g = u̇^m over u, at rest at both ends.
#[derive(Debug, Clone)]
pub struct SplineProfile {
    kv: KnotVector,
    c: Vec<f64>,
    m: f64,
    chain: ChainRule,
}

impl SplineProfile {
    pub(crate) fn new(kv: KnotVector, c: Vec<f64>, m: f64) -> Self {
        SplineProfile {
            kv,
            c,
            m,
            chain: ChainRule::new(m),
        }
    }
}

impl Profile for SplineProfile {
    fn u_range(&self) -> (f64, f64) {
        (self.kv.a(), self.kv.b())
    }

    fn motion(&self, u: f64) -> UMotion {
        let u = u.clamp(self.kv.a(), self.kv.b());
        let gd = self.kv.eval(&self.c, u, 5);
        UMotion(self.chain.motion(&gd, 5))
    }

    fn speed(&self, u: f64) -> f64 {
        let u = u.clamp(self.kv.a(), self.kv.b());
        self.kv.eval(&self.c, u, 1)[0].max(0.0).powf(1.0 / self.m)
    }

    fn breaks(&self) -> Vec<f64> {
        let br = self.kv.breaks();
        br[1..br.len() - 1].to_vec()
    }

    fn rest_exponent(&self) -> f64 {
        self.m
    }
}
