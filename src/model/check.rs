//! Checks a model's hold bounds against dense sampling: the test helper for hand-derived (or
//! derived) bounds.
//!
//! From sampled starts, inputs held over a hold and disturbances within the declared bound
//! (harmonics of random frequency, amplitude and phase whose rate stays within `dd_max`), the
//! model (1) is integrated with RK4 and, at every sub-step, compared with
//! - the hold bound: `h(t) >= h(0) + t hdot_min`, the integral form of `h' >= hdot_min` the
//!   certificate (21) relies on (it also covers h's dependence on the exogenous signal, which
//!   moves at a random rate within its bound);
//! - the observer's curvature bound: `|(f + g1 u)''|` by second differences.

use nalgebra::SVector;

use super::ControlAffine;
use crate::interval::Interval;
use crate::sim::rk4_step;

/// What the sampling found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SampleReport {
    pub samples: usize,
    /// Sub-step points where `h(t) < h(0) + t hdot_min` (beyond rounding), plus one for every
    /// hold whose bound hdot_min is not finite (no bound is not a sound bound: it certifies
    /// nothing, and a hold the controller meets without one is not certified).
    pub hold_violations: usize,
    /// Sub-step points where a second difference exceeded the curvature bound, plus one for
    /// every hold whose curvature bound is not finite in some component.
    pub curvature_violations: usize,
    /// Holds whose hold bound or curvature bound was not finite (counted in the violations
    /// above as well).
    pub unbounded: usize,
    /// Mean over the holds with a finite bound of hdot_min (how tight it is, compared with
    /// `mean_hdot`).
    pub mean_bound: f64,
    /// Mean over samples of the smallest h' seen along the sampled trajectory.
    pub mean_hdot: f64,
}

/// SplitMix64: a small seeded generator, so a failing sample can be replayed.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// Samples `count` holds of `period` from starts drawn by `start` (state and exogenous signal),
/// with |d| <= d_max, |d'| <= dd_max, and compares them with the model's bounds.
pub fn sample_hold_bounds<M, const N: usize>(
    model: &M,
    period: f64,
    (d_max, dd_max): (f64, f64),
    count: usize,
    seed: u64,
    mut start: impl FnMut(&mut Rng) -> (SVector<f64, N>, f64),
) -> SampleReport
where
    M: ControlAffine<N, Exo = f64>,
{
    const SUBSTEPS: usize = 200;
    let mut rng = Rng::new(seed);
    let mut report = SampleReport::default();
    let (u_min, u_max) = model.input_bounds();
    let rho = model.exo_rate_bound();
    let mut bounded = 0usize;
    for _ in 0..count {
        let (x0, w0) = start(&mut rng);
        let u = rng.range(u_min, u_max);
        // d(t) = a cos(nu t + phase) + c within |d| <= d_max and |d'| <= dd_max.
        let amp = rng.range(0.0, d_max);
        let nu = if amp > 0.0 {
            rng.range(0.0, dd_max / amp)
        } else {
            0.0
        };
        let bias = rng.range(-(d_max - amp), d_max - amp);
        let phase = rng.range(0.0, std::f64::consts::TAU);
        let d = |t: f64| bias + amp * (nu * t + phase).cos();
        let w_rate = rng.range(-rho, rho);
        let w = |t: f64| w0 + w_rate * t;
        let seg = model.hold_segment(
            &model.region_at(&x0, &w0),
            period,
            Interval::point(u),
            Interval::new(-d_max, d_max),
        );
        let curvature = model.drift_curvature_bound(&x0, &w0, Some(u), period, d_max, dd_max);
        let rhs =
            |t: f64, x: &SVector<f64, N>| model.f(x, &w(t)) + model.g1(x) * u + model.g2(x) * d(t);
        let drift = |t: f64, x: &SVector<f64, N>| model.f(x, &w(t)) + model.g1(x) * u;
        let hs = period / SUBSTEPS as f64;
        let h0 = model.h(&x0, &w0);
        let mut x = x0;
        let mut drifts = vec![drift(0.0, &x0)];
        let mut min_hdot = f64::INFINITY;
        let mut h_prev = h0;
        for i in 0..SUBSTEPS {
            let t = i as f64 * hs;
            x = rk4_step(rhs, t, &x, hs);
            let t1 = t + hs;
            let h = model.h(&x, &w(t1));
            let tol = 1e-9 * (1.0 + h0.abs() + seg.hdot_min.abs() * t1);
            if h < h0 + t1 * seg.hdot_min - tol {
                report.hold_violations += 1;
            }
            min_hdot = min_hdot.min((h - h_prev) / hs);
            h_prev = h;
            drifts.push(drift(t1, &x));
        }
        for k in 1..SUBSTEPS {
            let second = (drifts[k + 1] - drifts[k] * 2.0 + drifts[k - 1]) / (hs * hs);
            for i in 0..N {
                let scale = drifts[k][i].abs() / (hs * hs) * 1e-12 + 1e-9;
                if second[i].abs() > curvature[i] * (1.0 + 1e-6) + scale {
                    report.curvature_violations += 1;
                }
            }
        }
        report.samples += 1;
        let hold_finite = seg.hdot_min.is_finite();
        let curvature_finite = curvature.iter().all(|c| c.is_finite());
        report.hold_violations += usize::from(!hold_finite);
        report.curvature_violations += usize::from(!curvature_finite);
        report.unbounded += usize::from(!(hold_finite && curvature_finite));
        if hold_finite {
            report.mean_bound += seg.hdot_min;
            bounded += 1;
        }
        report.mean_hdot += min_hdot;
    }
    report.mean_bound /= bounded.max(1) as f64;
    report.mean_hdot /= report.samples.max(1) as f64;
    report
}

