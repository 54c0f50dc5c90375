//! What the modelDescription.xml of every FMI version shares: element helpers, the unit
//! definitions a table uses, the log categories, the default experiment, number formatting.

use quick_xml::Writer;
use quick_xml::events::{BytesEnd, BytesStart, Event};

use crate::{Causality, Initial, Kind, ModelInfo, Variable, units};

/// The log categories of every model, in the order of [`ModelInfo::log_categories`] (which
/// describes them for one model).
pub static LOG_CATEGORIES: [&str; 4] =
    ["logEvents", "logStatusWarning", "logStatusError", "logAll"];

/// A number as the XML writes it (the shortest form that reads back to the same f64).
pub fn num(v: f64) -> String {
    format!("{v}")
}

/// An element with its attributes.
pub fn elem<'a>(name: &'a str, attrs: &[(&str, String)]) -> BytesStart<'a> {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute((*k, v.as_str()));
    }
    e
}

pub fn write(w: &mut Writer<Vec<u8>>, ev: Event<'_>) {
    w.write_event(ev).expect("writing to a Vec cannot fail");
}

/// Units used by the table, in table order, each once, with their base exponents.
pub fn used_units<M>(vars: &[Variable<M>]) -> Vec<(&'static str, units::Exponents)> {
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

/// `<UnitDefinitions>`: every unit of the table, then the `extra` ones it does not use, with
/// their SI base exponents.
pub fn unit_definitions<M>(w: &mut Writer<Vec<u8>>, vars: &[Variable<M>], extra: &[&'static str]) {
    write(w, Event::Start(BytesStart::new("UnitDefinitions")));
    let mut all = used_units(vars);
    for unit in extra {
        if !all.iter().any(|(u, _)| u == unit) {
            let e =
                units::exponents(unit).unwrap_or_else(|| panic!("'{unit}' is not a unit symbol"));
            all.push((unit, e));
        }
    }
    for (name, exps) in all {
        let attrs: Vec<(&str, String)> = units::BASE
            .iter()
            .zip(exps.iter())
            .filter(|(_, e)| **e != 0)
            .map(|(b, e)| (*b, e.to_string()))
            .collect();
        write(w, Event::Start(elem("Unit", &[("name", name.into())])));
        write(w, Event::Empty(elem("BaseUnit", &attrs)));
        write(w, Event::End(BytesEnd::new("Unit")));
    }
    write(w, Event::End(BytesEnd::new("UnitDefinitions")));
}

/// `<LogCategories>` with the model's descriptions.
pub fn log_categories(w: &mut Writer<Vec<u8>>, info: &ModelInfo) {
    write(w, Event::Start(BytesStart::new("LogCategories")));
    for (name, description) in LOG_CATEGORIES.iter().zip(info.log_categories) {
        write(
            w,
            Event::Empty(elem(
                "Category",
                &[
                    ("name", (*name).into()),
                    ("description", (*description).into()),
                ],
            )),
        );
    }
    write(w, Event::End(BytesEnd::new("LogCategories")));
}

/// `<DefaultExperiment>`.
pub fn default_experiment(w: &mut Writer<Vec<u8>>, info: &ModelInfo) {
    write(
        w,
        Event::Empty(elem(
            "DefaultExperiment",
            &[
                ("startTime", num(info.default_start)),
                ("stopTime", num(info.default_stop)),
                ("stepSize", num(info.default_step)),
            ],
        )),
    );
}

/// A GUID-shaped identity of a model description: two FNV-1a hashes of its text (so it changes
/// whenever the interface does). FMI 2.0's guid and FMI 3.0's instantiationToken.
pub fn identity(description: &str) -> String {
    let a = crate::fnv1a(description.as_bytes(), 0xcbf2_9ce4_8422_2325);
    let b = crate::fnv1a(description.as_bytes(), 0x6c62_272e_07bb_0142);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// A writer with the XML declaration written.
pub fn document() -> Writer<Vec<u8>> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write(
        &mut w,
        Event::Decl(quick_xml::events::BytesDecl::new(
            "1.0",
            Some("UTF-8"),
            None,
        )),
    );
    w
}

/// The document's text, with a final newline.
pub fn finish(w: Writer<Vec<u8>>) -> String {
    let mut text = String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8");
    text.push('\n');
    text
}

/// The attributes of `fmiModelDescription` both versions give in this order after the version
/// and identity attributes: modelName, the identity (`id_name` = GUID or token), description,
/// version, generationTool (`tool`: the exporting crate and its version), the fixed
/// generation date and the naming convention.
pub fn description_attributes(
    info: &ModelInfo,
    fmi_version: &str,
    (id_name, id): (&'static str, &str),
    tool: String,
) -> Vec<(&'static str, String)> {
    vec![
        ("fmiVersion", fmi_version.into()),
        ("modelName", info.model_name.into()),
        (id_name, id.into()),
        ("description", info.description.into()),
        ("version", info.version.into()),
        ("generationTool", tool),
        ("generationDateAndTime", GENERATION_DATE.into()),
        ("variableNamingConvention", "flat".into()),
    ]
}

/// Fixed so that the same table always gives the same bytes (and GUID or token).
pub const GENERATION_DATE: &str = "2026-01-01T00:00:00Z";

/// A variable's name, value reference, description, causality, variability and initial.
pub fn variable_attributes<M>(vr: usize, v: &Variable<M>) -> Vec<(&'static str, String)> {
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
                Initial::Exact => "exact",
                Initial::Calculated => "calculated",
            }
            .into(),
        ));
    }
    attrs
}

