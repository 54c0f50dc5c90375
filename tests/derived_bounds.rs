//! The Theorem 2 bounds, derived from each model's equations and written by hand, hold on
//! sampled trajectories: for the ACC and the servo joint at T_s in {0.001, 0.01, 0.1}, no
//! sub-step of any sampled hold falls below the hold bound, and no second difference of
//! f + g1 u exceeds the curvature bound.

use dobscc::model::check::{Rng, SampleReport, sample_hold_bounds};
use dobscc::model::derived::Derived;
use dobscc::nalgebra::{SVector, vector};
use dobscc::plants::acc::{AccModel, Barrier};
use dobscc::plants::servo::ServoModel;

const PERIODS: [f64; 3] = [0.001, 0.01, 0.1];
const SAMPLES: usize = 300;

fn acc(barrier: Barrier) -> AccModel {
    AccModel {
        barrier,
        a_lead_max: 9.0,
        b_e: 9.81 - 9.81 * 300.0 / 1650.0,
        ..AccModel::default()
    }
}

/// Moving cars (the brakes' hold at standstill is outside (1)): v in [2, 40] m/s.
fn acc_start(rng: &mut Rng) -> (SVector<f64, 3>, f64) {
    (
        vector![0.0, rng.range(2.0, 40.0), rng.range(5.0, 150.0)],
        rng.range(0.0, 40.0),
    )
}

fn servo_start(rng: &mut Rng) -> (SVector<f64, 2>, f64) {
    (vector![rng.range(-1.0, 1.2), rng.range(-15.0, 15.0)], 0.0)
}

fn assert_holds(name: &str, r: SampleReport) {
    assert_eq!(r.samples, SAMPLES, "{name}");
    assert_eq!(r.unbounded, 0, "{name}: {r:?}");
    assert_eq!(r.hold_violations, 0, "{name}: {r:?}");
    assert_eq!(r.curvature_violations, 0, "{name}: {r:?}");
    assert!(r.mean_bound <= r.mean_hdot, "{name}: {r:?}");
}

/// The derived ACC: its hold bound is finite and sound; its curvature bound is not finite by
/// design (z' = v_l - v, and the lead's speed has no bounded second derivative), so the ACC's
/// observer uses the hand-written one.
fn assert_hold_bound_holds(name: &str, r: SampleReport) {
    assert_eq!(r.samples, SAMPLES, "{name}");
    assert_eq!(r.hold_violations, 0, "{name}: {r:?}");
    assert_eq!(
        (r.curvature_violations, r.unbounded),
        (SAMPLES, SAMPLES),
        "{name}: {r:?}"
    );
    assert!(r.mean_bound <= r.mean_hdot, "{name}: {r:?}");
}

#[test]
fn acc_hand_and_derived_bounds_hold_on_sampled_holds() {
    let d = (300.0, 400.0 * std::f64::consts::PI);
    for barrier in [Barrier::Paper, Barrier::BrakingDistance] {
        let m = acc(barrier);
        for (k, &t) in PERIODS.iter().enumerate() {
            let hand = sample_hold_bounds(&m, t, d, SAMPLES, 11 + k as u64, acc_start);
            let auto = sample_hold_bounds(&Derived(m), t, d, SAMPLES, 11 + k as u64, acc_start);
            assert_holds(&format!("ACC {barrier:?} hand, T = {t}"), hand);
            assert_hold_bound_holds(&format!("ACC {barrier:?} derived, T = {t}"), auto);
            println!(
                "ACC {barrier:?} T = {t}: mean hdot bound hand {:.4}, derived {:.4}, sampled min hdot {:.4}",
                hand.mean_bound, auto.mean_bound, hand.mean_hdot
            );
        }
    }
}

