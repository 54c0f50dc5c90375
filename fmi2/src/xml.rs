//! `modelDescription.xml` and the variable documentation, generated from the variable table.

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

use super::{Causality, FmuModel, Initial, Kind, Variability, Variable, units};

/// Fixed so that the same table always gives the same bytes (and GUID).
pub const GENERATION_DATE: &str = "2026-01-01T00:00:00Z";

/// The log categories of every model, in the order of [`crate::ModelInfo::log_categories`]
/// (which describes them for one model).
pub static LOG_CATEGORIES: [&str; 4] =
    ["logEvents", "logStatusWarning", "logStatusError", "logAll"];

fn num(v: f64) -> String {
    format!("{v}")
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn elem<'a>(name: &'a str, attrs: &[(&str, String)]) -> BytesStart<'a> {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute((*k, v.as_str()));
    }
    e
}

fn write(w: &mut Writer<Vec<u8>>, ev: Event<'_>) {
    w.write_event(ev).expect("writing to a Vec cannot fail");
}

/// Units used by the table, in table order, each once, with their base exponents.
fn used_units<M>(vars: &[Variable<M>]) -> Vec<(&'static str, units::Exponents)> {
    let mut out: Vec<(&'static str, units::Exponents)> = Vec::new();
    for v in vars.iter().filter(|v| v.kind == Kind::Real) {
        let e = units::exponents(v.unit)
            .unwrap_or_else(|| panic!("unit '{}' of {} is not a unit symbol", v.unit, v.name));
        if !out.iter().any(|o| o.0 == v.unit) {
            out.push((v.unit, e));
        }
    }
    out
}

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
    write(&mut w, Event::Start(BytesStart::new("UnitDefinitions")));
    for (name, exps) in used_units(&vars) {
        let attrs: Vec<(&str, String)> = units::BASE
            .iter()
            .zip(exps.iter())
            .filter(|(_, e)| **e != 0)
            .map(|(b, e)| (*b, e.to_string()))
            .collect();
        write(&mut w, Event::Start(elem("Unit", &[("name", name.into())])));
        write(&mut w, Event::Empty(elem("BaseUnit", &attrs)));
        write(&mut w, Event::End(BytesEnd::new("Unit")));
    }
    write(&mut w, Event::End(BytesEnd::new("UnitDefinitions")));
    write(&mut w, Event::Start(BytesStart::new("LogCategories")));
    for (name, description) in LOG_CATEGORIES.iter().zip(info.log_categories) {
        write(
            &mut w,
            Event::Empty(elem(
                "Category",
                &[
                    ("name", (*name).into()),
                    ("description", (*description).into()),
                ],
            )),
        );
    }
    write(&mut w, Event::End(BytesEnd::new("LogCategories")));
    write(
        &mut w,
        Event::Empty(elem(
            "DefaultExperiment",
            &[
                ("startTime", num(info.default_start)),
                ("stopTime", num(info.default_stop)),
                ("stepSize", num(info.default_step)),
            ],
        )),
    );
    write(&mut w, Event::Start(BytesStart::new("ModelVariables")));
    for (vr, v) in vars.iter().enumerate() {
        let mut attrs = vec![
            ("name", v.name.clone()),
            ("valueReference", vr.to_string()),
            ("description", v.description.clone()),
            ("causality", causality(v.causality).into()),
            ("variability", variability(v.variability).into()),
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

/// The documented columns of every variable: name, vr, causality, variability, type, unit,
/// start, min, max, description.
fn doc_rows<M: FmuModel>() -> Vec<[String; 10]> {
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
    M::variables()
        .iter()
        .enumerate()
        .map(|(vr, v)| {
            let start = if v.initial() == Some(Initial::Calculated) {
                None
            } else {
                v.start
            };
            let real = v.kind == Kind::Real;
            [
                v.name.clone(),
                vr.to_string(),
                causality(v.causality).into(),
                variability(v.variability).into(),
                if real { "Real" } else { "Integer" }.into(),
                if real { v.unit } else { "1" }.into(),
                opt(start),
                opt(v.min),
                opt(v.max),
                v.description.clone(),
            ]
        })
        .collect()
}

const DOC_HEADER: [&str; 10] = [
    "name",
    "vr",
    "causality",
    "variability",
    "type",
    "unit",
    "start",
    "min",
    "max",
    "description",
];

/// A Markdown table of the variables (for the README and the FMU's documentation).
pub fn variables_markdown<M: FmuModel>() -> String {
    let mut s = format!(
        "| {} |\n|{}\n",
        DOC_HEADER.join(" | "),
        "---|".repeat(DOC_HEADER.len())
    );
    for mut row in doc_rows::<M>() {
        row[0] = format!("`{}`", row[0]);
        row[9] = row[9].replace('|', "\\|");
        s.push_str(&format!("| {} |\n", row.join(" | ")));
    }
    s
}

/// The FMU's `documentation/index.html`.
pub fn documentation_html<M: FmuModel>() -> String {
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let info = M::info();
    let cells = |tag: &str, row: &[String]| {
        row.iter()
            .map(|c| format!("<{tag}>{}</{tag}>", esc(c)))
            .collect::<String>()
    };
    let header: Vec<String> = DOC_HEADER.iter().map(|h| h.to_string()).collect();
    let mut s = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title></head><body>\n<h1>{0}</h1>\n<p>{1}</p>\n<table border=\"1\">\n<tr>{2}</tr>\n",
        esc(info.model_name),
        esc(info.description),
        cells("th", &header)
    );
    for row in doc_rows::<M>() {
        s.push_str(&format!("<tr>{}</tr>\n", cells("td", &row)));
    }
    s.push_str("</table>\n</body></html>\n");
    s
}
