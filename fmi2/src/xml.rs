//! `modelDescription.xml` and the variable documentation, generated from the variable table.

use quick_xml::events::{BytesEnd, BytesStart, Event};

use fmu_core::xml::{
    after_structure, before_variables, co_simulation, description_attributes, document, elem,
    output_dependencies, type_attributes, unknown, variable_attributes, write,
};

use super::{FmuModel, Kind};

pub use fmu_core::LOG_CATEGORIES;
pub use fmu_core::xml::GENERATION_DATE;

/// The model description of `M` with the given guid.
pub fn model_description<M: FmuModel>(guid: &str) -> String {
    let info = M::info();
    let vars = M::variables();
    let mut w = document();
    let tool = format!("{} {}", env!("CARGO_PKG_NAME"), env!("CARGO_PKG_VERSION"));
    let mut root = description_attributes(&info, "2.0", ("guid", guid), tool);
    root.push(("numberOfEventIndicators", "0".into()));
    write(&mut w, Event::Start(elem("fmiModelDescription", &root)));
    co_simulation(
        &mut w,
        &info,
        &[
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
    );
    before_variables(&mut w, &info, &vars, &[]);
    for (vr, v) in vars.iter().enumerate() {
        let attrs = variable_attributes(vr, v);
        write(&mut w, Event::Start(elem("ScalarVariable", &attrs)));
        let tag = if v.kind == Kind::Real {
            "Real"
        } else {
            "Integer"
        };
        write(&mut w, Event::Empty(elem(tag, &type_attributes(v))));
        write(&mut w, Event::End(BytesEnd::new("ScalarVariable")));
    }
    write(&mut w, Event::End(BytesEnd::new("ModelVariables")));
    // Dependencies are indices into ModelVariables, from 1, in FMI 2.0.
    write(&mut w, Event::Start(BytesStart::new("ModelStructure")));
    for (tag, initial) in [("Outputs", false), ("InitialUnknowns", true)] {
        write(&mut w, Event::Start(BytesStart::new(tag)));
        for (i, deps) in output_dependencies(&vars, initial) {
            let indices: Vec<usize> = deps.iter().map(|d| d + 1).collect();
            write(&mut w, unknown("Unknown", ("index", i + 1), &indices));
        }
        write(&mut w, Event::End(BytesEnd::new(tag)));
    }
    after_structure(w)
}
