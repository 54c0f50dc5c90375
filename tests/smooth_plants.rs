//! Plants that are not polynomials: the elementary functions of `Scalar` enclose every sampled
//! value over intervals, differentiate by the chain rule, report a domain error naming the
//! function and the equation instead of a NaN, and carry a textbook water tank
//! `A h' = q - k sqrt(h) + d` through the contract, the derived bounds and the closed loop.

use dobscc::contract::{Dobscc, Plant};
use dobscc::dual::{Dual, Jet2, Scalar};
use dobscc::elementary::take_domain_error;
use dobscc::interval::Interval;
use dobscc::model::ObserverGain;
use dobscc::model::check::Rng;
use dobscc::model::derived::{Derived, Equations};
use dobscc::nalgebra::{SMatrix, SVector};
use dobscc::params::InputSpec;
use dobscc::setup::{ControllerSetup, OutputUnits, SampledController, SetupInfo};
use dobscc::sim::simulate_pair;
use dobscc::simulated::{Simulated, SimulatedPlant, StateOutput};

type Unary = (
    &'static str,
    fn(f64) -> f64,
    fn(Interval) -> Interval,
    (f64, f64),
);

fn functions() -> Vec<Unary> {
    vec![
        ("sqrt", f64::sqrt, Interval::sqrt, (0.0, 50.0)),
        ("exp", f64::exp, Interval::exp, (-30.0, 30.0)),
        ("ln", f64::ln, Interval::ln, (1e-6, 1e6)),
        ("sin", f64::sin, Interval::sin, (-20.0, 20.0)),
        ("cos", f64::cos, Interval::cos, (-20.0, 20.0)),
        ("recip", |x| 1.0 / x, Interval::recip, (0.01, 100.0)),
        ("powf 2.5", |x| x.powf(2.5), |x| x.powf(2.5), (0.0, 30.0)),
        (
            "powf -0.7",
            |x| x.powf(-0.7),
            |x| x.powf(-0.7),
            (1e-3, 30.0),
        ),
    ]
}

#[test]
fn interval_enclosures_hold_every_sampled_value() {
    let mut rng = Rng::new(3);
    for (name, f, fi, (lo, hi)) in functions() {
        for _ in 0..4000 {
            let a = rng.range(lo, hi);
            let width = if rng.unit() < 0.2 {
                0.0
            } else {
                rng.range(0.0, (hi - lo) * 0.1)
            };
            let b = (a + width).min(hi);
            let enclosure = fi(Interval::new(a, b));
            assert!(enclosure.lo <= enclosure.hi, "{name} [{a}, {b}]");
            for _ in 0..8 {
                let x = rng.range(a, b);
                let y = f(x);
                assert!(
                    enclosure.contains(y),
                    "{name}: {y} = f({x}) outside {enclosure:?} of [{a}, {b}]"
                );
            }
            assert!(take_domain_error().is_none(), "{name} [{a}, {b}]");
        }
    }
    // The extrema inside: sin over [1, 2] holds its maximum 1 at pi/2.
    assert_eq!(Interval::new(1.0, 2.0).sin().hi, 1.0);
    assert!(Interval::new(0.1, 0.2).sin().hi < 0.2);
}

#[test]
fn derivatives_follow_the_chain_rule() {
    // g(x) = sqrt(x) exp(-x / 3) + ln(x) sin(x) / cos(x / 5) + x^1.5
    fn g<S: Scalar>(x: S) -> S {
        x.sqrt() * (x.scale(-1.0 / 3.0)).exp() + x.ln() * x.sin() / x.scale(0.2).cos() + x.powf(1.5)
    }
    let mut rng = Rng::new(9);
    for _ in 0..500 {
        let x = rng.range(0.5, 6.0);
        let eps = 1e-5;
        let fd1 = (g(x + eps) - g(x - eps)) / (2.0 * eps);
        let fd2 = (g(x + eps) - 2.0 * g(x) + g(x - eps)) / (eps * eps);
        let dual = g(Dual::<f64, 1>::variable(x, 0));
        assert!((dual.v - g(x)).abs() < 1e-12);
        assert!((dual.d[0] - fd1).abs() < 1e-6 * (1.0 + fd1.abs()), "{x}");
        let jet = g(Jet2::line(x, 1.0));
        assert!((jet.d1 - fd1).abs() < 1e-6 * (1.0 + fd1.abs()), "{x}");
        assert!(
            (jet.d2 - fd2).abs() < 1e-3 * (1.0 + fd2.abs()),
            "{x}: {} vs {fd2}",
            jet.d2
        );
        // Over a small box the interval jet holds the point derivatives.
        let b = Interval::new(x, x + 1e-3);
        let ij = g(Jet2::line(b, Interval::point(1.0)));
        assert!(ij.d1.contains(fd1) || (ij.d1.lo - fd1).abs() < 1e-6, "{x}");
        assert!(ij.d2.lo <= jet.d2 && jet.d2 <= ij.d2.hi, "{x}");
    }
}

