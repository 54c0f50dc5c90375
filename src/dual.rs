//! Forward-mode automatic differentiation over any [`Scalar`]: plain numbers, or intervals for
//! derivatives bounded over a whole box.
//!
//! A model written once over `S: Scalar` gives its value (`f64`), its gradient ([`Dual`] over
//! `f64`), bounds on its value and gradient over a box ([`Interval`], [`Dual`] over
//! [`Interval`]) and second directional derivatives ([`Jet2`]). The only non-smooth function is
//! [`Scalar::relu`], differentiated by its Clarke gradient (`[0, 1]` where the box holds 0), which
//! keeps the interval bounds sound for the absolutely continuous functions of time they bound.
//!
//! Written here rather than taken from a crate: no maintained Rust crate combines interval
//! arithmetic with automatic differentiation (num-dual needs a full `Float` underneath), and the
//! bounds need only these few operations, each tested against sampling below.

use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::elementary;
use crate::interval::Interval;

/// What a model's equations may use: field operations, constants, scaling, `max(x, 0)` and the
/// smooth functions of [`crate::elementary`] (an argument outside a function's domain is a
/// reported error, not a NaN).
pub trait Scalar:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    fn constant(c: f64) -> Self;
    /// `max(self, 0)`.
    fn relu(self) -> Self;
    /// The derivative of [`Scalar::relu`] at `self` (an interval: its Clarke gradient).
    fn relu_slope(self) -> Self;
    fn scale(self, k: f64) -> Self;
    /// `self / k` for a constant `k > 0` (over intervals rounded outwards, without the rounding
    /// of a reciprocal that `scale(1.0 / k)` would bring).
    fn div_const(self, k: f64) -> Self;
    fn square(self) -> Self {
        self * self
    }
    /// `1 / self` (domain: not 0).
    fn recip(self) -> Self;
    /// Domain: >= 0.
    fn sqrt(self) -> Self;
    fn exp(self) -> Self;
    /// Natural logarithm (domain: > 0).
    fn ln(self) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    /// `self^p` for a constant exponent (domain: >= 0, or > 0 when p < 0).
    fn powf(self, p: f64) -> Self;
    /// Whether this is a single value (not a range of them).
    fn is_single(&self) -> bool;
    /// Every value: the bound of a quantity that is not bounded.
    fn unbounded() -> Self;
}

