//! Directed rounding pinned against an exact evaluation: every elementary function's interval
//! encloses the exact value (double-double, about 1e-30 relative) at sampled arguments, the
//! ones whose libm result is nearly half an ulp off included, and a whole expression's
//! `around_rounded` encloses its exact value under cancellation. Without the libm widening, or
//! with the expression's error bound at 0, these fail: the enclosure is then the rounded point,
//! which almost never is the exact value.

use dobscc::elementary;
use dobscc::interval::{Interval, around_rounded};
use dobscc::model::check::Rng;

/// A double-double `hi + lo`, |lo| <= ulp(hi) / 2.
#[derive(Clone, Copy, Debug)]
struct Dd {
    hi: f64,
    lo: f64,
}

fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd {
        hi: s,
        lo: (a - (s - bb)) + (b - bb),
    }
}

fn quick(hi: f64, lo: f64) -> Dd {
    let s = hi + lo;
    Dd {
        hi: s,
        lo: lo - (s - hi),
    }
}

impl Dd {
    fn from(x: f64) -> Self {
        Dd { hi: x, lo: 0.0 }
    }
    fn add(self, o: Dd) -> Dd {
        let s = two_sum(self.hi, o.hi);
        let t = two_sum(self.lo, o.lo);
        let s = quick(s.hi, s.lo + t.hi);
        quick(s.hi, s.lo + t.lo)
    }
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
    fn mul(self, o: Dd) -> Dd {
        let p = self.hi * o.hi;
        let e = self.hi.mul_add(o.hi, -p);
        quick(p, e + (self.hi * o.lo + self.lo * o.hi))
    }
    fn scale(self, k: f64) -> Dd {
        self.mul(Dd::from(k))
    }
    fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.add(o.scale(q1).neg());
        let q2 = r.hi / o.hi;
        let r = r.add(o.scale(q2).neg());
        let q3 = r.hi / o.hi;
        quick(q1, q2).add(Dd::from(q3))
    }
    /// Whether the exact value lies in [lo, hi].
    fn inside(self, i: Interval) -> bool {
        let ge = |b: f64| self.hi > b || (self.hi == b && self.lo >= 0.0);
        let le = |b: f64| self.hi < b || (self.hi == b && self.lo <= 0.0);
        ge(i.lo) && le(i.hi)
    }
}

const LN2: Dd = Dd {
    hi: std::f64::consts::LN_2,
    lo: 2.319_046_813_846_299_6e-17,
};
const PI_2: Dd = Dd {
    hi: std::f64::consts::FRAC_PI_2,
    lo: 6.123_233_995_736_766e-17,
};

fn exp(x: Dd) -> Dd {
    let k = (x.hi / LN2.hi).round();
    // r = (x - k ln 2) / 1024, then exp(r) by its series, squared ten times.
    let r = x.add(LN2.scale(k).neg()).scale(1.0 / 1024.0);
    let (mut sum, mut term) = (Dd::from(1.0), Dd::from(1.0));
    for n in 1..24 {
        term = term.mul(r).div(Dd::from(n as f64));
        sum = sum.add(term);
    }
    for _ in 0..10 {
        sum = sum.mul(sum);
    }
    sum.scale(2f64.powi(k as i32))
}

fn ln(x: f64) -> Dd {
    // Newton on exp: y <- y + x exp(-y) - 1.
    let mut y = Dd::from(x.ln());
    for _ in 0..3 {
        y = y.add(Dd::from(x).mul(exp(y.neg())).add(Dd::from(-1.0)));
    }
    y
}

/// sin and cos by their series after reducing by pi / 2 (|x| up to a few hundred).
fn sin_cos(x: f64) -> (Dd, Dd) {
    let k = (x / PI_2.hi).round();
    let r = Dd::from(x).add(PI_2.scale(k).neg());
    let (mut s, mut c) = (Dd::from(0.0), Dd::from(0.0));
    let mut term = Dd::from(1.0);
    for n in 0..40 {
        if n % 2 == 0 {
            c = c.add(if n % 4 == 0 { term } else { term.neg() });
        } else {
            s = s.add(if n % 4 == 1 { term } else { term.neg() });
        }
        term = term.mul(r).div(Dd::from((n + 1) as f64));
    }
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, s.neg()),
        2 => (s.neg(), c.neg()),
        _ => (c.neg(), s),
    }
}