#[test]
fn servo_hand_and_derived_bounds_hold_on_sampled_holds() {
    let m = ServoModel::default();
    let d = (m.d_max, 4.0 * std::f64::consts::PI * m.d_max);
    for (k, &t) in PERIODS.iter().enumerate() {
        let hand = sample_hold_bounds(&m, t, d, SAMPLES, 21 + k as u64, servo_start);
        let auto = sample_hold_bounds(&Derived(m), t, d, SAMPLES, 21 + k as u64, servo_start);
        assert_holds(&format!("servo hand, T = {t}"), hand);
        assert_holds(&format!("servo derived, T = {t}"), auto);
        println!(
            "servo T = {t}: mean hdot bound hand {:.4}, derived {:.4}, sampled min hdot {:.4}",
            hand.mean_bound, auto.mean_bound, hand.mean_hdot
        );
    }
}

#[test]
fn a_bound_that_is_too_tight_is_caught() {
    /// The servo with its hold bound raised by 1 rad/s: the sampler must see it.
    #[derive(Clone, Copy)]
    struct Optimistic(ServoModel);
    use dobscc::interval::Interval;
    use dobscc::model::{ControlAffine, HoldSegment};
    impl ControlAffine<2> for Optimistic {
        type Exo = f64;
        type Region = Interval;
        fn f(&self, x: &SVector<f64, 2>, w: &f64) -> SVector<f64, 2> {
            ControlAffine::f(&self.0, x, w)
        }
        fn g1(&self, x: &SVector<f64, 2>) -> SVector<f64, 2> {
            ControlAffine::g1(&self.0, x)
        }
        fn g2(&self, x: &SVector<f64, 2>) -> SVector<f64, 2> {
            ControlAffine::g2(&self.0, x)
        }
        fn h(&self, x: &SVector<f64, 2>, w: &f64) -> f64 {
            ControlAffine::h(&self.0, x, w)
        }
        fn h_lower(&self, x: &SVector<f64, 2>, w: &f64) -> f64 {
            self.0.h_lower(x, w)
        }
        fn grad_h(&self, x: &SVector<f64, 2>, w: &f64) -> SVector<f64, 2> {
            self.0.grad_h(x, w)
        }
        fn clf(&self, x: &SVector<f64, 2>, w: &f64) -> f64 {
            ControlAffine::clf(&self.0, x, w)
        }
        fn grad_clf(&self, x: &SVector<f64, 2>, w: &f64) -> SVector<f64, 2> {
            self.0.grad_clf(x, w)
        }
        fn u_ref(&self, x: &SVector<f64, 2>, w: &f64) -> f64 {
            ControlAffine::u_ref(&self.0, x, w)
        }
        fn input_bounds(&self) -> (f64, f64) {
            ControlAffine::input_bounds(&self.0)
        }
        fn k_d(&self, x: &SVector<f64, 2>) -> f64 {
            self.0.k_d(x)
        }
        fn exo_rate_bound(&self) -> f64 {
            0.0
        }
        fn region_at(&self, x: &SVector<f64, 2>, w: &f64) -> Interval {
            self.0.region_at(x, w)
        }
        fn hold_segment(
            &self,
            s: &Interval,
            t: f64,
            u: Interval,
            d: Interval,
        ) -> HoldSegment<Interval> {
            let seg = self.0.hold_segment(s, t, u, d);
            HoldSegment {
                hdot_min: seg.hdot_min + 1.0,
                ..seg
            }
        }
        fn drift_curvature_bound(
            &self,
            x: &SVector<f64, 2>,
            w: &f64,
            u: Option<f64>,
            t: f64,
            d: f64,
            dd: f64,
        ) -> SVector<f64, 2> {
            self.0.drift_curvature_bound(x, w, u, t, d, dd) * 1e-3
        }
    }
    let m = ServoModel::default();
    let r = sample_hold_bounds(
        &Optimistic(m),
        0.01,
        (m.d_max, 4.0 * std::f64::consts::PI * m.d_max),
        100,
        3,
        servo_start,
    );
    assert!(r.hold_violations > 0 && r.curvature_violations > 0, "{r:?}");
}
