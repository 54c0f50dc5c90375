//! The parameter vocabulary every model uses: a row ([`ParamSpec`]: name, unit, range,
//! tunability, description, accessors), a measured input ([`InputSpec`]), and [`params!`], which
//! writes a parameter struct, its `Default` and its table from one declaration per parameter.
//! The controller rows every plant shares (sampling, QP and observer tuning, disturbance class)
//! are written once, in the groups of [`params!`] (`@sampling`, `@qp`, `@class`) and in
//! [`crate::tuning`].

/// One parameter of a parameter struct `S`.
pub struct ParamSpec<S> {
    pub name: &'static str,
    /// Unit symbol (SI), "1" when dimensionless.
    pub unit: &'static str,
    pub description: &'static str,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The minimum itself is excluded (value must be > min).
    pub strict_min: bool,
    pub integer: bool,
    /// May change between steps of a running simulation.
    pub tunable: bool,
    /// Listed after the outputs that follow the parameters in an FMU (added after a release:
    /// the value references of what was there stay).
    pub after_outputs: bool,
    /// Listed last in an FMU, after its late inputs (a controller) or late outputs (a plant):
    /// added after the release that brought those.
    pub after_inputs: bool,
    pub get: fn(&S) -> f64,
    pub set: fn(&mut S, f64),
}

impl<S> ParamSpec<S> {
    /// Checks `value` against the range; the error names the parameter.
    pub fn check(&self, value: f64) -> Result<(), ParamError> {
        let error = |kind| {
            Err(ParamError {
                name: self.name,
                value,
                kind,
                range: self.range_text(),
            })
        };
        if !value.is_finite() {
            return error(ParamErrorKind::NotFinite);
        }
        if self.integer && value.fract() != 0.0 {
            return error(ParamErrorKind::NotInteger);
        }
        if let Some(min) = self.min
            && (value < min || (self.strict_min && value == min))
        {
            return error(ParamErrorKind::BelowMin {
                min,
                strict: self.strict_min,
            });
        }
        if let Some(max) = self.max
            && value > max
        {
            return error(ParamErrorKind::AboveMax { max });
        }
        Ok(())
    }

    /// " (valid: lo <= NAME <= hi)" with the bounds as numbers, or "" when unbounded.
    pub fn range_text(&self) -> String {
        let lo = self
            .min
            .map(|m| format!("{m} {} ", if self.strict_min { "<" } else { "<=" }));
        let hi = self.max.map(|m| format!(" <= {m}"));
        if lo.is_none() && hi.is_none() {
            return String::new();
        }
        format!(
            " (valid: {}{}{})",
            lo.unwrap_or_default(),
            self.name,
            hi.unwrap_or_default()
        )
    }
}

/// A parameter row without its accessors: what [`params!`] declares, and what two tables of
/// one plant share (e.g. a vehicle's mass in the controller's and the vehicle's table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    pub default: f64,
    pub min: f64,
    pub max: f64,
    pub strict_min: bool,
    pub integer: bool,
    pub tunable: bool,
    pub after_outputs: bool,
    pub after_inputs: bool,
}

impl Row {
    /// A fixed Real row in `[min, max]`; refine with [`Self::tunable`], [`Self::integer`],
    /// [`Self::above_min`].
    pub const fn new(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        default: f64,
        [min, max]: [f64; 2],
    ) -> Self {
        Self {
            name,
            unit,
            description: description.trim_ascii(),
            default,
            min,
            max,
            strict_min: false,
            integer: false,
            tunable: false,
            after_outputs: false,
            after_inputs: false,
        }
    }
    /// May change between steps.
    pub const fn tunable(mut self) -> Self {
        self.tunable = true;
        self
    }
    /// Listed after the late outputs in an FMU ([`ParamSpec::after_outputs`]).
    pub const fn after_outputs(mut self) -> Self {
        self.after_outputs = true;
        self
    }
    /// Listed last in an FMU ([`ParamSpec::after_inputs`]).
    pub const fn after_inputs(mut self) -> Self {
        self.after_inputs = true;
        self
    }
    /// Whole numbers only (an FMI Integer).
    pub const fn integer(mut self) -> Self {
        self.integer = true;
        self
    }
    /// The same row with another description (a plant that says more of it).
    pub const fn described(mut self, description: &'static str) -> Self {
        self.description = description.trim_ascii();
        self
    }
    /// The same row with another default.
    /// The same row in another unit (a shared row whose unit derives from the plant's).
    pub const fn with_unit(mut self, unit: &'static str) -> Self {
        self.unit = unit;
        self
    }
    pub const fn with_default(mut self, default: f64) -> Self {
        self.default = default;
        self
    }
    /// The minimum itself is excluded.
    pub const fn above_min(mut self) -> Self {
        self.strict_min = true;
        self
    }
    /// The row of a struct's field read by `get` and written by `set`.
    pub const fn spec<S>(self, get: fn(&S) -> f64, set: fn(&mut S, f64)) -> ParamSpec<S> {
        ParamSpec {
            name: self.name,
            unit: self.unit,
            description: self.description,
            min: Some(self.min),
            max: Some(self.max),
            strict_min: self.strict_min,
            integer: self.integer,
            tunable: self.tunable,
            after_outputs: self.after_outputs,
            after_inputs: self.after_inputs,
            get,
            set,
        }
    }
}

