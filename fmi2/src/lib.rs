//! A reusable FMI 2.0 co-simulation layer. It knows variables, states and the C ABI, nothing
//! about any model: a model implements [`FmuModel`] and lists its [`Variable`]s; the layer does
//! value references, get/set dispatch, validation order, the state machine, logging, FMU state,
//! serialization and `modelDescription.xml`.

pub mod exports;
pub mod files;
pub mod instance;
pub mod serialize;
pub mod types;
pub mod units;
pub mod xml;

#[cfg(test)]
mod state_machine_tests;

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

/// FMI variable type (only the ones this layer supports).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    Local,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
}

/// Read and write access of one variable on a model `M`.
pub type Getter<M> = Box<dyn Fn(&M) -> f64 + Send + Sync>;
pub type Setter<M> = Box<dyn Fn(&mut M, f64) + Send + Sync>;
/// A per-value check beyond min/max (e.g. a strict bound), with the message to log.
pub type Check = Box<dyn Fn(f64) -> Result<(), String> + Send + Sync>;

/// One row of a model's variable table: everything the XML, the docs and get/set need.
pub struct Variable<M> {
    pub name: String,
    pub kind: Kind,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: &'static str,
    pub description: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Start value (parameters and inputs).
    pub start: Option<f64>,
    /// Names of the inputs an output depends on directly (ModelStructure).
    pub depends_on: Vec<&'static str>,
    pub get: Getter<M>,
    pub set: Option<Setter<M>>,
    pub check: Option<Check>,
}

impl<M> Variable<M> {
    pub fn initial(&self) -> Option<Initial> {
        match self.causality {
            Causality::Parameter => Some(Initial::Exact),
            Causality::Output | Causality::Local => Some(Initial::Calculated),
            Causality::Input => None,
        }
    }
}

/// One row of a variable table without its accessors.
#[derive(Clone, Debug, PartialEq)]
pub struct VariableInfo {
    pub name: String,
    pub kind: Kind,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: &'static str,
    pub description: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub start: Option<f64>,
    pub depends_on: Vec<&'static str>,
    pub settable: bool,
}

impl VariableInfo {
    pub fn of<M>(v: &Variable<M>) -> Self {
        Self {
            name: v.name.clone(),
            kind: v.kind,
            causality: v.causality,
            variability: v.variability,
            unit: v.unit,
            description: v.description.clone(),
            min: v.min,
            max: v.max,
            start: v.start,
            depends_on: v.depends_on.clone(),
            settable: v.set.is_some(),
        }
    }
}

/// Identity and capabilities of a model.
#[derive(Clone, Copy, Debug)]
pub struct ModelInfo {
    pub model_name: &'static str,
    /// modelIdentifier: the shared library's name inside the FMU.
    pub identifier: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub default_start: f64,
    pub default_stop: f64,
    pub default_step: f64,
    /// What each of the layer's log categories ([`xml::LOG_CATEGORIES`]) reports for this model.
    pub log_categories: [&'static str; 4],
    /// canHandleVariableCommunicationStepSize.
    pub can_handle_variable_step: bool,
}

impl ModelInfo {
    /// Descriptions of the log categories that fit any model.
    pub const LOG_CATEGORIES: [&'static str; 4] = [
        "Initialization, resets, parameter changes and other events",
        "Warnings: results outside what the model guarantees",
        "Errors: illegal call sequences, invalid values, refused steps",
        "Everything, including per-step diagnostics",
    ];
}

/// A co-simulation model. All methods run inside `catch_unwind`; errors are messages the layer
/// logs and turns into fmi2Error.
pub trait FmuModel: Clone + Send + 'static {
    fn info() -> ModelInfo;
    /// The variable table; value reference = position.
    fn variables() -> Vec<Variable<Self>>;
    /// A fresh model with every variable at its start value.
    fn new() -> Self;
    /// Checks the parameters together (ranges are checked per set from the table).
    fn validate(&self) -> Result<(), String>;
    /// Called when a tunable parameter changed between steps.
    fn tunables_changed(&mut self, ctx: &mut Ctx) -> Result<(), String>;
    /// Recomputes outputs after inputs or parameters changed (lazy, before a read).
    fn update(&mut self, time: f64, ctx: &mut Ctx) -> Result<(), String>;
    /// Leaves Initialization Mode at `time`.
    fn exit_initialization(&mut self, time: f64, ctx: &mut Ctx) -> Result<(), String>;
    /// Advances from `time` over `step`.
    fn do_step(&mut self, time: f64, step: f64, ctx: &mut Ctx) -> Result<(), String>;
    /// Dynamic state as numbers (parameters included), for FMU state serialization.
    fn save(&self, out: &mut Vec<f64>);
    /// Restores what `save` wrote.
    fn load(&mut self, data: &[f64]) -> Result<(), String>;
}

/// GUID: a hash of the model description without the guid, so it changes whenever the
/// interface does.
pub fn guid<M: FmuModel>() -> String {
    let xml = xml::model_description::<M>("");
    let a = fnv1a(xml.as_bytes(), 0xcbf2_9ce4_8422_2325);
    let b = fnv1a(xml.as_bytes(), 0x6c62_272e_07bb_0142);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// FNV-1a 64-bit.
pub fn fnv1a(bytes: &[u8], seed: u64) -> u64 {
    bytes.iter().fold(seed, |h, b| {
        (h ^ *b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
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
    pub variables_markdown: fn() -> String,
    pub documentation_html: fn() -> String,
}

/// The registry entry of model `M`.
pub fn entry<M: FmuModel>() -> ModelEntry {
    ModelEntry {
        identifier: M::info().identifier,
        guid: guid::<M>,
        create: |ctx, guid| Box::new(instance::Instance::<M>::new(ctx, guid)),
        model_description: || xml::model_description::<M>(&guid::<M>()),
        describe: || M::variables().iter().map(VariableInfo::of).collect(),
        variables_markdown: xml::variables_markdown::<M>,
        documentation_html: xml::documentation_html::<M>,
        signature: || {
            M::variables()
                .iter()
                .map(|v| {
                    let t = if v.kind == Kind::Real { 'R' } else { 'I' };
                    let c = match v.causality {
                        Causality::Parameter => 'p',
                        Causality::Input => 'i',
                        Causality::Output => 'o',
                        Causality::Local => 'l',
                    };
                    format!("{t}{c}")
                })
                .collect()
        },
    }
}

/// The path of an fmuResourceLocation URI: `file:/p`, `file:///p`, `file:////p` and
/// `file://localhost/p`, percent-decoded. Other schemes give None.
pub fn resource_path(uri: &str) -> Option<std::path::PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let rest = rest.strip_prefix("//localhost").unwrap_or(rest);
    let trimmed = rest.trim_start_matches('/');
    let bytes = format!("/{trimmed}").into_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%'
            && i + 2 < bytes.len()
            && let Ok(b) = u8::from_str_radix(std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?, 16)
        {
            out.push(b);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(std::path::PathBuf::from(String::from_utf8(out).ok()?))
}

#[cfg(test)]
mod tests {
    use super::resource_path;
    use std::path::PathBuf;

    #[test]
    fn resource_uris_of_every_form_are_accepted() {
        for uri in [
            "file:/tmp/a%20b/resources",
            "file:///tmp/a%20b/resources",
            "file:////tmp/a%20b/resources",
            "file://localhost/tmp/a%20b/resources",
        ] {
            assert_eq!(
                resource_path(uri),
                Some(PathBuf::from("/tmp/a b/resources")),
                "{uri}"
            );
        }
        assert_eq!(resource_path("http://x/y"), None);
    }
}
