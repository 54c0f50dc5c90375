//! The command line that writes the files an FMU is packaged from, for any library's registered
//! models: `<bin> <MODEL> <xml|md|html|guid|signature>` or `<bin> --list`. A cdylib crate adds a
//! binary whose `main` is [`files_main`].

use std::process::ExitCode;

/// Runs the command line over [`crate::registry`] with the process arguments.
pub fn files_main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let registry = crate::registry();
    // Nothing is packaged while a registered model fails its checks.
    let problems: Vec<String> = registry.iter().flat_map(|e| (e.problems)()).collect();
    if let Some(first) = problems.first() {
        eprintln!("{first}");
        return ExitCode::from(2);
    }
    if args.first().map(String::as_str) == Some("--list") {
        for e in &registry {
            println!("{}", e.identifier);
        }
        return ExitCode::SUCCESS;
    }
    let names: Vec<&str> = registry.iter().map(|e| e.identifier).collect();
    let (Some(model), Some(what)) = (args.first(), args.get(1)) else {
        eprintln!(
            "usage: <{}> <xml|md|html|guid|signature> | --list",
            names.join("|")
        );
        return ExitCode::from(2);
    };
    let Some(e) = registry.iter().find(|e| e.identifier == model) else {
        eprintln!("unknown model '{model}' (models: {})", names.join(", "));
        return ExitCode::from(2);
    };
    let text = match what.as_str() {
        "xml" => (e.model_description)(),
        "md" => (e.variables_markdown)(),
        "html" => (e.documentation_html)(),
        "guid" => format!("{}\n", (e.guid)()),
        "signature" => format!("{}\n", (e.signature)()),
        _ => {
            eprintln!("unknown output '{what}' (xml, md, html, guid, signature)");
            return ExitCode::from(2);
        }
    };
    print!("{text}");
    ExitCode::SUCCESS
}