/// A parameter struct with its table (written by [`params!`]).
pub trait Table: Sized + 'static {
    fn table() -> &'static [ParamSpec<Self>];
}

/// What every parameter struct is: a plain value, shared between threads.
pub trait ParamStruct:
    Copy + Default + PartialEq + core::fmt::Debug + Send + Sync + 'static
{
}

impl<T: Copy + Default + PartialEq + core::fmt::Debug + Send + Sync + 'static> ParamStruct for T {}

/// Looks a parameter up by name.
pub fn find<'a, S>(table: &'a [ParamSpec<S>], name: &str) -> Option<&'a ParamSpec<S>> {
    table.iter().find(|p| p.name == name)
}

/// Sets a parameter by name after checking its range.
pub fn set_by_name<S>(
    table: &[ParamSpec<S>],
    s: &mut S,
    name: &str,
    value: f64,
) -> Result<(), ParamError> {
    let spec = find(table, name).ok_or_else(|| ParamError::unknown(name))?;
    spec.check(value)?;
    (spec.set)(s, value);
    Ok(())
}

/// A `B` at its defaults with every row it shares by name with `a` copied from `a` (one
/// plant's parameters seen as another's that has the same rows).
pub fn shared_rows<A: Table, B: Table + Default>(a: &A) -> B {
    let mut b = B::default();
    for row in B::table() {
        if let Some(from) = find(A::table(), row.name) {
            (row.set)(&mut b, (from.get)(a));
        }
    }
    b
}

/// `s` with `values` set by name, each checked against its row.
pub fn with_values<S: Table>(mut s: S, values: &[(&str, f64)]) -> Result<S, ParamError> {
    for (name, value) in values {
        set_by_name(S::table(), &mut s, name, *value)?;
    }
    Ok(s)
}

/// Checks every parameter of `s` against its row of `table`.
pub fn check_all<S>(table: &[ParamSpec<S>], s: &S) -> Result<(), ParamError> {
    table.iter().try_for_each(|p| p.check((p.get)(s)))
}

/// A measured input of the controller, with its physically meaningful range.
pub struct InputSpec {
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    pub start: f64,
    pub min: f64,
    pub max: f64,
    /// Listed after the parameters in an FMU (added after a release: the value references
    /// of what was there stay).
    pub after_parameters: bool,
}

impl InputSpec {
    /// An input starting at `start` within `[min, max]`.
    pub const fn new(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        start: f64,
        [min, max]: [f64; 2],
    ) -> Self {
        Self {
            name,
            unit,
            description,
            start,
            min,
            max,
            after_parameters: false,
        }
    }

    /// This input listed after the parameters ([`Self::after_parameters`]).
    pub const fn after_parameters(self) -> Self {
        Self {
            after_parameters: true,
            ..self
        }
    }
}

