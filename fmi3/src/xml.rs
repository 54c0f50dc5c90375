//! The FMI 3.0 `modelDescription.xml`, generated from the same variable table as the FMI 2.0
//! one: the same names, value references, units, ranges and starts, as Float64 and Int32.

use quick_xml::events::{BytesEnd, BytesStart, Event};

use fmu_core::xml::{
    after_structure, before_variables, co_simulation, description_attributes, document, elem,
    output_dependencies, type_attributes, unknown, variable_attributes, write,
};

use super::{FmuModel, Kind};

pub use fmu_core::xml::GENERATION_DATE;

/// The value reference of the independent variable `time` (FMI 3.0 declares it; the table's
/// value references stay those of FMI 2.0, so it takes one no table reaches).
pub const TIME_VR: u32 = 0x7fff_ffff;

/// The model description of `M` with the given instantiation token.
pub fn model_description<M: FmuModel>(token: &str) -> String {
    let info = M::info();
    let vars = M::variables();
    let sampled = M::new().event_period().is_some();
    let mut w = document();
    let tool = format!("{} {}", env!("CARGO_PKG_NAME"), env!("CARGO_PKG_VERSION"));
    let root = description_attributes(&info, "3.0", ("instantiationToken", token), tool);
    write(&mut w, Event::Start(elem("fmiModelDescription", &root)));
    co_simulation(
        &mut w,
        &info,
        &[
            ("canBeInstantiatedOnlyOncePerProcess", "false".into()),
            ("canGetAndSetFMUState", "true".into()),
            ("canSerializeFMUState", "true".into()),
            ("providesDirectionalDerivatives", "false".into()),
            ("providesAdjointDerivatives", "false".into()),
            ("providesPerElementDependencies", "false".into()),
            (
                "canHandleVariableCommunicationStepSize",
                info.can_handle_variable_step.to_string(),
            ),
            ("maxOutputDerivativeOrder", "0".into()),
            ("providesIntermediateUpdate", "false".into()),
            // A sampled model returns at its next sample when the master allows it.
            ("mightReturnEarlyFromDoStep", sampled.to_string()),
            ("canReturnEarlyAfterIntermediateUpdate", "false".into()),
            ("hasEventMode", "true".into()),
            ("providesEvaluateDiscreteStates", "false".into()),
        ],
    );
    before_variables(&mut w, &info, &vars, &["s"]);
    write(
        &mut w,
        Event::Empty(elem(
            "Float64",
            &[
                ("name", "time".into()),
                ("valueReference", TIME_VR.to_string()),
                ("description", "Simulation time".into()),
                ("causality", "independent".into()),
                ("variability", "continuous".into()),
                ("unit", "s".into()),
            ],
        )),
    );
    for (vr, v) in vars.iter().enumerate() {
        let mut attrs = variable_attributes(vr, v);
        attrs.extend(type_attributes(v));
        let tag = if v.kind == Kind::Real {
            "Float64"
        } else {
            "Int32"
        };
        write(&mut w, Event::Empty(elem(tag, &attrs)));
    }
    write(&mut w, Event::End(BytesEnd::new("ModelVariables")));
    // Dependencies are value references in FMI 3.0 (indices in FMI 2.0).
    write(&mut w, Event::Start(BytesStart::new("ModelStructure")));
    for (tag, initial) in [("Output", false), ("InitialUnknown", true)] {
        for (vr, deps) in output_dependencies(&vars, initial) {
            write(&mut w, unknown(tag, ("valueReference", vr), &deps));
        }
    }
    after_structure(w)
}
