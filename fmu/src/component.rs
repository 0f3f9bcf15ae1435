//! What both standards' functions share: the component an importer holds
//! (an [`Instance`] with its logger and the strings it was last given), the
//! logger, the resource folder's configuration, and the calls' guard.
//!
//! Every FMI function takes the component as a raw pointer that this
//! library created ([`Component::into_raw`]) and the importer hands back
//! until it frees it: the standard's contract, which makes the pointer
//! casts below sound (see each `unsafe` block).

use crate::instance::{FmuError, Instance};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::{Path, PathBuf};

/// FMI 2.0's logger: `(environment, instance name, status, category, message, ...)`.
pub type Fmi2Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);
/// FMI 3.0's logger: `(environment, status, category, message)`.
pub type Fmi3Logger = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// The status of a call (the same codes in FMI 2.0 and 3.0 up to Fatal).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i32)]
pub enum Status {
    /// fmi2OK / fmi3OK.
    Ok = 0,
    /// fmi2Error / fmi3Error.
    Error = 3,
    /// fmi2Fatal / fmi3Fatal.
    Fatal = 4,
}

/// Where log messages go.
#[derive(Clone, Copy)]
pub enum Logger {
    /// FMI 2.0's callback and its environment.
    Fmi2(Option<Fmi2Logger>, *mut c_void),
    /// FMI 3.0's callback and its environment.
    Fmi3(Option<Fmi3Logger>, *mut c_void),
}

/// The log categories of modelDescription.xml, in its order.
pub const CATEGORIES: &[(&str, &str)] = &[
    (
        "logStatusError",
        "a call that failed: what was wrong and where",
    ),
    (
        "logAll",
        "every call's progress (instantiation, initialization, steps refused)",
    ),
];

/// What an importer holds: one instance and what its calls need.
pub struct Component {
    /// The instance.
    pub inst: Instance,
    name: CString,
    logger: Logger,
    /// Debug logging (the `logAll` category) is on.
    pub logging_on: bool,
    /// The strings the last GetString returned (valid until the next call).
    pub strings: Vec<CString>,
}

impl Component {
    /// A component of `inst` named `name`.
    pub fn new(inst: Instance, name: &str, logger: Logger, logging_on: bool) -> Self {
        Self {
            inst,
            name: CString::new(name.replace('\0', "")).unwrap_or_default(),
            logger,
            logging_on,
            strings: Vec::new(),
        }
    }

    /// Hands the component to the importer.
    pub fn into_raw(self) -> *mut c_void {
        Box::into_raw(Box::new(self)).cast()
    }

    /// Logs `message` under `category` with `status`.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        if status == Status::Ok && !self.logging_on {
            return;
        }
        log_to(self.logger, &self.name, status, category, message);
    }

    /// Logs an error and returns its status.
    pub fn error(&mut self, e: &FmuError) -> Status {
        self.log(Status::Error, "logStatusError", &e.to_string());
        Status::Error
    }

    /// `Ok` or the error logged.
    pub fn status(&mut self, r: Result<(), FmuError>) -> Status {
        match r {
            Ok(()) => Status::Ok,
            Err(e) => self.error(&e),
        }
    }

    /// Fewer values than value references: the call's error.
    fn short(&mut self, what: &str, values: usize, refs: usize) -> Option<Status> {
        (values < refs).then(|| {
            self.error(&FmuError::BadValue {
                name: what.into(),
                reason: format!("{values} values for {refs} value references"),
            })
        })
    }

    /// GetReal / GetFloat64: `vr`'s values into `out`.
    pub fn get_reals(&mut self, what: &str, vr: &[u32], out: &mut [f64]) -> Status {
        if let Some(s) = self.short(what, out.len(), vr.len()) {
            return s;
        }
        for (r, o) in vr.iter().zip(out.iter_mut()) {
            match self.inst.get_real(*r) {
                Ok(x) => *o = x,
                Err(e) => return self.error(&e),
            }
        }
        Status::Ok
    }

    /// SetReal / SetFloat64: `vals` into `vr`.
    pub fn set_reals(&mut self, what: &str, vr: &[u32], vals: &[f64]) -> Status {
        if let Some(s) = self.short(what, vals.len(), vr.len()) {
            return s;
        }
        for (r, x) in vr.iter().zip(vals) {
            if let Err(e) = self.inst.set_real(*r, *x) {
                return self.error(&e);
            }
        }
        Status::Ok
    }

    /// GetBoolean: `vr`'s values into `out`, each as `as_c` makes it (FMI
    /// 2.0's int, FMI 3.0's bool).
    pub fn get_booleans<T>(&mut self, vr: &[u32], out: &mut [T], as_c: fn(bool) -> T) -> Status {
        if let Some(s) = self.short("GetBoolean", out.len(), vr.len()) {
            return s;
        }
        for (r, o) in vr.iter().zip(out.iter_mut()) {
            match self.inst.get_boolean(*r) {
                Ok(b) => *o = as_c(b),
                Err(e) => return self.error(&e),
            }
        }
        Status::Ok
    }

    /// SetBoolean: every boolean is an output.
    pub fn set_booleans(&mut self, vr: &[u32]) -> Status {
        match vr.first() {
            Some(r) => match self.inst.set_boolean(*r) {
                Err(e) => self.error(&e),
                Ok(()) => Status::Ok,
            },
            None => Status::Ok,
        }
    }

    /// GetString: `vr`'s values into `out`, the strings kept until the next call.
    pub fn get_strings(&mut self, vr: &[u32], out: &mut [*const c_char]) -> Status {
        if let Some(s) = self.short("GetString", out.len(), vr.len()) {
            return s;
        }
        let mut strings = Vec::with_capacity(vr.len());
        for r in vr {
            match self.inst.get_string(*r) {
                Ok(s) => strings.push(CString::new(s).unwrap_or_default()),
                Err(e) => return self.error(&e),
            }
        }
        for (o, s) in out.iter_mut().zip(&strings) {
            *o = s.as_ptr();
        }
        self.strings = strings;
        Status::Ok
    }

    /// SetString: `vals` (`None`: a null or non-UTF-8 string) into `vr`.
    pub fn set_strings(&mut self, vr: &[u32], vals: &[Option<String>]) -> Status {
        if let Some(s) = self.short("SetString", vals.len(), vr.len()) {
            return s;
        }
        for (r, s) in vr.iter().zip(vals) {
            let Some(s) = s else {
                return self.error(&FmuError::BadValue {
                    name: format!("value reference {r}"),
                    reason: "a null or non-UTF-8 string".into(),
                });
            };
            if let Err(e) = self.inst.set_string(*r, s) {
                return self.error(&e);
            }
        }
        Status::Ok
    }

    /// A getter or setter of a type this FMU has no variables of.
    pub fn none_of(&mut self, vr: &[u32], kind: &str) -> Status {
        match vr.first() {
            None => Status::Ok,
            Some(r) => self.error(&FmuError::BadValue {
                name: format!("value reference {r}"),
                reason: format!("this FMU has no {kind} variables"),
            }),
        }
    }
}

