//! A test plant from the same equations as the controller's model: `x' = f(x) + g1(x) u +
//! g2(x) d(t)` with the plant's true parameters and a harmonic disturbance d, integrated with RK4
//! sub-steps. A plant states its [`SimulatedPlant`]; [`Simulated`] is the front ends' plant.

use core::marker::PhantomData;

use nalgebra::SVector;

use crate::model::derived::Equations;
use crate::params::{HasUnits, InputSpec, ParamStruct, Table, check_all};
use crate::setup::{PlantOutput, PlantSetup, SetupInfo};
use crate::sim::{Wave, rk4_harmonic_hold};

/// Largest number of RK4 sub-steps in one step (bounded work per call).
pub const MAX_SUBSTEPS: f64 = 2e6;

/// Largest |x| a test plant integrates: beyond it the input was beyond reason.
pub const MAX_STATE: f64 = 1e12;

/// A plant parameter struct with the disturbance and integration rows (the `@wave` group of
/// [`crate::params!`]).
pub trait HasWave {
    fn wave(&self) -> Wave;
    /// Largest RK4 sub-step (s).
    fn max_substep(&self) -> f64;
}

/// A measured state of a test plant: its output name, unit and meaning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateOutput {
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
}

impl StateOutput {
    pub const fn new(name: &'static str, unit: &'static str, description: &'static str) -> Self {
        Self {
            name,
            unit,
            description,
        }
    }
}

/// What a test plant states.
pub trait SimulatedPlant<const N: usize>: Sized + 'static {
    const INFO: SetupInfo;
    /// The applied input with the range the plant accepts.
    const INPUT: InputSpec;
    /// The states, output in this order (the controller reads them by name).
    const STATES: [StateOutput; N];
    /// The state whose largest value over a step is also output, with that output's name and
    /// meaning (e.g. the peak angle of a joint with a position limit).
    const PEAK: (usize, StateOutput);
    /// The true disturbance's output (name, unit, meaning).
    const DISTURBANCE: StateOutput;
    /// Every parameter, written with [`crate::params!`] (the `@wave` group included).
    type Params: HasWave + HasUnits + Table + ParamStruct;
    type Equations: Equations<N>;

    /// The plant's equations with its true parameters.
    fn equations(p: &Self::Params) -> Self::Equations;
    fn initial_state(p: &Self::Params) -> [f64; N];
}

/// The test plant of `T`: state, clock and the peak of the last step.
pub struct Simulated<T: SimulatedPlant<N>, const N: usize> {
    pub params: T::Params,
    pub x: SVector<f64, N>,
    pub time: f64,
    pub peak: f64,
    /// The lowest barrier h over the last step (at every RK4 sub-step point).
    pub h_min: f64,
    plant: PhantomData<fn() -> T>,
}

impl<T: SimulatedPlant<N>, const N: usize> Clone for Simulated<T, N> {
    fn clone(&self) -> Self {
        Self { ..*self }
    }
}

impl<T: SimulatedPlant<N>, const N: usize> Simulated<T, N> {
    /// The barrier h of the plant's equations at `x` (no exogenous signal).
    fn barrier(eq: &T::Equations, x: &SVector<f64, N>) -> f64 {
        let xs: [f64; N] = core::array::from_fn(|i| x[i]);
        eq.h(&xs, 0.0)
    }

    /// The true disturbance at `t`.
    pub fn disturbance(&self, t: f64) -> f64 {
        self.params.wave().at(t)
    }
}

impl<T: SimulatedPlant<N>, const N: usize> PlantSetup for Simulated<T, N> {
    type Params = T::Params;

