//! Closed real intervals, for bounds over the set reachable in one hold.
//!
//! Only what the hold certificates need: sums, products, scaling, hulls. Every operation rounds
//! its endpoints outwards by itself ([`add_down`], [`mul_up`], ...): the rounded result widened
//! by the largest relative error of one operation (and, for products and quotients, the
//! underflow term), so a bound built from any chain of them is sound in floating point, under
//! cancellation too; an exact zero (a zero factor, a sum that cancels exactly) is not moved.
//! Endpoints are never NaN (`inf - inf` becomes the safe infinity), so plain comparisons order
//! them.

use core::ops::{Add, Div, Mul, Neg, Sub};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

/// Relative widening that covers one round-to-nearest operation (error at most u |x| with
/// u = 2^-53) and the widening's own rounding: `x (1 - 4u)` (x > 0) rounds to at most
/// `x (1 - 2.9 u)`, `x (1 + 4u)` (x < 0) to at most `x (1 + 2.9 u)`.
const WIDEN: f64 = 2.0 * f64::EPSILON;

/// The unit roundoff u = 2^-53 of round-to-nearest doubles.
pub const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// The smallest positive double, 2^-1074: an underflowing product or quotient errs by at most
/// half of it beyond its relative error.
pub const SMALLEST: f64 = f64::from_bits(1);

/// An enclosure of a value computed in plain floating point by a chain of at most `ops`
/// correctly rounded operations on terms of total magnitude `magnitude` (the sum of the
/// absolute values of every term and intermediate product): Higham's bound `gamma_ops
/// magnitude`, `gamma_k = k u / (1 - k u)`, widened by `4 u magnitude` for the bound's own
/// rounding, plus `absolute` for products and quotients that may have underflowed. One bound for
/// a whole expression: sound under cancellation (it is relative to the terms, not the result)
/// and cheaper than a directed rounding per operation.
#[inline]
pub fn around_rounded(value: f64, ops: u32, magnitude: f64, absolute: f64) -> Interval {
    debug_assert!(ops <= 64 && magnitude >= 0.0 && absolute >= 0.0);
    let err = (f64::from(ops + 4) * UNIT_ROUNDOFF) * magnitude + absolute;
    if !(err.is_finite() && value.is_finite()) {
        return Interval::ENTIRE;
    }
    Interval::new(value - err, value + err)
}

/// A lower bound on the exact value of one operation whose rounded result is `x` (no underflow
/// term: a sum's rounding error is relative, and 0 only for an exact 0). Infinities stay.
#[inline]
fn below(x: f64) -> f64 {
    x * if x > 0.0 { 1.0 - WIDEN } else { 1.0 + WIDEN }
}

/// An upper bound on the exact value of one operation whose rounded result is `x`.
#[inline]
fn above(x: f64) -> f64 {
    x * if x > 0.0 { 1.0 + WIDEN } else { 1.0 - WIDEN }
}

/// A lower bound on the exact `a + b`: the rounded sum widened by its largest relative error
/// (cheaper than an exact error term; an exact 0 stays 0). The one NaN of the operations,
/// `inf - inf`, becomes -inf, so no endpoint is ever NaN and plain comparisons order them.
#[inline]
pub fn add_down(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s.is_nan() {
        f64::NEG_INFINITY
    } else {
        below(s)
    }
}

/// An upper bound on the exact `a + b`.
#[inline]
pub fn add_up(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s.is_nan() { f64::INFINITY } else { above(s) }
}

/// The smaller of two endpoints (never NaN: a plain comparison).
#[inline]
fn min(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

/// The larger of two endpoints.
#[inline]
fn max(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// A lower bound on the exact `a * b` (relative rounding error plus the underflow term; a zero
/// factor gives an exact zero).
#[inline]
pub fn mul_down(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        below(a * b) - SMALLEST
    }
}

/// An upper bound on the exact `a * b`.
#[inline]
pub fn mul_up(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        above(a * b) + SMALLEST
    }
}

impl Interval {
    /// The whole real line (no bound known).
    pub const ENTIRE: Self = Self::new(f64::NEG_INFINITY, f64::INFINITY);

