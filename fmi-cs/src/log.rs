//! Safe calls of the importer's `fmi2CallbackLogger` (FMI 2.0 section 2.1.5) or
//! `fmi3LogMessageCallback` (FMI 3.0 section 2.3.1).
//!
//! The FMI 2.0 logger is a C variadic function. It is always called with the format `"%s"`
//! and the message as the single variadic argument, so a `%` or `#` inside a message is never
//! interpreted by the importer. The FMI 3.0 one takes the message as it is. Interior NUL bytes are replaced. Errors and warnings are always
//! passed on; informational messages only when debug logging is on for their category.

use crate::ffi::{
    fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status, fmi3LogMessageCallback,
};
use crate::spec::LOG_CATEGORIES;
use std::cell::Cell;
use std::ffi::CString;

/// The importer's callback, of either standard.
#[derive(Clone, Copy)]
enum Logger {
    Fmi2(fmi2CallbackLogger),
    Fmi3(fmi3LogMessageCallback),
}

impl Logger {
    fn is_some(&self) -> bool {
        match self {
            Logger::Fmi2(f) => f.is_some(),
            Logger::Fmi3(f) => f.is_some(),
        }
    }
}

/// The logging context of one instance.
pub struct Log {
    logger: Logger,
    env: fmi2ComponentEnvironment,
    instance_name: CString,
    /// Per category of [`LOG_CATEGORIES`]: debug logging enabled.
    enabled: [Cell<bool>; LOG_CATEGORIES.len()],
}

impl std::fmt::Debug for Log {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Log")
            .field("instance_name", &self.instance_name)
            .finish_non_exhaustive()
    }
}

const CAT_ERROR: usize = 0;
const CAT_WARNING: usize = 1;
const CAT_EVENTS: usize = 2;
const CAT_CALLS: usize = 3;

fn c_string(s: &str) -> CString {
    // After replacing NULs the conversion cannot fail; fall back to an empty string anyway.
    CString::new(s.replace('\0', "?")).unwrap_or_default()
}

impl Log {
    /// A logger for `instance_name`; `logger == None` silences everything.
    pub fn new(
        logger: fmi2CallbackLogger,
        env: fmi2ComponentEnvironment,
        instance_name: &str,
        debug: bool,
    ) -> Self {
        let log = Log {
            logger: Logger::Fmi2(logger),
            env,
            instance_name: c_string(instance_name),
            enabled: Default::default(),
        };
        log.set_all(debug);
        log
    }

    /// A logger for an FMI 3.0 instance: `callback == None` silences everything.
    pub fn new_fmi3(
        callback: fmi3LogMessageCallback,
        env: fmi2ComponentEnvironment,
        instance_name: &str,
        debug: bool,
    ) -> Self {
        let log = Log {
            logger: Logger::Fmi3(callback),
            env,
            instance_name: c_string(instance_name),
            enabled: Default::default(),
        };
        log.set_all(debug);
        log
    }

    /// A logger that discards everything (for tests and tools).
    pub fn silent() -> Self {
        Self::new(None, std::ptr::null_mut(), "", false)
    }

    pub(crate) fn set_all(&self, on: bool) {
        for c in &self.enabled {
            c.set(on);
        }
    }

    /// Enables or disables one category; `Err` for an unknown category name.
    pub(crate) fn set_category(&self, name: &str, on: bool) -> Result<(), String> {
        match LOG_CATEGORIES.iter().position(|(n, _)| *n == name) {
            Some(i) => {
                self.enabled[i].set(on);
                Ok(())
            }
            None => Err(format!(
                "unknown log category '{name}' (known: {})",
                LOG_CATEGORIES.map(|c| c.0).join(", ")
            )),
        }
    }

    fn emit(&self, status: fmi2Status, category: usize, message: &str) {
        if !self.logger.is_some() {
            return;
        }
        let cat = c_string(LOG_CATEGORIES[category].0);
        match self.logger {
            Logger::Fmi2(Some(f)) => {
                let msg = c_string(message);
                // SAFETY: the importer gave us this function pointer for exactly this
                // purpose; all string arguments are valid NUL-terminated strings that outlive
                // the call, and the format "%s" consumes exactly the one variadic argument we
                // pass.
                unsafe {
                    f(
                        self.env,
                        self.instance_name.as_ptr(),
                        status,
                        cat.as_ptr(),
                        c"%s".as_ptr(),
                        msg.as_ptr(),
                    );
                }
            }
            Logger::Fmi3(Some(f)) => {
                // FMI 3.0 passes no instance name: put it in front, as the FMI 2.0 importers
                // show it
                let msg = c_string(&format!(
                    "[{}] {message}",
                    self.instance_name.to_string_lossy()
                ));
                // SAFETY: as above; the callback is not variadic.
                unsafe { f(self.env, status.into(), cat.as_ptr(), msg.as_ptr()) };
            }
            _ => {}
        }
    }

    /// An error message (always passed on).
    pub fn error(&self, message: &str) {
        self.emit(fmi2Status::fmi2Error, CAT_ERROR, message);
    }

    /// A fatal error message (always passed on).
    pub fn fatal(&self, message: &str) {
        self.emit(fmi2Status::fmi2Fatal, CAT_ERROR, message);
    }

    /// A warning (always passed on).
    pub fn warning(&self, message: &str) {
        self.emit(fmi2Status::fmi2Warning, CAT_WARNING, message);
    }

    /// A discard message (always passed on).
    pub fn discard(&self, message: &str) {
        self.emit(fmi2Status::fmi2Discard, CAT_WARNING, message);
    }

    /// An informational message (category `logEvents`, only with debug logging on).
    pub fn info(&self, message: &str) {
        if self.enabled[CAT_EVENTS].get() {
            self.emit(fmi2Status::fmi2OK, CAT_EVENTS, message);
        }
    }

    /// Whether call tracing (`logCalls`) is on; check before formatting a trace message.
    pub fn calls_enabled(&self) -> bool {
        self.logger.is_some() && self.enabled[CAT_CALLS].get()
    }

    /// A call trace (category `logCalls`).
    pub fn call(&self, message: &str) {
        if self.calls_enabled() {
            self.emit(fmi2Status::fmi2OK, CAT_CALLS, message);
        }
    }
}
