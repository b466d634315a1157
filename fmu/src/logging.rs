//! Messages to the importer through its `fmi2CallbackLogger`.
//!
//! The status categories (`logStatusError`, `logStatusDiscard`, `logStatusWarning`) are
//! always reported: an importer must learn why a call did not return `fmi2OK` (the standard
//! leaves it to the importer's logger whether to show them). `logCalls` needs debug logging
//! on and the category enabled.
//!
//! The logger is `printf`-like; a message is always passed as the argument of a `"%s"`
//! format, so a '%' in it (a value, a file name) is printed as it is and never read as a
//! conversion.

use std::ffi::{c_char, CString};

use crate::description::LOG_CATEGORIES;
use crate::fmi2::{Fmi2CallbackFunctions, Fmi2Status};

/// Index of a category in [`LOG_CATEGORIES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Error = 0,
    Discard = 1,
    Warning = 2,
    Calls = 3,
}

const N_CATEGORIES: usize = LOG_CATEGORIES.len();

pub struct Logger {
    callbacks: Fmi2CallbackFunctions,
    instance_name: CString,
    category_names: [CString; N_CATEGORIES],
    logging_on: bool,
    enabled: [bool; N_CATEGORIES],
}

impl Logger {
    pub fn new(
        callbacks: Fmi2CallbackFunctions,
        instance_name: CString,
        logging_on: bool,
    ) -> Logger {
        Logger {
            callbacks,
            instance_name,
            category_names: LOG_CATEGORIES
                .map(|(n, _)| CString::new(n).expect("category names have no NUL")),
            logging_on,
            enabled: [true; N_CATEGORIES],
        }
    }

    /// `fmi2SetDebugLogging`: an empty list enables every category, otherwise exactly the
    /// listed ones that are known. Unknown names are ignored; they are returned in a message
    /// for a warning (`fmi2Warning`: the call did what it could).
    pub fn configure(&mut self, logging_on: bool, categories: &[String]) -> Option<String> {
        let mut enabled = [categories.is_empty(); N_CATEGORIES];
        let mut unknown = Vec::new();
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => enabled[i] = true,
                None => unknown.push(format!("{c:?}")),
            }
        }
        self.logging_on = logging_on;
        self.enabled = enabled;
        (!unknown.is_empty()).then(|| {
            let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
            format!(
                "unknown log categor{} {} ignored (known: {}); the known ones listed are set",
                if unknown.len() == 1 { "y" } else { "ies" },
                unknown.join(", "),
                known.join(", ")
            )
        })
    }

    /// The status categories are always reported: an importer must learn why a call did not
    /// return fmi2OK. `logCalls` needs debug logging on and the category enabled.
    fn wants(&self, category: Category) -> bool {
        category != Category::Calls || (self.logging_on && self.enabled[category as usize])
    }

    pub fn log(&self, status: Fmi2Status, category: Category, message: &str) {
        if !self.wants(category) {
            return;
        }
        let Some(logger) = self.callbacks.logger else {
            return;
        };
        let text = CString::new(message.replace('\0', "\\0")).expect("NULs were replaced");
        const FORMAT: &[u8] = b"%s\0";
        // SAFETY: the importer's logger is a printf-like variadic function; it gets valid
        // NUL-terminated strings that live until it returns, and "%s" consumes exactly the
        // one variadic argument given.
        unsafe {
            logger(
                self.callbacks.component_environment,
                self.instance_name.as_ptr(),
                status,
                self.category_names[category as usize].as_ptr(),
                FORMAT.as_ptr() as *const c_char,
                text.as_ptr(),
            );
        }
    }

    pub fn error(&self, message: &str) {
        self.log(Fmi2Status::Error, Category::Error, message);
    }

    pub fn discard(&self, message: &str) {
        self.log(Fmi2Status::Discard, Category::Discard, message);
    }

    pub fn warning(&self, message: &str) {
        self.log(Fmi2Status::Warning, Category::Warning, message);
    }

    pub fn call(&self, message: impl FnOnce() -> String) {
        if self.wants(Category::Calls) {
            self.log(Fmi2Status::Ok, Category::Calls, &message());
        }
    }
}
