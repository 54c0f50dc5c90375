//! Native C API: the controller of any registered model without an FMI master. See
//! `include/dobscc.h`. `dobscc_model_controller_new("servo", ...)` builds any registered model's
//! controller, `dobscc_controller_sample` takes its measurements as an array; the ACC-only
//! `dobscc_controller_new` / `dobscc_controller_step` of 0.2 remain.
//!
//! Every function catches panics and checks its pointers; errors are status codes, and the
//! message of the last error on a controller is available from `dobscc_last_error`.

use std::ffi::{CStr, CString, c_char, c_double, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};

use dobscc::StepOutput;
use dobscc::params::{InputSpec, set_by_name};
use dobscc::qp::clarabel::{ClarabelPersistent, ClarabelSolver};
use dobscc::qp::exact::ExactSolver;
use dobscc::qp::{CbfClfQp, QpSolver, QpStatus};
use dobscc::setup::{ControllerSetup, OUTPUTS, SampledController, check_inputs};

/// Status codes of the C API.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DobsccStatus {
    DobsccOk = 0,
    /// A required pointer was NULL.
    DobsccNullPointer = 1,
    /// Unknown parameter name, value out of range, or inconsistent parameters.
    DobsccInvalidParameter = 2,
    /// NaN or infinite measurement, or time not advancing.
    DobsccInvalidInput = 3,
    /// An internal error (a caught panic); the controller should be freed.
    DobsccInternalError = 4,
}

/// The result of one controller sample: the FMU's outputs (`clf` is the FMU's `V`, `certified`
/// its `precondition_ok`; a test holds the field order to the output table). Units are the
/// model's (ACC: N, kg, m; servo: N.m, N.m, rad).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DobsccStepResult {
    /// Applied input u = u_bar + k_d d_hat, to hold until the next sample.
    pub u: c_double,
    /// Nominal QP input.
    pub u_bar: c_double,
    /// Disturbance estimate.
    pub d_hat: c_double,
    /// Barrier h.
    pub h: c_double,
    /// h_e = h - beta e_bar^2 / 2.
    pub h_e: c_double,
    /// CLF V.
    pub clf: c_double,
    /// CLF slack.
    pub delta: c_double,
    /// Mode 2: effective margin phi of (21) at the chosen input.
    pub phi: c_double,
    /// Certified bound on |d - d_hat|.
    pub e_bound: c_double,
    /// 0 = QP solved, 1 = no certified input and fallback applied.
    pub qp_status: c_int,
    /// Mode 2: psi, the certified lower bound on h' + beta_c h over the hold.
    pub psi: c_double,
    /// 1 while the run is certified from its first sample (as the FMU's precondition_ok).
    pub certified: c_int,
    /// Mode 2: lower bound on the barrier the certificate keeps, at the sample (h otherwise).
    pub h_cert: c_double,
    /// Mode 2: the set this sample certifies: 2 = h, 1 = the collision barrier h_c, 0 = none.
    pub certified_set: c_int,
    /// The collision barrier h_c at the sample (h <= h_c).
    pub h_c: c_double,
    /// Time since the exogenous source (the lead) last changed, or since the first sample.
    pub since_change: c_double,
}

/// The controller of one registered model, its parameter table and measurements erased.
pub trait AnyController: Send {
    fn step(&mut self, t: f64, measured: &[f64]) -> Result<StepOutput, String>;
    fn reset(&mut self);
    fn parameter(&self, name: &str) -> Option<f64>;
    fn inputs(&self) -> &'static [InputSpec];
}

struct Erased<S: ControllerSetup> {
    params: S::Params,
    controller: S::Controller,
}

impl<S: ControllerSetup> AnyController for Erased<S> {
    fn step(&mut self, t: f64, measured: &[f64]) -> Result<StepOutput, String> {
        check_inputs(S::inputs(), measured)?;
        self.controller.step(t, measured).map_err(|e| e.to_string())
    }
    fn reset(&mut self) {
        self.controller.reset()
    }
    fn parameter(&self, name: &str) -> Option<f64> {
        S::params()
            .iter()
            .find(|p| p.name == name)
            .map(|p| (p.get)(&self.params))
    }
    fn inputs(&self) -> &'static [InputSpec] {
        S::inputs()
    }
}

