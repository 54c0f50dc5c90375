//! Every plant whose bounds are derived from its equations declares the region it operates in;
//! at the longest period the build check accepts (up to T_s's row maximum, 10 s), the derived
//! bounds from that region are finite and hold on sampled holds from anywhere inside it.

use dobscc::contract::Plant;
use dobscc::model::ControlAffine;
use dobscc::model::check::{Rng, sample_hold_bounds};
use dobscc::model::derived::{Derived, Equations, OperatingRegion};
use dobscc::nalgebra::SVector;
use dobscc::plants::dc_motor::{DcMotor, DcMotorParams};
use dobscc::plants::servo::ServoModel;

/// The row maximum of T_s.
const T_S_MAX: f64 = 10.0;

/// The longest accepted period, then the sampled check of the bounds there and at `period`.
fn check_region<E: Equations<N> + Copy, const N: usize>(
    name: &str,
    model: Derived<E>,
    period: f64,
    class: (f64, f64),
) -> f64 {
    let start = (&SVector::<f64, N>::zeros(), &0.0);
    let longest = match model.hold_bounds_close(T_S_MAX, class, start) {
        Ok(()) => T_S_MAX,
        Err(longest) => longest,
    };
    assert!(
        longest >= period,
        "{name}: its default T_s = {period} s must close, longest {longest}"
    );
    let ranges = model.0.state_ranges().expect("a declared region").states;
    for (k, t) in [period, longest].into_iter().enumerate() {
        let r = sample_hold_bounds(&model, t, class, 300, 40 + k as u64, |rng: &mut Rng| {
            (
                SVector::from_fn(|i, _| rng.range(ranges[i].0, ranges[i].1)),
                0.0,
            )
        });
        println!("{name}, T = {t} s: {r:?}");
        assert_eq!(r.unbounded, 0, "{name}, T = {t}: {r:?}");
        assert_eq!(
            (r.hold_violations, r.curvature_violations),
            (0, 0),
            "{name}, T = {t}: {r:?}"
        );
    }
    longest
}

#[test]
fn the_dc_motor_bounds_close_over_its_region_at_its_longest_period() {
    let p = DcMotorParams::default();
    check_region("dc_motor", DcMotor::model(&p), p.t_s, (p.d_max, p.dd_max));
}

#[test]
fn the_derived_servo_bounds_close_over_its_region_at_its_longest_period() {
    let m = ServoModel::default();
    let class = (m.d_max, 4.0 * std::f64::consts::PI * m.d_max);
    check_region("servo (derived)", Derived(m), 0.01, class);
}

/// `x' = x^2 + u + d` from [0, 2]: a finite escape, so there is a longest period (the battery
/// example's tests build a controller past it and see T_s refused).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Escape;

impl Equations<1> for Escape {
    fn f<S: dobscc::dual::Scalar>(&self, x: &[S; 1], _w: S) -> [S; 1] {
        [x[0].square()]
    }
    fn g1<S: dobscc::dual::Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(1.0)]
    }
    fn g2<S: dobscc::dual::Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(1.0)]
    }
    fn h<S: dobscc::dual::Scalar>(&self, x: &[S; 1], _w: S) -> S {
        S::constant(10.0) - x[0]
    }
    fn clf<S: dobscc::dual::Scalar>(&self, x: &[S; 1], _w: S) -> S {
        x[0].square()
    }
    fn u_ref(&self, _x: &[f64; 1], _w: f64) -> f64 {
        0.0
    }
    fn input_set(&self) -> (f64, f64) {
        (-1.0, 1.0)
    }
    fn state_ranges(&self) -> Option<OperatingRegion<1>> {
        Some(OperatingRegion::states([(0.0, 2.0)]))
    }
}

#[test]
fn a_finite_escape_has_a_longest_period_below_the_escape_time_and_it_closes() {
    let model = Derived(Escape);
    let class = (0.1, 1.0);
    let longest = model
        .hold_bounds_close(T_S_MAX, class, (&SVector::from([0.0]), &0.0))
        .expect_err("escapes");
    // From x = 2 with u + d = 1.1 the solution escapes at t = pi/2 - atan(2/sqrt(1.1))
    // / sqrt(1.1) ~ 0.45 s: no box can close there.
    let escape = (std::f64::consts::FRAC_PI_2 - (2.0 / 1.1f64.sqrt()).atan()) / 1.1f64.sqrt();
    assert!(
        longest > 0.0 && longest < escape,
        "{longest} vs escape at {escape}"
    );
    assert!(model.region_closes(longest, class, (&[0.0], 0.0)));
    check_region("escape", model, longest, class);
}
