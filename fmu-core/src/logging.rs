//! Logging through a master's callback, for every FMI version: the version states how a
//! message reaches its callback ([`LogSink`]); [`LogCtx`] honours loggingOn and the enabled
//! categories (errors always pass) and is the [`Log`] a model writes to.

use std::ffi::{CStr, CString};

use crate::boundary::{ERROR, OK, Status, WARNING};
use crate::{LOG_CATEGORIES, Log, LogFilter};

/// A master's logging callback of one FMI version.
pub trait LogSink: Clone + Send {
    /// Passes `msg` of `category` at `status` to the master (nothing without a callback).
    fn deliver(&self, status: Status, category: &CStr, msg: &str);
}

/// The log of one instance: its sink and which messages pass.
#[derive(Clone)]
pub struct LogCtx<S> {
    sink: S,
    filter: LogFilter,
}

impl<S: LogSink> LogCtx<S> {
    pub fn new(sink: S, logging_on: bool) -> Self {
        Self {
            sink,
            filter: LogFilter::new(logging_on),
        }
    }

    /// Enables the named categories (all when empty); returns the names it does not know.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Vec<String> {
        self.filter.set(on, categories)
    }

    /// The warning `function: unknown log categories ... ignored`, logged whatever the settings
    /// (the master must see it), and the status to return: OK when every name is known.
    pub fn unknown_categories(&self, function: &str, unknown: &[String]) -> Status {
        if unknown.is_empty() {
            return OK;
        }
        self.emit_with(
            WARNING,
            1,
            &format!(
                "{function}: unknown log categories {unknown:?} ignored (known: {})",
                LOG_CATEGORIES.join(", ")
            ),
            true,
        );
        WARNING
    }

    fn emit_with(&self, status: Status, category: usize, msg: &str, force: bool) {
        if !self.filter.passes(category, force || status >= ERROR) {
            return;
        }
        let cat = CString::new(LOG_CATEGORIES[category]).unwrap_or_default();
        self.sink.deliver(status, &cat, &msg.replace('\0', " "));
    }
}

/// The categories of [`LOG_CATEGORIES`]: events, warnings, errors, everything.
impl<S: LogSink> Log for LogCtx<S> {
    fn event(&self, msg: &str) {
        self.emit_with(OK, 0, msg, false);
    }
    fn warning(&self, msg: &str) {
        self.emit_with(WARNING, 1, msg, false);
    }
    fn error(&self, msg: &str) {
        self.emit_with(ERROR, 2, msg, false);
    }
    fn debug(&self, msg: &str) {
        self.emit_with(OK, 3, msg, false);
    }
    fn debug_enabled(&self) -> bool {
        self.filter.passes(3, false)
    }
}
