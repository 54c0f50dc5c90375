//! The variable table as documentation: a Markdown table (docs/variables.md, READMEs) and the
//! FMU's `documentation/index.html`, the same for every FMI version.

use crate::{FmuModel, Initial, Kind};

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
                v.causality.name().into(),
                v.variability.name().into(),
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
