//! Files generated from the code (modelDescription.xml, the C header, docs/variables.md's variable
//! tables) are committed; these tests fail when a committed copy differs from a fresh
//! generation. `DOBSCC_UPDATE_GENERATED=1` rewrites them instead.

use std::path::{Path, PathBuf};

use dobscc_fmu::fmi2::{Causality, FmuModel, Kind, VariableInfo, guid, xml};
use dobscc_fmu::{AccVehicle, DobsccAcc};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn updating() -> bool {
    std::env::var_os("DOBSCC_UPDATE_GENERATED").is_some()
}

fn check_file(path: &Path, fresh: &str) {
    if updating() {
        std::fs::write(path, fresh).unwrap();
        return;
    }
    let committed =
        std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        committed == fresh,
        "{} differs from what the code generates; run DOBSCC_UPDATE_GENERATED=1 cargo test -p dobscc-fmu --test generated_files",
        path.display()
    );
}

#[test]
fn committed_model_descriptions_match_the_variable_tables() {
    for e in dobscc_fmu::registry() {
        let dir = root().join("fmu").join(e.identifier);
        if updating() {
            std::fs::create_dir_all(&dir).unwrap();
        }
        check_file(&dir.join("modelDescription.xml"), &(e.model_description)());
    }
}

fn table_is_complete(vars: &[VariableInfo]) {
    let mut names = std::collections::HashSet::new();
    for v in vars {
        assert!(
            names.insert(v.name.clone()),
            "duplicate variable {}",
            v.name
        );
        assert!(
            !v.description.trim().is_empty(),
            "{} has no description",
            v.name
        );
        if v.kind == Kind::Real {
            assert!(
                dobscc_fmu::fmi2::units::exponents(v.unit).is_some(),
                "{} has undeclared unit {}",
                v.name,
                v.unit
            );
        }
        match v.causality {
            Causality::Parameter | Causality::Input => {
                let start = v
                    .start
                    .unwrap_or_else(|| panic!("{} needs a start value", v.name));
                assert!(
                    v.min.is_none_or(|m| start >= m) && v.max.is_none_or(|m| start <= m),
                    "{} start out of range",
                    v.name
                );
                assert!(v.settable);
            }
            _ => assert!(!v.settable && v.start.is_none()),
        }
        for d in &v.depends_on {
            assert!(
                vars.iter()
                    .any(|w| w.name == *d && w.causality == Causality::Input),
                "{}: {d} is not an input",
                v.name
            );
        }
    }
}

#[test]
fn every_variable_has_a_unit_a_description_and_a_consistent_start() {
    for e in dobscc_fmu::registry() {
        table_is_complete(&(e.describe)());
    }
}

#[test]
fn controller_output_u_declares_direct_feedthrough() {
    let vars = DobsccAcc::variables();
    let u = vars.iter().find(|v| v.name == "u").unwrap();
    assert_eq!(u.depends_on, &["v", "z", "v_l", "lead_changed"]);
    let text = xml::model_description::<DobsccAcc>("g");
    let index = |n: &str| vars.iter().position(|v| v.name == n).unwrap() + 1;
    let expected = format!(
        "<Unknown index=\"{}\" dependencies=\"{} {} {} {}\" dependenciesKind=\"dependent dependent dependent dependent\"/>",
        index("u"),
        index("v"),
        index("z"),
        index("v_l"),
        index("lead_changed")
    );
    assert!(text.contains(&expected), "ModelStructure lacks {expected}");
}

/// A one-variable model whose interface differs only by the output's name (or its unit).
#[derive(Clone)]
struct Probe<const VARIANT: u8>;

static PROBE_INFO: dobscc_fmu::fmi2::ModelInfo =
    dobscc_fmu::fmi2::ModelInfo::new("Probe", "interface probe", "0", (1.0, 0.1));

impl<const VARIANT: u8> FmuModel for Probe<VARIANT> {
    fn info() -> dobscc_fmu::fmi2::ModelInfo {
        PROBE_INFO
    }
    fn variables() -> Vec<dobscc_fmu::fmi2::Variable<Self>> {
        let (name, unit) = match VARIANT {
            0 => ("x", "m"),
            1 => ("y", "m"),
            _ => ("x", "s"),
        };
        vec![dobscc_fmu::models::output(
            name,
            dobscc_fmu::fmi2::Kind::Real,
            unit,
            "probe",
            Vec::new(),
            |_| 0.0,
        )]
    }
    fn new() -> Self {
        Self
    }
    fn do_step(&mut self, _: f64, _: f64, _: &dyn dobscc_fmu::fmi2::Log) -> Result<(), String> {
        Ok(())
    }
    fn save(&self, _: &mut Vec<f64>) {}
    fn load(&mut self, _: &[f64]) -> Result<(), String> {
        Ok(())
    }
}

