//! Forward-mode dual numbers `v + d ε` with `ε² = 0`, generic over the component type, and
//! the [`Real`] scalars the reference chain is written for (`f64`, `Dual<f64>`, ...).
//!
//! A quantity computed from `q = Dual(q, qd)` and `qd = Dual(qd, qdd)` carries its exact
//! total time derivative in `d`: that is how the reference solver gets every acceleration
//! of MODEL.md section 4 from the velocity expressions, without finite differences. Nesting
//! (`Dual<Dual<f64>>`: time outside, a direction in state space inside) gives the exact
//! partial derivatives of the forces for the linearization of MODEL.md section 13.

use std::fmt;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// What the reference chain computes with.
pub trait Real:
    nalgebra::Scalar
    + Copy
    + num_traits::Zero
    + num_traits::One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// A constant.
    fn c(v: f64) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn sqrt(self) -> Self;
    /// The plain value (the innermost real part).
    fn re(self) -> f64;
}

impl Real for f64 {
    fn c(v: f64) -> f64 {
        v
    }
    fn sin(self) -> f64 {
        f64::sin(self)
    }
    fn cos(self) -> f64 {
        f64::cos(self)
    }
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    fn re(self) -> f64 {
        self
    }
}

/// A value and its derivative.
#[derive(Clone, Copy, PartialEq, Default)]
pub struct Dual<T = f64> {
    pub v: T,
    pub d: T,
}

impl<T: fmt::Debug> fmt::Debug for Dual<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}+{:?}ε", self.v, self.d)
    }
}

impl<T: Real> Dual<T> {
    pub fn new(v: T, d: T) -> Dual<T> {
        Dual { v, d }
    }
}

impl<T: Real> Real for Dual<T> {
    /// A constant: its derivative is zero.
    fn c(v: f64) -> Dual<T> {
        Dual { v: T::c(v), d: T::zero() }
    }
    fn sin(self) -> Dual<T> {
        Dual::new(self.v.sin(), self.d * self.v.cos())
    }
    fn cos(self) -> Dual<T> {
        Dual::new(self.v.cos(), -(self.d * self.v.sin()))
    }
    fn sqrt(self) -> Dual<T> {
        let r = self.v.sqrt();
        Dual::new(r, self.d / (T::c(2.0) * r))
    }
    fn re(self) -> f64 {
        self.v.re()
    }
}

impl<T: Real> Add for Dual<T> {
    type Output = Dual<T>;
    fn add(self, o: Dual<T>) -> Dual<T> {
        Dual::new(self.v + o.v, self.d + o.d)
    }
}

impl<T: Real> Sub for Dual<T> {
    type Output = Dual<T>;
    fn sub(self, o: Dual<T>) -> Dual<T> {
        Dual::new(self.v - o.v, self.d - o.d)
    }
}

impl<T: Real> Mul for Dual<T> {
    type Output = Dual<T>;
    fn mul(self, o: Dual<T>) -> Dual<T> {
        Dual::new(self.v * o.v, self.d * o.v + self.v * o.d)
    }
}

impl<T: Real> Div for Dual<T> {
    type Output = Dual<T>;
    fn div(self, o: Dual<T>) -> Dual<T> {
        Dual::new(self.v / o.v, (self.d * o.v - self.v * o.d) / (o.v * o.v))
    }
}

impl<T: Real> Neg for Dual<T> {
    type Output = Dual<T>;
    fn neg(self) -> Dual<T> {
        Dual::new(-self.v, -self.d)
    }
}

impl<T: Real> AddAssign for Dual<T> {
    fn add_assign(&mut self, o: Dual<T>) {
        *self = *self + o;
    }
}

impl<T: Real> SubAssign for Dual<T> {
    fn sub_assign(&mut self, o: Dual<T>) {
        *self = *self - o;
    }
}

impl<T: Real> MulAssign for Dual<T> {
    fn mul_assign(&mut self, o: Dual<T>) {
        *self = *self * o;
    }
}

impl<T: Real> DivAssign for Dual<T> {
    fn div_assign(&mut self, o: Dual<T>) {
        *self = *self / o;
    }
}

impl<T: Real> num_traits::Zero for Dual<T> {
    fn zero() -> Dual<T> {
        Dual::c(0.0)
    }
    fn is_zero(&self) -> bool {
        self.v.is_zero() && self.d.is_zero()
    }
}

impl<T: Real> num_traits::One for Dual<T> {
    fn one() -> Dual<T> {
        Dual::c(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::{Dual, Real};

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

    /// Nested duals give second derivatives: d²/dt² sin(x) = -sin(x) x'^2 for x = 0.7 + 1.3 t.
    #[test]
    fn nested_duals_give_second_derivatives() {
        let x = Dual::new(Dual::new(0.7, 1.3), Dual::new(1.3, 0.0));
        let s = x.sin();
        assert!((s.d.d + 0.7f64.sin() * 1.3 * 1.3).abs() <= 1e-15, "{:?}", s);
        assert_eq!(s.re(), 0.7f64.sin());
    }
}
