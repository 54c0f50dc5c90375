//! The state machine of FMI 2.0 co-simulation (section 4.2.4), driven through the C exports
//! with a toy model: every function in and out of the states it is allowed in.

use std::ffi::CString;

use crate::exports::*;
use crate::types::*;
use crate::{Causality, FmuModel, Log, ModelInfo, Variability, Variable, guid};

/// x' = k: one input k, one output x, one tunable parameter gain (x' = gain k).
#[derive(Clone)]
struct Ramp {
    k: f64,
    gain: f64,
    x: f64,
}

impl FmuModel for Ramp {
    fn info() -> ModelInfo {
        ModelInfo::new("Ramp", "x' = gain k", "1", (1.0, 0.1))
    }
    fn variables() -> Vec<Variable<Self>> {
        use Causality::*;
        use Variability::*;
        let real = fmu_core::VariableMeta::real;
        let k = Variable::reading(real("k", Input, Continuous, Some(1.0)), |m: &Self| m.k)
            .writing(|m, v| m.k = v);
        let x = Variable::reading(real("x", Output, Continuous, None), |m: &Self| m.x);
        let gain = Variable::reading(real("gain", Parameter, Tunable, Some(1.0)), |m: &Self| {
            m.gain
        })
        .writing(|m, v| m.gain = v)
        .checked(|v| {
            if v > 0.0 {
                Ok(())
            } else {
                Err(format!("gain = {v} must be > 0"))
            }
        });
        vec![k, x, gain]
    }
    fn new() -> Self {
        Self {
            k: 1.0,
            gain: 1.0,
            x: 0.0,
        }
    }
    fn do_step(&mut self, _time: f64, step: f64, _log: &dyn Log) -> Result<(), String> {
        if self.k > 1e6 {
            return Err("k too large".into());
        }
        self.x += self.gain * self.k * step;
        Ok(())
    }
    fn save(&self, out: &mut Vec<f64>) {
        out.extend([self.k, self.gain, self.x]);
    }
    fn load(&mut self, d: &[f64]) -> Result<(), String> {
        if d.len() != 3 || d.iter().any(|v| !v.is_finite()) {
            return Err("bad Ramp state".into());
        }
        (self.k, self.gain, self.x) = (d[0], d[1], d[2]);
        Ok(())
    }
}

crate::export_models!(Ramp);

struct Fmu(Fmi2Component);

impl Fmu {
    fn new() -> Self {
        let callbacks = Fmi2CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        let name = CString::new("ramp").unwrap();
        let guid = CString::new(guid::<Ramp>()).unwrap();
        // SAFETY: valid strings and callbacks for the duration of the call.
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                std::ptr::null(),
                &callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        Fmu(c)
    }
    fn setup(&self) -> Fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2SetupExperiment(self.0, 0, 0.0, 0.0, 0, 0.0) }
    }
    fn enter(&self) -> Fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2EnterInitializationMode(self.0) }
    }
    fn exit(&self) -> Fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2ExitInitializationMode(self.0) }
    }
    fn step(&self, t: f64, h: f64) -> Fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2DoStep(self.0, t, h, 1) }
    }
    fn terminate(&self) -> Fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2Terminate(self.0) }
    }
    fn reset(&self) -> Fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2Reset(self.0) }
    }
    fn get(&self, vr: u32) -> (Fmi2Status, f64) {
        let mut v = f64::NAN;
        // SAFETY: one value reference and room for one value.
        let s = unsafe { fmi2GetReal(self.0, &vr, 1, &mut v) };
        (s, v)
    }
    fn set(&self, vr: u32, v: f64) -> Fmi2Status {
        // SAFETY: one value reference and one value.
        unsafe { fmi2SetReal(self.0, &vr, 1, &v) }
    }
    fn running() -> Self {
        let f = Self::new();
        assert_eq!(f.setup(), FMI2_OK);
        assert_eq!(f.enter(), FMI2_OK);
        assert_eq!(f.exit(), FMI2_OK);
        f
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: freed once.
        unsafe { fmi2FreeInstance(self.0) }
    }
}

const K: u32 = 0;
const X: u32 = 1;
const GAIN: u32 = 2;

#[test]
fn the_normal_sequence_runs() {
    let f = Fmu::running();
    assert_eq!(f.set(K, 2.0), FMI2_OK);
    assert_eq!(f.step(0.0, 0.5), FMI2_OK);
    assert_eq!(f.get(X), (FMI2_OK, 1.0));
    assert_eq!(f.terminate(), FMI2_OK);
    assert_eq!(
        f.get(X),
        (FMI2_OK, 1.0),
        "outputs stay readable after terminate"
    );
}

