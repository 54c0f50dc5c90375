//! The certificate's input search is warm-started from the previous sample's boundary: the warm
//! start must change nothing but the work. Along whole closed loops (the ACC at its defaults, in
//! the paper's configuration, at T_s 0.1, with a latency of one sample, in an emergency stop; the
//! servo at its limit) every sample is evaluated twice, once as the controller would (warm) and
//! once with the hint dropped (the cold search from the input bounds), and both inputs must agree
//! to 1e-6 N and be certified. The test plants' integration (ACC, servo) by a rotation recurrence must equal an
//! RK4 that evaluates the harmonic with `cos` at every point, to 1e-12.

use dobscc::controller::{Controller, ExoFinite, StepOutput};
use dobscc::model::{ControlAffine, ObserverGain};
use dobscc::nalgebra::{SVector, vector};
use dobscc::plants::acc::AccVehicle;
use dobscc::plants::acc::{AccController, AccControllerParams, AccVehicleParams};
use dobscc::qp::QpStatus;
use dobscc::sim::rk4_step;

/// The sample evaluated warm and cold; returns the warm output after committing it.
fn warm_and_cold<M, G, const N: usize, const P: usize, const Q: usize>(
    c: &mut Controller<M, G, N, P, Q>,
    t: f64,
    x: &SVector<f64, N>,
    w: &M::Exo,
    what: &str,
) -> StepOutput
where
    M: ControlAffine<N> + Clone,
    G: ObserverGain<N, P> + Clone,
    M::Exo: ExoFinite,
{
    let (warm, pending) = c.evaluate(t, x, w).expect("warm sample");
    let mut cold_ctrl = c.clone();
    let mut snapshot = c.snapshot();
    snapshot.hint = None;
    cold_ctrl.restore(&snapshot).expect("snapshot without hint");
    let (cold, _) = cold_ctrl.evaluate(t, x, w).expect("cold sample");
    assert!(
        (warm.u_bar - cold.u_bar).abs() <= 1e-6 * (1.0 + warm.u_bar.abs() / 1e4),
        "{what} t = {t}: warm u_bar {} cold {} (diff {:.2e})",
        warm.u_bar,
        cold.u_bar,
        warm.u_bar - cold.u_bar
    );
    assert_eq!(warm.qp_status, cold.qp_status, "{what} t = {t}");
    assert_eq!(warm.certified, cold.certified, "{what} t = {t}");
    if warm.qp_status == QpStatus::Solved {
        assert!(
            warm.psi >= 0.0 && cold.psi >= 0.0,
            "{what} t = {t}: psi {} {}",
            warm.psi,
            cold.psi
        );
    }
    c.commit(pending);
    warm
}

fn acc_run(ctrl: AccControllerParams, veh: AccVehicleParams, t_end: f64, what: &str) -> usize {
    fn drive<const Q: usize>(
        c: &mut Controller<
            dobscc::plants::acc::AccModel,
            dobscc::plants::acc::AccObserverGain,
            3,
            2,
            Q,
        >,
        veh: AccVehicleParams,
        period: f64,
        t_end: f64,
        what: &str,
    ) -> usize {
        let mut plant = AccVehicle::new(veh);
        let mut active = 0;
        let n = (t_end / period).round() as usize;
        for k in 0..n {
            let t = k as f64 * period;
            let v_l = plant.lead_speed(t);
            let out = warm_and_cold(c, t, &plant.x, &v_l, what);
            assert_eq!(out.qp_status, QpStatus::Solved, "{what} t = {t}: fallback");
            active += out.cbf_active as usize;
            plant.advance(t, period, out.u).expect("plant");
        }
        assert!(c.certified(), "{what}: not certified");
        active
    }
    let period = ctrl.t_s;
    match ctrl.build().expect("valid controller") {
        AccController::Harmonic(mut c) => drive(&mut c, veh, period, t_end, what),
        AccController::BiasHarmonic(mut c) => drive(&mut c, veh, period, t_end, what),
        AccController::BoundedRate(mut c) => drive(&mut c, veh, period, t_end, what),
    }
}

fn vehicle_for(ctrl: &AccControllerParams) -> AccVehicleParams {
    AccVehicleParams {
        barrier: ctrl.barrier,
        a_lead_max: ctrl.a_lead_max,
        ..AccVehicleParams::default()
    }
}

#[test]
fn acc_warm_start_changes_no_input() {
    let defaults = AccControllerParams::default();
    let paper = AccControllerParams::paper();
    let long = AccControllerParams {
        t_s: 0.1,
        ..defaults
    };
    let jacobi = AccControllerParams {
        latency_steps: 1.0,
        ..defaults
    };
    for (what, ctrl) in [
        ("defaults", defaults),
        ("paper", paper),
        ("T_s 0.1", long),
        ("latency 1", jacobi),
    ] {
        let active = acc_run(ctrl, vehicle_for(&ctrl), 12.0, what);
        println!("{what}: {active} samples with the certificate active");
        assert!(
            active > 100 || (what == "T_s 0.1" && active > 10),
            "{what}: {active} active samples"
        );
    }
    let emergency_ctrl = AccControllerParams {
        v_d: 35.0,
        ..defaults
    };
    let emergency = AccVehicleParams {
        barrier: emergency_ctrl.barrier,
        a_lead_max: emergency_ctrl.a_lead_max,
        ..AccVehicleParams::emergency_stop()
    };
    acc_run(emergency_ctrl, emergency, 20.0, "emergency stop");
}