/// Builds the controller of setup `S` from (name, value) pairs over its defaults.
pub type Constructor =
    fn(&[(String, f64)]) -> Result<Box<dyn AnyController>, (DobsccStatus, String)>;

/// The [`Constructor`] of setup `S` (listed by the library's model registration).
pub fn construct<S: ControllerSetup>(
    pairs: &[(String, f64)],
) -> Result<Box<dyn AnyController>, (DobsccStatus, String)> {
    let mut params = S::Params::default();
    for (name, value) in pairs {
        set_by_name(S::params(), &mut params, name, *value)
            .map_err(|e| (DobsccStatus::DobsccInvalidParameter, e.to_string()))?;
    }
    let controller =
        S::build(&params).map_err(|e| (DobsccStatus::DobsccInvalidParameter, e.to_string()))?;
    Ok(Box::new(Erased::<S> { params, controller }))
}

/// A controller (opaque).
pub struct DobsccController {
    controller: Box<dyn AnyController>,
    /// NUL-terminated names of the measurements, for `dobscc_controller_input_name`.
    input_names: Vec<CString>,
    last: Option<StepOutput>,
    last_error: CString,
}

fn guard(f: impl FnOnce() -> DobsccStatus) -> DobsccStatus {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(DobsccStatus::DobsccInternalError)
}

fn write_message(buf: *mut c_char, len: usize, msg: &str) {
    if buf.is_null() || len == 0 {
        return;
    }
    let bytes = msg.as_bytes();
    let n = bytes.len().min(len - 1);
    // SAFETY: the caller gives a buffer of `len` bytes; we write n + 1 <= len bytes.
    unsafe {
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf as *mut u8, n);
        *buf.add(n) = 0;
    }
}

/// Creates a controller of `model` ("acc", "servo": see `dobscc_model_name`) from `n`
/// (name, value) pairs over its defaults (names as the FMU parameters). On error returns a
/// status, writes a message into `err` (`err_len` bytes, may be NULL) and leaves `*out` NULL.
///
/// # Safety
/// `model` is NULL or NUL-terminated; `names` and `values` point to `n` elements (or are NULL
/// with `n == 0`); each name is a NUL-terminated string; `out` is a valid pointer; `err` is NULL
/// or holds `err_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_model_controller_new(
    model: *const c_char,
    names: *const *const c_char,
    values: *const c_double,
    n: usize,
    out: *mut *mut DobsccController,
    err: *mut c_char,
    err_len: usize,
) -> DobsccStatus {
    guard(|| {
        if model.is_null() {
            write_message(err, err_len, "NULL model name");
            return DobsccStatus::DobsccNullPointer;
        }
        // SAFETY: `model` is NUL-terminated.
        let model = unsafe { CStr::from_ptr(model) }.to_string_lossy();
        // SAFETY: the remaining arguments are as `create` requires.
        unsafe { create(&model, names, values, n, out, err, err_len) }
    })
}

