//! The FMI 3.0 co-simulation state machine driven through the C exports with a toy sampled
//! model: event mode with the samples as time events, early return, plain stepping, the calls
//! refused outside their states, FMU states and their bytes.

use std::ffi::{CStr, CString};

use crate::exports::*;
use crate::types::*;
use crate::xml::TIME_VR;
use crate::{Causality, FmuModel, Log, ModelInfo, Variability, Variable, token};

/// Samples its input k every `period` s: `count` samples taken, `last` the time of the last.
#[derive(Clone)]
struct Sampler {
    k: f64,
    period: f64,
    count: f64,
    last: f64,
    held: f64,
}

impl Sampler {
    fn take(&mut self, t: f64) {
        self.count += 1.0;
        self.last = t;
        self.held = self.k;
    }
}

impl FmuModel for Sampler {
    fn info() -> ModelInfo {
        ModelInfo::new("Sampler", "samples k every period", "1", (1.0, 0.1))
    }
    fn variables() -> Vec<Variable<Self>> {
        use Causality::*;
        use Variability::*;
        use fmu_core::VariableMeta;
        let real = VariableMeta::real;
        let k = VariableMeta {
            min: Some(-10.0),
            max: Some(10.0),
            ..real("k", Input, Continuous, Some(1.0))
        };
        let k = Variable::reading(k, |m: &Self| m.k).writing(|m, v| m.k = v);
        let count = Variable::reading(real("count", Output, Discrete, None), |m: &Self| m.count);
        let last = Variable::reading(real("last", Output, Discrete, None), |m: &Self| m.last);
        let held = VariableMeta {
            depends_on: vec!["k"],
            ..real("held", Output, Discrete, None)
        };
        let held = Variable::reading(held, |m: &Self| m.held);
        let period = VariableMeta {
            min: Some(1e-3),
            ..real("period", Parameter, Fixed, Some(0.1))
        };
        let period = Variable::reading(period, |m: &Self| m.period).writing(|m, v| m.period = v);
        vec![k, count, last, held, period]
    }
    fn new() -> Self {
        Self {
            k: 1.0,
            period: 0.1,
            count: 0.0,
            last: -1.0,
            held: 0.0,
        }
    }
    fn do_step(&mut self, time: f64, step: f64, _log: &dyn Log) -> Result<(), String> {
        if step > self.period * (1.0 + 1e-9) {
            return Err(format!("step {step} exceeds the period {}", self.period));
        }
        self.take(time);
        Ok(())
    }
    fn save(&self, out: &mut Vec<f64>) {
        out.extend([self.k, self.period, self.count, self.last, self.held]);
    }
    fn load(&mut self, data: &[f64]) -> Result<(), String> {
        let [k, period, count, last, held] = data else {
            return Err("bad length".into());
        };
        (self.k, self.period, self.count, self.last, self.held) =
            (*k, *period, *count, *last, *held);
        Ok(())
    }
    fn event_period(&self) -> Option<f64> {
        Some(self.period)
    }
    fn time_event(&mut self, time: f64, _log: &dyn Log) -> Result<(), String> {
        self.take(time);
        Ok(())
    }
    fn hold(&mut self, _time: f64, _step: f64, _log: &dyn Log) -> Result<(), String> {
        Ok(())
    }
}

crate::export_models!(Sampler);

