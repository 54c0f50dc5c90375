//! The FMI 3.0 library as C sees it: every function of fmi3Functions.h exported, and random
//! call sequences (tests/c/fmi3_fuzz.c) against every registered model.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The cdylib of this profile, rebuilt first: `cargo test` links the rlib and leaves the cdylib
/// as it was.
fn library() -> PathBuf {
    static BUILD: std::sync::Once = std::sync::Once::new();
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().parent().unwrap();
    BUILD.call_once(|| {
        let mut cmd = Command::new(env!("CARGO"));
        cmd.args(["build", "--quiet", "-p", "dobscc-fmu3", "--lib"]);
        if dir.ends_with("release") {
            cmd.arg("--release");
        }
        assert!(
            cmd.status().expect("cargo runs").success(),
            "building the cdylib failed"
        );
    });
    let lib = dir.join("libdobscc_fmu3.so");
    assert!(lib.exists(), "{} not built", lib.display());
    lib
}

/// Every function fmi3Functions.h declares (FMI 3.0.2).
const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

#[test]
fn every_fmi3_function_is_exported_and_no_fmi2_one() {
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(library())
        .output()
        .expect("nm runs (binutils)");
    let text = String::from_utf8_lossy(&out.stdout);
    let exported: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2))
        .collect();
    for f in FMI3_FUNCTIONS {
        assert!(exported.contains(&f), "{f} is not exported");
    }
    let fmi: Vec<&&str> = exported
        .iter()
        .filter(|s| s.starts_with("fmi2") || s.starts_with("fmi3"))
        .collect();
    assert_eq!(fmi.len(), FMI3_FUNCTIONS.len(), "{fmi:?}");
}

/// Calls per model of the seeded fuzz run (`DOBSCC_FUZZ_CALLS` overrides; `scripts/fuzz` runs
/// a million under AddressSanitizer where the toolchain allows).
fn fuzz_calls() -> String {
    std::env::var("DOBSCC_FUZZ_CALLS").unwrap_or_else(|_| "100000".into())
}

#[test]
fn random_fmi3_call_sequences_for_every_registered_model() {
    let lib = library();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let out = std::env::temp_dir().join(format!("dobscc-fmi3-fuzz-{}", std::process::id()));
    let status = Command::new("gcc")
        .args(["-std=c99", "-O1", "-g", "-Wall", "-Wextra", "-Werror"])
        .arg(root.join("tests/c/fmi3_fuzz.c"))
        .arg("-o")
        .arg(&out)
        .args(["-ldl", "-lm"])
        .status()
        .expect("gcc runs");
    assert!(status.success(), "fmi3_fuzz.c does not compile");
    for entry in dobscc_fmu3::registry() {
        for seed in ["1", "2"] {
            let run = Command::new(&out)
                .arg(&lib)
                .arg((entry.token)())
                .arg((entry.files.signature)())
                .arg(fuzz_calls())
                .arg(seed)
                .output()
                .expect("fmi3_fuzz runs");
            let text = String::from_utf8_lossy(&run.stdout);
            let err = String::from_utf8_lossy(&run.stderr);
            assert!(
                run.status.success(),
                "{} seed {seed}: {:?}\n{text}{err}",
                entry.identifier,
                run.status
            );
            assert!(text.contains("calls"), "{text}");
            assert!(
                err.is_empty(),
                "{}: nothing on stderr: {err}",
                entry.identifier
            );
            println!("{} seed {seed}: {text}", entry.identifier);
        }
    }
    let _ = std::fs::remove_file(out);
}
