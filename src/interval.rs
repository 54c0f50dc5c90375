//! Closed real intervals, for bounds over the set reachable in one hold.
//!
//! Only what the hold certificates need: sums, products, scaling, hulls. Endpoints are rounded
//! outwards by a few ulps at each product so that the bounds stay sound in floating point.

use core::ops::{Add, Mul, Neg, Sub};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

/// Outward rounding: one part in 1e15 plus the smallest normal, more than any single rounding.
fn down(x: f64) -> f64 {
    x - x.abs() * 1e-15 - f64::MIN_POSITIVE
}
fn up(x: f64) -> f64 {
    x + x.abs() * 1e-15 + f64::MIN_POSITIVE
}

impl Interval {
    pub const fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }
    pub const fn point(x: f64) -> Self {
        Self { lo: x, hi: x }
    }
    /// `[c - r, c + r]`.
    pub fn around(c: f64, r: f64) -> Self {
        Self::new(down(c - r), up(c + r))
    }
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
    /// Largest |x| over the interval.
    pub fn mag(&self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }
    pub fn hull(self, other: Self) -> Self {
        Self::new(self.lo.min(other.lo), self.hi.max(other.hi))
    }
    /// Intersection; when empty, the point of `self` nearest to `other`.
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
    pub fn max_with(self, floor: f64) -> Self {
        Self::new(self.lo.max(floor), self.hi.max(floor))
    }
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
    /// `self + t * rate` for t in [0, duration]: every value reachable at a rate within `rate`.
    pub fn sweep(self, rate: Self, duration: f64) -> Self {
        Self::new(
            down(self.lo + duration * rate.lo.min(0.0)),
            up(self.hi + duration * rate.hi.max(0.0)),
        )
    }
    pub fn scale(self, k: f64) -> Self {
        let (a, b) = (self.lo * k, self.hi * k);
        Self::new(down(a.min(b)), up(a.max(b)))
    }
    /// `{p(x) : x in self}` for p(x) = c0 + c1 x + c2 x^2, exactly (vertex included).
    pub fn quadratic(self, c0: f64, c1: f64, c2: f64) -> Self {
        let p = |x: f64| c0 + c1 * x + c2 * x * x;
        let (mut lo, mut hi) = (p(self.lo).min(p(self.hi)), p(self.lo).max(p(self.hi)));
        if c2 != 0.0 {
            let x = -c1 / (2.0 * c2);
            if self.contains(x) {
                lo = lo.min(p(x));
                hi = hi.max(p(x));
            }
        }
        Self::new(down(lo), up(hi))
    }
}

impl Add for Interval {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(down(self.lo + o.lo), up(self.hi + o.hi))
    }
}

impl Sub for Interval {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(down(self.lo - o.hi), up(self.hi - o.lo))
    }
}

impl Neg for Interval {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.hi, -self.lo)
    }
}

impl Mul for Interval {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let c = [
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ];
        let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Self::new(down(lo), up(hi))
    }
}

impl Add<f64> for Interval {
    type Output = Self;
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
}
