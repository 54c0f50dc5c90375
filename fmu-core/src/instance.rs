//! What an FMU instance of every FMI version shares: the log, the [`Engine`], the state of the
//! version's state machine with its one escalation path ([`Core::fail`]), get/set, reset, and
//! FMU states (saved, restored, serialized). A version states only what differs
//! ([`Version`]): its states and their names, its log callback, how the master instantiated it,
//! and what it saves beside the engine; its adapter implements the calls of its own state
//! machine over a [`Core`].

use std::any::Any;

use crate::boundary::{self, FmuStates, Guarded, Status};
use crate::engine::{Engine, Phase, Snapshot, StateFormat};
use crate::logging::{LogCtx, LogSink};
use crate::{FmuModel, Kind, Log};

/// The names of a version's functions that the shared code logs under.
pub struct FunctionNames {
    pub set_debug_logging: &'static str,
    pub set_state: &'static str,
    pub serialize_state: &'static str,
    pub deserialize_state: &'static str,
}

/// A version's instance states: each a distinct bit (the masks of the version's `allowed`
/// table), with its name in messages. Declared by [`instance_states!`].
pub trait MachineState: Copy + PartialEq + Send + 'static {
    /// Every state, the first the one after instantiation, the last the error state.
    const ALL: &'static [Self];
    fn bits(self) -> u32;
    /// The state as the standard names it in messages.
    fn name(self) -> &'static str;
}

/// Declares a version's instance states (`Name = bit => "name in messages"`, the first the
/// state after instantiation, the last the error state) and `mask`, the states a function may
/// be called in as one number.
#[macro_export]
macro_rules! instance_states {
    ($(#[$doc:meta])* pub enum $t:ident { $($state:ident = $bit:literal => $name:literal),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $t {
            $($state = $bit),+
        }

        impl $crate::instance::MachineState for $t {
            const ALL: &'static [$t] = &[$($t::$state),+];
            fn bits(self) -> u32 {
                self as u32
            }
            fn name(self) -> &'static str {
                match self {
                    $($t::$state => $name),+
                }
            }
        }

        /// The states of `states` as one mask.
        pub const fn mask(states: &[$t]) -> u32 {
            let mut m = 0;
            let mut i = 0;
            while i < states.len() {
                m |= states[i] as u32;
                i += 1;
            }
            m
        }
    };
}

/// One FMI version, as the shared instance needs it.
pub trait Version: Sized + 'static {
    /// The master's log callback.
    type Sink: LogSink;
    type State: MachineState;
    /// How the master instantiated the FMU (fixed for the instance's life).
    type Options: Copy + Send + 'static;
    /// What an instance keeps beside the engine and saves with an FMU state.
    type Saved: Clone + Default + Send + 'static;
    const STATE_FORMAT: StateFormat;
    const NAMES: FunctionNames;
    /// The value reference of the independent variable (time), where the version lists it
    /// beside the model's variables.
    const TIME_VR: Option<u32> = None;
    /// Whether values set in `state` configure the model (initialization is not over).
    fn configuring(state: Self::State) -> bool;
    /// Prepares a fresh or restored engine for the instance's options.
    fn prepare<M: FmuModel>(_engine: &mut Engine<M>, _options: &Self::Options) {}
    /// Why an FMU state saved in `state` cannot be restored into an instance with `options`.
    fn refuses(_state: Self::State, _options: &Self::Options) -> Option<&'static str> {
        None
    }
    /// The saved part as the serialized state's extra numbers (`STATE_FORMAT.extra` of them).
    fn encode_saved(_saved: &Self::Saved) -> Vec<f64> {
        Vec::new()
    }
    /// The saved part from the serialized state's extra numbers.
    fn decode_saved(_extra: &[f64]) -> Result<Self::Saved, &'static str> {
        Ok(Self::Saved::default())
    }
}

/// One instance of model `M` under version `V`.
pub struct Core<V: Version, M: FmuModel> {
    pub ctx: LogCtx<V::Sink>,
    pub engine: Engine<M>,
    pub state: V::State,
    pub options: V::Options,
    pub saved: V::Saved,
    /// The GUID or instantiation token a serialized state must carry.
    token: String,
}

/// What an FMU state holds.
struct Saved<V: Version, M> {
    engine: Snapshot<M>,
    state: V::State,
    saved: V::Saved,
}

impl<V: Version, M: FmuModel> Core<V, M> {
    pub fn new(ctx: LogCtx<V::Sink>, token: String, options: V::Options) -> Self {
        let mut engine = Engine::new();
        V::prepare(&mut engine, &options);
        Self {
            ctx,
            engine,
            state: <V::State as MachineState>::ALL[0],
            options,
            saved: V::Saved::default(),
            token,
        }
    }

    fn error_state() -> V::State {
        <V::State as MachineState>::ALL[<V::State as MachineState>::ALL.len() - 1]
    }

    /// OK, or the engine's refusal logged as `function: msg` (and the error state).
    pub fn or_fail(&mut self, function: &str, r: Result<(), String>) -> Status {
        match r {
            Ok(()) => boundary::OK,
            Err(e) => self.fail(function, &e),
        }
    }