#[test]
fn calls_outside_their_states_are_refused_and_end_in_error() {
    // Instantiated: no doStep, no exit, no terminate, no get of outputs.
    for call in [
        |f: &Fmu| f.step(0.0, 0.1),
        |f: &Fmu| f.exit(),
        |f: &Fmu| f.terminate(),
        |f: &Fmu| f.get(X).0,
    ] {
        let f = Fmu::new();
        assert_eq!(call(&f), FMI2_ERROR);
        // Error state: only reset (and free, get, state functions) remain.
        assert_eq!(f.setup(), FMI2_ERROR);
        assert_eq!(f.reset(), FMI2_OK);
        assert_eq!(f.setup(), FMI2_OK, "reset leaves the Error state");
    }
    // Initialization Mode: no second enter, no doStep.
    let f = Fmu::new();
    assert_eq!(f.enter(), FMI2_OK);
    assert_eq!(f.enter(), FMI2_ERROR);
    let f = Fmu::new();
    assert_eq!(f.enter(), FMI2_OK);
    assert_eq!(f.step(0.0, 0.1), FMI2_ERROR);
    // Step Complete: no setup, no enter, no exit.
    for call in [|f: &Fmu| f.setup(), |f: &Fmu| f.enter(), |f: &Fmu| f.exit()] {
        let f = Fmu::running();
        assert_eq!(call(&f), FMI2_ERROR);
        assert_eq!(f.step(0.0, 0.1), FMI2_ERROR, "an error is final");
    }
    // Terminated: no doStep, no set.
    let f = Fmu::running();
    assert_eq!(f.terminate(), FMI2_OK);
    assert_eq!(f.step(0.0, 0.1), FMI2_ERROR);
    let f = Fmu::running();
    assert_eq!(f.terminate(), FMI2_OK);
    assert_eq!(f.set(K, 1.0), FMI2_ERROR);
}

#[test]
fn a_failed_step_is_not_committed() {
    let f = Fmu::running();
    assert_eq!(f.step(0.0, 0.5), FMI2_OK);
    assert_eq!(f.set(K, 1e7), FMI2_OK);
    assert_eq!(f.step(0.5, 0.5), FMI2_ERROR);
    assert_eq!(f.get(X), (FMI2_OK, 0.5), "the state before the failed step");
    let mut t = f64::NAN;
    // SAFETY: a live component and a valid out pointer.
    let s = unsafe { fmi2GetRealStatus(f.0, FMI2_LAST_SUCCESSFUL_TIME, &mut t) };
    assert_eq!(s, FMI2_ERROR, "status kinds are refused in Error");
    assert!(t.is_nan(), "nothing written on refusal");
}

#[test]
fn bad_values_and_references_are_refused() {
    let f = Fmu::new();
    assert_eq!(f.set(GAIN, -1.0), FMI2_ERROR, "the per-value check");
    let f = Fmu::new();
    assert_eq!(f.set(K, f64::NAN), FMI2_ERROR);
    let f = Fmu::new();
    assert_eq!(f.set(X, 1.0), FMI2_ERROR, "an output is not settable");
    let f = Fmu::running();
    assert_eq!(f.get(7).0, FMI2_ERROR, "unknown value reference");
    let f = Fmu::running();
    // SAFETY: NULL arrays with a non-zero count must be refused, not read.
    let s = unsafe { fmi2GetReal(f.0, std::ptr::null(), 1, std::ptr::null_mut()) };
    assert_eq!(s, FMI2_ERROR);
    // SAFETY: a NULL component is refused.
    assert_eq!(
        unsafe { fmi2DoStep(std::ptr::null_mut(), 0.0, 0.1, 1) },
        FMI2_ERROR
    );
}

#[test]
fn fmu_state_round_trips_through_bytes() {
    let f = Fmu::running();
    assert_eq!(f.set(K, 3.0), FMI2_OK);
    assert_eq!(f.step(0.0, 1.0), FMI2_OK);
    let mut state: Fmi2FmuState = std::ptr::null_mut();
    // SAFETY: a live component and an empty state slot.
    assert_eq!(unsafe { fmi2GetFMUstate(f.0, &mut state) }, FMI2_OK);
    let mut size = 0;
    // SAFETY: a state from this library.
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(f.0, state, &mut size) },
        FMI2_OK
    );
    let mut bytes = vec![0 as Fmi2Byte; size];
    // SAFETY: a buffer of `size` bytes.
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.0, state, bytes.as_mut_ptr(), size) },
        FMI2_OK
    );
    assert_eq!(f.step(1.0, 1.0), FMI2_OK);
    assert_eq!(f.get(X).1, 6.0);
    let g = Fmu::new();
    let mut restored: Fmi2FmuState = std::ptr::null_mut();
    // SAFETY: `size` bytes and an empty slot.
    let s = unsafe { fmi2DeSerializeFMUstate(g.0, bytes.as_ptr(), size, &mut restored) };
    assert_eq!(s, FMI2_OK);
    // SAFETY: a state from this library.
    assert_eq!(unsafe { fmi2SetFMUstate(g.0, restored) }, FMI2_OK);
    assert_eq!(
        g.get(X),
        (FMI2_OK, 3.0),
        "the saved time and state in another instance"
    );
    assert_eq!(g.step(1.0, 1.0), FMI2_OK);
    assert_eq!(g.get(X).1, 6.0);
    bytes[size / 2] ^= 1;
    let mut broken: Fmi2FmuState = std::ptr::null_mut();
    // SAFETY: as above.
    let s = unsafe { fmi2DeSerializeFMUstate(g.0, bytes.as_ptr(), size, &mut broken) };
    assert_eq!(s, FMI2_ERROR, "a corrupted blob is refused");
    for (c, mut st) in [(&f, state), (&g, restored)] {
        // SAFETY: states from this library, freed once.
        assert_eq!(unsafe { fmi2FreeFMUstate(c.0, &mut st) }, FMI2_OK);
    }
}
