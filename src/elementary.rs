//! The smooth functions a model's equations may use beyond the ring operations: `1/x`, `sqrt`,
//! `exp`, `ln`, `sin`, `cos`, `x^p`, with sound interval enclosures, and the domain errors they
//! raise.
//!
//! Over intervals each function is enclosed from its monotone pieces (and, for `sin`/`cos`, the
//! extrema inside the interval), every endpoint widened outwards by [`LIBM_ULPS`] ulps: `sqrt`
//! is correctly rounded by IEEE 754, the others come from the platform's libm, which keeps them
//! within 1-2 ulps (glibc's documented bounds; musl's are the same order).
//!
//! An argument that leaves a function's domain (`sqrt` of a negative number, `ln` of a
//! non-positive one, `1/x` across 0) is not a NaN that travels on: the function returns every
//! value ([`crate::dual::Scalar::unbounded`]) and records a [`DomainError`] that the model
//! wrapper reports with the equation it occurred in ([`take_domain_error`]).

use core::cell::Cell;

use crate::interval::{Interval, SMALLEST};

/// How many ulps of error the enclosures allow for each libm function (more than glibc's
/// worst case of 1-2 ulps for exp, ln, sin, cos, pow).
pub const LIBM_ULPS: f64 = 4.0;

/// An argument outside a function's domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DomainError {
    /// The function (`sqrt`, `ln`, `recip`, `powf`).
    pub function: &'static str,
    /// The argument (a point when lo = hi).
    pub lo: f64,
    pub hi: f64,
    /// The domain, as text (`x >= 0`).
    pub domain: &'static str,
    /// The equation it occurred in, when the model wrapper knows it (`f`, `h`, ...).
    pub equation: Option<&'static str>,
}

impl core::fmt::Display for DomainError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let arg = if self.lo == self.hi {
            format!("{}", self.lo)
        } else {
            format!("[{}, {}]", self.lo, self.hi)
        };
        write!(
            f,
            "{} of {arg} leaves its domain {}",
            self.function, self.domain
        )?;
        if let Some(eq) = self.equation {
            write!(f, " in the model's {eq}")?;
        }
        Ok(())
    }
}

thread_local! {
    static DOMAIN: Cell<Option<DomainError>> = const { Cell::new(None) };
}

/// Records the first domain error since the last [`take_domain_error`].
pub fn domain_error(function: &'static str, domain: &'static str, lo: f64, hi: f64) {
    DOMAIN.with(|d| {
        if d.get().is_none() {
            d.set(Some(DomainError {
                function,
                lo,
                hi,
                domain,
                equation: None,
            }));
        }
    });
}

/// The first domain error since the last call, and clears it.
pub fn take_domain_error() -> Option<DomainError> {
    DOMAIN.with(|d| d.take())
}

/// Runs `f` (a bound over boxes) and says whether it raised a domain error, which it does not
/// leave behind: a box that leaves a function's domain makes that bound unbounded, it is not
/// the sample's error. A domain error raised before stays for [`take_domain_error`].
pub fn over_boxes<T>(f: impl FnOnce() -> T) -> (T, bool) {
    let earlier = take_domain_error();
    let out = f();
    let raised = take_domain_error().is_some();
    DOMAIN.with(|d| d.set(earlier));
    (out, raised)
}

/// Evaluates `f` (an equation of the model called `equation`) and names the equation in a
/// domain error it raised.
pub fn in_equation<T>(equation: &'static str, f: impl FnOnce() -> T) -> T {
    let out = f();
    DOMAIN.with(|d| {
        if let Some(mut e) = d.get()
            && e.equation.is_none()
        {
            e.equation = Some(equation);
            d.set(Some(e));
        }
    });
    out
}

/// A lower bound on the exact value of a function whose libm result is `x`.
fn down(x: f64) -> f64 {
    if x.is_nan() {
        f64::NEG_INFINITY
    } else {
        x - x.abs() * (LIBM_ULPS * f64::EPSILON) - SMALLEST
    }
}

/// An upper bound on the exact value of a function whose libm result is `x`.
fn up(x: f64) -> f64 {
    if x.is_nan() {
        f64::INFINITY
    } else {
        x + x.abs() * (LIBM_ULPS * f64::EPSILON) + SMALLEST
    }
}

fn everything() -> Interval {
    Interval::ENTIRE
}

/// An increasing function over `x`, clipped to its range `[floor, ceiling]`.
fn increasing(x: Interval, f: impl Fn(f64) -> f64, floor: f64, ceiling: f64) -> Interval {
    Interval::new(down(f(x.lo)).max(floor), up(f(x.hi)).min(ceiling))
}