    /// The FMU state `state` of this model, or the refusal logged under `function`.
    fn saved_of<'a>(
        &mut self,
        function: &str,
        state: &'a (dyn Any + Send),
    ) -> Result<&'a Saved<V, M>, Status> {
        state
            .downcast_ref::<Saved<V, M>>()
            .ok_or_else(|| self.fail(function, "the FMU state belongs to another model"))
    }
}

/// The calls every version's instance answers alike (the exports reach them through the
/// adapter's component trait).
pub trait Calls: FmuStates {
    fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Status;
    /// Exactly what instantiation built: fresh model, table, clock and state.
    fn reset(&mut self) -> Status;
    /// Reads `vrs` (unchecked in the error state: the instance reports what it has).
    fn get(&mut self, function: &str, kind: Kind, vrs: &[u32], out: &mut [f64]) -> Status;
    fn set(&mut self, function: &str, kind: Kind, vrs: &[u32], values: &[f64]) -> Status;
    /// The refusal of a function this FMU does not support.
    fn unsupported(&mut self, function: &str) -> Status {
        self.fail(function, "not supported by this FMU")
    }
}

impl<V: Version, M: FmuModel> Calls for Core<V, M> {
    fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Status {
        let unknown = self.ctx.set_debug_logging(on, categories);
        let function = format!("{} {}", M::info().identifier, V::NAMES.set_debug_logging);
        self.ctx.unknown_categories(&function, &unknown)
    }

    fn reset(&mut self) -> Status {
        self.engine.reset();
        V::prepare(&mut self.engine, &self.options);
        self.state = <V::State as MachineState>::ALL[0];
        self.saved = V::Saved::default();
        self.ctx.event("reset");
        boundary::OK
    }

    fn get(&mut self, function: &str, kind: Kind, vrs: &[u32], out: &mut [f64]) -> Status {
        let checked = self.state != Self::error_state();
        if let Some(time_vr) = V::TIME_VR.filter(|t| kind == Kind::Real && vrs.contains(t)) {
            // The independent variable, read one by one beside the table's.
            for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
                let r = if *vr == time_vr {
                    *slot = self.engine.clock.time;
                    Ok(())
                } else {
                    let mut one = [0.0];
                    let r = self.engine.get(kind, &[*vr], &mut one, checked, &self.ctx);
                    *slot = one[0];
                    r
                };
                if r.is_err() {
                    return self.or_fail(function, r);
                }
            }
            return boundary::OK;
        }
        let r = self.engine.get(kind, vrs, out, checked, &self.ctx);
        self.or_fail(function, r)
    }

    fn set(&mut self, function: &str, kind: Kind, vrs: &[u32], values: &[f64]) -> Status {
        let phase = if V::configuring(self.state) {
            Phase::Configuring
        } else {
            Phase::Running
        };
        let r = self.engine.set(
            kind,
            vrs,
            values,
            phase,
            MachineState::name(self.state),
            &self.ctx,
        );
        self.or_fail(function, r)
    }
}

/// The boundary's view of an instance: the state check and the one escalation path.
impl<V: Version, M: FmuModel> Guarded for Core<V, M> {
    fn fail(&mut self, function: &str, msg: &str) -> Status {
        self.ctx
            .error(&format!("{} {function}: {msg}", M::info().identifier));
        self.state = Self::error_state();
        boundary::ERROR
    }

    fn check(&mut self, function: &str, mask: u32) -> Result<(), Status> {
        if MachineState::bits(self.state) & mask == 0 {
            let msg = format!(
                "illegal call sequence (called in {})",
                MachineState::name(self.state)
            );
            return Err(self.fail(function, &msg));
        }
        Ok(())
    }
}

/// FMU states: the engine's snapshot, the instance state and the version's saved part.
impl<V: Version, M: FmuModel> FmuStates for Core<V, M> {
    fn get_fmu_state(&mut self) -> Result<Box<dyn Any + Send>, Status> {
        Ok(Box::new(Saved::<V, M> {
            engine: self.engine.snapshot(),
            state: self.state,
            saved: self.saved.clone(),
        }))
    }

    fn set_fmu_state(&mut self, state: &(dyn Any + Send)) -> Status {
        let s = match self.saved_of(V::NAMES.set_state, state) {
            Ok(s) => s,
            Err(status) => return status,
        };
        if let Some(why) = V::refuses(s.state, &self.options) {
            return self.fail(V::NAMES.set_state, why);
        }
        self.engine.restore(&s.engine);
        V::prepare(&mut self.engine, &self.options);
        self.state = s.state;
        self.saved = s.saved.clone();
        boundary::OK
    }

    fn serialize(&mut self, state: &(dyn Any + Send)) -> Result<Vec<u8>, Status> {
        let s = self.saved_of(V::NAMES.serialize_state, state)?;
        let extra = V::encode_saved(&s.saved);
        Ok(V::STATE_FORMAT.encode(&self.token, s.state, &s.engine, &extra))
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<Box<dyn Any + Send>, Status> {
        let function = V::NAMES.deserialize_state;
        let decoded = match V::STATE_FORMAT.decode::<M, V::State>(&self.token, bytes) {
            Ok(d) => d,
            Err(e) => return Err(self.fail(function, &e)),
        };
        let saved = match V::decode_saved(&decoded.extra) {
            Ok(s) => s,
            Err(e) => return Err(self.fail(function, e)),
        };
        Ok(Box::new(Saved::<V, M> {
            engine: decoded.snapshot,
            state: decoded.state,
            saved,
        }))
    }
}
