//! Native C API: the ACC controller without an FMI master. See `include/dobscc.h`.
//!
//! Every function catches panics and checks its pointers; errors are status codes, and the
//! message of the last error on a controller is available from `dobscc_last_error`.

use std::ffi::{CStr, CString, c_char, c_double, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};

use dobscc::params::{
    AccController, AccControllerParams, CONTROLLER_PARAMS, check_measurements, set_by_name,
};
use dobscc::qp::QpStatus;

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

/// The result of one controller sample.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DobsccStepResult {
    /// Applied force u = u_bar + k_d d_hat (N), to hold until the next sample.
    pub u: c_double,
    /// Nominal QP input (N).
    pub u_bar: c_double,
    /// Disturbance estimate (units of dtheta).
    pub d_hat: c_double,
    /// Barrier h (m).
    pub h: c_double,
    /// h_e = h - beta e_bar^2 / 2 (m).
    pub h_e: c_double,
    /// CLF V (m^2/s^2).
    pub clf: c_double,
    /// CLF slack.
    pub delta: c_double,
    /// Mode 2: effective margin phi of (21) at the chosen input (m/s).
    pub phi: c_double,
    /// Certified bound on |d - d_hat|.
    pub e_bound: c_double,
    /// 0 = QP solved, 1 = no certified input and fallback applied.
    pub qp_status: c_int,
    /// Mode 2: psi, the certified lower bound on h' + beta_c h over the hold (m/s).
    pub psi: c_double,
    /// 1 while the run is certified from its first sample (as the FMU's precondition_ok).
    pub certified: c_int,
}

/// An ACC controller (opaque).
pub struct DobsccController {
    params: AccControllerParams,
    controller: AccController,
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

/// Creates a controller from `n` (name, value) pairs over the paper's defaults (names as the
/// FMU parameters, e.g. "T_s", "mode", "c_a"). On error returns a status, writes a message into
/// `err` (`err_len` bytes, may be NULL) and leaves `*out` NULL.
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
    guard(|| {
        if out.is_null() || (n > 0 && (names.is_null() || values.is_null())) {
            write_message(err, err_len, "NULL pointer argument");
            return DobsccStatus::DobsccNullPointer;
        }
        // SAFETY: `out` is valid (checked non-NULL).
        unsafe { *out = std::ptr::null_mut() };
        let mut params = AccControllerParams::default();
        for i in 0..n {
            // SAFETY: `names` and `values` hold n elements.
            let (name_ptr, value) = unsafe { (*names.add(i), *values.add(i)) };
            if name_ptr.is_null() {
                write_message(err, err_len, "NULL parameter name");
                return DobsccStatus::DobsccNullPointer;
            }
            // SAFETY: each name is NUL-terminated.
            let name = unsafe { CStr::from_ptr(name_ptr) }.to_string_lossy();
            if let Err(e) = set_by_name(CONTROLLER_PARAMS, &mut params, &name, value) {
                write_message(err, err_len, &e);
                return DobsccStatus::DobsccInvalidParameter;
            }
        }
        match params.build() {
            Ok(controller) => {
                let c = Box::new(DobsccController {
                    params,
                    controller,
                    last_error: CString::default(),
                });
                // SAFETY: `out` is valid.
                unsafe { *out = Box::into_raw(c) };
                DobsccStatus::DobsccOk
            }
            Err(e) => {
                write_message(err, err_len, &e.to_string());
                DobsccStatus::DobsccInvalidParameter
            }
        }
    })
}

/// One sample at time `t` (s) with measured speed `v` (m/s), gap `z` (m) and lead speed `v_l`
/// (m/s). Writes the result into `*result`.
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
    guard(|| {
        if controller.is_null() || result.is_null() {
            return DobsccStatus::DobsccNullPointer;
        }
        // SAFETY: non-NULL pointers from dobscc_controller_new and the caller.
        let (c, result) = unsafe { (&mut *controller, &mut *result) };
        let stepped = check_measurements([v, z, v_l])
            .and_then(|()| c.controller.step(t, v, z, v_l).map_err(|e| e.to_string()));
        match stepped {
            Ok(o) => {
                *result = DobsccStepResult {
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
                };
                DobsccStatus::DobsccOk
            }
            Err(e) => {
                c.last_error = CString::new(e).unwrap_or_default();
                DobsccStatus::DobsccInvalidInput
            }
        }
    })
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
        match CONTROLLER_PARAMS.iter().find(|p| p.name == name) {
            Some(p) => {
                // SAFETY: `value` is valid.
                unsafe { *value = (p.get)(&c.params) };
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