#[test]
fn an_argument_outside_the_domain_is_an_error_not_a_nan() {
    let _ = take_domain_error();
    let out = Interval::new(-0.25, 4.0).sqrt();
    assert_eq!(out, Interval::new(f64::NEG_INFINITY, f64::INFINITY));
    let e = take_domain_error().expect("a domain error");
    assert_eq!((e.function, e.lo, e.hi), ("sqrt", -0.25, 4.0));
    assert!(
        e.to_string()
            .contains("sqrt of [-0.25, 4] leaves its domain x >= 0")
    );
    assert!(take_domain_error().is_none(), "taken once");
    let _ = Interval::new(-1.0, 1.0).recip();
    assert_eq!(take_domain_error().map(|e| e.function), Some("recip"));
    let _ = Scalar::ln(-2.0f64);
    assert_eq!(take_domain_error().map(|e| e.function), Some("ln"));
}

/// The textbook tank: `A h' = q - k sqrt(h) + d`, inflow q in [-q_max, q_max] (a pump that can
/// drain), level limit h <= h_max, reference above the limit.
#[derive(Clone, Copy, Debug, PartialEq)]
struct TankEquations {
    area: f64,
    k: f64,
    q_max: f64,
    h_max: f64,
    h_ref: f64,
}

impl Equations<1> for TankEquations {
    fn f<S: Scalar>(&self, x: &[S; 1], _w: S) -> [S; 1] {
        [x[0].sqrt().scale(-self.k / self.area)]
    }
    fn g1<S: Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(1.0 / self.area)]
    }
    fn g2<S: Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(1.0 / self.area)]
    }
    fn h<S: Scalar>(&self, x: &[S; 1], _w: S) -> S {
        S::constant(self.h_max) - x[0]
    }
    fn clf<S: Scalar>(&self, x: &[S; 1], _w: S) -> S {
        (x[0] - S::constant(self.h_ref)).square()
    }
    fn u_ref(&self, x: &[f64; 1], _w: f64) -> f64 {
        self.k * x[0].max(0.0).sqrt()
    }
    fn input_set(&self) -> (f64, f64) {
        (-self.q_max, self.q_max)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct TankGain {
    l_1: f64,
    l_2: f64,
    area: f64,
}

impl ObserverGain<1, 2> for TankGain {
    fn r(&self, x: &SVector<f64, 1>) -> SVector<f64, 2> {
        SVector::from([self.l_1 * self.area * x[0], self.l_2 * self.area * x[0]])
    }
    fn s(&self, _x: &SVector<f64, 1>) -> SMatrix<f64, 2, 1> {
        SMatrix::<f64, 2, 1>::new(self.l_1 * self.area, self.l_2 * self.area)
    }
}

const UNITS: OutputUnits = OutputUnits {
    input: "m3/s",
    disturbance: "m3/s",
    barrier: "m",
    barrier_rate: "m/s",
    clf: "m2",
    clf_rate: "m2/s",
    disturbance_rate: "m3/s2",
    error_weight: "s2/m5",
    slack_penalty: "s2/m4",
    input_weight: "s2/m6",
};

dobscc::params! {
    struct TankParams in TANK_PARAMS, units UNITS {
        @sampling { mode: 2.0, T_s: 0.2 }
        /// Cross-section A
        area "A": "m2" = 1.0, [1e-3, 1e3];
        /// Outflow coefficient k of q_out = k sqrt(h)
        k "k": "m5/2/s" = 0.5, [0.0, 1e3];
        /// Pump limit |q| <= q_max
        q_max "q_max": "m3/s" = 1.0, [0.0, 1e3], above_min;
        /// Level limit
        h_max "h_max": "m" = 2.0, [0.0, 1e3];
        /// Level reference (above the limit)
        h_ref "h_ref": "m" = 2.5, [0.0, 1e3], tunable;
        @qp { beta_c: 1.0, sigma: 1.0, beta_e: 2.0, beta: 1.0, mu: 1.0, H: 1.0, omega: 0.5 }
        /// Observer gain
        l_1 "l_1": "1/s" = 4.0, [-1e9, 1e9];
        /// Observer gain
        l_2 "l_2": "1/s2" = 4.0, [-1e9, 1e9];
        @class { xi_err0_max: 0.1, d_max: 0.1, dd_max: 0.05 }
    }
}

static INPUTS: [InputSpec; 1] = [InputSpec::new(
    "level",
    "m",
    "Measured level",
    1.0,
    [-10.0, 1e3],
)];

struct Tank;

/// The contract, its functions first.
impl Plant<1> for Tank {
    fn model(p: &TankParams) -> Derived<TankEquations> {
        Derived(TankEquations {
            area: p.area,
            k: p.k,
            q_max: p.q_max,
            h_max: p.h_max,
            h_ref: p.h_ref,
        })
    }
    fn gain(p: &TankParams) -> TankGain {
        TankGain {
            l_1: p.l_1,
            l_2: p.l_2,
            area: p.area,
        }
    }
    type Params = TankParams;
    type Model = Derived<TankEquations>;
    type Gain = TankGain;
    const INPUTS: &'static [InputSpec] = &INPUTS;
    const INFO: SetupInfo = SetupInfo::new(
        "TankController",
        "Level limiter of a tank with a square-root outflow",
        (60.0, 0.2),
    );
}

dobscc::params! {
    struct VesselParams in VESSEL_PARAMS, units UNITS {
        /// Cross-section
        area "A": "m2" = 1.0, [1e-3, 1e3];
        /// Outflow coefficient
        k "k": "m5/2/s" = 0.5, [0.0, 1e3];
        /// Initial level
        level0 "level0": "m" = 1.0, [0.0, 1e3];
        @wave { dist_amp: 0.1, dist_freq: 0.0795, max_substep: 0.01 }
    }
}

struct Vessel;

/// The test plant, its functions first.
impl SimulatedPlant<1> for Vessel {
    fn equations(p: &VesselParams) -> TankEquations {
        TankEquations {
            area: p.area,
            k: p.k,
            q_max: 0.0,
            h_max: 0.0,
            h_ref: 0.0,
        }
    }
    fn initial_state(p: &VesselParams) -> [f64; 1] {
        [p.level0]
    }
    type Params = VesselParams;
    type Equations = TankEquations;
    const INFO: SetupInfo =
        SetupInfo::new("TankPlant", "Tank A h' = q - k sqrt(h) + d", (60.0, 0.2));
    const INPUT: InputSpec = InputSpec::new("q", "m3/s", "Pump flow", 0.0, [-1e3, 1e3]);
    const STATES: [StateOutput; 1] = [StateOutput::new("level", "m", "Level")];
    const PEAK: (usize, StateOutput) = (0, StateOutput::new("level_peak", "m", "Highest level"));
    const DISTURBANCE: StateOutput = StateOutput::new("d", "m3/s", "Disturbance inflow");
}

#[test]
fn the_tank_stays_below_its_limit_at_long_periods() {
    for t_s in [0.05, 0.2, 0.5] {
        let ctrl = TankParams {
            t_s,
            ..TankParams::default()
        };
        let run = simulate_pair::<Dobscc<Tank, 1>, Simulated<Vessel, 1>>(
            &ctrl,
            &VesselParams::default(),
            60.0,
        )
        .unwrap_or_else(|e| panic!("T_s = {t_s}: {e}"));
        let peak = run.plant_max[1];
        let last = run.plant_final[0];
        println!("tank, T_s = {t_s} s: peak {peak:.5} m, final {last:.5} m");
        assert!(run.certified, "T_s = {t_s}");
        assert_eq!(run.fallbacks, 0, "T_s = {t_s}");
        assert!(peak <= ctrl.h_max, "T_s = {t_s}: peak {peak}");
        // The longer the hold, the wider its margin: within 5 % of the limit up to 0.2 s.
        let settle = if t_s <= 0.2 { 0.1 } else { 0.25 };
        assert!(ctrl.h_max - last < settle, "T_s = {t_s}: settles at {last}");
    }
}

#[test]
fn a_level_outside_the_model_is_refused_naming_the_square_root() {
    let mut c = Dobscc::<Tank, 1>::build(&TankParams::default()).expect("tank controller");
    // A level below 0 (a sensor offset): the outflow k sqrt(h) is not defined there.
    let err = c
        .step(0.0, &[-0.01])
        .expect_err("the model's domain is left");
    let text = err.to_string();
    assert!(text.contains("sqrt of -0.01"), "{text}");
    assert!(text.contains("leaves its domain x >= 0"), "{text}");
    assert!(text.contains("in the model's drift f"), "{text}");
    // A level well inside the domain samples again.
    c.step(0.0, &[1.0]).expect("a sample at 1 m");
}

/// `x' = x^2 + u + d`: a finite escape within a long hold, where no box closes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Escape;

impl Equations<1> for Escape {
    fn f<S: Scalar>(&self, x: &[S; 1], _w: S) -> [S; 1] {
        [x[0].square()]
    }
    fn g1<S: Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(1.0)]
    }
    fn g2<S: Scalar>(&self, _x: &[S; 1]) -> [S; 1] {
        [S::constant(1.0)]
    }
    fn h<S: Scalar>(&self, x: &[S; 1], _w: S) -> S {
        S::constant(10.0) - x[0]
    }
    fn clf<S: Scalar>(&self, x: &[S; 1], _w: S) -> S {
        x[0].square()
    }
    fn u_ref(&self, _x: &[f64; 1], _w: f64) -> f64 {
        0.0
    }
    fn input_set(&self) -> (f64, f64) {
        (-1.0, 1.0)
    }
}