    #[inline]
    pub const fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }
    #[inline]
    pub const fn point(x: f64) -> Self {
        Self { lo: x, hi: x }
    }
    /// `[c - r, c + r]`.
    #[inline]
    pub fn around(c: f64, r: f64) -> Self {
        Self::new(add_down(c, -r), add_up(c, r))
    }
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
    /// Largest |x| over the interval.
    #[inline]
    pub fn mag(&self) -> f64 {
        max(self.lo.abs(), self.hi.abs())
    }
    #[inline]
    pub fn hull(self, other: Self) -> Self {
        Self::new(min(self.lo, other.lo), max(self.hi, other.hi))
    }
    /// Intersection; when empty, the point of `self` nearest to `other`.
    #[inline]
    pub fn clip(self, other: Self) -> Self {
        let lo = max(self.lo, other.lo);
        let hi = min(self.hi, other.hi);
        if lo <= hi {
            Self::new(lo, hi)
        } else if self.hi < other.lo {
            Self::point(self.hi)
        } else {
            Self::point(self.lo)
        }
    }
    /// `{max(x, floor)}`.
    #[inline]
    pub fn max_with(self, floor: f64) -> Self {
        Self::new(max(self.lo, floor), max(self.hi, floor))
    }
    #[inline]
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
    /// `self + t * rate` for t in [0, duration]: every value reachable at a rate within `rate`.
    #[inline]
    pub fn sweep(self, rate: Self, duration: f64) -> Self {
        Self::new(
            add_down(self.lo, mul_down(duration, min(rate.lo, 0.0))),
            add_up(self.hi, mul_up(duration, max(rate.hi, 0.0))),
        )
    }
    #[inline]
    pub fn scale(self, k: f64) -> Self {
        if k >= 0.0 {
            Self::new(mul_down(self.lo, k), mul_up(self.hi, k))
        } else {
            Self::new(mul_down(self.hi, k), mul_up(self.lo, k))
        }
    }
    /// `{x / k}` for a divisor `k > 0` (IEEE division is correctly rounded, so one widening per
    /// endpoint covers it; a zero endpoint stays exact). Dividing by `k` instead of scaling by
    /// `1 / k` avoids the reciprocal's own rounding.
    #[inline]
    pub fn div_pos(self, k: f64) -> Self {
        debug_assert!(k > 0.0);
        let down = |a: f64| {
            if a == 0.0 {
                0.0
            } else {
                below(a / k) - SMALLEST
            }
        };
        let up = |a: f64| {
            if a == 0.0 {
                0.0
            } else {
                above(a / k) + SMALLEST
            }
        };
        Self::new(down(self.lo), up(self.hi))
    }
    /// `{x^2 : x in self}`.
    #[inline]
    pub fn square(self) -> Self {
        let m = self.mag();
        let low = if self.contains(0.0) {
            0.0
        } else {
            min(self.lo.abs(), self.hi.abs())
        };
        Self::new(mul_down(low, low), mul_up(m, m))
    }
    /// `{p(x) : x in self}` for p(x) = c0 + c1 x + c2 x^2 (vertex included). Each endpoint is
    /// evaluated in plain floating point and widened by a rigorous bound on its rounding: the
    /// terms carry at most 2 u (c2 x^2), u (c1 x), the two sums gamma_2 of the magnitudes, and
    /// the widening itself rounds by u, so 6 u of the magnitudes (u = EPSILON / 2) plus an
    /// absolute term for underflow cover it. One bound per evaluation instead of a directed
    /// rounding per operation, on the certificate's hot path.
    pub fn quadratic(self, c0: f64, c1: f64, c2: f64) -> Self {
        let p = |x: f64| {
            let (linear, square) = (c1 * x, c2 * (x * x));
            let value = c0 + linear + square;
            let err = 3.0 * f64::EPSILON * (c0.abs() + linear.abs() + square.abs())
                + 4.0 * f64::from_bits(1);
            Self::new(value - err, value + err)
        };
        let mut out = p(self.lo).hull(p(self.hi));
        if c2 != 0.0 {
            let x = -c1 / (2.0 * c2);
            if self.contains(x) {
                out = out.hull(p(x));
            }
        }
        out
    }
}

/// `{a / b}` for `b` without 0 (else a domain error and every value): `a` times the enclosure
/// of `1 / b`.
#[allow(clippy::suspicious_arithmetic_impl)]
impl Div for Interval {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        self * crate::elementary::recip(o)
    }
}

impl Add for Interval {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self::new(add_down(self.lo, o.lo), add_up(self.hi, o.hi))
    }
}

impl Sub for Interval {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self::new(add_down(self.lo, -o.hi), add_up(self.hi, -o.lo))
    }
}

impl Neg for Interval {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.hi, -self.lo)
    }
}