/// Why a parameter value was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", self.message())]
pub struct ParamError {
    pub name: &'static str,
    pub value: f64,
    pub kind: ParamErrorKind,
    /// " (valid: lo <= NAME <= hi)", or "".
    pub range: String,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ParamErrorKind {
    NotFinite,
    NotInteger,
    BelowMin {
        min: f64,
        strict: bool,
    },
    AboveMax {
        max: f64,
    },
    /// No parameter has this name (the name is in [`ParamError::range`]).
    Unknown,
}

impl ParamError {
    fn unknown(name: &str) -> Self {
        Self {
            name: "",
            value: f64::NAN,
            kind: ParamErrorKind::Unknown,
            range: name.to_string(),
        }
    }
}

impl ParamError {
    fn message(&self) -> String {
        let (name, value, range) = (self.name, self.value, &self.range);
        match &self.kind {
            ParamErrorKind::NotFinite => format!("{name} = {value} is not finite"),
            ParamErrorKind::NotInteger => format!("{name} = {value} must be an integer"),
            ParamErrorKind::BelowMin { min, strict } => {
                let op = if *strict { ">" } else { ">=" };
                format!("{name} = {value} must be {op} {min}{range}")
            }
            ParamErrorKind::AboveMax { max } => format!("{name} = {value} must be <= {max}{range}"),
            ParamErrorKind::Unknown => format!("unknown parameter '{range}'"),
        }
    }
}

impl From<ParamError> for String {
    fn from(e: ParamError) -> String {
        e.to_string()
    }
}

/// Parameters each inside its range but together outside what the method covers: the
/// parameter to change, and why, in one line.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct Refusal {
    pub parameter: &'static str,
    pub message: String,
}

impl Refusal {
    /// A refusal of the parameter `row` (the row names it: its name is spelled once, where
    /// the row is declared), saying why in one line.
    pub fn new(row: &Row, message: impl Into<String>) -> Self {
        Self {
            parameter: row.name,
            message: message.into(),
        }
    }
}

impl From<Refusal> for String {
    fn from(e: Refusal) -> String {
        e.message
    }
}

