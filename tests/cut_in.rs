//! Outside the safe set: cars cutting in ahead of both ACC models, against the UN R157
//! "competent and careful driver". Over a grid of cut-ins (ego 10-33 m/s, the cutting car 0-10
//! m/s slower keeping its speed, 5-40 m ahead), with the harmonic disturbance (DobsccAcc) and
//! through the powertrain (DobsccAccLag): no collision wherever the careful driver avoids one;
//! h_c >= 0 at every plant sub-step of a hold whose sample certified h_c (h >= 0 where it
//! certified h); the commanded deceleration at most 1.5 times the constant one that stops the
//! closing at the standstill gap (or 3 m/s^2 when larger); certified again within 5 s of h
//! returning to >= 0.

use dobscc::controller::CertifiedSet;
use dobscc::plants::acc::{AccControllerParams, AccPlant, AccSetup, AccVehicleParams};
use dobscc::plants::acc_lag::{
    AccLagControllerParams, AccLagSetup, AccVehicleLag, AccVehicleLagParams,
};
use dobscc::setup::{ControllerSetup, PlantSetup, SampledController};
use dobscc::{StepOutput, qp::QpStatus};

const G: f64 = 9.81;
const CUT_AT: f64 = 2.0;
/// Long enough for h to come back at the default restore rate from the deepest cut-in.
const T_END: f64 = 60.0;

/// One cut-in: the ego at `v` behind a far lead at its own speed, at CUT_AT a car `gap` ahead
/// at `v - slower` takes its place.
#[derive(Clone, Copy, Debug)]
struct CutIn {
    v: f64,
    slower: f64,
    gap: f64,
}

impl CutIn {
    fn v_cut(&self) -> f64 {
        (self.v - self.slower).max(0.0)
    }
    /// The constant deceleration that stops the closing at the standstill gap d_0 from the
    /// cut-in on, for a vehicle whose deceleration starts `response` seconds after its
    /// command (0 for the ACC; a powertrain's slowest lag plus its dead time).
    fn needed(&self, d0: f64, response: f64) -> f64 {
        let dv = self.v - self.v_cut();
        if dv <= 0.0 {
            0.0
        } else {
            dv * dv / (2.0 * (self.gap - d0 - dv * response).max(1e-9))
        }
    }
}

fn grid() -> Vec<CutIn> {
    let mut out = Vec::new();
    for v in [10.0, 17.67, 25.33, 33.0] {
        for slower in [0.0, 3.33, 6.67, 10.0] {
            for gap in [5.0, 16.67, 28.33, 40.0] {
                out.push(CutIn { v, slower, gap });
            }
        }
    }
    out
}

/// The UN R157 (Annex 3) competent and careful driver: perceives the cut-in at once, reacts
/// after 0.75 s, then brakes with the deceleration rising to 0.774 g over 0.6 s. Whether the
/// closing stops before the gap does (1 ms steps, exact enough for a reference).
fn careful_driver_avoids(c: &CutIn) -> bool {
    let dt = 1e-4;
    let (mut v, mut gap, mut t) = (c.v, c.gap, 0.0);
    let v_l = c.v_cut();
    while v > v_l {
        let decel = if t < 0.75 {
            0.0
        } else {
            (0.774 * G * (t - 0.75) / 0.6).min(0.774 * G)
        };
        gap -= (v - v_l) * dt;
        v -= decel * dt;
        t += dt;
        if gap <= 0.0 {
            return false;
        }
    }
    true
}

/// What one closed loop through a cut-in showed.
#[derive(Debug, Default)]
struct Run {
    min_gap: f64,
    /// Largest deceleration the controller asked of the vehicle after the cut-in, with the
    /// estimated disturbance compensated: `(F - F_r) / m` of the force F that reaches the
    /// wheels from the nominal input (u_bar for the ACC, the delivered force plus g d_hat
    /// through the powertrain).
    peak_decel: f64,
    /// Samples certified h (or h_c) whose hold then went below 0.
    broken: usize,
    fallbacks: usize,
    /// First time from the cut-in with h >= 0 at a sample (h_cert: the set the certificate
    /// keeps), and the first certified sample from then on.
    h_back: Option<f64>,
    recertified: Option<f64>,
    /// Whether the cut-in sample itself certified h_c.
    first_set: Option<CertifiedSet>,
    sets: [usize; 3],
}

