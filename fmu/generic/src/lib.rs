//! The two generic FMUs: [`controller::ControllerFmu`] over any controller setup and
//! [`plant::PlantFmu`] over any plant; the control math and the models come from `dobscc`, the
//! version-neutral FMU vocabulary from `fmu-core`. A shared library exports them with
//! `fmi2::export_models!(ControllerFmu<MySetup>, PlantFmu<MyPlant>);`.

// `!(x > 0.0)` is how this crate rejects NaN together with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod controller;
pub mod plant;

use dobscc::params::ParamSpec;

use dobscc::setup::SetupInfo;
use fmu_core::{Causality, Kind, ModelInfo, Variability, Variable, VariableMeta};

/// The FMI identity of a setup: its name is the model name and the library's identifier.
pub fn model_info(
    i: &SetupInfo,
    log_categories: [&'static str; 4],
    max_step: Option<f64>,
) -> ModelInfo {
    ModelInfo {
        log_categories,
        max_step,
        ..ModelInfo::new(
            i.name,
            i.description,
            env!("CARGO_PKG_VERSION"),
            (i.default_stop, i.default_step),
        )
    }
}

/// An FMI parameter from a `dobscc` parameter spec; `on_set` marks the model for rebuilding.
pub fn parameter<M: 'static, S: 'static>(
    spec: &'static ParamSpec<S>,
    defaults: &S,
    params: fn(&M) -> &S,
    params_mut: fn(&mut M) -> &mut S,
    on_set: fn(&mut M),
) -> Variable<M> {
    Variable {
        meta: VariableMeta {
            name: spec.name.to_string(),
            kind: if spec.integer {
                Kind::Integer
            } else {
                Kind::Real
            },
            causality: Causality::Parameter,
            variability: if spec.tunable {
                Variability::Tunable
            } else {
                Variability::Fixed
            },
            unit: spec.unit,
            description: spec.description.to_string(),
            min: spec.min,
            max: spec.max,
            start: Some((spec.get)(defaults)),
            depends_on: Vec::new(),
        },
        get: Box::new(move |m| (spec.get)(params(m))),
        set: Some(Box::new(move |m, v| {
            (spec.set)(params_mut(m), v);
            on_set(m);
        })),
        check: Some(Box::new(move |v| Ok(spec.check(v)?))),
    }
}

/// An output (continuous Real or discrete Integer) read with `get`.
pub fn output<M: 'static>(
    name: &str,
    kind: Kind,
    unit: &'static str,
    description: &str,
    depends_on: Vec<&'static str>,
    get: impl Fn(&M) -> f64 + Send + Sync + 'static,
) -> Variable<M> {
    Variable {
        meta: VariableMeta {
            name: name.to_string(),
            kind,
            causality: Causality::Output,
            variability: if kind == Kind::Real {
                Variability::Continuous
            } else {
                Variability::Discrete
            },
            unit,
            description: description.to_string(),
            min: None,
            max: None,
            start: None,
            depends_on,
        },
        get: Box::new(get),
        set: None,
        check: None,
    }
}

/// A continuous Real input.
pub fn input<M: 'static>(
    name: &str,
    unit: &'static str,
    description: &str,
    start: f64,
    get: impl Fn(&M) -> f64 + Send + Sync + 'static,
    set: impl Fn(&mut M, f64) + Send + Sync + 'static,
) -> Variable<M> {
    Variable {
        meta: VariableMeta {
            name: name.to_string(),
            kind: Kind::Real,
            causality: Causality::Input,
            variability: Variability::Continuous,
            unit,
            description: description.to_string(),
            min: None,
            max: None,
            start: Some(start),
            depends_on: Vec::new(),
        },
        get: Box::new(get),
        set: Some(Box::new(set)),
        check: None,
    }
}