thread_local! {
    static ERRORS: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

unsafe extern "C" fn log(
    _env: Fmi3InstanceEnvironment,
    status: Fmi3Status,
    _category: Fmi3String,
    message: Fmi3String,
) {
    if status >= FMI3_ERROR {
        // SAFETY: the adapter passes a NUL-terminated message.
        let text = unsafe { CStr::from_ptr(message) }
            .to_string_lossy()
            .into_owned();
        ERRORS.with(|e| e.borrow_mut().push(text));
    }
}

fn last_error() -> String {
    ERRORS.with(|e| e.borrow().last().cloned().unwrap_or_default())
}

struct Run {
    inst: Fmi3Instance,
}

const K: u32 = 0;
const COUNT: u32 = 1;
const LAST: u32 = 2;
const HELD: u32 = 3;

impl Run {
    fn new(event_mode: bool, early_return: bool) -> Self {
        let name = CString::new("s").unwrap();
        let tok = CString::new(token::<Sampler>()).unwrap();
        // SAFETY: valid strings and a logger of the right type.
        let inst = unsafe {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                tok.as_ptr(),
                std::ptr::null(),
                false,
                false,
                event_mode,
                early_return,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                Some(log),
                None,
            )
        };
        assert!(!inst.is_null());
        Self { inst }
    }

    fn init(&self) -> Fmi3Status {
        // SAFETY: a live instance.
        unsafe {
            assert_eq!(
                fmi3EnterInitializationMode(self.inst, false, 0.0, 0.0, true, 10.0),
                FMI3_OK
            );
            fmi3ExitInitializationMode(self.inst)
        }
    }

    fn get(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        // SAFETY: one value reference, one slot.
        let st = unsafe { fmi3GetFloat64(self.inst, &vr, 1, &mut v, 1) };
        assert_eq!(st, FMI3_OK, "{}", last_error());
        v
    }

    fn set(&self, vr: u32, v: f64) -> Fmi3Status {
        // SAFETY: one value reference, one value.
        unsafe { fmi3SetFloat64(self.inst, &vr, 1, &v, 1) }
    }

    fn step(&self, t: f64, h: f64) -> Result<StepReport, Fmi3Status> {
        let mut r = StepReport::default();
        // SAFETY: valid out-pointers.
        let st = unsafe {
            fmi3DoStep(
                self.inst,
                t,
                h,
                true,
                &mut r.event_handling_needed,
                &mut r.terminate_simulation,
                &mut r.early_return,
                &mut r.last_successful_time,
            )
        };
        if st == FMI3_OK { Ok(r) } else { Err(st) }
    }

    fn update(&self) -> Result<Option<f64>, Fmi3Status> {
        let (mut a, mut b, mut c, mut d, mut defined, mut next) =
            (false, false, false, false, false, 0.0);
        // SAFETY: valid out-pointers.
        let st = unsafe {
            fmi3UpdateDiscreteStates(
                self.inst,
                &mut a,
                &mut b,
                &mut c,
                &mut d,
                &mut defined,
                &mut next,
            )
        };
        if st == FMI3_OK {
            Ok(defined.then_some(next))
        } else {
            Err(st)
        }
    }
}

impl Drop for Run {
    fn drop(&mut self) {
        // SAFETY: the instance is freed once.
        unsafe { fmi3FreeInstance(self.inst) };
    }
}

#[test]
fn event_mode_takes_the_samples_at_the_time_events() {
    let r = Run::new(true, true);
    assert_eq!(r.init(), FMI3_OK);
    r.set(K, 2.0);
    assert_eq!(r.update(), Ok(Some(0.1)), "first sample at 0, next at 0.1");
    assert_eq!((r.get(COUNT), r.get(LAST), r.get(HELD)), (1.0, 0.0, 2.0));
    // SAFETY: a live instance in Event Mode.
    assert_eq!(unsafe { fmi3EnterStepMode(r.inst) }, FMI3_OK);
    // Inputs set between events do not sample: the outputs hold.
    r.set(K, 5.0);
    let a = r.step(0.0, 0.04).unwrap();
    assert!(!a.event_handling_needed && !a.early_return);
    assert_eq!((r.get(COUNT), r.get(HELD)), (1.0, 2.0));
    // A step that would pass the event returns early at it.
    let b = r.step(0.04, 0.25).unwrap();
    assert!(b.event_handling_needed && b.early_return, "{b:?}");
    assert_eq!(b.last_successful_time, 0.1);
    // SAFETY: a live instance in Step Mode.
    assert_eq!(unsafe { fmi3EnterEventMode(r.inst) }, FMI3_OK);
    assert_eq!(r.update(), Ok(Some(0.1 + 0.1)));
    assert_eq!((r.get(COUNT), r.get(LAST), r.get(HELD)), (2.0, 0.1, 5.0));
    // A second update at the same instant takes no second sample.
    assert_eq!(r.update(), Ok(Some(0.2)));
    assert_eq!(r.get(COUNT), 2.0);
    // SAFETY: a live instance in Event Mode.
    assert_eq!(unsafe { fmi3EnterStepMode(r.inst) }, FMI3_OK);
    // A step that ends on the event reports it without returning early.
    let c = r.step(0.1, 0.1).unwrap();
    assert!(c.event_handling_needed && !c.early_return);
    // The independent variable reads as the FMU's time.
    assert_eq!(r.get(TIME_VR), 0.2);
}

