//! The FMI 3.0 co-simulation adapter over `fmu-core`, the same core the FMI 2.0 adapter
//! (`fmi2-export`) stands on: a model implements [`FmuModel`] and lists its [`Variable`]s; this
//! crate does the fmi3 C ABI, the FMI 3.0 state machine with event mode and early return, the
//! logger callback, FMU state and its serialization, and `modelDescription.xml`.

pub mod exports;
pub mod instance;
pub mod types;
pub mod xml;

#[cfg(test)]
mod state_machine_tests;

pub use fmu_core::{
    Causality, FmuModel, Kind, LOG_CATEGORIES, Log, ModelInfo, Variability, Variable, VariableInfo,
    check, fnv1a,
};
pub use instance::{Ctx, Options};

unsafe extern "Rust" {
    /// The models of the shared library, defined by [`export_models!`] in the crate that builds
    /// it. The macro writes exactly this signature.
    safe fn __fmi3_export_registry() -> Vec<ModelEntry>;
}

/// The models registered with [`export_models!`].
pub fn registry() -> Vec<ModelEntry> {
    __fmi3_export_registry()
}

/// Registers the models a cdylib exports (once per library): `fmi3::export_models!(A, B);`.
/// `fmi3InstantiateCoSimulation` then creates the model whose instantiation token the master
/// passes.
#[macro_export]
macro_rules! export_models {
    ($($model:ty),+ $(,)?) => {
        /// The models this library exports (read by fmi3InstantiateCoSimulation).
        #[unsafe(no_mangle)]
        pub fn __fmi3_export_registry() -> ::std::vec::Vec<$crate::ModelEntry> {
            ::std::vec![$($crate::entry::<$model>()),+]
        }
    };
}

/// The instantiation token: a hash of the model description without it, so it changes
/// whenever the interface does.
pub fn token<M: FmuModel>() -> String {
    fmu_core::xml::identity(&xml::model_description::<M>(""))
}

/// How the library creates an instance of one of its models.
pub struct ModelEntry {
    pub identifier: &'static str,
    pub token: fn() -> String,
    pub create: fn(Ctx, String, Options) -> Box<dyn instance::Component>,
    pub model_description: fn() -> String,
    pub files: fmu_core::files::ModelFiles,
}

/// The registry entry of model `M`.
pub fn entry<M: FmuModel>() -> ModelEntry {
    ModelEntry {
        identifier: M::info().identifier,
        token: token::<M>,
        create: |ctx, token, options| Box::new(instance::Instance::<M>::new(ctx, token, options)),
        model_description: || xml::model_description::<M>(&token::<M>()),
        files: fmu_core::files::ModelFiles {
            identifier: M::info().identifier,
            guid: token::<M>,
            model_description: || xml::model_description::<M>(&token::<M>()),
            documentation_html: fmu_core::docs::documentation_html::<M>,
            variables_markdown: fmu_core::docs::variables_markdown::<M>,
            signature: fmu_core::check::signature::<M>,
            problems: check::problems::<M>,
        },
    }
}

/// The files tool over this library's FMI 3.0 models (`fmu_core::files`).
pub mod files {
    /// Runs `<bin> package|--list|<MODEL> <what>` over [`crate::registry`]: FMI 3.0 FMUs,
    /// their binaries under `binaries/x86_64-linux/` (and the cross-built platforms').
    pub fn files_main() -> std::process::ExitCode {
        let entries: Vec<fmu_core::files::ModelFiles> =
            crate::registry().into_iter().map(|e| e.files).collect();
        fmu_core::files::main(&entries, &PLATFORMS)
    }

    /// FMI 3.0's platform tuples.
    pub const PLATFORMS: [fmu_core::files::Platform; 3] = [
        fmu_core::files::Platform {
            triple: fmu_core::files::HOST_TRIPLE,
            folder: "x86_64-linux",
            suffix: ".so",
        },
        fmu_core::files::Platform {
            triple: "x86_64-pc-windows-gnu",
            folder: "x86_64-windows",
            suffix: ".dll",
        },
        fmu_core::files::Platform {
            triple: "aarch64-unknown-linux-gnu",
            folder: "aarch64-linux",
            suffix: ".so",
        },
    ];
}