/// # Safety
/// As [`dobscc_model_controller_new`].
unsafe fn create(
    model: &str,
    names: *const *const c_char,
    values: *const c_double,
    n: usize,
    out: *mut *mut DobsccController,
    err: *mut c_char,
    err_len: usize,
) -> DobsccStatus {
    if out.is_null() || (n > 0 && (names.is_null() || values.is_null())) {
        write_message(err, err_len, "NULL pointer argument");
        return DobsccStatus::DobsccNullPointer;
    }
    // SAFETY: `out` is valid (checked non-NULL).
    unsafe { *out = std::ptr::null_mut() };
    let Some((_, construct)) = crate::CONTROLLERS.iter().find(|(m, _)| *m == model) else {
        let known: Vec<&str> = crate::CONTROLLERS.iter().map(|(m, _)| *m).collect();
        write_message(
            err,
            err_len,
            &format!("unknown model '{model}' (models: {})", known.join(", ")),
        );
        return DobsccStatus::DobsccInvalidParameter;
    };
    let mut pairs = Vec::with_capacity(n.min(1024));
    for i in 0..n {
        // SAFETY: `names` and `values` hold n elements.
        let (name_ptr, value) = unsafe { (*names.add(i), *values.add(i)) };
        if name_ptr.is_null() {
            write_message(err, err_len, "NULL parameter name");
            return DobsccStatus::DobsccNullPointer;
        }
        // SAFETY: each name is NUL-terminated.
        let name = unsafe { CStr::from_ptr(name_ptr) }.to_string_lossy();
        pairs.push((name.into_owned(), value));
    }
    match construct(&pairs) {
        Ok(controller) => {
            let input_names = controller
                .inputs()
                .iter()
                .map(|s| CString::new(s.name).unwrap_or_default())
                .collect();
            let c = Box::new(DobsccController {
                controller,
                input_names,
                last: None,
                last_error: CString::default(),
            });
            // SAFETY: `out` is valid.
            unsafe { *out = Box::into_raw(c) };
            DobsccStatus::DobsccOk
        }
        Err((status, e)) => {
            write_message(err, err_len, &e);
            status
        }
    }
}

/// Creates an ACC controller (model "acc") from `n` (name, value) pairs over its defaults
/// (names as the FMU parameters, e.g. "T_s", "mode", "c_a"). On error returns a status, writes
/// a message into `err` (`err_len` bytes, may be NULL) and leaves `*out` NULL.
///
/// # Safety
/// `names` and `values` point to `n` elements (or are NULL with `n == 0`); each name is a
/// NUL-terminated string; `out` is a valid pointer; `err` is NULL or holds `err_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_controller_new(
    names: *const *const c_char,
    values: *const c_double,
    n: usize,
    out: *mut *mut DobsccController,
    err: *mut c_char,
    err_len: usize,
) -> DobsccStatus {
    // SAFETY: the caller's guarantees are those `create` needs.
    guard(|| unsafe { create("acc", names, values, n, out, err, err_len) })
}

fn result_of(o: &StepOutput) -> DobsccStepResult {
    DobsccStepResult {
        u: o.u,
        u_bar: o.u_bar,
        d_hat: o.d_hat,
        h: o.h,
        h_e: o.h_e,
        clf: o.clf,
        delta: o.delta,
        phi: o.phi,
        e_bound: o.e_bound,
        qp_status: (o.qp_status != QpStatus::Solved) as c_int,
        psi: o.psi,
        certified: o.certified as c_int,
        h_cert: o.h_cert,
        certified_set: o.certified_set as c_int,
        h_c: o.h_c,
        since_change: o.since_exo_change,
    }
}

/// One sample at time `t` (s) with the `n` measurements of the controller's model, in the order
/// of `dobscc_controller_input_name` (ACC: v, z, v_l; servo: theta, theta_dot). Writes the result
/// into `*result`.
///
/// # Safety
/// `controller` is NULL or from a `*_new` function; `measured` points to `n` numbers (or is NULL
/// with n = 0); `result` is NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_controller_sample(
    controller: *mut DobsccController,
    t: c_double,
    measured: *const c_double,
    n: usize,
    result: *mut DobsccStepResult,
) -> DobsccStatus {
    guard(|| {
        if controller.is_null() || result.is_null() || (n > 0 && measured.is_null()) {
            return DobsccStatus::DobsccNullPointer;
        }
        // SAFETY: non-NULL pointers from a *_new function and the caller.
        let (c, result) = unsafe { (&mut *controller, &mut *result) };
        if n != c.controller.inputs().len() {
            let msg = format!(
                "{n} measurements given, the model takes {}",
                c.controller.inputs().len()
            );
            c.last_error = CString::new(msg).unwrap_or_default();
            return DobsccStatus::DobsccInvalidInput;
        }
        // SAFETY: `measured` holds n numbers (n matches the model, at most a handful).
        let y = if n == 0 {
            &[][..]
        } else {
            unsafe { std::slice::from_raw_parts(measured, n) }
        };
        match c.controller.step(t, y) {
            Ok(o) => {
                *result = result_of(&o);
                c.last = Some(o);
                DobsccStatus::DobsccOk
            }
            Err(e) => {
                c.last_error = CString::new(e).unwrap_or_default();
                DobsccStatus::DobsccInvalidInput
            }
        }
    })
}

