//! Forward-mode dual numbers for exact derivatives of the corner kinematics.
//! `Dual<f64>` gives a first derivative, `Dual<Dual<f64>>` a second one
//! (seed both tangents with 1): the velocity Jacobian and the
//! velocity-product terms of the equations of motion are then exact, which
//! is what makes the energy books close to integrator truncation only.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic the kinematics needs.
pub trait Real: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self> {
    fn cst(v: f64) -> Self;
    fn val(self) -> f64;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    /// (sin, cos) from one evaluation of the pair.
    fn sin_cos(self) -> (Self, Self);
    fn sqrt(self) -> Self;
    fn atan2(self, x: Self) -> Self;
}

impl Real for f64 {
    fn cst(v: f64) -> Self {
        v
    }
    fn val(self) -> f64 {
        self
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
}

/// `re + du * eps` with `eps^2 = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<T> {
    pub re: T,
    pub du: T,
}

impl<T: Real> Dual<T> {
    /// The variable `v` itself (tangent 1).
    pub fn var(v: T) -> Self {
        Dual { re: v, du: T::cst(1.0) }
    }
}

impl<T: Real> Add for Dual<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Dual { re: self.re + o.re, du: self.du + o.du }
    }
}
impl<T: Real> Sub for Dual<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Dual { re: self.re - o.re, du: self.du - o.du }
    }
}
impl<T: Real> Mul for Dual<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Dual { re: self.re * o.re, du: self.du * o.re + self.re * o.du }
    }
}
impl<T: Real> Div for Dual<T> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let inv = T::cst(1.0) / o.re;
        Dual { re: self.re * inv, du: (self.du - self.re * inv * o.du) * inv }
    }
}
impl<T: Real> Neg for Dual<T> {
    type Output = Self;
    fn neg(self) -> Self {
        Dual { re: -self.re, du: -self.du }
    }
}

impl<T: Real> Real for Dual<T> {
    fn cst(v: f64) -> Self {
        Dual { re: T::cst(v), du: T::cst(0.0) }
    }
    fn val(self) -> f64 {
        self.re.val()
    }
    fn sin(self) -> Self {
        Dual { re: self.re.sin(), du: self.du * self.re.cos() }
    }
    fn cos(self) -> Self {
        Dual { re: self.re.cos(), du: -(self.du * self.re.sin()) }
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (Dual { re: s, du: self.du * c }, Dual { re: c, du: -(self.du * s) })
    }
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        Dual { re: s, du: self.du / (T::cst(2.0) * s) }
    }
    fn atan2(self, x: Self) -> Self {
        let r2 = x.re * x.re + self.re * self.re;
        Dual { re: self.re.atan2(x.re), du: (x.re * self.du - self.re * x.du) / r2 }
    }
}

/// Value, first and second derivative of `f` at `x`.
pub fn d2<F: Fn(Dual<Dual<f64>>) -> Dual<Dual<f64>>>(f: F, x: f64) -> (f64, f64, f64) {
    let v = Dual { re: Dual::var(x), du: Dual { re: 1.0, du: 0.0 } };
    let r = f(v);
    (r.re.re, r.re.du, r.du.du)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_derivative_of_a_composite_is_exact() {
        let x = 0.7;
        let (v, d1, dd) = d2(|t| (t.sin() * t).sqrt(), x);
        let f = |t: f64| (t.sin() * t).sqrt();
        let h = 1e-4;
        assert!((v - f(x)).abs() < 1e-15);
        assert!((d1 - (f(x + h) - f(x - h)) / (2.0 * h)).abs() < 1e-8);
        assert!((dd - (f(x + h) - 2.0 * f(x) + f(x - h)) / (h * h)).abs() < 1e-5);
        let (_, da, _) = d2(|t| t.atan2(<Dual<Dual<f64>> as Real>::cst(0.3) + t * t), x);
        let g = |t: f64| t.atan2(0.3 + t * t);
        assert!((da - (g(x + h) - g(x - h)) / (2.0 * h)).abs() < 1e-8);
    }
}
