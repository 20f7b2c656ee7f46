//! Feedrate profiles with closed-form time laws, for tests and benchmarks of the time
//! integration (and as simple stand-ins for planned profiles).
//!
//! - [`Trapezoid`] (m = 2): accelerate at a from rest, cruise at v, decelerate at a to rest:
//!   u̇ = min(√(2a(u − u₀)), v, √(2a(u₁ − u))), duration L/v + v/a when the cruise is reached,
//!   2√(L/a) otherwise; u(t) = u₀ + ½at² while accelerating.
//! - `JerkTriangle` (m = 3/2; only in the crate's own tests): u = u₀ + j·t³/6 up to the middle, mirrored after:
//!   u̇ = (j/2)(6(u − u₀)/j)^(2/3), duration 2·(3L/j)^(1/3).

use super::Profile;
use crate::kinematics::UMotion;

/// Constant-acceleration rest-to-rest motion over [u0, u1] with speed cap `v`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trapezoid {
    /// Start of the range (u units).
    pub u0: f64,
    /// End of the range (u units).
    pub u1: f64,
    /// Acceleration ü while speeding up and slowing down (u units/s²).
    pub a: f64,
    /// Speed cap u̇ (u units/s).
    pub v: f64,
}

impl Trapezoid {
    fn length(&self) -> f64 {
        self.u1 - self.u0
    }
    /// Peak speed: v, or √(aL) when the cruise is never reached.
    fn peak(&self) -> f64 {
        self.v.min((self.a * self.length()).sqrt())
    }
    fn ramp_s(&self) -> f64 {
        self.peak() / self.a
    }
    fn ramp_u(&self) -> f64 {
        self.peak() * self.peak() / (2.0 * self.a)
    }

    /// Duration of the motion (s).
    pub fn duration_s(&self) -> f64 {
        let cruise_u = self.length() - 2.0 * self.ramp_u();
        2.0 * self.ramp_s() + cruise_u.max(0.0) / self.peak()
    }

    /// The closed-form u(t).
    pub fn u_at(&self, t: f64) -> f64 {
        let d = self.duration_s();
        let t = t.clamp(0.0, d);
        let (tr, ur, vp) = (self.ramp_s(), self.ramp_u(), self.peak());
        if t <= tr {
            self.u0 + 0.5 * self.a * t * t
        } else if t >= d - tr {
            let r = d - t;
            self.u1 - 0.5 * self.a * r * r
        } else {
            self.u0 + ur + vp * (t - tr)
        }
    }
}

impl Profile for Trapezoid {
    fn u_range(&self) -> (f64, f64) {
        (self.u0, self.u1)
    }

    fn motion(&self, u: f64) -> UMotion {
        let up = (2.0 * self.a * (u - self.u0).max(0.0)).sqrt();
        let down = (2.0 * self.a * (self.u1 - u).max(0.0)).sqrt();
        let ud = up.min(down).min(self.v);
        let udd = if ud >= self.v {
            0.0
        } else if up <= down {
            self.a
        } else {
            -self.a
        };
        UMotion([ud, udd, 0.0, 0.0, 0.0])
    }

    fn rest_exponent(&self) -> f64 {
        2.0
    }
}

/// Jerk-limited rest-to-rest motion over [u0, u1] at constant u⃛ = j (no cruise); an exact
/// case for the trajectory tests.
#[cfg(test)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JerkTriangle {
    pub(crate) u0: f64,
    pub(crate) u1: f64,
    pub(crate) j: f64,
}

#[cfg(test)]
impl JerkTriangle {
    fn half_s(&self) -> f64 {
        (3.0 * (self.u1 - self.u0) / self.j).cbrt()
    }

    pub(crate) fn duration_s(&self) -> f64 {
        2.0 * self.half_s()
    }

    pub(crate) fn u_at(&self, t: f64) -> f64 {
        let d = self.duration_s();
        let t = t.clamp(0.0, d);
        if t <= 0.5 * d {
            self.u0 + self.j * t.powi(3) / 6.0
        } else {
            self.u1 - self.j * (d - t).powi(3) / 6.0
        }
    }
}

#[cfg(test)]
impl Profile for JerkTriangle {
    fn u_range(&self) -> (f64, f64) {
        (self.u0, self.u1)
    }

    fn motion(&self, u: f64) -> UMotion {
        let mid = 0.5 * (self.u0 + self.u1);
        let (dist, sign) = if u <= mid {
            ((u - self.u0).max(0.0), 1.0)
        } else {
            ((self.u1 - u).max(0.0), -1.0)
        };
        // Time from the nearer rest end: dist = j·τ³/6.
        let tau = (6.0 * dist / self.j).cbrt();
        UMotion([
            0.5 * self.j * tau * tau,
            sign * self.j * tau,
            self.j,
            0.0,
            0.0,
        ])
    }

    fn rest_exponent(&self) -> f64 {
        1.5
    }
}