/// A variable's unit (Reals), min, max and start (unless calculated), in its type's syntax.
pub fn type_attributes<M>(v: &Variable<M>) -> Vec<(&'static str, String)> {
    let real = v.kind == Kind::Real;
    let fmt = |x: f64| {
        if real {
            num(x)
        } else {
            format!("{}", x as i64)
        }
    };
    let mut attrs = Vec::new();
    if real {
        attrs.push(("unit", v.unit.into()));
    }
    if let Some(min) = v.min {
        attrs.push(("min", fmt(min)));
    }
    if let Some(max) = v.max {
        attrs.push(("max", fmt(max)));
    }
    if v.initial() != Some(Initial::Calculated)
        && let Some(start) = v.start
    {
        attrs.push(("start", fmt(start)));
    }
    attrs
}

/// The outputs with the positions of what they depend on: in Continuous Time Mode the inputs
/// they list, in Initialization Mode (`initial`) those and every parameter (initial = exact),
/// never an input they do not list. Positions in the table (from 0), sorted.
pub fn output_dependencies<M>(vars: &[Variable<M>], initial: bool) -> Vec<(usize, Vec<usize>)> {
    let position = |name: &str| {
        vars.iter()
            .position(|v| v.name == name)
            .unwrap_or_else(|| panic!("dependency '{name}' is not a variable"))
    };
    let parameters: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Parameter)
        .map(|(i, _)| i)
        .collect();
    vars.iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| {
            let mut deps: Vec<usize> = v.depends_on.iter().map(|n| position(n)).collect();
            if initial {
                deps.extend(&parameters);
                deps.sort_unstable();
            }
            (i, deps)
        })
        .collect()
}

/// One `Unknown` element (`tag`) of ModelStructure: `key` (index or valueReference) `id`, its
/// dependencies and their kinds.
pub fn unknown<'a>(tag: &'a str, (key, id): (&'static str, usize), deps: &[usize]) -> Event<'a> {
    let text: Vec<String> = deps.iter().map(|d| d.to_string()).collect();
    let kinds: Vec<&str> = deps.iter().map(|_| "dependent").collect();
    let mut attrs = vec![(key, id.to_string()), ("dependencies", text.join(" "))];
    if !kinds.is_empty() {
        attrs.push(("dependenciesKind", kinds.join(" ")));
    }
    Event::Empty(elem(tag, &attrs))
}

/// The `CoSimulation` element: modelIdentifier and needsExecutionTool, then the version's own
/// capability flags `rest` in its order.
pub fn co_simulation(w: &mut Writer<Vec<u8>>, info: &ModelInfo, rest: &[(&'static str, String)]) {
    let mut attrs = vec![
        ("modelIdentifier", info.identifier.to_string()),
        ("needsExecutionTool", "false".into()),
    ];
    attrs.extend_from_slice(rest);
    write(w, Event::Empty(elem("CoSimulation", &attrs)));
}

/// UnitDefinitions (the table's units and `extra`), LogCategories and DefaultExperiment, then
/// the start of ModelVariables.
pub fn before_variables<M>(
    w: &mut Writer<Vec<u8>>,
    info: &ModelInfo,
    vars: &[Variable<M>],
    extra: &[&'static str],
) {
    unit_definitions(w, vars, extra);
    log_categories(w, info);
    default_experiment(w, info);
    write(w, Event::Start(BytesStart::new("ModelVariables")));
}

/// Closes ModelStructure and the document; its text.
pub fn after_structure(mut w: Writer<Vec<u8>>) -> String {
    write(&mut w, Event::End(BytesEnd::new("ModelStructure")));
    write(&mut w, Event::End(BytesEnd::new("fmiModelDescription")));
    finish(w)
}
