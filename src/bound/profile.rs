//! A straight section's feedrate as an exact time law: u(t) = u₀ + x(t) with x a
//! [`TimeLaw`] (the cascade of [`super::cascade`]), evaluated in the path parameter like
//! every profile (t(u) by bisection on the monotone x).

use super::cascade::TimeLaw;
use crate::kinematics::UMotion;
use crate::trajectory::{Profile, ProfileSource};

/// The profile u(t) = u₀ + x(t) over [u₀, u₀ + length of x].
#[derive(Debug, Clone, PartialEq)]
pub struct LawProfile {
    u0: f64,
    u1: f64,
    law: TimeLaw,
}

impl LawProfile {
    /// The law `law` played from `u0` (its end is u₀ + its length).
    pub fn new(u0: f64, law: TimeLaw) -> LawProfile {
        LawProfile {
            u0,
            u1: u0 + law.length(),
            law,
        }
    }

    /// The time law.
    pub fn law(&self) -> &TimeLaw {
        &self.law
    }

    fn at_u(&self, u: f64) -> [f64; 6] {
        let x = (u - self.u0).clamp(0.0, self.u1 - self.u0);
        self.law.at(self.law.time_at(x))
    }
}

impl Profile for LawProfile {
    fn u_range(&self) -> (f64, f64) {
        (self.u0, self.u1)
    }

    fn motion(&self, u: f64) -> UMotion {
        let d = self.at_u(u);
        UMotion([d[1], d[2], d[3], d[4], d[5]])
    }

    fn breaks(&self) -> Vec<f64> {
        let mut out: Vec<f64> = Vec::new();
        for &t in self.law.breaks_s().iter().skip(1) {
            let u = self.u0 + self.law.at(t)[0];
            if u > out.last().copied().unwrap_or(self.u0) && u < self.u1 {
                out.push(u);
            }
        }
        out
    }

    /// x ∝ tⁿ at the rest ends (constant x⁽ⁿ⁾ from rest), u̇ ∝ (u − u₀)^((n−1)/n).
    fn rest_exponent(&self) -> f64 {
        let n = self.law.order() as f64;
        n / (n - 1.0)
    }
}

/// A cascade kept as its durations and built when played ([`ProfileSource`]): deterministic,
/// the same law bit for bit on every build.
#[derive(Debug, Clone, PartialEq)]
pub struct CascadeSource {
    /// Start of the section.
    pub u0: f64,
    /// Length of the section.
    pub length: f64,
    /// The filter durations T₁ … Tₙ (s).
    pub durations: Vec<f64>,
}

impl CascadeSource {
    /// The profile.
    pub fn profile(&self) -> LawProfile {
        LawProfile::new(self.u0, TimeLaw::cascade(self.length, &self.durations))
    }
}

impl ProfileSource for CascadeSource {
    fn build(&self) -> Box<dyn Profile> {
        Box::new(self.profile())
    }
    fn u_range(&self) -> (f64, f64) {
        self.profile().u_range()
    }
}
