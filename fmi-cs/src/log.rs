//! Safe calls of the importer's `fmi2CallbackLogger` (FMI 2.0 section 2.1.5).
//!
//! The logger is a C variadic function. It is always called with the format `"%s"` and the
//! message as the single variadic argument, so a `%` or `#` inside a message is never
//! interpreted by the importer. Interior NUL bytes are replaced. Errors and warnings are always
//! passed on; informational messages only when debug logging is on for their category.

use crate::ffi::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};
use crate::spec::LOG_CATEGORIES;
use std::cell::Cell;
use std::ffi::CString;

/// The logging context of one instance.
pub struct Log {
    logger: fmi2CallbackLogger,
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
            logger,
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
        let Some(f) = self.logger else { return };
        let cat = c_string(LOG_CATEGORIES[category].0);
        let msg = c_string(message);
        // SAFETY: the importer gave us this function pointer for exactly this purpose; all
        // string arguments are valid NUL-terminated strings that outlive the call, and the
        // format "%s" consumes exactly the one variadic argument we pass.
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