/// What an Instantiate call of either standard hands over, as text.
pub struct Instantiation<'a> {
    /// The function (for messages).
    pub what: &'a str,
    /// The instance's name.
    pub name: Option<&'a str>,
    /// The GUID (2.0) or instantiation token (3.0) the importer read.
    pub token: Option<&'a str>,
    /// The resource location (a URI in 2.0, a path in 3.0).
    pub location: Option<&'a str>,
    /// Where messages go.
    pub logger: Logger,
    /// Debug logging on.
    pub logging_on: bool,
}

/// An instance of the packaged configuration, or null with the reason logged.
pub fn instantiate(i: &Instantiation<'_>) -> *mut c_void {
    let name = i.name.unwrap_or("hexapod");
    let cname = CString::new(name.replace('\0', "")).unwrap_or_default();
    let fail = |m: String| {
        log_to(
            i.logger,
            &cname,
            Status::Error,
            "logStatusError",
            &format!("{}: {m}", i.what),
        );
        std::ptr::null_mut()
    };
    let Some(location) = i.location else {
        return fail(
            "no resource location (the FMU's resources folder holds its configuration)".into(),
        );
    };
    let dir = resource_dir(location);
    let (config, token) = match read_resources(&dir) {
        Ok(r) => r,
        Err(e) => return fail(e),
    };
    if i.token != Some(token.as_str()) {
        return fail(format!(
            "token {:?} is not this FMU's {token:?} (modelDescription.xml and resources/token disagree)",
            i.token.unwrap_or("")
        ));
    }
    match Instance::new(&config) {
        Ok(inst) => {
            let c = Component::new(inst, name, i.logger, i.logging_on);
            c.log(
                Status::Ok,
                "logAll",
                &format!("instantiated from {}", dir.display()),
            );
            c.into_raw()
        }
        Err(e) => fail(e.to_string()),
    }
}

/// The category names of a SetDebugLogging call.
///
/// # Safety
/// `categories` points to `n` NUL-terminated strings, or `n` is 0.
pub unsafe fn categories(categories: *const *const c_char, n: usize) -> Vec<String> {
    // SAFETY: the caller's contract.
    let cats = unsafe { input(categories, n) };
    cats.iter()
        // SAFETY: each is a NUL-terminated string (the contract).
        .filter_map(|&p| unsafe { text(p) }.map(str::to_string))
        .collect()
}

impl Component {
    /// SetDebugLogging: `logAll` on or off (errors are always logged).
    pub fn set_debug_logging(&mut self, what: &str, on: bool, names: &[String]) -> Status {
        if let Some(bad) = names
            .iter()
            .find(|n| !CATEGORIES.iter().any(|(k, _)| k == n))
        {
            self.log(
                Status::Error,
                "logStatusError",
                &format!("{what}: unknown category {bad:?}"),
            );
            return Status::Error;
        }
        self.logging_on = on && (names.is_empty() || names.iter().any(|n| n == "logAll"));
        Status::Ok
    }
}

