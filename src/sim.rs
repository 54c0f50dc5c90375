//! The generic closed loop: RK4 for test plants (with a harmonic disturbance by a rotation
//! recurrence), and any controller setup sampling at period T against any plant with its input
//! held in between (18). The plants' own loops (the ACC's) live with them in [`crate::plants`].

use nalgebra::SVector;

use crate::qp::QpStatus;
use crate::setup::{ControllerSetup, PlantSetup, SampledController};

/// One classical Runge-Kutta step of `x' = rhs(t, x)` from `(t, x)` over `h`.
pub fn rk4_step<const N: usize>(
    rhs: impl Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t: f64,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = rhs(t, x);
    let k2 = rhs(t + 0.5 * h, &(x + k1 * (0.5 * h)));
    let k3 = rhs(t + 0.5 * h, &(x + k2 * (0.5 * h)));
    let k4 = rhs(t + h, &(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// A harmonic disturbance `bias + amp cos(2 pi freq t + phase)` of a test plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wave {
    pub bias: f64,
    pub amp: f64,
    pub freq: f64,
    pub phase: f64,
}

impl Wave {
    pub fn at(&self, t: f64) -> f64 {
        self.bias + self.amp * (2.0 * std::f64::consts::PI * self.freq * t + self.phase).cos()
    }
}

/// A [`Wave`] along the sub-step points of one hold by a rotation recurrence (two
/// multiplications per half sub-step instead of a `cos`), re-anchored on the exact value every
/// [`Harmonic::REANCHOR`] sub-steps so the rounding never accumulates beyond ~1e-15.
struct Harmonic {
    wave: Wave,
    cos: f64,
    sin: f64,
    /// Rotation by half a sub-step.
    rot_cos: f64,
    rot_sin: f64,
}

impl Harmonic {
    const REANCHOR: usize = 32;

    fn angle(w: &Wave, t: f64) -> f64 {
        2.0 * std::f64::consts::PI * w.freq * t + w.phase
    }

    /// At `t`, for sub-steps of `hs`.
    fn new(wave: Wave, t: f64, hs: f64) -> Self {
        let (sin, cos) = Self::angle(&wave, t).sin_cos();
        let (rot_sin, rot_cos) = (std::f64::consts::PI * wave.freq * hs).sin_cos();
        Self {
            wave,
            cos,
            sin,
            rot_cos,
            rot_sin,
        }
    }

    /// Called at the start of sub-step `i` (at `t`): re-anchors every [`Self::REANCHOR`].
    fn reanchor_every(&mut self, i: usize, t: f64) {
        if i > 0 && i % Self::REANCHOR == 0 {
            (self.sin, self.cos) = Self::angle(&self.wave, t).sin_cos();
        }
    }

    /// On by half a sub-step.
    fn rotate(&mut self) {
        let (c, s) = (self.cos, self.sin);
        self.cos = c * self.rot_cos - s * self.rot_sin;
        self.sin = s * self.rot_cos + c * self.rot_sin;
    }

    fn value(&self) -> f64 {
        self.wave.bias + self.wave.amp * self.cos
    }

    /// The wave at the start, middle and end of sub-step `i` starting at `ti`.
    fn sub_step(&mut self, i: usize, ti: f64, start: f64) -> [f64; 3] {
        self.reanchor_every(i, ti);
        let start = if i % Self::REANCHOR == 0 {
            self.value()
        } else {
            start
        };
        self.rotate();
        let mid = self.value();
        self.rotate();
        [start, mid, self.value()]
    }
}

/// `n` RK4 sub-steps (as [`rk4_step`]) of `x' = rhs(t, x, d(t))` over `dt` from `t`, a plant
/// whose disturbance is the harmonic `wave` (the other time dependence through `t`); `after`
/// sees the state after each sub-step with the time it ends at (`t + dt` exactly for the last),
/// may clamp it (a brake holding a car) and may refuse it.
pub fn rk4_harmonic_hold<const N: usize>(
    x0: &SVector<f64, N>,
    (t, dt, n): (f64, f64, usize),
    wave: Wave,
    rhs: impl Fn(f64, &SVector<f64, N>, f64) -> SVector<f64, N>,
    mut after: impl FnMut(f64, &mut SVector<f64, N>) -> Result<(), String>,
) -> Result<SVector<f64, N>, String> {
    let hs = dt / n as f64;
    let mut harmonic = Harmonic::new(wave, t, hs);
    let mut d_start = harmonic.value();
    let mut x = *x0;
    for i in 0..n {
        let ti = t + hs * i as f64;
        let [d0, dm, d1] = harmonic.sub_step(i, ti, d_start);
        let k1 = rhs(ti, &x, d0);
        let k2 = rhs(ti + 0.5 * hs, &(x + k1 * (0.5 * hs)), dm);
        let k3 = rhs(ti + 0.5 * hs, &(x + k2 * (0.5 * hs)), dm);
        let k4 = rhs(ti + hs, &(x + k3 * hs), d1);
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (hs / 6.0);
        after(if i + 1 == n { t + dt } else { ti + hs }, &mut x)?;
        d_start = d1;
    }
    Ok(x)
}

/// A number as JSON writes it: `null` for NaN and infinities.
pub fn json_number(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        "null".into()
    }
}

/// A time as written in results: rounded to the nanosecond, so that `t + T` accumulations
/// print as the communication points they are (19.88, not 19.880000000000308).
pub fn time_text(t: f64) -> String {
    format!("{}", (t * 1e9).round() / 1e9)
}

/// One sample of a generic closed loop: the time, the plant's outputs (in their table order),
/// the controller's outputs ([`crate::setup::OUTPUTS`] order) and the true disturbance.
#[derive(Clone, Debug, PartialEq)]
pub struct PairRow {
    pub t: f64,
    pub plant: Vec<f64>,
    pub controller: Vec<f64>,
    pub disturbance: f64,
}

/// What a generic closed loop shows.
#[derive(Clone, Debug, PartialEq)]
pub struct PairResult {
    /// CSV column names: t, the plant outputs, the controller outputs (prefixed `ctrl_` where a
    /// plant output has the same name), d_true.
    pub columns: Vec<String>,
    pub rows: Vec<PairRow>,
    pub certified: bool,
    pub fallbacks: usize,
    /// Samples that certified no h >= 0 over their hold (`precondition_ok = 0`).
    pub uncertified: usize,
    /// Smallest and largest value of each plant output over every step (after each step).
    pub plant_min: Vec<f64>,
    pub plant_max: Vec<f64>,
    /// Plant outputs at t_end (after the last step).
    pub plant_final: Vec<f64>,
    pub min_h_samples: f64,
    /// h at the first sample (the start: the claim needs h(x0) >= 0).
    pub h0: f64,
    pub max_abs_e_after_2s: f64,
    /// Samples where |d - d_hat| exceeded the certified bound.
    pub e_bound_violations: usize,
}

impl PairResult {
    pub fn csv(&self) -> String {
        let mut out = self.columns.join(",");
        out.push('\n');
        for r in &self.rows {
            out.push_str(&time_text(r.t));
            for v in r.plant.iter().chain(&r.controller).chain([&r.disturbance]) {
                out.push_str(&format!(",{v}"));
            }
            out.push('\n');
        }
        out
    }

    /// The summary as JSON: the run's flags, then per plant output its final, min and max value.
    pub fn json<P: PlantSetup>(&self, model: &str, mode: &str, period: f64, t_end: f64) -> String {
        let num = json_number;
        let per_output = |values: &[f64]| {
            P::outputs()
                .iter()
                .zip(values)
                .map(|(o, v)| format!("\"{}\":{}", o.name, num(*v)))
                .collect::<Vec<_>>()
                .join(",")
        };
        format!(
            "{{\"model\":\"{model}\",\"mode\":\"{mode}\",\"T_s\":{},\"t_end\":{},\"certified\":{},\"qp_infeasible_steps\":{},\"min_h\":{},\"max_abs_e_after_2s\":{},\"e_bound_violations\":{},\"final\":{{{}}},\"min\":{{{}}},\"max\":{{{}}}}}",
            num(period),
            num(t_end),
            self.certified,
            self.fallbacks,
            num(self.min_h_samples),
            num(self.max_abs_e_after_2s),
            self.e_bound_violations,
            per_output(&self.plant_final),
            per_output(&self.plant_min),
            per_output(&self.plant_max),
        )
    }
}

/// The closed loop of any controller setup `S` against any plant `P` for `t_end` seconds at
/// T_s: the controller's measurements are the plant outputs of the same names.
pub fn simulate_pair<S: ControllerSetup, P: PlantSetup>(
    ctrl: &S::Params,
    plant: &P::Params,
    t_end: f64,
) -> Result<PairResult, String> {
    S::validate(ctrl)?;
    let controller = S::build(ctrl).map_err(|e| e.to_string())?;
    simulate_built::<S, P>(controller, ctrl, plant, t_end)
}

/// [`simulate_pair`] with a controller already built from `ctrl` (e.g. one that skipped the
/// checks of [`ControllerSetup::build`], to see what they refuse).
pub fn simulate_built<S: ControllerSetup, P: PlantSetup>(
    mut controller: S::Controller,
    ctrl: &S::Params,
    plant: &P::Params,
    t_end: f64,
) -> Result<PairResult, String> {
    P::validate(plant)?;
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(format!("t_end = {t_end} must be finite and > 0"));
    }
    let outputs = P::outputs();
    let wiring: Vec<usize> = S::inputs()
        .iter()
        .map(|i| {
            outputs
                .iter()
                .position(|o| o.name == i.name)
                .ok_or_else(|| {
                    format!(
                        "the plant {} has no output '{}' for the controller {}",
                        P::INFO.name,
                        i.name,
                        S::info().name
                    )
                })
        })
        .collect::<Result<_, _>>()?;
    let mut p = P::start(plant, 0.0);
    let period = S::period(ctrl);
    let mut columns = vec!["t".to_string()];
    columns.extend(outputs.iter().map(|o| o.name.to_string()));
    columns.extend(crate::setup::OUTPUTS.iter().map(|o| {
        if outputs.iter().any(|p| p.name == o.name) {
            format!("ctrl_{}", o.name)
        } else {
            o.name.to_string()
        }
    }));
    columns.push("d_true".into());
    let read = |p: &P| outputs.iter().map(|o| (o.get)(p)).collect::<Vec<f64>>();
    let mut result = PairResult {
        columns,
        rows: Vec::new(),
        certified: true,
        fallbacks: 0,
        uncertified: 0,
        plant_min: read(&p),
        plant_max: read(&p),
        plant_final: Vec::new(),
        min_h_samples: f64::INFINITY,
        h0: f64::NAN,
        max_abs_e_after_2s: 0.0,
        e_bound_violations: 0,
    };
    let mut t = 0.0;
    while t < t_end - 1e-9 * period {
        let dt = period.min(t_end - t);
        let y = read(&p);
        let measured: Vec<f64> = wiring.iter().map(|&i| y[i]).collect();
        let out = controller
            .step(t, &measured)
            .map_err(|e| format!("t = {t}: {e}"))?;
        let d = p.true_disturbance();
        let e = (d - out.d_hat).abs();
        if t >= 2.0 {
            result.max_abs_e_after_2s = result.max_abs_e_after_2s.max(e);
        }
        result.e_bound_violations += (e > out.e_bound * (1.0 + 1e-9) + 1e-9) as usize;
        result.fallbacks += (out.qp_status != QpStatus::Solved) as usize;
        result.uncertified += !out.certified as usize;
        result.min_h_samples = result.min_h_samples.min(out.h);
        if result.rows.is_empty() {
            result.h0 = out.h;
        }
        result.rows.push(PairRow {
            t,
            plant: y,
            controller: crate::setup::OUTPUTS
                .iter()
                .map(|o| (o.get)(&out))
                .collect(),
            disturbance: d,
        });
        p.advance(t, dt, out.u)?;
        for (i, v) in read(&p).into_iter().enumerate() {
            result.plant_min[i] = result.plant_min[i].min(v);
            result.plant_max[i] = result.plant_max[i].max(v);
        }
        t += dt;
    }
    result.certified = controller.certified();
    result.plant_final = read(&p);
    Ok(result)
}
