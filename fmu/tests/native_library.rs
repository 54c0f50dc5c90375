//! The shared library as C sees it: the 34 fmi2 symbols, and a C99 program using the generated
//! header (compiled with -Wall -Wextra -Werror) that runs the ACC closed loop and its error paths.

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "support/native.rs"]
mod native;

/// The FMI 2.0 cdylib of this profile (rebuilt once per test process).
fn library() -> PathBuf {
    static LIB: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    LIB.get_or_init(|| native::library("dobscc-fmu", "libdobscc_fmu.so"))
        .clone()
}

const FMI2_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

#[test]
fn library_exports_all_34_fmi2_functions() {
    let exported = native::exported_symbols(&library());
    for f in FMI2_FUNCTIONS {
        assert!(exported.iter().any(|e| e == f), "{f} is not exported");
    }
    for f in [
        "dobscc_controller_new",
        "dobscc_controller_step",
        "dobscc_controller_free",
        "dobscc_model_controller_new",
        "dobscc_controller_sample",
        "dobscc_controller_outputs",
        "dobscc_output_name",
        "dobscc_model_name",
        "dobscc_qp_solver_new",
        "dobscc_qp_solve",
        "dobscc_qp_solver_free",
    ] {
        assert!(exported.iter().any(|e| e == f), "{f} is not exported");
    }
}

/// Compiles `tests/c/<program>.c` against the header, runs it, and returns its stdout.
fn run_c_program(program: &str) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let lib = library();
    let exe = std::env::temp_dir().join(format!("dobscc-c-{program}-{}", std::process::id()));
    let status = Command::new("gcc")
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-O2",
            "-I",
        ])
        .arg(root.join("include"))
        .arg(root.join(format!("tests/c/{program}.c")))
        .arg("-o")
        .arg(&exe)
        .arg("-L")
        .arg(lib.parent().unwrap())
        .args(["-ldobscc_fmu", "-lm"])
        .status()
        .expect("gcc runs");
    assert!(status.success(), "gcc failed on {program}.c");
    let out = Command::new(&exe)
        .env("LD_LIBRARY_PATH", lib.parent().unwrap())
        .output()
        .expect("program runs");
    std::fs::remove_file(&exe).ok();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{program} failed:\n{stdout}\n{stderr}"
    );
    assert!(stdout.contains(" 0 failures"), "{stdout}");
    stdout
}

#[test]
fn c99_program_runs_the_acc_closed_loop_through_the_header() {
    run_c_program("acc_closed_loop");
}

#[test]
fn c99_program_runs_the_servo_through_the_model_generic_api() {
    run_c_program("servo_closed_loop");
}

#[test]
fn c99_program_runs_the_acc_through_a_powertrain_with_a_dead_time() {
    run_c_program("acc_lag_closed_loop");
}

#[test]
fn c99_program_solves_qps_with_every_solver_and_refuses_bad_arguments() {
    run_c_program("qp_solve");
}

#[test]
fn random_fmi_call_sequences_for_every_registered_model() {
    let models: Vec<_> = dobscc_fmu::registry()
        .iter()
        .map(|e| (e.identifier.to_string(), (e.guid)(), (e.signature)()))
        .collect();
    native::fuzz_every_model("fmi_fuzz", &library(), &models);
}