pub fn sqrt(x: Interval) -> Interval {
    if x.lo < 0.0 {
        domain_error("sqrt", "x >= 0", x.lo, x.hi);
        return everything();
    }
    increasing(x, f64::sqrt, 0.0, f64::INFINITY)
}

pub fn exp(x: Interval) -> Interval {
    increasing(x, f64::exp, 0.0, f64::INFINITY)
}

pub fn ln(x: Interval) -> Interval {
    if x.lo <= 0.0 {
        domain_error("ln", "x > 0", x.lo, x.hi);
        return everything();
    }
    increasing(x, f64::ln, f64::NEG_INFINITY, f64::INFINITY)
}

/// `1 / x` for an interval that does not hold 0.
pub fn recip(x: Interval) -> Interval {
    if x.lo <= 0.0 && x.hi >= 0.0 {
        domain_error("recip", "x != 0", x.lo, x.hi);
        return everything();
    }
    // Decreasing on each side of 0 (IEEE division: one widening covers it).
    Interval::new(down(1.0 / x.hi), up(1.0 / x.lo))
}

/// `x^p`: increasing for p > 0 (domain x >= 0), decreasing for p < 0 (domain x > 0).
pub fn powf(x: Interval, p: f64) -> Interval {
    if p == 0.0 {
        return Interval::point(1.0);
    }
    if x.lo < 0.0 || (p < 0.0 && x.lo <= 0.0) {
        domain_error("powf", if p > 0.0 { "x >= 0" } else { "x > 0" }, x.lo, x.hi);
        return everything();
    }
    let f = |v: f64| v.powf(p);
    if p > 0.0 {
        increasing(x, f, 0.0, f64::INFINITY)
    } else {
        Interval::new(down(f(x.hi)).max(0.0), up(f(x.lo)))
    }
}

/// Whether `x` may hold a point `phase + k 2 pi` (k an integer), with a margin for the
/// rounding of the reduction: a doubtful case counts as held (which only widens the bound).
fn may_hold(x: Interval, phase: f64) -> bool {
    let tau = std::f64::consts::TAU;
    let k = ((x.lo - phase) / tau).ceil();
    let point = phase + k * tau;
    let margin = 1e-12 * (1.0 + point.abs());
    point - margin <= x.hi || phase + (k - 1.0) * tau + margin >= x.lo
}

/// sin or cos over `x`: the endpoint values, and +-1 where a maximum (at `max_at + 2 pi k`) or a
/// minimum (`min_at + 2 pi k`) may lie inside.
fn periodic(x: Interval, f: impl Fn(f64) -> f64, max_at: f64, min_at: f64) -> Interval {
    let unit = Interval::new(-1.0, 1.0);
    if !(x.lo.is_finite() && x.hi.is_finite())
        || x.hi - x.lo >= std::f64::consts::TAU
        || x.lo.abs().max(x.hi.abs()) > 1e8
    {
        return unit;
    }
    let (a, b) = (f(x.lo), f(x.hi));
    let mut out = Interval::new(down(a.min(b)).max(-1.0), up(a.max(b)).min(1.0));
    if may_hold(x, max_at) {
        out.hi = 1.0;
    }
    if may_hold(x, min_at) {
        out.lo = -1.0;
    }
    out
}

pub fn sin(x: Interval) -> Interval {
    let half_pi = std::f64::consts::FRAC_PI_2;
    periodic(x, f64::sin, half_pi, -half_pi)
}

pub fn cos(x: Interval) -> Interval {
    periodic(x, f64::cos, 0.0, std::f64::consts::PI)
}

/// The domain checks of the plain-number functions (the value is libm's).
pub mod point {
    use super::domain_error;

    pub fn sqrt(x: f64) -> f64 {
        if x < 0.0 {
            domain_error("sqrt", "x >= 0", x, x);
        }
        x.sqrt()
    }
    pub fn ln(x: f64) -> f64 {
        if x <= 0.0 {
            domain_error("ln", "x > 0", x, x);
        }
        x.ln()
    }
    pub fn recip(x: f64) -> f64 {
        if x == 0.0 {
            domain_error("recip", "x != 0", x, x);
        }
        1.0 / x
    }
    pub fn powf(x: f64, p: f64) -> f64 {
        if x < 0.0 || (p < 0.0 && x == 0.0) {
            domain_error("powf", if p > 0.0 { "x >= 0" } else { "x > 0" }, x, x);
        }
        x.powf(p)
    }
}
