//! Writes the files an FMU is built from, generated from the variable tables:
//! `fmu-files <MODEL> <xml|md|html|guid|signature>`, `fmu-files --list` (the registered models).

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let registry = dobscc_fmu::registry();
    if args.first().map(String::as_str) == Some("--list") {
        for e in &registry {
            println!("{}", e.identifier);
        }
        return ExitCode::SUCCESS;
    }
    let names: Vec<&str> = registry.iter().map(|e| e.identifier).collect();
    let (Some(model), Some(what)) = (args.first(), args.get(1)) else {
        eprintln!(
            "usage: fmu-files <{}> <xml|md|html|guid|signature> | --list",
            names.join("|")
        );
        return ExitCode::from(2);
    };
    let Some(e) = registry.iter().find(|e| e.identifier == model) else {
        eprintln!(
            "fmu-files: unknown model '{model}' (models: {})",
            names.join(", ")
        );
        return ExitCode::from(2);
    };
    let text = match what.as_str() {
        "xml" => (e.model_description)(),
        "md" => (e.variables_markdown)(),
        "html" => (e.documentation_html)(),
        "guid" => format!("{}\n", (e.guid)()),
        "signature" => format!("{}\n", (e.signature)()),
        _ => {
            eprintln!("fmu-files: unknown output '{what}' (xml, md, html, guid, signature)");
            return ExitCode::from(2);
        }
    };
    print!("{text}");
    ExitCode::SUCCESS
}
