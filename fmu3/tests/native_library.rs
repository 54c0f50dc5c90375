//! The FMI 3.0 library as C sees it: every function of fmi3Functions.h exported, and random
//! call sequences (tests/c/fmi3_fuzz.c) against every registered model.

use std::path::PathBuf;

#[path = "../../fmu/tests/support/native.rs"]
mod native;

/// The FMI 3.0 cdylib of this profile (rebuilt once per test process).
fn library() -> PathBuf {
    static LIB: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    LIB.get_or_init(|| native::library("dobscc-fmu3", "libdobscc_fmu3.so"))
        .clone()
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
    let exported = native::exported_symbols(&library());
    for f in FMI3_FUNCTIONS {
        assert!(exported.iter().any(|e| e == f), "{f} is not exported");
    }
    let fmi: Vec<&String> = exported
        .iter()
        .filter(|s| s.starts_with("fmi2") || s.starts_with("fmi3"))
        .collect();
    assert_eq!(fmi.len(), FMI3_FUNCTIONS.len(), "{fmi:?}");
}

#[test]
fn random_fmi3_call_sequences_for_every_registered_model() {
    let models: Vec<_> = dobscc_fmu3::registry()
        .iter()
        .map(|e| (e.identifier.to_string(), (e.token)(), (e.files.signature)()))
        .collect();
    native::fuzz_every_model("fmi3_fuzz", &library(), &models);
}