impl Mul for Interval {
    type Output = Self;
    /// The four endpoint products in plain floating point, their min and max widened once:
    /// the widening is monotone, so widening the extreme rounded product bounds every exact
    /// product. A zero extreme is exact unless some product of nonzero factors underflowed.
    #[inline]
    fn mul(self, o: Self) -> Self {
        let factors = [
            (self.lo, o.lo),
            (self.lo, o.hi),
            (self.hi, o.lo),
            (self.hi, o.hi),
        ];
        let p = factors.map(|(a, b)| a * b);
        if p.iter().any(|x| x.is_nan()) {
            return Self::new(f64::NEG_INFINITY, f64::INFINITY);
        }
        let (mut lo, mut hi) = (p[0], p[0]);
        for &x in &p[1..] {
            lo = if x < lo { x } else { lo };
            hi = if x > hi { x } else { hi };
        }
        let exact_zero = |x: f64| {
            x == 0.0
                && !p
                    .iter()
                    .zip(factors)
                    .any(|(&q, (a, b))| q == 0.0 && a != 0.0 && b != 0.0)
        };
        let lo = if exact_zero(lo) {
            0.0
        } else {
            below(lo) - SMALLEST
        };
        let hi = if exact_zero(hi) {
            0.0
        } else {
            above(hi) + SMALLEST
        };
        Self::new(lo, hi)
    }
}

impl Add<f64> for Interval {
    type Output = Self;
    #[inline]
    fn add(self, k: f64) -> Self {
        self + Self::point(k)
    }
}

#[cfg(test)]
mod tests {
    use super::Interval;

    #[test]
    fn products_and_quadratics_enclose_every_sample() {
        let a = Interval::new(-1.5, 2.0);
        let b = Interval::new(-3.0, 0.5);
        let p = a * b;
        let q = a.quadratic(1.0, -2.0, 3.0);
        for i in 0..=40 {
            let x = a.lo + a.width() * i as f64 / 40.0;
            assert!(q.contains(1.0 - 2.0 * x + 3.0 * x * x));
            for j in 0..=40 {
                let y = b.lo + b.width() * j as f64 / 40.0;
                assert!(p.contains(x * y));
            }
        }
        assert!(q.lo <= 1.0 - 1.0 / 3.0 + 1e-12, "vertex included");
    }

    #[test]
    fn sweep_and_clip() {
        let v = Interval::point(1.0).sweep(Interval::new(-2.0, 3.0), 0.5);
        assert!(v.contains(0.0) && v.contains(2.5));
        assert_eq!(
            Interval::new(0.0, 1.0).clip(Interval::new(2.0, 3.0)),
            Interval::point(1.0)
        );
    }

    #[test]
    fn directed_operations_enclose_the_exact_result() {
        use super::{add_down, add_up, mul_down, mul_up};
        // exact a + b = s + err (TwoSum), exact a * b = p + fma(a, b, -p).
        let sum_error = |a: f64, b: f64, s: f64| {
            let bb = s - a;
            (a - (s - bb)) + (b - bb)
        };
        let mut seed = 3u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let m = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            m * 10f64.powi(((seed >> 3) % 12) as i32 - 6)
        };
        for _ in 0..20000 {
            let (a, b0) = (next(), next());
            // Cancelling pairs too.
            let b = if b0 > 0.0 {
                -a * (1.0 + b0 * 1e-12)
            } else {
                b0
            };
            let s = a + b;
            let err = sum_error(a, b, s);
            let (lo, hi) = (add_down(a, b), add_up(a, b));
            assert!(lo < s || (lo == s && err >= 0.0), "{a} + {b}");
            assert!(hi > s || (hi == s && err <= 0.0), "{a} + {b}");
            let p = a * b;
            let perr = a.mul_add(b, -p);
            let (lo, hi) = (mul_down(a, b), mul_up(a, b));
            assert!(lo < p || (lo == p && perr >= 0.0), "{a} * {b}");
            assert!(hi > p || (hi == p && perr <= 0.0), "{a} * {b}");
        }
        // Exact results are not moved.
        assert_eq!(add_down(2.0, -2.0), 0.0);
        assert_eq!(mul_up(0.0, 7.3), 0.0);
        assert_eq!(
            Interval::point(0.0).sweep(Interval::new(-3.0, 0.0), 0.1).hi,
            0.0
        );
    }

    #[test]
    fn a_sweep_under_cancellation_stays_outward() {
        // lo + T rate with a large product and a small result: the product's rounding must
        // not be lost (0.3 rounded only the final sum, relative to its small size).
        let (v, rate, t) = (0.3, -3.0, 0.1);
        let swept = Interval::point(v).sweep(Interval::new(rate, 0.0), t);
        let exact_err = t.mul_add(rate, -(t * rate)); // exact T rate = fl(T rate) + exact_err
        let s = v + t * rate;
        assert!(swept.lo <= s);
        assert!(swept.lo < s || exact_err >= 0.0);
    }
}