#[test]
fn event_mode_without_early_return_refuses_a_step_past_the_sample() {
    let r = Run::new(true, false);
    assert_eq!(r.init(), FMI3_OK);
    assert_eq!(r.update(), Ok(Some(0.1)));
    // SAFETY: a live instance in Event Mode.
    unsafe { fmi3EnterStepMode(r.inst) };
    assert_eq!(r.step(0.0, 0.15), Err(FMI3_ERROR));
    assert!(
        last_error().contains("passes the sample at 0.1"),
        "{}",
        last_error()
    );
}

#[test]
fn a_master_that_skips_the_event_update_still_gets_every_sample() {
    let r = Run::new(true, true);
    assert_eq!(r.init(), FMI3_OK);
    // SAFETY: a live instance in Event Mode.
    unsafe { fmi3EnterStepMode(r.inst) };
    for k in 0..5 {
        let s = r.step(k as f64 * 0.1, 0.1).unwrap();
        assert!(s.event_handling_needed);
    }
    assert_eq!((r.get(COUNT), r.get(LAST)), (5.0, 0.4));
}

#[test]
fn plain_stepping_samples_every_communication_point_and_returns_early_after_one_period() {
    let r = Run::new(false, true);
    assert_eq!(r.init(), FMI3_OK);
    let s = r.step(0.0, 0.35).unwrap();
    assert!(s.early_return && !s.event_handling_needed);
    assert!((s.last_successful_time - 0.1).abs() < 1e-15);
    r.step(s.last_successful_time, 0.05).unwrap();
    assert_eq!(r.get(COUNT), 2.0);
    // Without early return the model's own check refuses the long step.
    let q = Run::new(false, false);
    assert_eq!(q.init(), FMI3_OK);
    assert_eq!(q.step(0.0, 0.35), Err(FMI3_ERROR));
    assert!(
        last_error().contains("exceeds the period"),
        "{}",
        last_error()
    );
}