/// How far (in ulps of the libm result) the exact value lies from it.
fn ulps_off(libm: f64, exact: Dd) -> f64 {
    let diff = exact.add(Dd::from(-libm));
    let ulp = (libm.abs() * f64::EPSILON).max(f64::MIN_POSITIVE);
    diff.hi.abs() / ulp
}

#[test]
fn every_elementary_enclosure_holds_the_exact_value_near_the_rounding_boundary_too() {
    let mut rng = Rng::new(2026);
    let point = |x: f64| Interval::point(x);
    let mut near_half = 0;
    for i in 0..20_000 {
        let x = rng.range(-20.0, 20.0);
        let y = rng.range(1e-3, 1e3);
        let p = rng.range(-3.0, 3.0);
        let (s, c) = sin_cos(x);
        let cases: [(&str, f64, Interval, Dd); 7] = [
            ("exp", x, elementary::exp(point(x)), exp(Dd::from(x))),
            ("ln", y, elementary::ln(point(y)), ln(y)),
            ("sin", x, elementary::sin(point(x)), s),
            ("cos", x, elementary::cos(point(x)), c),
            (
                "powf",
                y,
                elementary::powf(point(y), p),
                exp(ln(y).scale(p)),
            ),
            (
                "recip",
                y,
                elementary::recip(point(y)),
                Dd::from(1.0).div(Dd::from(y)),
            ),
            ("sqrt", y, elementary::sqrt(point(y)), {
                let r = y.sqrt();
                // One Newton step in double-double: (r + y / r) / 2.
                Dd::from(r).add(Dd::from(y).div(Dd::from(r))).scale(0.5)
            }),
        ];
        for (name, arg, enclosure, exact) in cases {
            assert!(
                exact.inside(enclosure),
                "{i}: {name}({arg}{}) = {exact:?} outside {enclosure:?}",
                if name == "powf" {
                    format!(", {p}")
                } else {
                    String::new()
                }
            );
            let libm = 0.5 * (enclosure.lo + enclosure.hi);
            near_half += (ulps_off(libm, exact) > 0.4) as usize;
        }
    }
    // The hard cases of libm's rounding were among the samples.
    assert!(
        near_half > 1000,
        "only {near_half} samples near half an ulp"
    );
}

#[test]
fn a_whole_expressions_rounding_bound_holds_its_exact_value_under_cancellation() {
    let mut rng = Rng::new(35);
    let mut beyond_ulp = 0;
    for i in 0..20_000 {
        // sum_j a_j b_j, left to right, with terms of similar size and either sign.
        let n = 2 + i % 7;
        let scale = 10f64.powf(rng.range(-6.0, 6.0));
        let (mut value, mut exact, mut magnitude) = (0.0, Dd::from(0.0), 0.0);
        for _ in 0..n {
            let (a, b) = (rng.range(-1.0, 1.0) * scale, rng.range(0.5, 2.0));
            value += a * b;
            exact = exact.add(Dd::from(a).mul(Dd::from(b)));
            magnitude += (a * b).abs();
        }
        let ops = 2 * n as u32 - 1;
        let enclosure = around_rounded(value, ops, magnitude, 0.0);
        assert!(
            exact.inside(enclosure),
            "{i}: {n} products: exact {exact:?} outside {enclosure:?}"
        );
        let off = exact.add(Dd::from(-value)).hi.abs();
        beyond_ulp += (off > value.abs() * f64::EPSILON) as usize;
    }
    // Cancellation made the rounded value more than an ulp of itself off in many samples.
    assert!(
        beyond_ulp > 500,
        "only {beyond_ulp} samples with a large relative error"
    );
}