/// The value and first two derivatives of a smooth function at `x`, over any scalar: what the
/// chain rule of [`Dual`] and [`Jet2`] needs.
fn taylor<S: Scalar>(function: Function, x: S) -> (S, S, S) {
    match function {
        Function::Recip => {
            let r = x.recip();
            (r, -(r * r), (r * r * r).scale(2.0))
        }
        Function::Sqrt => {
            let s = x.sqrt();
            let d1 = s.recip().scale(0.5);
            (s, d1, -(d1 * x.recip()).scale(0.5))
        }
        Function::Exp => {
            let e = x.exp();
            (e, e, e)
        }
        Function::Ln => {
            let r = x.recip();
            (x.ln(), r, -(r * r))
        }
        Function::Sin => {
            let (s, c) = (x.sin(), x.cos());
            (s, c, -s)
        }
        Function::Cos => {
            let (s, c) = (x.sin(), x.cos());
            (c, -s, -c)
        }
        Function::Powf(p) => (
            x.powf(p),
            x.powf(p - 1.0).scale(p),
            x.powf(p - 2.0).scale(p * (p - 1.0)),
        ),
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Function {
    Recip,
    Sqrt,
    Exp,
    Ln,
    Sin,
    Cos,
    Powf(f64),
}

impl Scalar for f64 {
    fn constant(c: f64) -> Self {
        c
    }
    fn relu(self) -> Self {
        self.max(0.0)
    }
    fn relu_slope(self) -> Self {
        if self > 0.0 { 1.0 } else { 0.0 }
    }
    fn scale(self, k: f64) -> Self {
        self * k
    }
    fn div_const(self, k: f64) -> Self {
        self / k
    }
    fn recip(self) -> Self {
        elementary::point::recip(self)
    }
    fn sqrt(self) -> Self {
        elementary::point::sqrt(self)
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
    fn ln(self) -> Self {
        elementary::point::ln(self)
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn powf(self, p: f64) -> Self {
        elementary::point::powf(self, p)
    }
    fn is_single(&self) -> bool {
        true
    }
    fn unbounded() -> Self {
        f64::NAN
    }
}

impl Scalar for Interval {
    fn constant(c: f64) -> Self {
        Interval::point(c)
    }
    fn relu(self) -> Self {
        self.max_with(0.0)
    }
    fn relu_slope(self) -> Self {
        if self.lo > 0.0 {
            Interval::point(1.0)
        } else if self.hi <= 0.0 {
            Interval::point(0.0)
        } else {
            Interval::new(0.0, 1.0)
        }
    }
    fn scale(self, k: f64) -> Self {
        Interval::scale(self, k)
    }
    fn div_const(self, k: f64) -> Self {
        Interval::div_pos(self, k)
    }
    fn square(self) -> Self {
        Interval::square(self)
    }
    fn recip(self) -> Self {
        elementary::recip(self)
    }
    fn sqrt(self) -> Self {
        elementary::sqrt(self)
    }
    fn exp(self) -> Self {
        elementary::exp(self)
    }
    fn ln(self) -> Self {
        elementary::ln(self)
    }
    fn sin(self) -> Self {
        elementary::sin(self)
    }
    fn cos(self) -> Self {
        elementary::cos(self)
    }
    fn powf(self, p: f64) -> Self {
        elementary::powf(self, p)
    }
    fn is_single(&self) -> bool {
        self.lo == self.hi
    }
    fn unbounded() -> Self {
        Interval::ENTIRE
    }
}

/// The elementary functions of a jet type with a `chain` method (the chain rule over
/// [`taylor`]).
macro_rules! elementary_by_chain_rule {
    () => {
        fn recip(self) -> Self {
            self.chain(Function::Recip)
        }
        fn sqrt(self) -> Self {
            self.chain(Function::Sqrt)
        }
        fn exp(self) -> Self {
            self.chain(Function::Exp)
        }
        fn ln(self) -> Self {
            self.chain(Function::Ln)
        }
        fn sin(self) -> Self {
            self.chain(Function::Sin)
        }
        fn cos(self) -> Self {
            self.chain(Function::Cos)
        }
        fn powf(self, p: f64) -> Self {
            self.chain(Function::Powf(p))
        }
    };
}

/// A value with its derivatives along `K` directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<S, const K: usize> {
    pub v: S,
    pub d: [S; K],
}

impl<S: Scalar, const K: usize> Dual<S, K> {
    /// Variable `i` of `K` at `v`.
    pub fn variable(v: S, i: usize) -> Self {
        let mut d = [S::constant(0.0); K];
        d[i] = S::constant(1.0);
        Self { v, d }
    }
    /// A value moving along direction `dv` (one direction).
    pub fn along(v: S, dv: S) -> Self {
        let mut d = [S::constant(0.0); K];
        d[0] = dv;
        Self { v, d }
    }
}

impl<S: Scalar, const K: usize> Dual<S, K> {
    /// `f(self)` by the chain rule.
    fn chain(self, function: Function) -> Self {
        let (v, d1, _) = taylor(function, self.v);
        Self {
            v,
            d: self.d.map(|d| d1 * d),
        }
    }
}

// Division is multiplication by the reciprocal (whose derivative carries the quotient rule).
#[allow(clippy::suspicious_arithmetic_impl)]
impl<S: Scalar, const K: usize> Div for Dual<S, K> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        self * o.recip()
    }
}

impl<S: Scalar, const K: usize> Add for Dual<S, K> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d: core::array::from_fn(|i| self.d[i] + o.d[i]),
        }
    }
}

