//! The FMI 3.0 `modelDescription.xml`, generated from the same variable table as the FMI 2.0
//! one: the same names, value references, units, ranges and starts, as Float64 and Int32.

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

use fmu_core::xml::{default_experiment, elem, log_categories, num, unit_definitions, write};

use super::{Causality, FmuModel, Kind};

/// The value reference of the independent variable `time` (FMI 3.0 declares it; the table's
/// value references stay those of FMI 2.0, so it takes one no table reaches).
pub const TIME_VR: u32 = 0x7fff_ffff;

/// Fixed so that the same table always gives the same bytes (and token).
pub const GENERATION_DATE: &str = "2026-01-01T00:00:00Z";

/// The model description of `M` with the given instantiation token.
pub fn model_description<M: FmuModel>(token: &str) -> String {
    let info = M::info();
    let vars = M::variables();
    let sampled = M::new().event_period().is_some();
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write(
        &mut w,
        Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)),
    );
    write(
        &mut w,
        Event::Start(elem(
            "fmiModelDescription",
            &[
                ("fmiVersion", "3.0".into()),
                ("modelName", info.model_name.into()),
                ("instantiationToken", token.into()),
                ("description", info.description.into()),
                ("version", info.version.into()),
                (
                    "generationTool",
                    format!("{} {}", env!("CARGO_PKG_NAME"), env!("CARGO_PKG_VERSION")),
                ),
                ("generationDateAndTime", GENERATION_DATE.into()),
                ("variableNamingConvention", "flat".into()),
            ],
        )),
    );
    write(
        &mut w,
        Event::Empty(elem(
            "CoSimulation",
            &[
                ("modelIdentifier", info.identifier.into()),
                ("needsExecutionTool", "false".into()),
                ("canBeInstantiatedOnlyOncePerProcess", "false".into()),
                ("canGetAndSetFMUState", "true".into()),
                ("canSerializeFMUState", "true".into()),
                ("providesDirectionalDerivatives", "false".into()),
                ("providesAdjointDerivatives", "false".into()),
                ("providesPerElementDependencies", "false".into()),
                (
                    "canHandleVariableCommunicationStepSize",
                    info.can_handle_variable_step.to_string(),
                ),
                ("maxOutputDerivativeOrder", "0".into()),
                ("providesIntermediateUpdate", "false".into()),
                // A sampled model returns at its next sample when the master allows it.
                ("mightReturnEarlyFromDoStep", sampled.to_string()),
                ("canReturnEarlyAfterIntermediateUpdate", "false".into()),
                ("hasEventMode", "true".into()),
                ("providesEvaluateDiscreteStates", "false".into()),
            ],
        )),
    );
    unit_definitions(&mut w, &vars, &["s"]);
    log_categories(&mut w, &info);
    default_experiment(&mut w, &info);
    write(&mut w, Event::Start(BytesStart::new("ModelVariables")));
    write(
        &mut w,
        Event::Empty(elem(
            "Float64",
            &[
                ("name", "time".into()),
                ("valueReference", TIME_VR.to_string()),
                ("description", "Simulation time".into()),
                ("causality", "independent".into()),
                ("variability", "continuous".into()),
                ("unit", "s".into()),
            ],
        )),
    );
    for (vr, v) in vars.iter().enumerate() {
        let mut attrs = vec![
            ("name", v.name.clone()),
            ("valueReference", vr.to_string()),
            ("description", v.description.clone()),
            ("causality", v.causality.name().into()),
            ("variability", v.variability.name().into()),
        ];
        if let Some(initial) = v.initial() {
            attrs.push((
                "initial",
                match initial {
                    fmu_core::Initial::Exact => "exact",
                    fmu_core::Initial::Calculated => "calculated",
                }
                .into(),
            ));
        }
        let real = v.kind == Kind::Real;
        if real {
            attrs.push(("unit", v.unit.into()));
        }
        let fmt = |x: f64| {
            if real {
                num(x)
            } else {
                format!("{}", x as i64)
            }
        };
        if let Some(min) = v.min {
            attrs.push(("min", fmt(min)));
        }
        if let Some(max) = v.max {
            attrs.push(("max", fmt(max)));
        }
        if v.initial() != Some(fmu_core::Initial::Calculated)
            && let Some(start) = v.start
        {
            attrs.push(("start", fmt(start)));
        }
        let tag = if real { "Float64" } else { "Int32" };
        write(&mut w, Event::Empty(elem(tag, &attrs)));
    }
    write(&mut w, Event::End(BytesEnd::new("ModelVariables")));
    // Dependencies are value references in FMI 3.0 (indices in FMI 2.0).
    write(&mut w, Event::Start(BytesStart::new("ModelStructure")));
    let vr_of = |name: &str| {
        vars.iter()
            .position(|v| v.name == name)
            .unwrap_or_else(|| panic!("dependency '{name}' is not a variable"))
    };
    let outputs: Vec<(usize, &fmu_core::Variable<M>)> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .collect();
    let unknown = |tag: &'static str, vr: usize, deps: &[usize]| {
        let text: Vec<String> = deps.iter().map(|d| d.to_string()).collect();
        let kinds: Vec<&str> = deps.iter().map(|_| "dependent").collect();
        let mut attrs = vec![
            ("valueReference", vr.to_string()),
            ("dependencies", text.join(" ")),
        ];
        if !kinds.is_empty() {
            attrs.push(("dependenciesKind", kinds.join(" ")));
        }
        Event::Empty(elem(tag, &attrs))
    };
    for (vr, v) in &outputs {
        let deps: Vec<usize> = v.depends_on.iter().map(|n| vr_of(n)).collect();
        write(&mut w, unknown("Output", *vr, &deps));
    }
    // In Initialization Mode an output depends on the inputs it feeds through and on the
    // parameters (initial = exact), never on an input it does not list.
    let parameters: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Parameter)
        .map(|(i, _)| i)
        .collect();
    for (vr, v) in &outputs {
        let mut deps: Vec<usize> = v.depends_on.iter().map(|n| vr_of(n)).collect();
        deps.extend(&parameters);
        deps.sort_unstable();
        write(&mut w, unknown("InitialUnknown", *vr, &deps));
    }
    write(&mut w, Event::End(BytesEnd::new("ModelStructure")));
    write(&mut w, Event::End(BytesEnd::new("fmiModelDescription")));
    let mut text = String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8");
    text.push('\n');
    text
}