#[test]
fn guid_changes_with_the_interface() {
    assert_ne!(guid::<DobsccAcc>(), guid::<AccVehicle>());
    assert_eq!(guid::<Probe<0>>(), guid::<Probe<0>>(), "deterministic");
    assert_ne!(guid::<Probe<0>>(), guid::<Probe<1>>(), "a renamed variable");
    assert_ne!(guid::<Probe<0>>(), guid::<Probe<2>>(), "a changed unit");
}

/// The section of model `name` replaced by `body`; a model registered since is appended under
/// its own heading (no hand edit of the document for a new model).
fn replace_section(text: &str, name: &str, description: &str, body: &str) -> String {
    let begin = format!("<!-- BEGIN GENERATED {name} -->\n");
    let end = format!("<!-- END GENERATED {name} -->");
    let Some(a) = text.find(&begin).map(|a| a + begin.len()) else {
        return format!("{text}\n## {name}\n\n{description}.\n\n{begin}{body}{end}\n");
    };
    let b = text[a..]
        .find(&end)
        .unwrap_or_else(|| panic!("docs/variables.md lacks marker {end}"))
        + a;
    format!("{}{}{}", &text[..a], body, &text[b..])
}

#[test]
fn documented_variable_tables_match_the_variable_tables() {
    let path = root().join("docs").join("variables.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let fresh = dobscc_fmu::registry().iter().fold(text, |text, e| {
        let description = (e.describe_model)();
        replace_section(&text, e.identifier, &description, &(e.variables_markdown)())
    });
    check_file(&path, &fresh);
}

#[test]
fn committed_c_header_matches_cbindgen() {
    let crate_dir = env!("CARGO_MANIFEST_DIR");
    let config = cbindgen::Config::from_file(Path::new(crate_dir).join("cbindgen.toml")).unwrap();
    let mut out = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header")
        .write(&mut out);
    let fresh = String::from_utf8(out).unwrap();
    assert!(fresh.contains("dobscc_controller_step") && !fresh.contains("fmi2DoStep"));
    check_file(&root().join("include").join("dobscc.h"), &fresh);
}

#[test]
fn the_c_result_struct_has_a_field_for_every_output() {
    let header = std::fs::read_to_string(root().join("include").join("dobscc.h")).unwrap();
    let body = header
        .split("typedef struct DobsccStepResult {")
        .nth(1)
        .and_then(|b| b.split('}').next())
        .expect("DobsccStepResult in the header");
    let fields: Vec<&str> = body
        .lines()
        .map(str::trim)
        .filter(|l| !l.starts_with("//") && l.ends_with(';'))
        .map(|l| l.trim_end_matches(';').rsplit(' ').next().unwrap())
        .collect();
    // The struct names two outputs as in 0.1 (clf for V, certified for precondition_ok).
    let expected: Vec<&str> = dobscc::setup::OUTPUTS
        .iter()
        .map(|o| match o.name {
            "V" => "clf",
            "precondition_ok" => "certified",
            n => n,
        })
        .collect();
    let mut sorted_fields = fields.clone();
    sorted_fields.sort();
    let mut sorted_expected = expected.clone();
    sorted_expected.sort();
    assert_eq!(sorted_fields, sorted_expected, "fields of DobsccStepResult");
}

#[test]
fn controller_and_plant_tables_share_their_physics_rows() {
    // Registered in (controller, plant) pairs: a parameter both name is one row, declared once.
    let registry = dobscc_fmu::registry();
    for pair in registry.chunks(2) {
        let (c, p) = ((pair[0].describe)(), (pair[1].describe)());
        let params = |t: &[VariableInfo]| -> Vec<VariableInfo> {
            t.iter()
                .filter(|v| v.causality == Causality::Parameter)
                .cloned()
                .collect()
        };
        let (cp, pp) = (params(&c), params(&p));
        let shared: Vec<_> = cp
            .iter()
            .filter_map(|v| pp.iter().find(|w| w.name == v.name).map(|w| (v, w)))
            .collect();
        assert!(
            !shared.is_empty(),
            "{} and {}",
            pair[0].identifier,
            pair[1].identifier
        );
        for (v, w) in shared {
            assert_eq!(
                v, w,
                "{} in {} and {}",
                v.name, pair[0].identifier, pair[1].identifier
            );
        }
    }
}

#[test]
fn every_registered_model_passes_its_registration_checks() {
    for e in dobscc_fmu::registry() {
        let problems = (e.problems)();
        assert!(problems.is_empty(), "{}: {problems:?}", e.identifier);
    }
}
