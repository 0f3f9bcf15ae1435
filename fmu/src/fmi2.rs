//! FMI 2.0 for co-simulation: the C functions of `fmi2Functions.h`, each
//! translating its arguments to the [`Instance`] and its result to an
//! `fmi2Status`. Model exchange, input derivatives, directional
//! derivatives and serialised states are not offered (modelDescription.xml
//! says so); their functions exist, as the standard requires, and refuse
//! with a logged reason.

use crate::component::{
    self, free, input, output, refs, text, with, Component, Fmi2Logger, Logger, Status,
};
use crate::instance::FmuError;
use std::ffi::{c_char, c_int, c_void, CString};

/// fmi2Boolean's true.
const TRUE: c_int = 1;

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    logger: Option<Fmi2Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

fn unsupported(c: &mut Component, what: &str) -> Status {
    c.log(
        Status::Error,
        "logStatusError",
        &format!("{what}: not supported by this FMU (see modelDescription.xml's capabilities)"),
    );
    Status::Error
}

/// `fmi2GetTypesPlatform`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: a co-simulation instance of the packaged configuration.
///
/// # Safety
/// The strings are null or NUL-terminated; `functions` is null or points to
/// the importer's callback functions (FMI 2.0, 2.1.5).
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    // SAFETY: null or the importer's callback struct (the function's contract).
    let cb = unsafe { functions.as_ref() };
    let logger = Logger::Fmi2(
        cb.and_then(|f| f.logger),
        cb.map_or(std::ptr::null_mut(), |f| f.component_environment),
    );
    // SAFETY: null or NUL-terminated strings (the function's contract).
    let (name, token, location) =
        unsafe { (text(instance_name), text(guid), text(resource_location)) };
    if fmu_type != 1 {
        let cname = CString::new(name.unwrap_or("hexapod")).unwrap_or_default();
        let m = format!("fmi2Instantiate: fmuType {fmu_type}: this FMU is for co-simulation (fmi2CoSimulation = 1) only");
        component::log_to(logger, &cname, Status::Error, "logStatusError", &m);
        return std::ptr::null_mut();
    }
    component::instantiate(&component::Instantiation {
        what: "fmi2Instantiate",
        name,
        token,
        location,
        logger,
        logging_on: logging_on == TRUE,
    })
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` is null or an instance from `fmi2Instantiate`, not used again.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    // SAFETY: the function's contract.
    unsafe { free(c) }
}

/// `fmi2SetDebugLogging`: `logAll` on or off (errors are always logged).
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `categories` points to
/// `n` NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    on: c_int,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    // SAFETY: the function's contract.
    let names = unsafe { component::categories(categories, n) };
    // SAFETY: the function's contract.
    unsafe {
        with(c, |c| {
            c.set_debug_logging("fmi2SetDebugLogging", on == TRUE, &names)
        })
    }
}

/// `fmi2SetupExperiment`: the start time must be 0 (the plant starts at
/// the walk's first tick).
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tol_defined: c_int,
    _tol: f64,
    start: f64,
    _stop_defined: c_int,
    _stop: f64,
) -> c_int {
    // SAFETY: the function's contract.
    unsafe {
        with(c, |c| {
            if start != 0.0 {
                return c.error(&FmuError::BadStep(format!(
                    "fmi2SetupExperiment: startTime {start} s: the plant starts at 0 s"
                )));
            }
            Status::Ok
        })
    }
}

macro_rules! phase_call {
    ($name:ident, $method:ident) => {
        #[doc = concat!("`", stringify!($name), "`.")]
        ///
        /// # Safety
        /// `c` is an instance from `fmi2Instantiate`.
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: *mut c_void) -> c_int {
            // SAFETY: the function's contract.
            unsafe {
                with(c, |c| {
                    let r = c.inst.$method();
                    c.status(r)
                })
            }
        }
    };
}

phase_call!(fmi2EnterInitializationMode, enter_initialization);
phase_call!(fmi2ExitInitializationMode, exit_initialization);
phase_call!(fmi2Terminate, terminate);
phase_call!(fmi2Reset, reset);

/// `fmi2GetReal`.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *mut f64,
) -> c_int {
    // SAFETY: the function's contract.
    let (vr, out) = unsafe { (refs(vr, n), output(value, n)) };
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.get_reals("fmi2GetReal", vr, out)) }
}

/// `fmi2SetReal`: torque inputs, or parameters before initialization ends.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *const f64,
) -> c_int {
    // SAFETY: the function's contract.
    let (vr, vals) = unsafe { (refs(vr, n), input(value, n)) };
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.set_reals("fmi2SetReal", vr, vals)) }
}

/// `fmi2GetInteger`: this FMU has no integer variables.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `vr` points to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    _value: *mut c_int,
) -> c_int {
    // SAFETY: the function's contract.
    let vr = unsafe { refs(vr, n) };
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.none_of(vr, "Integer")) }
}

/// `fmi2SetInteger`: this FMU has no integer variables.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `vr` points to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    _value: *const c_int,
) -> c_int {
    // SAFETY: the function's contract.
    unsafe { fmi2GetInteger(c, vr, n, std::ptr::null_mut()) }
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *mut c_int,
) -> c_int {
    // SAFETY: the function's contract.
    let (vr, out) = unsafe { (refs(vr, n), output(value, n)) };
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.get_booleans(vr, out, c_int::from)) }
}

/// `fmi2SetBoolean`: every boolean is an output.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `vr` points to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    _value: *const c_int,
) -> c_int {
    // SAFETY: the function's contract.
    let vr = unsafe { refs(vr, n) };
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.set_booleans(vr)) }
}

/// `fmi2GetString`: the word parameters; the strings live until the next call.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *mut *const c_char,
) -> c_int {
    // SAFETY: the function's contract.
    let (vr, out) = unsafe { (refs(vr, n), output(value, n)) };
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.get_strings(vr, out)) }
}

/// `fmi2SetString`: the word parameters, before initialization ends.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `vr` and `value` point to `n`
/// elements, each value a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *const *const c_char,
) -> c_int {
    // SAFETY: the function's contract.
    let (vr, vals) = unsafe { (refs(vr, n), input(value, n)) };
    // SAFETY: each value is NUL-terminated (the contract).
    let vals: Vec<Option<String>> = vals
        .iter()
        .map(|&p| unsafe { text(p) }.map(str::to_string))
        .collect();
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.set_strings(vr, &vals)) }
}

/// `fmi2DoStep`.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, _no_set_prior: c_int) -> c_int {
    // SAFETY: the function's contract.
    unsafe {
        with(c, |c| {
            let r = c.inst.do_step(t, h);
            c.status(r)
        })
    }
}

/// `fmi2CancelStep`: steps are never asynchronous here.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe {
        with(c, |c| {
            unsupported(c, "fmi2CancelStep (no step is ever pending)")
        })
    }
}

/// `fmi2GetFMUstate`: a copy of everything that evolves.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `state` points to null or a
/// state this instance gave before.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe { crate::fmi3::get_state(c, state) }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `state` one its GetFMUstate gave.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, state: *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe { crate::fmi3::set_state(c, state) }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `c` is an instance from `fmi2Instantiate`; `state` points to null or a
/// state it gave, not used again.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe { crate::fmi3::free_state(c, state) }
}

macro_rules! refused {
    ($name:ident ( $($arg:ident : $ty:ty),* ), $why:literal) => {
        #[doc = concat!("`", stringify!($name), "`: ", $why, ".")]
        ///
        /// # Safety
        /// `c` is an instance from `fmi2Instantiate`.
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: *mut c_void $(, $arg: $ty)*) -> c_int {
            $( let _ = $arg; )*
            // SAFETY: the function's contract.
            unsafe { with(c, |c| unsupported(c, concat!(stringify!($name), " (", $why, ")"))) }
        }
    };
}

refused!(fmi2SerializedFMUstateSize(state: *mut c_void, size: *mut usize), "canSerializeFMUstate is false");
refused!(fmi2SerializeFMUstate(state: *mut c_void, bytes: *mut u8, size: usize), "canSerializeFMUstate is false");
refused!(fmi2DeSerializeFMUstate(bytes: *const u8, size: usize, state: *mut *mut c_void), "canSerializeFMUstate is false");
refused!(fmi2GetDirectionalDerivative(u: *const u32, nu: usize, k: *const u32, nk: usize, dk: *const f64, du: *mut f64), "providesDirectionalDerivative is false");
refused!(fmi2SetRealInputDerivatives(vr: *const u32, n: usize, order: *const c_int, value: *const f64), "canInterpolateInputs is false");
refused!(fmi2GetRealOutputDerivatives(vr: *const u32, n: usize, order: *const c_int, value: *mut f64), "maxOutputDerivativeOrder is 0");

// fmi2GetStatus and the typed status queries: no step is ever pending, so
// there is no status to ask for.
macro_rules! status_query {
    ($name:ident, $ty:ty) => {
        #[doc = concat!("`", stringify!($name), "`: only for asynchronous steps, which this FMU never takes.")]
        ///
        /// # Safety
        /// `c` is an instance from `fmi2Instantiate`.
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: *mut c_void, _kind: c_int, _value: *mut $ty) -> c_int {
            // SAFETY: the function's contract.
            unsafe { with(c, |c| unsupported(c, concat!(stringify!($name), " (steps are never asynchronous)"))) }
        }
    };
}

status_query!(fmi2GetStatus, c_int);
status_query!(fmi2GetRealStatus, f64);
status_query!(fmi2GetIntegerStatus, c_int);
status_query!(fmi2GetBooleanStatus, c_int);
status_query!(fmi2GetStringStatus, *const c_char);
