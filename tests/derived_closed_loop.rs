//! Closed loops whose certificate uses the bounds derived from the equations alone
//! ([`Derived`]) instead of the hand-written ones: the servo joint stays below its limit at
//! every sub-step, and the ACC paper scenario stays safe; the printed numbers are the
//! conservativeness of the derived bounds (min h and final gap against the hand bounds).

use dobscc::contract::Plant;
use dobscc::controller::{Controller, ControllerConfig};
use dobscc::model::ControlAffine;
use dobscc::model::derived::{Derived, Equations};
use dobscc::nalgebra::{Complex, SVector, vector};
use dobscc::observer::{Exosystem, injection_poles};
use dobscc::plants::acc::Acc;
use dobscc::plants::acc::AccVehicle;
use dobscc::plants::acc::{AccControllerParams, AccVehicleParams};
use dobscc::plants::acc::{AccObserverGain, V, Z};
use dobscc::plants::servo::{ServoControllerParams, ServoObserverGain};
use dobscc::qp::QpStatus;
use dobscc::tuning::HasTuning;

struct AccRun {
    min_h: f64,
    final_gap: f64,
    fallbacks: usize,
    certified: bool,
}

/// The ACC controller of `p` over `model`, with the exosystem `p` selects.
fn acc_run<M>(model: M, p: &AccControllerParams, veh: &AccVehicleParams, t_end: f64) -> AccRun
where
    M: ControlAffine<3, Exo = f64> + Clone,
{
    let gain = AccObserverGain {
        l_1: p.l_1,
        l_2: p.l_2,
    };
    let poles = injection_poles(&Exosystem::harmonic(p.omega), &Acc::injection(p));
    let disturbance = Acc::disturbance_model(p);
    if p.exo_bias == 0.0 {
        let config: ControllerConfig<2> = p.tuning().config(disturbance);
        let c = Controller::new(model, gain, Exosystem::harmonic(p.omega), poles, config)
            .expect("valid controller");
        acc_loop(c, p, veh, t_end)
    } else {
        let rate = -poles[0].re.max(poles[1].re);
        let config: ControllerConfig<3> = p.tuning().config(disturbance);
        let c = Controller::new(
            model,
            gain,
            Exosystem::bias_harmonic(p.omega),
            [poles[0], poles[1], Complex::new(-rate, 0.0)],
            config,
        )
        .expect("valid controller");
        acc_loop(c, p, veh, t_end)
    }
}

fn acc_loop<M, const Q: usize>(
    mut c: Controller<M, AccObserverGain, 3, 2, Q>,
    p: &AccControllerParams,
    veh: &AccVehicleParams,
    t_end: f64,
) -> AccRun
where
    M: ControlAffine<3, Exo = f64>,
{
    let mut plant = AccVehicle::new(*veh);
    let mut run = AccRun {
        min_h: f64::INFINITY,
        final_gap: 0.0,
        fallbacks: 0,
        certified: true,
    };
    let steps = (t_end / p.t_s).round() as usize;
    for k in 0..steps {
        let t = k as f64 * p.t_s;
        let v_l = plant.lead_speed(t);
        let x = plant.x;
        let out = c.step(t, &vector![0.0, x[V], x[Z]], &v_l).expect("sample");
        run.fallbacks += (out.qp_status != QpStatus::Solved) as usize;
        let hold = plant.advance(t, p.t_s, out.u).expect("hold");
        run.min_h = run.min_h.min(hold.h_min);
    }
    run.final_gap = plant.x[Z];
    run.certified = c.certified();
    run
}

#[test]
fn acc_with_derived_bounds_is_safe_and_reports_its_conservativeness() {
    let presets = [
        (
            "paper",
            AccControllerParams::paper(),
            AccVehicleParams::paper(),
        ),
        (
            "default",
            AccControllerParams::default(),
            AccVehicleParams::default(),
        ),
    ];
    for (name, ctrl, veh) in presets {
        for t_s in [0.01, 0.05, 0.1] {
            let p = AccControllerParams { t_s, ..ctrl };
            let hand = acc_run(p.model(), &p, &veh, 20.0);
            let auto = acc_run(Derived(p.model()), &p, &veh, 20.0);
            println!(
                "ACC {name}, T_s = {t_s}: hand bounds min h {:.4} m, final gap {:.3} m; derived bounds min h {:.4} m, final gap {:.3} m",
                hand.min_h, hand.final_gap, auto.min_h, auto.final_gap
            );
            for (bounds, r) in [("hand", &hand), ("derived", &auto)] {
                assert!(r.min_h >= 0.0, "{name} {t_s} {bounds}: min h {}", r.min_h);
                assert_eq!(r.fallbacks, 0, "{name} {t_s} {bounds}");
                assert!(r.certified, "{name} {t_s} {bounds}");
            }
            // Boxes see less structure than the hand bounds: the derived certificate keeps at
            // least the hand gap (within a centimetre of integration noise).
            assert!(auto.final_gap >= hand.final_gap - 0.01, "{name} {t_s}");
        }
    }
}

fn servo_run<M>(
    mut c: Controller<M, ServoObserverGain, 2, 2, 2>,
    p: &ServoControllerParams,
) -> (f64, f64, bool, usize)
where
    M: ControlAffine<2, Exo = f64>,
{
    let (j, b) = (p.j, p.b);
    let d = |t: f64| 0.5 * (4.0 * std::f64::consts::PI * t).cos();
    let mut x = vector![0.0, 0.0];
    let (mut peak, mut fallbacks) = (f64::NEG_INFINITY, 0);
    let sub = 10;
    for k in 0..5000 {
        let t = k as f64 * p.t_s;
        let out = c.step(t, &x, &0.0).expect("sample");
        fallbacks += (out.qp_status != QpStatus::Solved) as usize;
        let rhs = |t: f64, x: &SVector<f64, 2>| vector![x[1], (out.u - b * x[1] + d(t)) / j];
        let hs = p.t_s / sub as f64;
        for i in 0..sub {
            let ti = t + i as f64 * hs;
            x = dobscc::sim::rk4_step(rhs, ti, &x, hs);
            peak = peak.max(x[0]);
        }
    }
    (peak, x[0], c.certified(), fallbacks)
}

#[test]
fn servo_with_derived_bounds_stays_below_its_limit() {
    let p = ServoControllerParams::default();
    let model = p.model();
    let hand = servo_run(p.build_with(model).unwrap(), &p);
    let auto = servo_run(p.build_with(Derived(model)).unwrap(), &p);
    println!(
        "servo, T_s = {}: hand bounds peak {:.5} rad, final {:.5} rad; derived bounds peak {:.5} rad, final {:.5} rad",
        p.t_s, hand.0, hand.1, auto.0, auto.1
    );
    for (name, (peak, fin, certified, fallbacks)) in [("hand", hand), ("derived", auto)] {
        assert!(peak <= p.theta_max, "{name}: peak {peak}");
        assert!(
            p.theta_max - fin < 0.02 * p.theta_max,
            "{name}: final {fin}"
        );
        assert!(certified && fallbacks == 0, "{name}");
    }
    // The equations alone give the same h and V as the hand model.
    let x = [0.3, 1.2];
    assert_eq!(
        Equations::h(&model, &x, 0.0),
        ControlAffine::h(&model, &vector![0.3, 1.2], &0.0)
    );
}