/// What [`sample_certificate`] found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CertificateReport {
    pub holds: usize,
    /// Sub-step points where `h'(t) + beta_c h(t) < psi(u)` (beyond rounding).
    pub violations: usize,
    /// The smallest `h'(t) + beta_c h(t) - psi(u)` seen, over every hold: how close the
    /// sampled worst cases come to the certificate (a tight bound has it near 0).
    pub min_slack: f64,
}

/// One hold for [`sample_certificate`]: where it starts, the inputs, where d lies.
#[derive(Clone, Copy, Debug)]
pub struct HoldDraw<const N: usize> {
    pub x: SVector<f64, N>,
    pub w: f64,
    /// The candidate input (applied, compensation included).
    pub u: f64,
    /// Inputs already decided for the `pre` seconds before the window (latency), if any.
    pub decided: Option<(f64, f64)>,
    pub pre: f64,
    /// Where d(t) lies during the window (the certificate's d interval).
    pub d_window: Interval,
}

/// Checks the hold certificate psi of [`crate::controller::margin`] against sampled worst-case
/// holds: from each drawn start, for `window` seconds after `pre` seconds under the decided
/// input, the disturbance at either end of its interval or moving inside it at up to `dd_max`,
/// the exogenous signal at its extreme rates or a random one, integrated by RK4 with `plant`
/// (the model's own vector field, or one that adds what the model declares, such as the ACC's
/// brakes at standstill). At every sub-step of the window `h' + beta_c h >= psi(u)` must hold:
/// psi is a lower bound on it over the whole window.
pub fn sample_certificate<M, const N: usize>(
    model: &M,
    beta_c: f64,
    window: f64,
    dd_max: f64,
    (count, seed): (usize, u64),
    mut draw: impl FnMut(&mut Rng) -> HoldDraw<N>,
    plant: impl Fn(&SVector<f64, N>, f64, f64, f64) -> SVector<f64, N>,
) -> CertificateReport
where
    M: ControlAffine<N, Exo = f64>,
{
    use crate::controller::margin::HoldCertificate;
    const SUBSTEPS: usize = 200;
    let mut rng = Rng::new(seed);
    let mut report = CertificateReport {
        min_slack: f64::INFINITY,
        ..Default::default()
    };
    let rho = model.exo_rate_bound();
    for i in 0..count {
        let hd = draw(&mut rng);
        let mut cert = HoldCertificate::new(
            model,
            (&hd.x, &hd.w),
            model.h_lower(&hd.x, &hd.w),
            beta_c,
            window,
            0.0,
            hd.d_window,
        );
        if let Some((lo, hi)) = hd.decided {
            let hold = crate::model::DecidedHold {
                duration: hd.pre,
                shortest: 0.0,
                u: Interval::new(lo, hi),
                d_rate: Interval::ENTIRE,
            };
            cert = cert.after_decided(&[hold], hd.d_window);
        }
        let psi = cert.psi(hd.u);
        if !psi.is_finite() {
            continue;
        }
        let pre_u = hd.decided.map(|(lo, hi)| rng.range(lo, hi)).unwrap_or(hd.u);
        let pre = if hd.decided.is_some() { hd.pre } else { 0.0 };
        // The worst cases: d at an end, or a harmonic inside the interval; w at +-rho or random.
        let dw = hd.d_window;
        let (d_lo, d_hi) = (dw.lo, dw.hi);
        let kind = i % 4;
        let nu = if dw.width() > 0.0 {
            rng.range(0.0, 2.0 * dd_max / dw.width())
        } else {
            0.0
        };
        let phase = rng.range(0.0, std::f64::consts::TAU);
        let d = move |t: f64| match kind {
            0 => d_lo,
            1 => d_hi,
            _ => 0.5 * (d_lo + d_hi) + 0.5 * (d_hi - d_lo) * (nu * t + phase).cos(),
        };
        let w_rate = match i % 3 {
            0 => -rho,
            1 => rho,
            _ => rng.range(-rho, rho),
        };
        // The exogenous signal stays >= 0 where it is a speed (its declared floor is 0).
        let w = |t: f64| (hd.w + w_rate * t).max(0.0);
        let w_dot = |t: f64| if hd.w + w_rate * t > 0.0 { w_rate } else { 0.0 };
        let total = pre + window;
        let n = SUBSTEPS + (SUBSTEPS as f64 * pre / window).ceil() as usize;
        let hs = total / n as f64;
        let mut x = hd.x;
        for k in 0..=n {
            let t = k as f64 * hs;
            if t >= pre - 1e-15 {
                // h' = grad h . x' + dh/dw w', dh/dw by a central difference.
                let u = hd.u;
                let xdot = plant(&x, u, d(t), w(t));
                let eps = 1e-6 * (1.0 + w(t).abs());
                let dh_dw = (model.h(&x, &(w(t) + eps)) - model.h(&x, &(w(t) - eps))) / (2.0 * eps);
                let h = model.h(&x, &w(t));
                let value = model.grad_h(&x, &w(t)).dot(&xdot) + dh_dw * w_dot(t) + beta_c * h;
                let slack = value - psi;
                report.min_slack = report.min_slack.min(slack);
                if slack < -1e-7 * (1.0 + value.abs() + psi.abs()) {
                    report.violations += 1;
                }
            }
            if k < n {
                let u = if t < pre { pre_u } else { hd.u };
                x = rk4_step(|t, x| plant(x, u, d(t), w(t)), t, &x, hs);
            }
        }
        report.holds += 1;
    }
    report
}