#[test]
fn calls_outside_their_states_are_refused() {
    let r = Run::new(false, false);
    // SAFETY: a live instance; every call is one the state machine must refuse.
    unsafe {
        assert_eq!(fmi3ExitInitializationMode(r.inst), FMI3_ERROR);
    }
    let r = Run::new(false, false);
    assert_eq!(r.init(), FMI3_OK);
    // SAFETY: as above.
    unsafe {
        assert_eq!(fmi3EnterEventMode(r.inst), FMI3_ERROR, "no event mode");
        assert!(last_error().contains("eventModeUsed = false"));
    }
    let r = Run::new(true, false);
    assert_eq!(r.init(), FMI3_OK);
    assert_eq!(r.step(0.0, 0.1), Err(FMI3_ERROR), "DoStep in Event Mode");
    let r = Run::new(true, false);
    assert_eq!(r.init(), FMI3_OK);
    // SAFETY: a live instance in Event Mode.
    unsafe { fmi3EnterStepMode(r.inst) };
    assert_eq!(
        r.update(),
        Err(FMI3_ERROR),
        "UpdateDiscreteStates in Step Mode"
    );
    let r = Run::new(false, false);
    assert_eq!(r.init(), FMI3_OK);
    assert_eq!(r.set(K, f64::NAN), FMI3_ERROR);
    let r = Run::new(false, false);
    assert_eq!(r.init(), FMI3_OK);
    assert_eq!(r.set(K, 11.0), FMI3_ERROR);
    assert!(last_error().contains("outside its range"));
    let r = Run::new(false, false);
    assert_eq!(r.init(), FMI3_OK);
    assert_eq!(
        r.set(4, 0.2),
        FMI3_ERROR,
        "a fixed parameter after initialization"
    );
    let r = Run::new(false, false);
    assert_eq!(r.init(), FMI3_OK);
    let mut v = [0.0; 2];
    // SAFETY: two slots, nValues 3: refused before any access.
    assert_eq!(
        unsafe { fmi3GetFloat64(r.inst, [0u32, 1].as_ptr(), 2, v.as_mut_ptr(), 3) },
        FMI3_ERROR
    );
}

#[test]
fn a_wrong_token_or_a_missing_name_instantiates_nothing() {
    let name = CString::new("s").unwrap();
    let bad = CString::new("{0}").unwrap();
    // SAFETY: valid strings.
    let inst = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            bad.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(log),
            None,
        )
    };
    assert!(inst.is_null());
    assert!(last_error().contains("does not match"));
}

#[test]
fn fmu_states_round_trip_through_bytes_and_refuse_corruption() {
    let r = Run::new(true, true);
    assert_eq!(r.init(), FMI3_OK);
    r.set(K, 3.0);
    r.update().unwrap();
    let mut state: Fmi3FmuState = std::ptr::null_mut();
    let mut size = 0;
    // SAFETY: valid pointers throughout; the buffer has `size` bytes.
    unsafe {
        assert_eq!(fmi3GetFMUState(r.inst, &mut state), FMI3_OK);
        assert_eq!(
            fmi3SerializedFMUStateSize(r.inst, state, &mut size),
            FMI3_OK
        );
        let mut bytes = vec![0u8; size];
        assert_eq!(
            fmi3SerializeFMUState(r.inst, state, bytes.as_mut_ptr(), size),
            FMI3_OK
        );
        fmi3FreeFMUState(r.inst, &mut state);
        // Another instance in event mode resumes from the bytes: Event Mode, next event 0.1.
        let q = Run::new(true, true);
        let mut restored: Fmi3FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(q.inst, bytes.as_ptr(), size, &mut restored),
            FMI3_OK
        );
        assert_eq!(fmi3SetFMUState(q.inst, restored), FMI3_OK);
        assert_eq!((q.get(COUNT), q.get(HELD)), (1.0, 3.0));
        assert_eq!(q.update(), Ok(Some(0.1)), "no second sample at 0");
        assert_eq!(q.get(COUNT), 1.0);
        fmi3FreeFMUState(q.inst, &mut restored);
        let mut flipped = bytes.clone();
        flipped[30] ^= 1;
        let mut s: Fmi3FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(q.inst, flipped.as_ptr(), size, &mut s),
            FMI3_ERROR
        );
        assert!(last_error().contains("corrupted"), "{}", last_error());
        // A state saved in Event Mode does not restore into an instance without event mode.
        let plain = Run::new(false, false);
        let mut s: Fmi3FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(plain.inst, bytes.as_ptr(), size, &mut s),
            FMI3_OK
        );
        assert_eq!(fmi3SetFMUState(plain.inst, s), FMI3_ERROR);
        assert!(
            last_error().contains("eventModeUsed = false"),
            "{}",
            last_error()
        );
        fmi3FreeFMUState(plain.inst, &mut s);
    }
}
