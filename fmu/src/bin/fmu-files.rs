//! Writes the files an FMU is built from, generated from the variable tables:
//! `fmu-files <DobsccAcc|AccVehicle> <xml|md|html|guid|signature>`, `fmu-files --list`.

use std::process::ExitCode;

use dobscc_fmu::fmi2::{FmuModel, guid, xml};
use dobscc_fmu::models::{acc_vehicle::AccVehicle, dobscc_acc::DobsccAcc};

fn emit<M: FmuModel>(what: &str) -> Option<String> {
    Some(match what {
        "xml" => xml::model_description::<M>(&guid::<M>()),
        "md" => xml::variables_markdown::<M>(),
        "html" => xml::documentation_html::<M>(),
        "guid" => format!("{}\n", guid::<M>()),
        _ => return None,
    })
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--list") {
        for e in dobscc_fmu::registry() {
            println!("{}", e.identifier);
        }
        return ExitCode::SUCCESS;
    }
    let (Some(model), Some(what)) = (args.first(), args.get(1)) else {
        eprintln!("usage: fmu-files <DobsccAcc|AccVehicle> <xml|md|html|guid|signature> | --list");
        return ExitCode::from(2);
    };
    if what == "signature" {
        return match dobscc_fmu::registry()
            .into_iter()
            .find(|e| e.identifier == model)
        {
            Some(e) => {
                println!("{}", (e.signature)());
                ExitCode::SUCCESS
            }
            None => {
                eprintln!("fmu-files: unknown model '{model}'");
                ExitCode::from(2)
            }
        };
    }
    let text = match model.as_str() {
        "DobsccAcc" => emit::<DobsccAcc>(what),
        "AccVehicle" => emit::<AccVehicle>(what),
        _ => None,
    };
    match text {
        Some(t) => {
            print!("{t}");
            ExitCode::SUCCESS
        }
        None => {
            eprintln!("fmu-files: unknown model '{model}' or output '{what}'");
            ExitCode::from(2)
        }
    }
}