/// Number of measurements the controller takes.
///
/// # Safety
/// `controller` is NULL (gives 0) or from a `*_new` function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_controller_input_count(
    controller: *const DobsccController,
) -> usize {
    if controller.is_null() {
        return 0;
    }
    // SAFETY: non-NULL pointer from a *_new function.
    unsafe { (*controller).controller.inputs().len() }
}

/// Name of measurement `i` (NULL when out of range), valid while the controller lives.
///
/// # Safety
/// `controller` is NULL (gives NULL) or from a `*_new` function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_controller_input_name(
    controller: *const DobsccController,
    i: usize,
) -> *const c_char {
    if controller.is_null() {
        return std::ptr::null();
    }
    // SAFETY: non-NULL pointer from a *_new function.
    let names = unsafe { &(*controller).input_names };
    names.get(i).map_or(std::ptr::null(), |c| c.as_ptr())
}

/// NUL-terminated output and model names.
static OUTPUT_NAMES: std::sync::LazyLock<Vec<CString>> = std::sync::LazyLock::new(|| {
    OUTPUTS
        .iter()
        .map(|o| CString::new(o.name).unwrap_or_default())
        .collect()
});
static MODEL_NAMES: std::sync::LazyLock<Vec<CString>> = std::sync::LazyLock::new(|| {
    crate::CONTROLLERS
        .iter()
        .map(|(m, _)| CString::new(*m).unwrap_or_default())
        .collect()
});

/// Number of outputs of a sample (the FMU's outputs, in their order).
#[unsafe(no_mangle)]
pub extern "C" fn dobscc_output_count() -> usize {
    OUTPUTS.len()
}

/// Name of output `i` as in the FMU (u, u_bar, d_hat, h, ...), NULL when out of range.
#[unsafe(no_mangle)]
pub extern "C" fn dobscc_output_name(i: usize) -> *const c_char {
    OUTPUT_NAMES.get(i).map_or(std::ptr::null(), |c| c.as_ptr())
}

/// Number of registered models.
#[unsafe(no_mangle)]
pub extern "C" fn dobscc_model_count() -> usize {
    crate::CONTROLLERS.len()
}

/// Name of registered model `i` ("acc", "servo"), NULL when out of range.
#[unsafe(no_mangle)]
pub extern "C" fn dobscc_model_name(i: usize) -> *const c_char {
    MODEL_NAMES.get(i).map_or(std::ptr::null(), |c| c.as_ptr())
}

/// The outputs of the last sample, in `dobscc_output_name` order, into `values` (`n` slots;
/// at most `dobscc_output_count()` are written).
///
/// # Safety
/// `controller` is NULL or from a `*_new` function; `values` is NULL or holds `n` numbers.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_controller_outputs(
    controller: *const DobsccController,
    values: *mut c_double,
    n: usize,
) -> DobsccStatus {
    guard(|| {
        if controller.is_null() || (n > 0 && values.is_null()) {
            return DobsccStatus::DobsccNullPointer;
        }
        // SAFETY: non-NULL pointer from a *_new function.
        let c = unsafe { &*controller };
        let Some(o) = c.last else {
            return DobsccStatus::DobsccInvalidInput;
        };
        for (i, spec) in OUTPUTS.iter().take(n).enumerate() {
            // SAFETY: `values` holds n numbers and i < n.
            unsafe { *values.add(i) = (spec.get)(&o) };
        }
        DobsccStatus::DobsccOk
    })
}

