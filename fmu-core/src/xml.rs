//! What the modelDescription.xml of every FMI version shares: element helpers, the unit
//! definitions a table uses, the log categories, the default experiment, number formatting.

use quick_xml::Writer;
use quick_xml::events::{BytesEnd, BytesStart, Event};

use crate::{Kind, ModelInfo, Variable, units};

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