#[test]
fn an_unbounded_hold_is_an_uncertified_sample_with_the_fallback_never_a_step_error() {
    use dobscc::controller::Controller;
    use dobscc::observer::{Exosystem, injection_poles};
    use dobscc::tuning::{DisturbanceModel, HasTuning};
    let p = TankParams {
        t_s: 2.0,
        omega: 0.3,
        ..TankParams::default()
    };
    let exo = Exosystem::harmonic(p.omega);
    let poles = injection_poles(&exo, &SVector::from([p.l_1, p.l_2]));
    let gain = TankGain {
        l_1: p.l_1,
        l_2: p.l_2,
        area: 1.0,
    };
    let config = p.tuning().config(DisturbanceModel::Harmonic);
    let mut c = Controller::new(Derived(Escape), gain, exo, poles, config).expect("controller");
    // The certificate of a 2 s hold from x = 3 (x' >= 9 - 1.1: escape within half a second
    // under any input) has no finite bound: the sample is not certified, it says why, and its
    // outputs stay finite.
    let x = SVector::from([3.0]);
    let out = c
        .step(0.0, &x, &0.0)
        .expect("an unbounded hold is not a step error");
    assert!(!out.certified && out.violations.hold_unbounded, "{out:?}");
    assert_eq!(out.certified_set, dobscc::controller::CertifiedSet::None);
    assert!(out.psi.is_finite() && out.h_cert.is_finite(), "{out:?}");
    // No safest input declared: the input with the largest certificate found, in the set.
    assert!((-1.0..=1.0).contains(&out.u), "{}", out.u);
    // Mode 1 has no certificate: the observer's quadrature bound is what is not finite; the
    // sample is not certified and the envelope is marked, not the run stopped.
    let mut config = p.tuning().config(DisturbanceModel::Harmonic);
    config.mode = dobscc::Mode::DobsccContinuous;
    let mut c = Controller::new(Derived(Escape), gain, exo, poles, config).expect("controller");
    c.step(0.0, &x, &0.0)
        .expect("the first sample has no hold behind it");
    let out = c
        .step(2.0, &x, &0.0)
        .expect("an unbounded quadrature is not a step error");
    assert!(
        out.violations.quadrature_unbounded && !out.certified,
        "{out:?}"
    );
    assert!(out.e_bound.is_finite(), "{out:?}");
}

#[test]
fn without_a_declared_region_a_period_whose_hold_from_the_start_values_escapes_is_refused() {
    // From the measurement's start value (1 m) the pump may empty the tank within 10 s: the
    // outflow's square root leaves its domain, no box closes, and T_s is refused when the
    // controller is built, with the longest period that closes; that one is accepted.
    let long = TankParams {
        t_s: 10.0,
        ..TankParams::default()
    };
    let err = Dobscc::<Tank, 1>::build(&long)
        .map(|_| ())
        .expect_err("refused")
        .to_string();
    assert!(
        err.contains("T_s = 10 s") && err.contains("start values"),
        "{err}"
    );
    // The advice is the model's own longest period from the start value.
    let hold = long.t_s * (1.0 + dobscc::controller::HOLD_TOLERANCE);
    let advised =
        Tank::model(&long).longest_closed_period(hold, (long.d_max, long.dd_max), (&[1.0], 0.0));
    assert!(advised > 0.0 && advised < 10.0, "{advised}");
    assert!(err.contains(&format!("close is {advised} s")), "{err}");
    Dobscc::<Tank, 1>::build(&TankParams {
        t_s: advised,
        ..TankParams::default()
    })
    .expect("the advice is accepted");
}