/// One ACC sample at time `t` (s) with measured speed `v` (m/s), gap `z` (m) and lead speed
/// `v_l` (m/s): `dobscc_controller_sample` with three measurements.
///
/// # Safety
/// `controller` is NULL or was returned by `dobscc_controller_new`; `result` is NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_controller_step(
    controller: *mut DobsccController,
    t: c_double,
    v: c_double,
    z: c_double,
    v_l: c_double,
    result: *mut DobsccStepResult,
) -> DobsccStatus {
    // The ACC's measurements, the same lead as at the last sample (lead_changed = 0).
    let y = [v, z, v_l, 0.0];
    // SAFETY: `y` holds 4 numbers; the other pointers are the caller's.
    unsafe { dobscc_controller_sample(controller, t, y.as_ptr(), y.len(), result) }
}

/// Back to the state before the first sample (same parameters).
///
/// # Safety
/// `controller` is NULL or was returned by `dobscc_controller_new`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_controller_reset(
    controller: *mut DobsccController,
) -> DobsccStatus {
    guard(|| {
        if controller.is_null() {
            return DobsccStatus::DobsccNullPointer;
        }
        // SAFETY: non-NULL pointer from dobscc_controller_new.
        let c = unsafe { &mut *controller };
        c.controller.reset();
        c.last = None;
        c.last_error = CString::default();
        DobsccStatus::DobsccOk
    })
}

/// Reads a parameter's current value by name.
///
/// # Safety
/// `controller` is NULL or from `dobscc_controller_new`; `name` is NULL or NUL-terminated;
/// `value` is NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_controller_get_parameter(
    controller: *const DobsccController,
    name: *const c_char,
    value: *mut c_double,
) -> DobsccStatus {
    guard(|| {
        if controller.is_null() || name.is_null() || value.is_null() {
            return DobsccStatus::DobsccNullPointer;
        }
        // SAFETY: non-NULL pointers checked above.
        let (c, name) = unsafe { (&*controller, CStr::from_ptr(name).to_string_lossy()) };
        match c.controller.parameter(&name) {
            Some(v) => {
                // SAFETY: `value` is valid.
                unsafe { *value = v };
                DobsccStatus::DobsccOk
            }
            None => DobsccStatus::DobsccInvalidParameter,
        }
    })
}

/// The message of the last failed call on this controller ("" if none). Valid until the next
/// call on the controller.
///
/// # Safety
/// `controller` is NULL or from `dobscc_controller_new`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_last_error(controller: *const DobsccController) -> *const c_char {
    if controller.is_null() {
        return c"NULL controller".as_ptr();
    }
    // SAFETY: non-NULL pointer from dobscc_controller_new.
    unsafe { (*controller).last_error.as_ptr() }
}

/// Frees a controller; NULL is a no-op.
///
/// # Safety
/// `controller` is NULL or from `dobscc_controller_new`, freed once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_controller_free(controller: *mut DobsccController) {
    if controller.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: from Box::into_raw in dobscc_controller_new, freed once.
        drop(unsafe { Box::from_raw(controller) });
    }));
}

/// One instance of the QP (17)/(29): minimise `h_weight (u - u_ref)^2 + mu delta^2` subject to
/// `cbf_a u >= cbf_b` (CBF; `cbf_b = -inf` leaves it out), `clf_a u - delta <= clf_b` (CLF with
/// slack) and `u_lo <= u <= u_hi`. What the controller solves at every sample, for solving
/// recorded instances (the peer benchmark) or a QP of one's own.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DobsccQp {
    pub h_weight: c_double,
    pub u_ref: c_double,
    pub mu: c_double,
    pub cbf_a: c_double,
    pub cbf_b: c_double,
    pub clf_a: c_double,
    pub clf_b: c_double,
    pub u_lo: c_double,
    pub u_hi: c_double,
}

/// The QP solvers of `dobscc_qp_solver_new`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DobsccQpSolverKind {
    /// The closed form the controller uses.
    DobsccQpExact = 0,
    /// Clarabel, a new problem per call.
    DobsccQpClarabel = 1,
    /// Clarabel set up once and updated per call.
    DobsccQpClarabelUpdated = 2,
}

/// A QP solver (opaque).
pub struct DobsccQpSolver {
    solver: Box<dyn QpSolver + Send>,
}