    const INFO: &'static SetupInfo = &T::INFO;
    const INPUT: &'static InputSpec = &T::INPUT;
    fn outputs() -> Vec<PlantOutput<Self>> {
        let mut out: Vec<PlantOutput<Self>> = (0..N)
            .map(|i| {
                let s = T::STATES[i];
                PlantOutput::new(s.name, s.unit, s.description, move |m: &Self| m.x[i])
            })
            .collect();
        let peak = T::PEAK.1;
        out.push(PlantOutput::new(
            peak.name,
            peak.unit,
            peak.description,
            |m: &Self| m.peak,
        ));
        let d = T::DISTURBANCE;
        out.push(PlantOutput::new(
            d.name,
            d.unit,
            d.description,
            |m: &Self| m.disturbance(m.time),
        ));
        // After the parameters: the variables of 0.3 keep their value references.
        out.push(PlantOutput::new(
            "h_min",
            <T::Params as HasUnits>::UNITS.barrier,
            "Lowest barrier h over the last step at the RK4 sub-step points, with the limits of the plant's equations (the safety claim between samples)",
            |m: &Self| m.h_min,
        )
        .after_parameters());
        out
    }
    fn validate(p: &T::Params) -> Result<(), crate::params::Invalid> {
        Ok(check_all(T::Params::table(), p)?)
    }
    fn start(p: &T::Params, t0: f64) -> Self {
        let x = SVector::from(T::initial_state(p));
        Self {
            params: *p,
            x,
            time: t0,
            peak: x[T::PEAK.0],
            h_min: Self::barrier(&T::equations(p), &x),
            plant: PhantomData,
        }
    }
    fn parameters(&self) -> &T::Params {
        &self.params
    }
    fn advance(&mut self, t: f64, dt: f64, u: f64) -> Result<(), String> {
        if !(u.is_finite() && t.is_finite() && dt.is_finite() && dt >= 0.0) {
            return Err(format!("input u = {u} or step {t} + {dt} is not finite"));
        }
        let count = (dt / self.params.max_substep()).ceil().max(1.0);
        if !(count <= MAX_SUBSTEPS) {
            return Err(format!(
                "step of {dt} s needs {count:.3e} RK4 sub-steps of at most max_substep = {} s, more than {MAX_SUBSTEPS:.0e}",
                self.params.max_substep()
            ));
        }
        let eq = T::equations(&self.params);
        let (k, unit) = (T::PEAK.0, T::INPUT.unit);
        let mut peak = self.x[k];
        let mut h_min = Self::barrier(&eq, &self.x);
        let rhs = |_: f64, x: &SVector<f64, N>, d: f64| {
            let xs: [f64; N] = core::array::from_fn(|i| x[i]);
            let (f, g1, g2) = (eq.f(&xs, 0.0), eq.g1(&xs), eq.g2(&xs));
            SVector::from_fn(|i, _| f[i] + g1[i] * u + g2[i] * d)
        };
        let x = rk4_harmonic_hold(
            &self.x,
            (t, dt, count as usize),
            self.params.wave(),
            rhs,
            |_, x| {
                if !x.iter().all(|v| v.is_finite() && v.abs() <= MAX_STATE) {
                    return Err(format!(
                        "the state left the numeric range under u = {u} {unit}"
                    ));
                }
                peak = peak.max(x[k]);
                h_min = h_min.min(Self::barrier(&eq, x));
                Ok(())
            },
        )?;
        (self.x, self.peak, self.h_min, self.time) = (x, peak, h_min, t + dt);
        Ok(())
    }
    fn true_disturbance(&self) -> f64 {
        self.disturbance(self.time)
    }
    fn after_step(&self) -> Option<String> {
        None
    }
    fn save(&self, out: &mut Vec<f64>) {
        out.extend([self.time, self.peak, self.h_min]);
        out.extend(self.x.iter());
    }
    fn load(&mut self, r: &[f64]) -> Result<(), String> {
        if r.len() != N + 3 || r.iter().any(|v| !(v.is_finite() && v.abs() <= MAX_STATE)) {
            return Err(format!(
                "serialized {} state has the wrong length or out-of-range numbers",
                T::INFO.name
            ));
        }
        (self.time, self.peak, self.h_min) = (r[0], r[1], r[2]);
        self.x = SVector::from_column_slice(&r[3..]);
        Ok(())
    }
}
