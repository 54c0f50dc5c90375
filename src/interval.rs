//! Closed real intervals, for bounds over the set reachable in one hold.
//!
//! Only what the hold certificates need: sums, products, scaling, hulls. Every operation rounds
//! its endpoints outwards by itself ([`add_down`], [`mul_up`], ...), so a bound built from any
//! chain of them is sound in floating point, under cancellation too; an exact result (a product
//! with a zero factor, a sum without rounding error) is not moved.

use core::ops::{Add, Mul, Neg, Sub};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

/// The next float above `x` (`f64::next_up`, stable only since Rust 1.86, above this crate's
/// MSRV).
#[inline]
fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        x
    } else if x == 0.0 {
        f64::from_bits(1)
    } else if x > 0.0 {
        f64::from_bits(x.to_bits() + 1)
    } else {
        f64::from_bits(x.to_bits() - 1)
    }
}

/// The next float below `x`.
#[inline]
fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// The rounding error of `a + b` (Knuth's TwoSum: `a + b = s + err` exactly, `s = fl(a + b)`).
#[inline]
fn sum_error(a: f64, b: f64, s: f64) -> f64 {
    let bb = s - a;
    (a - (s - bb)) + (b - bb)
}

/// A lower bound on the exact `a + b`.
#[inline]
pub fn add_down(a: f64, b: f64) -> f64 {
    let s = a + b;
    if !s.is_finite() {
        return if s.is_nan() { f64::NEG_INFINITY } else { s };
    }
    if sum_error(a, b, s) < 0.0 {
        next_down(s)
    } else {
        s
    }
}

/// An upper bound on the exact `a + b`.
#[inline]
pub fn add_up(a: f64, b: f64) -> f64 {
    let s = a + b;
    if !s.is_finite() {
        return if s.is_nan() { f64::INFINITY } else { s };
    }
    if sum_error(a, b, s) > 0.0 {
        next_up(s)
    } else {
        s
    }
}

/// A lower bound on the exact `a * b` (IEEE products are correctly rounded, so one ulp covers
/// the error; a zero factor gives an exact zero).
#[inline]
pub fn mul_down(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        let p = a * b;
        if p.is_nan() {
            f64::NEG_INFINITY
        } else {
            next_down(p)
        }
    }
}

/// An upper bound on the exact `a * b`.
#[inline]
pub fn mul_up(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        let p = a * b;
        if p.is_nan() {
            f64::INFINITY
        } else {
            next_up(p)
        }
    }
}

impl Interval {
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
        self.lo.abs().max(self.hi.abs())
    }
    #[inline]
    pub fn hull(self, other: Self) -> Self {
        Self::new(self.lo.min(other.lo), self.hi.max(other.hi))
    }
    /// Intersection; when empty, the point of `self` nearest to `other`.
    #[inline]
    pub fn clip(self, other: Self) -> Self {
        let lo = self.lo.max(other.lo);
        let hi = self.hi.min(other.hi);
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
        Self::new(self.lo.max(floor), self.hi.max(floor))
    }
    #[inline]
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
    /// `self + t * rate` for t in [0, duration]: every value reachable at a rate within `rate`.
    #[inline]
    pub fn sweep(self, rate: Self, duration: f64) -> Self {
        Self::new(
            add_down(self.lo, mul_down(duration, rate.lo.min(0.0))),
            add_up(self.hi, mul_up(duration, rate.hi.max(0.0))),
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
    /// `{x^2 : x in self}`.
    #[inline]
    pub fn square(self) -> Self {
        let m = self.mag();
        let low = if self.contains(0.0) {
            0.0
        } else {
            self.lo.abs().min(self.hi.abs())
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
    #[inline]
    fn mul(self, o: Self) -> Self {
        let pairs = [
            (self.lo, o.lo),
            (self.lo, o.hi),
            (self.hi, o.lo),
            (self.hi, o.hi),
        ];
        let lo = pairs
            .iter()
            .map(|&(a, b)| mul_down(a, b))
            .fold(f64::INFINITY, f64::min);
        let hi = pairs
            .iter()
            .map(|&(a, b)| mul_up(a, b))
            .fold(f64::NEG_INFINITY, f64::max);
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
    fn next_float_steps_one_ulp() {
        use super::{next_down, next_up};
        for x in [0.0, -0.0, 1.0, -1.0, 1e-310, -1e-310, 3.5e300, f64::MAX] {
            let (u, d) = (next_up(x), next_down(x));
            assert!(u > x && d < x, "{x}");
            assert!(u == f64::INFINITY || next_down(u) == x || x == 0.0, "{x}");
        }
        assert_eq!(next_up(f64::INFINITY), f64::INFINITY);
        assert_eq!(next_down(f64::NEG_INFINITY), f64::NEG_INFINITY);
    }

    #[test]
    fn directed_operations_enclose_the_exact_result() {
        use super::{add_down, add_up, mul_down, mul_up, sum_error};
        // exact a + b = s + err (TwoSum), exact a * b = p + fma(a, b, -p).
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
