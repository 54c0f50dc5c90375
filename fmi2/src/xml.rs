//! `modelDescription.xml` and the variable documentation, generated from the variable table.

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

use fmu_core::xml::{default_experiment, elem, log_categories, num, unit_definitions, write};

use super::{Causality, FmuModel, Initial, Kind};

/// Fixed so that the same table always gives the same bytes (and GUID).
pub const GENERATION_DATE: &str = "2026-01-01T00:00:00Z";

pub use fmu_core::LOG_CATEGORIES;

/// The model description of `M` with the given guid.
pub fn model_description<M: FmuModel>(guid: &str) -> String {
    let info = M::info();
    let vars = M::variables();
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
                ("fmiVersion", "2.0".into()),
                ("modelName", info.model_name.into()),
                ("guid", guid.into()),
                ("description", info.description.into()),
                ("version", info.version.into()),
                (
                    "generationTool",
                    format!("{} {}", env!("CARGO_PKG_NAME"), env!("CARGO_PKG_VERSION")),
                ),
                ("generationDateAndTime", GENERATION_DATE.into()),
                ("variableNamingConvention", "flat".into()),
                ("numberOfEventIndicators", "0".into()),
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
                (
                    "canHandleVariableCommunicationStepSize",
                    info.can_handle_variable_step.to_string(),
                ),
                ("canInterpolateInputs", "false".into()),
                ("maxOutputDerivativeOrder", "0".into()),
                ("canRunAsynchronuously", "false".into()),
                ("canBeInstantiatedOnlyOncePerProcess", "false".into()),
                ("canNotUseMemoryManagementFunctions", "true".into()),
                ("canGetAndSetFMUstate", "true".into()),
                ("canSerializeFMUstate", "true".into()),
                ("providesDirectionalDerivative", "false".into()),
            ],
        )),
    );
    unit_definitions(&mut w, &vars, &[]);
    log_categories(&mut w, &info);
    default_experiment(&mut w, &info);
    write(&mut w, Event::Start(BytesStart::new("ModelVariables")));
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
                if initial == Initial::Exact {
                    "exact"
                } else {
                    "calculated"
                }
                .into(),
            ));
        }
        write(&mut w, Event::Start(elem("ScalarVariable", &attrs)));
        let mut typed: Vec<(&str, String)> = Vec::new();
        if v.kind == Kind::Real {
            typed.push(("unit", v.unit.into()));
        }
        let fmt = |x: f64| {
            if v.kind == Kind::Integer {
                format!("{}", x as i64)
            } else {
                num(x)
            }
        };
        if let Some(min) = v.min {
            typed.push(("min", fmt(min)));
        }
        if let Some(max) = v.max {
            typed.push(("max", fmt(max)));
        }
        if v.initial() != Some(Initial::Calculated)
            && let Some(start) = v.start
        {
            typed.push(("start", fmt(start)));
        }
        let tag = if v.kind == Kind::Real {
            "Real"
        } else {
            "Integer"
        };
        write(&mut w, Event::Empty(elem(tag, &typed)));
        write(&mut w, Event::End(BytesEnd::new("ScalarVariable")));
    }
    write(&mut w, Event::End(BytesEnd::new("ModelVariables")));
    write(&mut w, Event::Start(BytesStart::new("ModelStructure")));
    let index_of = |name: &str| {
        vars.iter()
            .position(|v| v.name == name)
            .unwrap_or_else(|| panic!("dependency '{name}' is not a variable"))
            + 1
    };
    write(&mut w, Event::Start(BytesStart::new("Outputs")));
    for (i, v) in vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
    {
        let deps: Vec<String> = v
            .depends_on
            .iter()
            .map(|n| index_of(n).to_string())
            .collect();
        let kinds: Vec<&str> = v.depends_on.iter().map(|_| "dependent").collect();
        let mut attrs = vec![
            ("index", (i + 1).to_string()),
            ("dependencies", deps.join(" ")),
        ];
        if !kinds.is_empty() {
            attrs.push(("dependenciesKind", kinds.join(" ")));
        }
        write(&mut w, Event::Empty(elem("Unknown", &attrs)));
    }
    write(&mut w, Event::End(BytesEnd::new("Outputs")));
    // In Initialization Mode an output depends on the inputs it feeds through and on the
    // parameters (initial = exact), never on an input it does not list.
    write(&mut w, Event::Start(BytesStart::new("InitialUnknowns")));
    let parameters: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Parameter)
        .map(|(i, _)| i + 1)
        .collect();
    for (i, v) in vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
    {
        let mut deps: Vec<usize> = v.depends_on.iter().map(|n| index_of(n)).collect();
        deps.extend(&parameters);
        deps.sort_unstable();
        let text: Vec<String> = deps.iter().map(|d| d.to_string()).collect();
        let kinds: Vec<&str> = deps.iter().map(|_| "dependent").collect();
        let mut attrs = vec![
            ("index", (i + 1).to_string()),
            ("dependencies", text.join(" ")),
        ];
        if !kinds.is_empty() {
            attrs.push(("dependenciesKind", kinds.join(" ")));
        }
        write(&mut w, Event::Empty(elem("Unknown", &attrs)));
    }
    write(&mut w, Event::End(BytesEnd::new("InitialUnknowns")));
    write(&mut w, Event::End(BytesEnd::new("ModelStructure")));
    write(&mut w, Event::End(BytesEnd::new("fmiModelDescription")));
    let mut text = String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8");
    text.push('\n');
    text
}