/// The loop of any ACC setup against its vehicle and a twin of it reporting h_c (the same
/// vehicle with T_h = 0: its h is h_c), both integrated by the plant's RK4 sub-steps.
fn run_loop<S: ControllerSetup, P: PlantSetup>(
    ctrl: &S::Params,
    (plant, twin): (P, P),
    decel: impl Fn(&[f64], &StepOutput) -> f64,
    names: (&[&str], usize, usize),
    (beta_c, t_end): (f64, f64),
) -> Run {
    let (inputs, h_min_col, lead_changed_col) = names;
    let mut c = S::build(ctrl).expect("controller");
    let outputs = P::outputs();
    let col = |n: &str| outputs.iter().position(|o| o.name == n).unwrap();
    let wiring: Vec<usize> = inputs.iter().map(|n| col(n)).collect();
    let (mut p, mut q) = (plant, twin);
    let period = S::period(ctrl);
    let mut run = Run {
        min_gap: f64::INFINITY,
        ..Run::default()
    };
    let z = col("z");
    let mut t = 0.0;
    let mut cut_seen = false;
    while t < t_end - 1e-9 {
        let y: Vec<f64> = outputs.iter().map(|o| (o.get)(&p)).collect();
        let measured: Vec<f64> = wiring.iter().map(|&i| y[i]).collect();
        let out: StepOutput = c.step(t, &measured).expect("sample");
        run.fallbacks += (out.qp_status != QpStatus::Solved) as usize;
        run.sets[out.certified_set as usize] += 1;
        // From the first sample that sees the new lead (the plant's lead_changed after the
        // step that held the cut-in).
        cut_seen |= y[lead_changed_col] == 1.0;
        if cut_seen {
            if run.first_set.is_none() {
                run.first_set = Some(out.certified_set);
            }
            run.peak_decel = run.peak_decel.max(decel(&measured, &out));
            if run.h_back.is_none() && out.h_cert >= 0.0 {
                run.h_back = Some(t);
            }
            if run.h_back.is_some() && run.recertified.is_none() && out.certified {
                run.recertified = Some(t);
            }
        }
        p.advance(t, period, out.u).expect("plant");
        q.advance(t, period, out.u).expect("twin");
        let yp: Vec<f64> = outputs.iter().map(|o| (o.get)(&p)).collect();
        let yq: Vec<f64> = outputs.iter().map(|o| (o.get)(&q)).collect();
        // A hold that ends with a new lead is the old lead's certificate: not checked.
        if yp[lead_changed_col] == 0.0 {
            let broken = match out.certified_set {
                // h stays above its certificate's decay, h_cert exp(-beta_c T) (h_cert bounds
                // the certified set, which lies below h).
                CertifiedSet::Barrier => {
                    let promised = out.h_cert * (-beta_c * period).exp();
                    yp[h_min_col] < 0.0 || yp[h_min_col] < promised - 1e-9 * (1.0 + promised.abs())
                }
                CertifiedSet::Collision => yq[h_min_col] < 0.0,
                CertifiedSet::None => false,
            };
            run.broken += broken as usize;
        }
        run.min_gap = run.min_gap.min(yp[z]);
        t += period;
    }
    run
}

fn acc_run(c: &CutIn) -> Run {
    let ctrl = AccControllerParams {
        v_d: c.v,
        ..Default::default()
    };
    let veh = AccVehicleParams {
        v0: c.v,
        v_l0: c.v,
        z0: 250.0,
        cut_in_gap: c.gap,
        cut_in_t: CUT_AT,
        cut_in_v: c.v_cut(),
        ..Default::default()
    };
    let twin = AccVehicleParams { t_h: 0.0, ..veh };
    let model = ctrl.model();
    let start = |p: &AccVehicleParams| <AccPlant as PlantSetup>::start(p, 0.0);
    run_loop::<AccSetup, _>(
        &ctrl,
        (start(&veh), start(&twin)),
        |y, out| -(out.u_bar - model.drag(y[0])) / model.m,
        (&["v", "z", "v_l", "lead_changed"], 6, 7),
        (ctrl.beta_c, T_END),
    )
}

