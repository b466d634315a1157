//! Forward-mode dual numbers in time: `v + d ε` with `ε² = 0`.
//!
//! A quantity computed from `q = Dual(q, qd)` and `qd = Dual(qd, qdd)` carries its exact
//! total time derivative in `d`: that is how the reference solver gets every acceleration
//! of MODEL.md section 4 from the velocity expressions, without finite differences.

use std::fmt;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A value and its time derivative.
#[derive(Clone, Copy, PartialEq, Default)]
pub struct Dual {
    pub v: f64,
    pub d: f64,
}

impl fmt::Debug for Dual {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}+{:?}ε", self.v, self.d)
    }
}

impl Dual {
    pub const fn new(v: f64, d: f64) -> Dual {
        Dual { v, d }
    }

    /// A constant: its time derivative is zero.
    pub const fn c(v: f64) -> Dual {
        Dual { v, d: 0.0 }
    }

    pub fn sin(self) -> Dual {
        Dual::new(self.v.sin(), self.d * self.v.cos())
    }

    pub fn cos(self) -> Dual {
        Dual::new(self.v.cos(), -self.d * self.v.sin())
    }

    pub fn sqrt(self) -> Dual {
        let r = self.v.sqrt();
        Dual::new(r, self.d / (2.0 * r))
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.v + o.v, self.d + o.d)
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.v - o.v, self.d - o.d)
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.v * o.v, self.d * o.v + self.v * o.d)
    }
}

impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        Dual::new(self.v / o.v, (self.d * o.v - self.v * o.d) / (o.v * o.v))
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.d)
    }
}

impl AddAssign for Dual {
    fn add_assign(&mut self, o: Dual) {
        *self = *self + o;
    }
}

impl SubAssign for Dual {
    fn sub_assign(&mut self, o: Dual) {
        *self = *self - o;
    }
}

impl MulAssign for Dual {
    fn mul_assign(&mut self, o: Dual) {
        *self = *self * o;
    }
}

impl num_traits::Zero for Dual {
    fn zero() -> Dual {
        Dual::c(0.0)
    }
    fn is_zero(&self) -> bool {
        self.v == 0.0 && self.d == 0.0
    }
}

impl num_traits::One for Dual {
    fn one() -> Dual {
        Dual::c(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::Dual;

    /// d/dt of each expression at t where x(t) = 0.7 + 1.3 t, checked against the
    /// hand-derived derivative.
    #[test]
    fn derivatives_of_elementary_functions() {
        let x = Dual::new(0.7, 1.3);
        let cases: [(&str, Dual, f64); 5] = [
            ("sin x", x.sin(), 0.7f64.cos() * 1.3),
            ("cos x", x.cos(), -(0.7f64.sin()) * 1.3),
            ("sqrt x", x.sqrt(), 1.3 / (2.0 * 0.7f64.sqrt())),
            ("x*x", x * x, 2.0 * 0.7 * 1.3),
            ("1/x", Dual::c(1.0) / x, -1.3 / (0.7 * 0.7)),
        ];
        for (name, got, want) in cases {
            assert!((got.d - want).abs() <= 1e-15, "{name}: {} vs {want}", got.d);
        }
    }
}