#[test]
fn servo_warm_start_changes_no_input() {
    use dobscc::nalgebra::Vector2;
    use dobscc::plants::servo::ServoControllerParams;
    // The servo's defaults: mode dobscc-sampled at T_s = 1 ms.
    let p = ServoControllerParams::default();
    let mut c = p.build_with(p.model()).expect("servo controller");
    let omega = 2.0 * std::f64::consts::PI;
    let (j, b) = (0.01, 0.1);
    let d = |t: f64| 0.5 * (omega * t).cos();
    let mut x = Vector2::new(0.0, 0.0);
    let mut active = 0;
    for k in 0..3000 {
        let t = k as f64 * 0.001;
        let out = warm_and_cold(&mut c, t, &x, &0.0, "servo");
        active += out.cbf_active as usize;
        let rhs = |t: f64, x: &Vector2<f64>| vector![x[1], (out.u - b * x[1] + d(t)) / j];
        for i in 0..10 {
            x = rk4_step(rhs, t + i as f64 * 1e-4, &x, 1e-4);
        }
    }
    assert!(active > 500, "servo: {active} active samples");
}

/// The ACC plant integrated as `AccVehicle` did before its recurrence: RK4 with the harmonic by
/// `cos` at every stage point.
fn reference_hold(p: &AccVehicleParams, x0: [f64; 3], t: f64, dt: f64, u: f64) -> [f64; 3] {
    let veh = AccVehicle::new(*p);
    let n = (dt / p.max_substep).ceil().max(1.0) as usize;
    let hs = dt / n as f64;
    let rhs = |t: f64, x: &SVector<f64, 3>| {
        let v = x[1].max(0.0);
        let d = p.dist_bias
            + p.dist_amp * (2.0 * std::f64::consts::PI * p.dist_freq * t + p.dist_phase).cos();
        let mut a = (-(p.f0 + p.f1 * v + p.f2 * v * v) + u + p.g * d) / p.m;
        if x[1] <= 0.0 && a < 0.0 {
            a = 0.0;
        }
        vector![v, a, veh.lead_speed(t) - v]
    };
    let mut x = SVector::<f64, 3>::from(x0);
    for i in 0..n {
        x = rk4_step(rhs, t + hs * i as f64, &x, hs);
        x[1] = x[1].max(0.0);
    }
    x.into()
}

#[test]
fn plant_recurrence_equals_cos_at_every_point() {
    let cases = [
        (AccVehicleParams::default(), 0.01, 1500.0),
        (AccVehicleParams::default(), 0.1, -4000.0),
        (
            AccVehicleParams {
                dist_freq: 3.7,
                dist_phase: 1.1,
                dist_amp: 300.0,
                dist_bias: -50.0,
                lead_profile: 2.0,
                ..AccVehicleParams::default()
            },
            1.0, // 1000 sub-steps: re-anchored 31 times
            800.0,
        ),
    ];
    for (p, dt, u) in cases {
        let mut veh = AccVehicle::new(p);
        let mut t = 0.0;
        for _ in 0..30 {
            let expected = reference_hold(&p, veh.x.into(), t, dt, u);
            veh.advance(t, dt, u).expect("hold");
            for (got, want) in veh.x.iter().zip(expected) {
                assert!(
                    (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "dt {dt}: {got} vs {want}"
                );
            }
            t += dt;
        }
    }
}

#[test]
fn servo_plant_recurrence_equals_cos_at_every_point() {
    use dobscc::plants::servo::{ServoPlant, ServoPlantParams};
    use dobscc::setup::PlantSetup;
    let p = ServoPlantParams {
        dist_bias: 0.05,
        dist_phase: 0.4,
        dist_freq: 2.3,
        ..ServoPlantParams::default()
    };
    let mut plant = ServoPlant::start(&p, 0.0);
    let rhs = |u: f64| {
        move |t: f64, x: &SVector<f64, 2>| {
            let d = p.dist_bias
                + p.dist_amp * (2.0 * std::f64::consts::PI * p.dist_freq * t + p.dist_phase).cos();
            vector![x[1], (u - p.b * x[1] + d) / p.j]
        }
    };
    let mut t = 0.0;
    for (k, dt) in [0.001, 0.01, 0.37].into_iter().cycle().take(30).enumerate() {
        let u = 0.3 * (k as f64).sin();
        let n = (dt / p.max_substep).ceil().max(1.0) as usize;
        let hs = dt / n as f64;
        let mut want = plant.x;
        for i in 0..n {
            want = rk4_step(rhs(u), t + hs * i as f64, &want, hs);
        }
        plant.advance(t, dt, u).expect("servo hold");
        for (got, want) in plant.x.iter().zip(want.iter()) {
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "dt {dt}: {got} vs {want}"
            );
        }
        t += dt;
    }
}