/// Why a parameter set was refused: a value outside its row, or a combination the method does
/// not cover.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Invalid {
    #[error(transparent)]
    Range(#[from] ParamError),
    #[error(transparent)]
    Joint(#[from] Refusal),
}

impl Invalid {
    /// The parameter to change.
    pub fn parameter(&self) -> &str {
        match self {
            Invalid::Range(e) if e.kind == ParamErrorKind::Unknown => &e.range,
            Invalid::Range(e) => e.name,
            Invalid::Joint(r) => r.parameter,
        }
    }
}

impl From<Invalid> for String {
    fn from(e: Invalid) -> String {
        e.to_string()
    }
}

/// The description of the shared `d_max` row (a plant's test vehicle that reports h with it
/// declares the same row).
/// The rows every controller (or test plant) shares, written once: the `params!` groups
/// insert them with the plant's defaults and units, and a refusal names them through these.
pub mod shared {
    use super::Row;

    pub const MODE: Row = Row::new("mode", "1", "Controller: 0 = SCC (nominal CBF-CLF QP), 1 = DOBSCC with the continuous constraint (13) as published, 2 = sampled-data DOBSCC (21) certified over the whole hold", 0.0, [0.0, 2.0]).integer();
    pub const LATENCY_STEPS: Row = Row::new("latency_steps", "1", "Steps between a sample and the application of its input: 0 = u applied in the step it was computed for (masters that set inputs, then read u), 1 = applied one step late (Jacobi masters such as libcosim read u after the step); the certificate covers the inputs already decided and the observer uses the input actually applied", 0.0, [0.0, crate::controller::MAX_LATENCY as f64]).integer();
    pub const T_S: Row = Row::new("T_s", "s", "Sampling period T: the longest hold covered by the certificate; a communication step longer than T_s is refused", 0.0, [0.0, 10.0]).above_min();
    pub const BETA_C: Row = Row::new(
        "beta_c",
        "1/s",
        "CBF rate beta_c; Theorem 1 needs 2 beta_e > beta_c > 0",
        0.0,
        [0.0, 1e6],
    )
    .above_min();
    pub const SIGMA: Row = Row::new(
        "sigma",
        "1/s",
        "CLF rate sigma (mode 2: sigma_d = 1 - exp(-sigma T_s))",
        0.0,
        [0.0, 1e6],
    )
    .above_min()
    .tunable();
    pub const BETA_E: Row = Row::new(
        "beta_e",
        "1/s",
        "Observer error decay rate beta_e of Lemma 1 used by mode 1 (2 beta_e > beta_c)",
        0.0,
        [0.0, 1e6],
    )
    .above_min();
    pub const BETA: Row = Row::new(
        "beta",
        "1",
        "Weight beta of h_e = h - beta e^2/2 (12), used by mode 1",
        0.0,
        [0.0, 1e12],
    )
    .above_min();
    pub const MU: Row = Row::new(
        "mu",
        "1",
        "Penalty mu of the CLF slack delta in the QP (17)",
        0.0,
        [0.0, 1e12],
    )
    .above_min()
    .tunable();
    pub const H: Row = Row::new(
        "H",
        "1",
        "Weight H of (u_bar - u_ref)^2 in the QP (17)",
        0.0,
        [0.0, 1e12],
    )
    .above_min()
    .tunable();
    pub const OMEGA: Row = Row::new(
        "omega",
        "rad/s",
        "Angular frequency of the harmonic disturbance model A = [0 1; -omega^2 0], C = [1 0] (31)",
        0.0,
        [0.0, 1e5],
    )
    .above_min();
    pub const XI_HAT0_1: Row = Row::new(
        "xi_hat0_1",
        "1",
        "Observer initial estimate of the harmonic part of the disturbance",
        0.0,
        [-1e6, 1e6],
    );
    pub const XI_HAT0_2: Row = Row::new(
        "xi_hat0_2",
        "1",
        "Observer initial estimate of the disturbance rate",
        0.0,
        [-1e9, 1e9],
    );
    pub const XI_ERR0_MAX: Row = Row::new(
        "xi_err0_max",
        "1",
        "Declared bound on the initial error of the harmonic estimate, sqrt(e^2 + (e'/omega)^2) (a bias estimate starts at 0, its error within the bias bound)",
        0.0,
        [0.0, 1e6],
    );
    pub const D_MAX: Row = Row::new("d_max", "1", super::D_MAX_DESCRIPTION, 0.0, [0.0, 1e6]);
    pub const DD_MAX: Row = Row::new(
        "dd_max",
        "1",
        "Declared disturbance rate bound |d'| <= dd_max (at least omega d_max for the harmonic class)",
        0.0,
        [0.0, 1e9],
    );
    pub const DIST_AMP: Row = Row::new(
        "dist_amp",
        "1",
        "Amplitude of the disturbance d = dist_bias + dist_amp cos(2 pi dist_freq t + dist_phase)",
        0.0,
        [-1e9, 1e9],
    );
    pub const DIST_FREQ: Row = Row::new(
        "dist_freq",
        "Hz",
        "Frequency of the disturbance",
        0.0,
        [0.0, 1e4],
    );
    pub const DIST_PHASE: Row = Row::new(
        "dist_phase",
        "rad",
        "Phase of the disturbance",
        0.0,
        [-1e3, 1e3],
    );
    pub const DIST_BIAS: Row = Row::new(
        "dist_bias",
        "1",
        "Constant part of the disturbance",
        0.0,
        [-1e9, 1e9],
    );
    pub const MAX_SUBSTEP: Row = Row::new("max_substep", "s", "Largest RK4 sub-step inside a communication step (peaks are taken over the sub-step points)", 0.0, [0.0, 1.0]).above_min();
}

/// A parameter table that names the units of u, d, h and V (`units` in [`params!`]).
pub trait HasUnits {
    const UNITS: crate::setup::OutputUnits;
}

pub const D_MAX_DESCRIPTION: &str = "Declared bound on the disturbance: the amplitude of the harmonic (disturbance models 0 and 1), the whole |d| (bounded rate, model 2)";

/// One declaration per parameter: writes the struct (one `f64` field per row, documented by
/// the row's description), its `Default` (the rows' defaults) and a static table of
/// [`ParamSpec`] in declaration order (the order of the FMU's value references).
///
/// ```ignore
/// dobscc::params! {
///     /// Every parameter of my controller.
///     pub struct MyParams in MY_PARAMS, units MY_UNITS {
///         @sampling { mode: 2.0, T_s: 0.01 }
///         /// Heat capacity
///         c "C": "J/K" = 50.0, [1e-3, 1e9];
///         /// Temperature reference (may lie above T_max)
///         t_ref "T_ref": "K" = 340.0, [0.0, 1e4], tunable;
///         @qp { beta_c: 2.0, sigma: 1.0, beta_e: 2.0, beta: 1e-3, mu: 1e-2, H: 1e-4, omega: 1.0 }
///         /// Observer gain
///         l_1 "l_1": "1/s" = 8.0, [-1e9, 1e9];
///         @class { xi_err0_max: 40.0, d_max: 40.0, dd_max: 40.0 }
///     }
/// }
/// ```
///
/// A row is `field "NAME": "unit" = default, [min, max]` followed by any of the flags
/// `tunable` (may change between steps), `integer` (an FMI Integer), `above_min` (the minimum
/// itself is excluded). `field = path::ROW;` takes a [`Row`] constant declared elsewhere (a row
/// two tables share), `a, b = module::{A, B};` several from one module. The groups insert the
/// shared controller rows where they stand, with units from `units` (an
/// [`crate::setup::OutputUnits`] constant) and the plant's defaults; a struct with groups
/// implements [`crate::tuning::HasTuning`] (its units included).
#[macro_export]
macro_rules! params {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident in $table:ident $(, units $units:path)? {
            $($body:tt)*
        }
    ) => {
        $crate::params!(@rows [$(#[$meta])* $vis $name $table] ($($units)?) [] $($body)*);
    };

    // A row of the plant's own.
    (@rows $hdr:tt $u:tt [$($acc:tt)*]
        $(#[doc = $doc:literal])*
        $field:ident $pname:literal : $unit:literal = $default:expr, [$lo:expr, $hi:expr] $(, $flag:ident)* ;
        $($rest:tt)*
    ) => {
        $crate::params!(@rows $hdr $u [$($acc)*
            ($field, $crate::params::Row::new($pname, $unit, concat!($($doc),*), $default, [$lo, $hi]) $(.$flag())*, concat!($($doc),*))
        ] $($rest)*);
    };

    // Rows declared elsewhere, several from one module: `m, g = rows::{M, G};`.
    (@rows $hdr:tt $u:tt [$($acc:tt)*]
        $($field:ident),+ = $module:ident :: { $($row:ident),+ $(,)? };
        $($rest:tt)*
    ) => {
        $crate::params!(@rows $hdr $u [$($acc)* $(($field, $module::$row, concat!("The row `", stringify!($module), "::", stringify!($row), "`.")))+] $($rest)*);
    };

    // A row declared elsewhere (a `Row` constant).
    (@rows $hdr:tt $u:tt [$($acc:tt)*]
        $(#[doc = $doc:literal])*
        $field:ident = $row:path;
        $($rest:tt)*
    ) => {
        $crate::params!(@rows $hdr $u [$($acc)* ($field, $row, concat!("The row `", stringify!($row), "`.", $($doc),*))] $($rest)*);
    };

    // The sampling rows.
    (@rows [$(#[$meta:meta])* $vis:vis $name:ident $table:ident] ($units:path) [$($acc:tt)*]
        @sampling { mode: $mode:expr, T_s: $ts:expr $(,)? }
        $($rest:tt)*
    ) => {
        impl $crate::tuning::HasTuning for $name {
            fn tuning(&self) -> $crate::tuning::DobsccTuning {
                $crate::tuning::DobsccTuning {
                    mode: self.mode,
                    t_s: self.t_s,
                    latency_steps: self.latency_steps,
                    rates: $crate::controller::Rates {
                        beta_c: self.beta_c,
                        sigma: self.sigma,
                        beta_e: self.beta_e,
                        beta: self.beta,
                        mu: self.mu,
                        h_weight: self.h_weight,
                    },
                    omega: self.omega,
                    xi_hat0_1: self.xi_hat0_1,
                    xi_hat0_2: self.xi_hat0_2,
                    xi_err0_max: self.xi_err0_max,
                    d_max: self.d_max,
                    dd_max: self.dd_max,
                }
            }
        }
        $crate::params!(@rows [$(#[$meta])* $vis $name $table] ($units) [$($acc)*
            (mode, $crate::params::shared::MODE.with_default($mode), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (latency_steps, $crate::params::shared::LATENCY_STEPS, "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (t_s, $crate::params::shared::T_S.with_default($ts), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
        ] $($rest)*);
    };

    // The QP and observer rates.
    (@rows $hdr:tt ($units:path) [$($acc:tt)*]
        @qp {
            beta_c: $beta_c:expr, sigma: $sigma:expr, beta_e: $beta_e:expr, beta: $beta:expr,
            mu: $mu:expr, H: $h:expr, omega: $omega:expr $(,)?
        }
        $($rest:tt)*
    ) => {
        $crate::params!(@rows $hdr ($units) [$($acc)*
            (beta_c, $crate::params::shared::BETA_C.with_default($beta_c), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (sigma, $crate::params::shared::SIGMA.with_default($sigma), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (beta_e, $crate::params::shared::BETA_E.with_default($beta_e), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (beta, $crate::params::shared::BETA.with_default($beta).with_unit($units.error_weight), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (mu, $crate::params::shared::MU.with_default($mu).with_unit($units.slack_penalty), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (h_weight, $crate::params::shared::H.with_default($h).with_unit($units.input_weight), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (omega, $crate::params::shared::OMEGA.with_default($omega), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
        ] $($rest)*);
    };

    // The observer's start and the declared disturbance class.
    (@rows $hdr:tt ($units:path) [$($acc:tt)*]
        @class { xi_err0_max: $e0:expr, d_max: $d_max:expr, dd_max: $dd_max:expr $(,)? }
        $($rest:tt)*
    ) => {
        $crate::params!(@rows $hdr ($units) [$($acc)*
            (xi_hat0_1, $crate::params::shared::XI_HAT0_1.with_unit($units.disturbance), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (xi_hat0_2, $crate::params::shared::XI_HAT0_2.with_unit($units.disturbance_rate), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (xi_err0_max, $crate::params::shared::XI_ERR0_MAX.with_default($e0).with_unit($units.disturbance), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (d_max, $crate::params::shared::D_MAX.with_default($d_max).with_unit($units.disturbance), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
            (dd_max, $crate::params::shared::DD_MAX.with_default($dd_max).with_unit($units.disturbance_rate), "Shared tuning row, see `dobscc::tuning::DobsccTuning`.")
        ] $($rest)*);
    };

    // A test plant's disturbance and integration rows.
    (@rows [$(#[$meta:meta])* $vis:vis $name:ident $table:ident] ($units:path) [$($acc:tt)*]
        @wave { dist_amp: $amp:expr, dist_freq: $freq:expr, max_substep: $sub:expr $(,)? }
        $($rest:tt)*
    ) => {
        impl $crate::simulated::HasWave for $name {
            fn wave(&self) -> $crate::sim::Wave {
                $crate::sim::Wave {
                    bias: self.dist_bias,
                    amp: self.dist_amp,
                    freq: self.dist_freq,
                    phase: self.dist_phase,
                }
            }
            fn max_substep(&self) -> f64 {
                self.max_substep
            }
        }
        $crate::params!(@rows [$(#[$meta])* $vis $name $table] ($units) [$($acc)*
            (dist_amp, $crate::params::shared::DIST_AMP.with_default($amp).with_unit($units.disturbance), "Shared test-plant row, see `dobscc::simulated::HasWave`.")
            (dist_freq, $crate::params::shared::DIST_FREQ.with_default($freq), "Shared test-plant row, see `dobscc::simulated::HasWave`.")
            (dist_phase, $crate::params::shared::DIST_PHASE, "Shared test-plant row, see `dobscc::simulated::HasWave`.")
            (dist_bias, $crate::params::shared::DIST_BIAS.with_unit($units.disturbance), "Shared test-plant row, see `dobscc::simulated::HasWave`.")
            (max_substep, $crate::params::shared::MAX_SUBSTEP.with_default($sub), "Shared test-plant row, see `dobscc::simulated::HasWave`.")
        ] $($rest)*);
    };

    // Everything collected.
    (@rows $hdr:tt $u:tt [$($rows:tt)*]) => {
        $crate::params!(@emit $hdr $($rows)*);
        $crate::params!(@units $hdr $u);
    };

    // The table's units, when it names them.
    (@units [$(#[$meta:meta])* $vis:vis $name:ident $table:ident] ($units:path)) => {
        impl $crate::params::HasUnits for $name {
            const UNITS: $crate::setup::OutputUnits = $units;
        }
    };
    (@units $hdr:tt ()) => {};

    (@emit [$(#[$meta:meta])* $vis:vis $name:ident $table:ident]
        $(($field:ident, $row:expr, $doc:expr))*
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        $vis struct $name {
            $(#[doc = $doc] pub $field: f64,)*
        }

        impl ::core::default::Default for $name {
            fn default() -> Self {
                Self { $($field: const { $row.default },)* }
            }
        }

        // A default outside its range does not compile.
        const _: () = {
            $(
                let row = $row;
                assert!(
                    row.min <= row.default && row.default <= row.max
                        && !(row.strict_min && row.default == row.min),
                    concat!("the default of `", stringify!($field), "` is outside its range")
                );
            )*
        };

        impl $crate::params::Table for $name {
            fn table() -> &'static [$crate::params::ParamSpec<Self>] {
                $table
            }
        }

        /// The parameter table, in declaration order.
        $vis static $table: &[$crate::params::ParamSpec<$name>] = &[$(
            $row.spec(|s: &$name| s.$field, |s: &mut $name, v| s.$field = v),
        )*];
    };
}