/// Logs through `logger` (also before a component exists).
pub fn log_to(logger: Logger, name: &CStr, status: Status, category: &str, message: &str) {
    let category = CString::new(category).unwrap_or_default();
    match logger {
        Logger::Fmi2(Some(cb), env) => {
            // The message is a printf format for FMI 2.0's logger.
            let text =
                CString::new(message.replace('%', "%%").replace('\0', "")).unwrap_or_default();
            // SAFETY: `cb` is the importer's logger from its callback
            // functions, called with the arguments the standard gives it:
            // its environment, NUL-terminated strings that live across the
            // call, and no variadic arguments (the message has no format
            // directives left).
            unsafe {
                cb(
                    env,
                    name.as_ptr(),
                    status as c_int,
                    category.as_ptr(),
                    text.as_ptr(),
                )
            };
        }
        Logger::Fmi3(Some(cb), env) => {
            let text = CString::new(message.replace('\0', "")).unwrap_or_default();
            // SAFETY: as above: the importer's logger, its environment and
            // NUL-terminated strings that outlive the call.
            unsafe { cb(env, status as c_int, category.as_ptr(), text.as_ptr()) };
        }
        _ => {}
    }
}

/// A NUL-terminated string from the importer, or `None` for a null pointer
/// or text that is not UTF-8.
///
/// # Safety
/// `p` is null or points to a NUL-terminated string that lives for `'a`.
pub unsafe fn text<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

/// The resource folder of an FMI 2.0 location (a `file:` URI) or an FMI 3.0
/// path.
pub fn resource_dir(location: &str) -> PathBuf {
    let path = match location.strip_prefix("file://") {
        // file:///abs (empty host) or file://localhost/abs.
        Some(rest) => rest.strip_prefix("localhost").unwrap_or(rest).to_string(),
        None => location
            .strip_prefix("file:")
            .unwrap_or(location)
            .to_string(),
    };
    PathBuf::from(percent_decode(&path))
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The packaged configuration and token in `dir` (`config.toml`, `token`).
pub fn read_resources(dir: &Path) -> Result<(String, String), String> {
    let read = |f: &str| {
        std::fs::read_to_string(dir.join(f)).map_err(|e| {
            format!(
                "{}: {e} (the FMU's resources folder)",
                dir.join(f).display()
            )
        })
    };
    Ok((read("config.toml")?, read("token")?.trim().to_string()))
}

/// Runs `f` on the component behind `c`; a null or panicking call is
/// reported as Fatal (a panic must not cross into the importer).
///
/// # Safety
/// `c` is null or a pointer [`Component::into_raw`] returned and not yet freed,
/// used by one thread at a time (FMI's rule for an instance).
pub unsafe fn with<F>(c: *mut c_void, f: F) -> c_int
where
    F: FnOnce(&mut Component) -> Status,
{
    if c.is_null() {
        return Status::Fatal as c_int;
    }
    // SAFETY: by the contract above the pointer is a live, exclusively used Component.
    let comp = unsafe { &mut *c.cast::<Component>() };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(comp))) {
        Ok(s) => s as c_int,
        Err(_) => {
            comp.inst.fail();
            comp.log(
                Status::Fatal,
                "logStatusError",
                "internal error (a panic in the FMU)",
            );
            Status::Fatal as c_int
        }
    }
}

/// Frees the component behind `c` (null: nothing).
///
/// # Safety
/// As [`with`]; `c` is not used again.
pub unsafe fn free(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: `c` came from Box::into_raw in Component::into_raw and is
        // freed once (the importer's contract).
        drop(unsafe { Box::from_raw(c.cast::<Component>()) });
    }
}

/// The value references `vr[..n]` of a call.
///
/// # Safety
/// `vr` points to `n` value references, or `n` is 0.
pub unsafe fn refs<'a>(vr: *const u32, n: usize) -> &'a [u32] {
    if n == 0 || vr.is_null() {
        &[]
    } else {
        // SAFETY: the caller's contract: n readable u32s.
        unsafe { std::slice::from_raw_parts(vr, n) }
    }
}

/// The slice `p[..n]` the importer hands over to be read.
///
/// # Safety
/// `p` points to `n` readable values, or `n` is 0.
pub unsafe fn input<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 || p.is_null() {
        &[]
    } else {
        // SAFETY: the caller's contract.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

/// The slice `p[..n]` the importer hands over to be written.
///
/// # Safety
/// `p` points to `n` writable values, or `n` is 0.
pub unsafe fn output<'a, T>(p: *mut T, n: usize) -> &'a mut [T] {
    if n == 0 || p.is_null() {
        &mut []
    } else {
        // SAFETY: the caller's contract.
        unsafe { std::slice::from_raw_parts_mut(p, n) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_locations_of_both_standards_give_the_folder() {
        assert_eq!(
            resource_dir("file:///tmp/a%20b/resources"),
            PathBuf::from("/tmp/a b/resources")
        );
        assert_eq!(
            resource_dir("file:/tmp/x/resources/"),
            PathBuf::from("/tmp/x/resources/")
        );
        assert_eq!(
            resource_dir("file://localhost/tmp/x"),
            PathBuf::from("/tmp/x")
        );
        assert_eq!(
            resource_dir("/tmp/x/resources/"),
            PathBuf::from("/tmp/x/resources/")
        );
    }
}