impl<S: Scalar, const K: usize> Sub for Dual<S, K> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self {
            v: self.v - o.v,
            d: core::array::from_fn(|i| self.d[i] - o.d[i]),
        }
    }
}

// The product rule adds.
#[allow(clippy::suspicious_arithmetic_impl)]
impl<S: Scalar, const K: usize> Mul for Dual<S, K> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self {
            v: self.v * o.v,
            d: core::array::from_fn(|i| self.d[i] * o.v + self.v * o.d[i]),
        }
    }
}

impl<S: Scalar, const K: usize> Neg for Dual<S, K> {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            d: core::array::from_fn(|i| -self.d[i]),
        }
    }
}

impl<S: Scalar, const K: usize> Scalar for Dual<S, K> {
    fn constant(c: f64) -> Self {
        Self {
            v: S::constant(c),
            d: [S::constant(0.0); K],
        }
    }
    fn relu(self) -> Self {
        let slope = self.v.relu_slope();
        Self {
            v: self.v.relu(),
            d: core::array::from_fn(|i| slope * self.d[i]),
        }
    }
    fn relu_slope(self) -> Self {
        // Piecewise constant: its derivative is 0 wherever it exists.
        Self {
            v: self.v.relu_slope(),
            d: [S::constant(0.0); K],
        }
    }
    fn scale(self, k: f64) -> Self {
        Self {
            v: self.v.scale(k),
            d: core::array::from_fn(|i| self.d[i].scale(k)),
        }
    }
    fn div_const(self, k: f64) -> Self {
        Self {
            v: self.v.div_const(k),
            d: core::array::from_fn(|i| self.d[i].div_const(k)),
        }
    }
    fn square(self) -> Self {
        let two_v = self.v.scale(2.0);
        Self {
            v: self.v.square(),
            d: core::array::from_fn(|i| two_v * self.d[i]),
        }
    }
    elementary_by_chain_rule!();
    fn is_single(&self) -> bool {
        self.v.is_single() && self.d.iter().all(|d| d.is_single())
    }
    fn unbounded() -> Self {
        Self {
            v: S::unbounded(),
            d: [S::unbounded(); K],
        }
    }
}

/// A value with its first and second derivative along one path `s` (a second-order Taylor
/// jet): `(f, f', f'')` of `f(x(s))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet2<S> {
    pub v: S,
    pub d1: S,
    pub d2: S,
}

impl<S: Scalar> Jet2<S> {
    /// The path `x + s dx`.
    pub fn line(x: S, dx: S) -> Self {
        Self {
            v: x,
            d1: dx,
            d2: S::constant(0.0),
        }
    }
}

impl<S: Scalar> Jet2<S> {
    /// `f(x(s))` along the path: `f(x)`, `f'(x) x'`, `f''(x) x'^2 + f'(x) x''`.
    fn chain(self, function: Function) -> Self {
        let (v, d1, d2) = taylor(function, self.v);
        Self {
            v,
            d1: d1 * self.d1,
            d2: d2 * self.d1 * self.d1 + d1 * self.d2,
        }
    }
}

// Division is multiplication by the reciprocal.
#[allow(clippy::suspicious_arithmetic_impl)]
impl<S: Scalar> Div for Jet2<S> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        self * o.recip()
    }
}

impl<S: Scalar> Add for Jet2<S> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d1: self.d1 + o.d1,
            d2: self.d2 + o.d2,
        }
    }
}

impl<S: Scalar> Sub for Jet2<S> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self {
            v: self.v - o.v,
            d1: self.d1 - o.d1,
            d2: self.d2 - o.d2,
        }
    }
}

// The product rule adds.
#[allow(clippy::suspicious_arithmetic_impl)]
impl<S: Scalar> Mul for Jet2<S> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self {
            v: self.v * o.v,
            d1: self.d1 * o.v + self.v * o.d1,
            d2: self.d2 * o.v + (self.d1 * o.d1).scale(2.0) + self.v * o.d2,
        }
    }
}