fn lag_run(c: &CutIn) -> Run {
    let ctrl = AccLagControllerParams {
        v_d: c.v,
        ..Default::default()
    };
    let veh = AccVehicleLagParams {
        v0: c.v,
        v_l0: c.v,
        z0: 300.0,
        cut_in_gap: c.gap,
        cut_in_t: CUT_AT,
        cut_in_v: c.v_cut(),
        ..Default::default()
    };
    let twin = AccVehicleLagParams { t_h: 0.0, ..veh };
    let drag = |v: f64| ctrl.f0 + ctrl.f1 * v + ctrl.f2 * v * v;
    run_loop::<AccLagSetup, _>(
        &ctrl,
        (
            AccVehicleLag::start(&veh, 0.0),
            AccVehicleLag::start(&twin, 0.0),
        ),
        |y, out| -(y[3] - drag(y[0]) + G * out.d_hat) / ctrl.m,
        (&["v", "z", "v_l", "F", "lead_changed"], 7, 9),
        (ctrl.beta_c, T_END),
    )
}

/// Every claim of the module docs over the grid, for one model's runs. `response`: the time
/// the vehicle takes to answer a command (its powertrain's slowest lag plus dead time), which
/// enters the deceleration a cut-in needs and bounds how long after a cut-in that leaves
/// h_cert >= 0 the model may take to certify h (it certifies h_c at once).
fn assert_grid(model: &str, run: impl Fn(&CutIn) -> Run, response: f64) {
    let d0 = 2.0;
    let (mut avoided, mut checked) = (0, 0);
    let (mut worst_delay, mut worst_peak, mut longest_back) = (0.0_f64, 0.0_f64, 0.0_f64);
    for c in grid() {
        let r = run(&c);
        let what = format!("{model}: {c:?}");
        assert_eq!(r.broken, 0, "{what}: a certified hold left its set");
        if careful_driver_avoids(&c) {
            checked += 1;
            assert!(
                r.min_gap > 0.0,
                "{what}: collision (gap {:.3} m)",
                r.min_gap
            );
            let need = c.needed(d0, response);
            let bound = (1.5 * need).max(3.0);
            assert!(
                r.peak_decel <= bound,
                "{what}: braked at {:.2} m/s2, the cut-in needs {need:.2} (bound {bound:.2})",
                r.peak_decel,
            );
            assert_eq!(r.fallbacks, 0, "{what}: full braking");
            if 1.5 * need <= 3.0 {
                worst_peak = worst_peak.max(r.peak_decel);
            }
        }
        avoided += (r.min_gap > 0.0) as usize;
        if r.min_gap <= 0.0 {
            continue;
        }
        let back = r
            .h_back
            .unwrap_or_else(|| panic!("{what}: h never back within {T_END} s"));
        let again = r
            .recertified
            .unwrap_or_else(|| panic!("{what}: never certified again"));
        assert!(
            again - back <= 5.0,
            "{what}: h back at {back:.2} s, certified at {again:.2} s"
        );
        worst_delay = worst_delay.max(again - back);
        longest_back = longest_back.max(back - CUT_AT);
        if back <= CUT_AT + 1e-6 {
            assert!(
                again - back <= response + 1e-9,
                "{what}: the cut-in left h >= 0, certified only at {again:.2} s"
            );
            assert_ne!(
                r.first_set,
                Some(CertifiedSet::None),
                "{what}: nothing certified at the cut-in"
            );
        }
    }
    println!(
        "{model}: the careful driver avoids {checked} of 64, dobscc {avoided}; peak deceleration \
         {worst_peak:.2} m/s2 where 1.5 times the need is below 3; certified again at most \
         {worst_delay:.2} s after h is back, which takes at most {longest_back:.1} s"
    );
    // The careful driver avoids most of the grid; dobscc avoids at least as many.
    assert!(
        checked >= 50 && avoided >= checked,
        "{model}: {avoided} avoided, {checked} by the careful driver"
    );
}

#[test]
fn cut_ins_ahead_of_dobscc_acc_are_answered_in_proportion_and_certified_again() {
    assert_grid("DobsccAcc", acc_run, 0.0);
}

#[test]
fn cut_ins_ahead_of_dobscc_acc_lag_are_answered_in_proportion_and_certified_again() {
    let p = AccLagControllerParams::default();
    assert_grid("DobsccAccLag", lag_run, p.tau_max + p.input_delay);
}

#[test]
fn the_careful_driver_reference_is_the_regulations() {
    // 0.75 s at the cut-in speed, then 0.774 g reached over 0.6 s: 20 m/s closing on 30 m.
    assert!(careful_driver_avoids(&CutIn {
        v: 30.0,
        slower: 20.0,
        gap: 60.0
    }));
    assert!(!careful_driver_avoids(&CutIn {
        v: 30.0,
        slower: 20.0,
        gap: 30.0
    }));
    assert!(careful_driver_avoids(&CutIn {
        v: 30.0,
        slower: 0.0,
        gap: 1.0
    }));
}
