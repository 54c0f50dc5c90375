//! The FMU core, apart from any version of the standard: a model's variable table
//! ([`Variable`]), identity ([`ModelInfo`]), behaviour ([`FmuModel`]) and logging ([`Log`]), the
//! units its variables carry ([`units`]), the checks a model passes when it is registered
//! ([`check`]), the instance machinery every version shares ([`engine`]: get/set with their
//! checks, the committed step, the FMU state's bytes), the XML pieces and documentation both
//! model descriptions share ([`xml`], [`docs`]) and the packager ([`files`]). The adapters
//! `fmi2-export` (FMI 2.0) and `fmi3-export` (FMI 3.0) add the C ABI and the state machine of
//! their version.

pub mod boundary;
pub mod check;
pub mod docs;
pub mod engine;
pub mod files;
pub mod instance;
pub mod logging;
pub mod units;
pub mod xml;

pub use xml::LOG_CATEGORIES;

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

impl Causality {
    /// The name the model descriptions use.
    pub fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

impl Variability {
    /// The name the model descriptions use.
    pub fn name(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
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

/// What a variable is, without its accessors: everything the XML and the docs need.
#[derive(Clone, Debug, PartialEq)]
pub struct VariableMeta {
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
}

impl VariableMeta {
    /// A Real variable named and described `name`, of unit "1", without a range or
    /// dependencies (refine its fields).
    pub fn real(
        name: &str,
        causality: Causality,
        variability: Variability,
        start: Option<f64>,
    ) -> Self {
        Self {
            name: name.into(),
            kind: Kind::Real,
            causality,
            variability,
            unit: "1",
            description: name.into(),
            min: None,
            max: None,
            start,
            depends_on: Vec::new(),
        }
    }

    pub fn initial(&self) -> Option<Initial> {
        match self.causality {
            Causality::Parameter => Some(Initial::Exact),
            Causality::Output | Causality::Local => Some(Initial::Calculated),
            Causality::Input => None,
        }
    }
}

/// One row of a model's variable table: what it is, and how get/set reach the model.
pub struct Variable<M> {
    pub meta: VariableMeta,
    pub get: Getter<M>,
    pub set: Option<Setter<M>>,
    pub check: Option<Check>,
}

impl<M> Variable<M> {
    /// The variable `meta`, read by `get`, not settable (add [`Self::writing`],
    /// [`Self::checked`]).
    pub fn reading(meta: VariableMeta, get: impl Fn(&M) -> f64 + Send + Sync + 'static) -> Self {
        Self {
            meta,
            get: Box::new(get),
            set: None,
            check: None,
        }
    }
    /// Settable through `set`.
    pub fn writing(mut self, set: impl Fn(&mut M, f64) + Send + Sync + 'static) -> Self {
        self.set = Some(Box::new(set));
        self
    }
    /// A value is refused with the message `check` returns.
    pub fn checked(
        mut self,
        check: impl Fn(f64) -> Result<(), String> + Send + Sync + 'static,
    ) -> Self {
        self.check = Some(Box::new(check));
        self
    }
}

impl<M> core::ops::Deref for Variable<M> {
    type Target = VariableMeta;
    fn deref(&self) -> &VariableMeta {
        &self.meta
    }
}

impl<M> core::ops::DerefMut for Variable<M> {
    fn deref_mut(&mut self) -> &mut VariableMeta {
        &mut self.meta
    }
}

/// One row of a variable table as a test or a tool sees it: what it is and whether a master
/// may set it.
#[derive(Clone, Debug, PartialEq)]
pub struct VariableInfo {
    pub meta: VariableMeta,
    pub settable: bool,
}

impl core::ops::Deref for VariableInfo {
    type Target = VariableMeta;
    fn deref(&self) -> &VariableMeta {
        &self.meta
    }
}

impl VariableInfo {
    pub fn of<M>(v: &Variable<M>) -> Self {
        Self {
            meta: v.meta.clone(),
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
    /// What each of the adapters' four log categories (events, warnings, errors, all) reports
    /// for this model.
    pub log_categories: [&'static str; 4],
    /// canHandleVariableCommunicationStepSize.
    pub can_handle_variable_step: bool,
    /// The longest communication step the model accepts at its defaults (a sampled controller:
    /// its period), None when any step is accepted.
    pub max_step: Option<f64>,
}

impl ModelInfo {
    /// A model named `name` (model name and identifier), any step size, the generic log
    /// categories, the experiment 0 to `stop` in steps of `step`.
    pub const fn new(
        name: &'static str,
        description: &'static str,
        version: &'static str,
        (stop, step): (f64, f64),
    ) -> Self {
        Self {
            model_name: name,
            identifier: name,
            description,
            version,
            default_start: 0.0,
            default_stop: stop,
            default_step: step,
            log_categories: Self::LOG_CATEGORIES,
            can_handle_variable_step: true,
            max_step: None,
        }
    }

    /// Descriptions of the log categories that fit any model.
    pub const LOG_CATEGORIES: [&'static str; 4] = [
        "Initialization, resets, parameter changes and other events",
        "Warnings: results outside what the model guarantees",
        "Errors: illegal call sequences, invalid values, refused steps",
        "Everything, including per-step diagnostics",
    ];
}

/// Which messages reach the master's logger: `loggingOn` and the enabled categories of
/// [`LOG_CATEGORIES`] (fmi2SetDebugLogging, fmi3SetDebugLogging). Errors always pass.
#[derive(Clone, Copy, Debug)]
pub struct LogFilter {
    logging_on: bool,
    enabled: [bool; 4],
}

impl LogFilter {
    pub fn new(logging_on: bool) -> Self {
        Self {
            logging_on,
            enabled: [true; 4],
        }
    }

    /// Enables the named categories (all when empty); returns the names it does not know, which
    /// are ignored.
    pub fn set(&mut self, on: bool, categories: &[String]) -> Vec<String> {
        self.logging_on = on;
        if categories.is_empty() {
            self.enabled = [true; 4];
            return Vec::new();
        }
        let mut enabled = [false; 4];
        let mut unknown = Vec::new();
        for c in categories {
            match LOG_CATEGORIES.iter().position(|n| n == c) {
                Some(i) => enabled[i] = true,
                None => unknown.push(c.clone()),
            }
        }
        self.enabled = enabled;
        unknown
    }

    /// Whether a message of `category` (an index into [`LOG_CATEGORIES`]) passes; `forced`
    /// (an error, a warning the master must see) always does.
    pub fn passes(&self, category: usize, forced: bool) -> bool {
        forced || (self.logging_on && (self.enabled[category] || self.enabled[3]))
    }
}

/// Where a model reports what happened: the FMI version's logger (category and status are the
/// adapter's business).
pub trait Log {
    /// Initialization, resets, parameter changes and other events.
    fn event(&self, msg: &str);
    /// Results outside what the model guarantees.
    fn warning(&self, msg: &str);
    fn error(&self, msg: &str);
    /// Per-step diagnostics.
    fn debug(&self, msg: &str);
    /// Whether [`Log::debug`] reaches the master: a per-step message is formatted only then.
    fn debug_enabled(&self) -> bool {
        true
    }
}

/// A co-simulation model. All methods run inside `catch_unwind`; errors are messages the
/// adapter logs and turns into the FMI version's error status.
pub trait FmuModel: Clone + Send + 'static {
    fn info() -> ModelInfo;
    /// The variable table; value reference = position.
    fn variables() -> Vec<Variable<Self>>;
    /// A fresh model with every variable at its start value.
    fn new() -> Self;
    /// Checks the parameters together (ranges are checked per set from the table); none by
    /// default.
    fn validate(&self) -> Result<(), String> {
        Ok(())
    }
    /// Called when a tunable parameter changed between steps (nothing to do by default).
    fn tunables_changed(&mut self, _log: &dyn Log) -> Result<(), String> {
        Ok(())
    }
    /// Recomputes outputs after inputs or parameters changed (lazy, before a read); a model
    /// whose outputs are its state has nothing to do.
    fn update(&mut self, _time: f64, _log: &dyn Log) -> Result<(), String> {
        Ok(())
    }
    /// Leaves Initialization Mode at `time` (nothing to do by default).
    fn exit_initialization(&mut self, _time: f64, _log: &dyn Log) -> Result<(), String> {
        Ok(())
    }
    /// Advances from `time` over `step`.
    fn do_step(&mut self, time: f64, step: f64, log: &dyn Log) -> Result<(), String>;
    /// Dynamic state as numbers (parameters included), for FMU state serialization.
    fn save(&self, out: &mut Vec<f64>);
    /// Restores what `save` wrote.
    fn load(&mut self, data: &[f64]) -> Result<(), String>;

    /// The period of the model's time events with the current parameters (a sampled
    /// controller: its sample period), None for a model without them. An adapter whose master
    /// handles events (FMI 3.0 event mode) reports them; one that does not steps the model with
    /// [`FmuModel::do_step`], which samples at every communication point.
    fn event_period(&self) -> Option<f64> {
        None
    }

    /// Switches the model to event-driven sampling (FMI 3.0 `eventModeUsed`): samples are taken
    /// only by [`FmuModel::time_event`], and outputs hold between them.
    fn use_time_events(&mut self, _on: bool) {}

    /// The model's time event at `time` (FMI 3.0 `fmi3UpdateDiscreteStates`): a sampled
    /// controller takes its sample here, from the inputs set now.
    fn time_event(&mut self, _time: f64, _log: &dyn Log) -> Result<(), String> {
        Ok(())
    }

    /// Advances from `time` over `step`, a step with no time event inside (the FMI 3.0 step
    /// mode between events). A model without events steps as in [`FmuModel::do_step`].
    fn hold(&mut self, time: f64, step: f64, log: &dyn Log) -> Result<(), String> {
        self.do_step(time, step, log)
    }

    /// True when [`FmuModel::do_step`], [`FmuModel::time_event`] and [`FmuModel::hold`] leave
    /// the model as it was when they fail, and every output finite when they succeed (a model
    /// that computes its step first and commits it last): the engine then steps it in place
    /// instead of on a copy it commits. False by default.
    fn steps_atomically() -> bool {
        false
    }
}

/// FNV-1a 64-bit.
pub fn fnv1a(bytes: &[u8], seed: u64) -> u64 {
    bytes.iter().fold(seed, |h, b| {
        (h ^ *b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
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