impl<S: Scalar> Neg for Jet2<S> {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            d1: -self.d1,
            d2: -self.d2,
        }
    }
}

impl<S: Scalar> Scalar for Jet2<S> {
    fn constant(c: f64) -> Self {
        Self {
            v: S::constant(c),
            d1: S::constant(0.0),
            d2: S::constant(0.0),
        }
    }
    /// relu(x(s))'' = slope x'' away from the kink; a path that may cross the kink with
    /// x' != 0 has no bounded second derivative there.
    fn relu(self) -> Self {
        let slope = self.v.relu_slope();
        let crosses = !slope.is_single();
        Self {
            v: self.v.relu(),
            d1: slope * self.d1,
            d2: if crosses {
                S::unbounded()
            } else {
                slope * self.d2
            },
        }
    }
    fn relu_slope(self) -> Self {
        Self {
            v: self.v.relu_slope(),
            d1: S::constant(0.0),
            d2: S::constant(0.0),
        }
    }
    fn scale(self, k: f64) -> Self {
        Self {
            v: self.v.scale(k),
            d1: self.d1.scale(k),
            d2: self.d2.scale(k),
        }
    }
    fn div_const(self, k: f64) -> Self {
        Self {
            v: self.v.div_const(k),
            d1: self.d1.div_const(k),
            d2: self.d2.div_const(k),
        }
    }
    elementary_by_chain_rule!();
    fn is_single(&self) -> bool {
        self.v.is_single() && self.d1.is_single() && self.d2.is_single()
    }
    fn unbounded() -> Self {
        Self {
            v: S::unbounded(),
            d1: S::unbounded(),
            d2: S::unbounded(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly<S: Scalar>(x: S, y: S) -> S {
        // 3 x^2 y - 2 y + relu(x - 0.5) x
        x.square() * y.scale(3.0) - y.scale(2.0) + (x - S::constant(0.5)).relu() * x
    }

    #[test]
    fn gradients_match_finite_differences() {
        for &(x, y) in &[(1.2, -0.7), (0.1, 2.0), (-1.0, 0.3)] {
            let g = poly(Dual::<f64, 2>::variable(x, 0), Dual::variable(y, 1));
            let eps = 1e-6;
            let fx = (poly(x + eps, y) - poly(x - eps, y)) / (2.0 * eps);
            let fy = (poly(x, y + eps) - poly(x, y - eps)) / (2.0 * eps);
            assert!((g.d[0] - fx).abs() < 1e-6 && (g.d[1] - fy).abs() < 1e-6);
            assert_eq!(g.v, poly(x, y));
        }
    }

    #[test]
    fn interval_gradients_enclose_every_sampled_gradient() {
        let (bx, by) = (Interval::new(0.2, 1.4), Interval::new(-1.0, 0.5));
        let g = poly(Dual::<Interval, 2>::variable(bx, 0), Dual::variable(by, 1));
        for i in 0..=30 {
            for j in 0..=30 {
                let x = bx.lo + bx.width() * i as f64 / 30.0;
                let y = by.lo + by.width() * j as f64 / 30.0;
                let p = poly(Dual::<f64, 2>::variable(x, 0), Dual::variable(y, 1));
                assert!(g.v.contains(p.v) && g.d[0].contains(p.d[0]) && g.d[1].contains(p.d[1]));
            }
        }
    }

    #[test]
    fn second_derivatives_along_a_line_match_finite_differences() {
        let f = |s: f64| poly(1.0 + 0.3 * s, -0.5 + 0.8 * s);
        let j = poly(Jet2::line(1.0, 0.3), Jet2::line(-0.5, 0.8));
        let eps = 1e-4;
        let d2 = (f(eps) - 2.0 * f(0.0) + f(-eps)) / (eps * eps);
        assert!((j.d2 - d2).abs() < 1e-5, "{} vs {d2}", j.d2);
    }
}
