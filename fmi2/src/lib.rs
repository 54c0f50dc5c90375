//! The FMI 2.0 co-simulation adapter over the version-neutral vocabulary of `fmu-core`: a model
//! implements [`FmuModel`] and lists its [`Variable`]s; this crate does the fmi2 C ABI, value
//! references, get/set dispatch, validation order, the FMI 2.0 state machine, the logger
//! callback, FMU state and its serialization, and `modelDescription.xml`.

pub mod exports;
pub mod instance;
pub mod types;
pub mod xml;

#[cfg(test)]
mod state_machine_tests;

pub use fmu_core::{
    Causality, Check, FmuModel, Getter, Initial, Kind, Log, ModelInfo, Setter, Variability,
    Variable, VariableInfo, check, fnv1a, resource_path, units,
};
pub use instance::Ctx;

unsafe extern "Rust" {
    /// The models of the shared library, defined by [`export_models!`] in the crate that builds
    /// it. The macro writes exactly this signature.
    safe fn __fmi2_export_registry() -> Vec<ModelEntry>;
}

/// The models registered with [`export_models!`].
pub fn registry() -> Vec<ModelEntry> {
    __fmi2_export_registry()
}

/// The files tool over this library's FMI 2.0 models (`fmu_core::files`).
pub mod files {
    /// Runs `<bin> package|--list|<MODEL> <what>` over [`crate::registry`].
    pub fn files_main() -> std::process::ExitCode {
        let entries: Vec<fmu_core::files::ModelFiles> =
            crate::registry().iter().map(|e| e.files()).collect();
        fmu_core::files::main(&entries, &PLATFORMS)
    }

    /// FMI 2.0's platform folders (it names none for 64-bit ARM Linux).
    pub const PLATFORMS: [fmu_core::files::Platform; 2] = [
        fmu_core::files::Platform {
            triple: fmu_core::files::HOST_TRIPLE,
            folder: "linux64",
            suffix: ".so",
        },
        fmu_core::files::Platform {
            triple: "x86_64-pc-windows-gnu",
            folder: "win64",
            suffix: ".dll",
        },
    ];
}

/// Registers the models a cdylib exports (once per library): `fmi2::export_models!(A, B);`.
/// `fmi2Instantiate` then creates the model whose GUID the master passes. A binary that links
/// the exports without invoking it fails to link with `undefined symbol __fmi2_export_registry`.
#[macro_export]
macro_rules! export_models {
    ($($model:ty),+ $(,)?) => {
        /// The models this library exports (read by fmi2Instantiate).
        #[unsafe(no_mangle)]
        pub fn __fmi2_export_registry() -> ::std::vec::Vec<$crate::ModelEntry> {
            ::std::vec![$($crate::entry::<$model>()),+]
        }
    };
}

/// GUID: a hash of the model description without the guid, so it changes whenever the
/// interface does.
pub fn guid<M: FmuModel>() -> String {
    fmu_core::xml::identity(&xml::model_description::<M>(""))
}

/// How the library creates an instance of one of its models.
pub struct ModelEntry {
    pub identifier: &'static str,
    pub guid: fn() -> String,
    pub create: fn(Ctx, String) -> Box<dyn instance::Component>,
    /// One code per value reference: type (`R`eal, `I`nteger) then causality (`p`arameter,
    /// `i`nput, `o`utput, `l`ocal), e.g. "RiRoIp" (for test drivers such as the fuzzer).
    pub signature: fn() -> String,
    /// modelDescription.xml, the variable table as Markdown, documentation/index.html.
    pub model_description: fn() -> String,
    /// The variable table without its accessors (for checks and tools).
    pub describe: fn() -> Vec<VariableInfo>,
    /// The model's one-line description.
    pub describe_model: fn() -> String,
    /// The registration checks of [`check::problems`].
    pub problems: fn() -> Vec<String>,
    pub variables_markdown: fn() -> String,
    pub documentation_html: fn() -> String,
}

impl ModelEntry {
    /// What the files tool needs of this entry.
    pub fn files(&self) -> fmu_core::files::ModelFiles {
        fmu_core::files::ModelFiles {
            identifier: self.identifier,
            guid: self.guid,
            model_description: self.model_description,
            documentation_html: self.documentation_html,
            variables_markdown: self.variables_markdown,
            signature: self.signature,
            problems: self.problems,
        }
    }
}

/// The registry entry of model `M`.
pub fn entry<M: FmuModel>() -> ModelEntry {
    ModelEntry {
        identifier: M::info().identifier,
        guid: guid::<M>,
        create: |ctx, guid| Box::new(instance::Instance::<M>::new(ctx, guid, ())),
        model_description: || xml::model_description::<M>(&guid::<M>()),
        describe: || M::variables().iter().map(VariableInfo::of).collect(),
        problems: check::problems::<M>,
        describe_model: || M::info().description.to_string(),
        variables_markdown: fmu_core::docs::variables_markdown::<M>,
        documentation_html: fmu_core::docs::documentation_html::<M>,
        signature: fmu_core::check::signature::<M>,
    }
}