/// Creates a QP solver: `kind` one of `DobsccQpSolverKind`, `input_scale` (> 0, finite) the
/// scale of u inside Clarabel (m g for the ACC), `tolerance` Clarabel's gap and feasibility
/// tolerance in [1e-14, 1e-3] (ignored by the exact solver).
///
/// # Safety
/// `out` is NULL or a valid pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_qp_solver_new(
    kind: c_int,
    input_scale: c_double,
    tolerance: c_double,
    out: *mut *mut DobsccQpSolver,
) -> DobsccStatus {
    guard(|| {
        if out.is_null() {
            return DobsccStatus::DobsccNullPointer;
        }
        // SAFETY: `out` is valid (checked non-NULL).
        unsafe { *out = std::ptr::null_mut() };
        if !(input_scale.is_finite() && input_scale > 0.0 && (1e-14..=1e-3).contains(&tolerance)) {
            return DobsccStatus::DobsccInvalidParameter;
        }
        let solver: Box<dyn QpSolver + Send> = match kind {
            0 => Box::new(ExactSolver),
            1 => Box::new(ClarabelSolver::new(input_scale).with_tolerance(tolerance)),
            2 => Box::new(ClarabelPersistent::new(input_scale).with_tolerance(tolerance)),
            _ => return DobsccStatus::DobsccInvalidParameter,
        };
        // SAFETY: `out` is valid.
        unsafe { *out = Box::into_raw(Box::new(DobsccQpSolver { solver })) };
        DobsccStatus::DobsccOk
    })
}

/// Solves one QP: writes the optimal `u` and `delta` and the QP status (0 solved, 1 infeasible,
/// 2 the solver failed; then `u` and `delta` are NaN). A NaN field, an infinite one other than
/// `cbf_b = -inf`, `h_weight <= 0`, `mu <= 0` or `u_lo > u_hi` is `DobsccInvalidInput`.
///
/// # Safety
/// `solver` is NULL or from `dobscc_qp_solver_new`; `qp`, `u`, `delta` and `status` are NULL or
/// valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_qp_solve(
    solver: *mut DobsccQpSolver,
    qp: *const DobsccQp,
    u: *mut c_double,
    delta: *mut c_double,
    status: *mut c_int,
) -> DobsccStatus {
    guard(|| {
        if solver.is_null() || qp.is_null() || u.is_null() || delta.is_null() || status.is_null() {
            return DobsccStatus::DobsccNullPointer;
        }
        // SAFETY: non-NULL pointers checked above, from the caller.
        let (s, q) = unsafe { (&mut *solver, *qp) };
        let finite = [
            q.h_weight, q.u_ref, q.mu, q.cbf_a, q.clf_a, q.clf_b, q.u_lo, q.u_hi,
        ]
        .iter()
        .all(|v| v.is_finite())
            && (q.cbf_b.is_finite() || q.cbf_b == f64::NEG_INFINITY);
        if !(finite && q.h_weight > 0.0 && q.mu > 0.0 && q.u_lo <= q.u_hi) {
            return DobsccStatus::DobsccInvalidInput;
        }
        let sol = s.solver.solve(&CbfClfQp {
            h_weight: q.h_weight,
            u_ref: q.u_ref,
            mu: q.mu,
            cbf_a: q.cbf_a,
            cbf_b: q.cbf_b,
            clf_a: q.clf_a,
            clf_b: q.clf_b,
            u_lo: q.u_lo,
            u_hi: q.u_hi,
        });
        // SAFETY: the output pointers are valid.
        unsafe {
            *u = sol.u;
            *delta = sol.delta;
            *status = match sol.status {
                QpStatus::Solved => 0,
                QpStatus::Infeasible => 1,
                QpStatus::Failed => 2,
            };
        }
        DobsccStatus::DobsccOk
    })
}

/// Frees a QP solver; NULL is a no-op.
///
/// # Safety
/// `solver` is NULL or from `dobscc_qp_solver_new`, freed once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dobscc_qp_solver_free(solver: *mut DobsccQpSolver) {
    if solver.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: from Box::into_raw in dobscc_qp_solver_new, freed once.
        drop(unsafe { Box::from_raw(solver) });
    }));
}
