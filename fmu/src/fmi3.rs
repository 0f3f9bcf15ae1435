//! FMI 3.0 for co-simulation: the C functions of `fmi3Functions.h`, each
//! translating its arguments to the [`Instance`] and its result to an
//! `fmi3Status`. Model exchange, scheduled execution, clocks, event mode,
//! derivatives and serialised states are not offered (modelDescription.xml
//! says so); their functions exist, as the standard requires, and refuse
//! with a logged reason. The FMU-state functions here serve FMI 2.0 too.

use crate::component::{
    self, free, input, output, refs, text, with, Component, Fmi3Logger, Logger, Status,
};
use crate::instance::{FmuError, Snapshot};
use std::ffi::{c_char, c_int, c_void, CString};

fn unsupported(c: &mut Component, what: &str) -> Status {
    c.log(
        Status::Error,
        "logStatusError",
        &format!("{what}: not supported by this FMU (see modelDescription.xml's capabilities)"),
    );
    Status::Error
}

/// `fmi3GetVersion`.
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3InstantiateCoSimulation`: an instance of the packaged configuration.
///
/// # Safety
/// The strings are null or NUL-terminated; `log` is null or the importer's
/// logger (FMI 3.0, 2.3.1).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    event_mode_used: bool,
    _early_return_allowed: bool,
    _required: *const u32,
    _n_required: usize,
    environment: *mut c_void,
    log: Option<Fmi3Logger>,
    _intermediate_update: *mut c_void,
) -> *mut c_void {
    let logger = Logger::Fmi3(log, environment);
    // SAFETY: null or NUL-terminated strings (the function's contract).
    let (name, token, path) = unsafe { (text(instance_name), text(token), text(resource_path)) };
    if event_mode_used {
        let cname = CString::new(name.unwrap_or("hexapod")).unwrap_or_default();
        let m = "fmi3InstantiateCoSimulation: eventModeUsed: this FMU has no events (hasEventMode is false)";
        component::log_to(logger, &cname, Status::Error, "logStatusError", m);
        return std::ptr::null_mut();
    }
    component::instantiate(&component::Instantiation {
        what: "fmi3InstantiateCoSimulation",
        name,
        token,
        location: path,
        logger,
        logging_on,
    })
}

/// `fmi3InstantiateModelExchange`: this FMU is for co-simulation only.
///
/// # Safety
/// As `fmi3InstantiateCoSimulation`.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    environment: *mut c_void,
    log: Option<Fmi3Logger>,
) -> *mut c_void {
    // SAFETY: null or NUL-terminated (the contract).
    let name =
        CString::new(unsafe { text(instance_name) }.unwrap_or("hexapod")).unwrap_or_default();
    component::log_to(
        Logger::Fmi3(log, environment),
        &name,
        Status::Error,
        "logStatusError",
        "fmi3InstantiateModelExchange: this FMU is for co-simulation only",
    );
    std::ptr::null_mut()
}

/// `fmi3InstantiateScheduledExecution`: this FMU is for co-simulation only.
///
/// # Safety
/// As `fmi3InstantiateCoSimulation`.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instance_name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    environment: *mut c_void,
    log: Option<Fmi3Logger>,
    _clock_update: *mut c_void,
    _lock: *mut c_void,
    _unlock: *mut c_void,
) -> *mut c_void {
    // SAFETY: null or NUL-terminated (the contract).
    let name =
        CString::new(unsafe { text(instance_name) }.unwrap_or("hexapod")).unwrap_or_default();
    component::log_to(
        Logger::Fmi3(log, environment),
        &name,
        Status::Error,
        "logStatusError",
        "fmi3InstantiateScheduledExecution: this FMU is for co-simulation only",
    );
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`.
///
/// # Safety
/// `c` is null or an instance this library made, not used again.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: *mut c_void) {
    // SAFETY: the function's contract.
    unsafe { free(c) }
}

/// `fmi3SetDebugLogging`.
///
/// # Safety
/// `c` is an instance this library made; `categories` points to `n` strings.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: *mut c_void,
    on: bool,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    // SAFETY: the function's contract.
    let names = unsafe { component::categories(categories, n) };
    // SAFETY: the function's contract.
    unsafe {
        with(c, |c| {
            c.set_debug_logging("fmi3SetDebugLogging", on, &names)
        })
    }
}

/// `fmi3EnterInitializationMode`: the start time must be 0.
///
/// # Safety
/// `c` is an instance this library made.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: *mut c_void,
    _tol_defined: bool,
    _tol: f64,
    start: f64,
    _stop_defined: bool,
    _stop: f64,
) -> c_int {
    // SAFETY: the function's contract.
    unsafe {
        with(c, |c| {
            if start != 0.0 {
                return c.error(&FmuError::BadStep(format!(
                    "fmi3EnterInitializationMode: startTime {start} s: the plant starts at 0 s"
                )));
            }
            let r = c.inst.enter_initialization();
            c.status(r)
        })
    }
}

macro_rules! phase_call {
    ($name:ident, $method:ident) => {
        #[doc = concat!("`", stringify!($name), "`.")]
        ///
        /// # Safety
        /// `c` is an instance this library made.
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

phase_call!(fmi3ExitInitializationMode, exit_initialization);
phase_call!(fmi3Terminate, terminate);
phase_call!(fmi3Reset, reset);

/// `fmi3EnterConfigurationMode`: the structural parameters (plant rate,
/// integrator) are set here or right after instantiation; nothing to do.
///
/// # Safety
/// `c` is an instance this library made.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe {
        with(c, |c| match c.inst.phase() {
            crate::instance::Phase::Instantiated => Status::Ok,
            p => {
                c.log(Status::Error, "logStatusError", &format!("fmi3EnterConfigurationMode: not allowed in {p}; structural parameters are fixed once initialization begins"));
                Status::Error
            }
        })
    }
}

/// `fmi3ExitConfigurationMode`.
///
/// # Safety
/// `c` is an instance this library made.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe { fmi3EnterConfigurationMode(c) }
}

/// `fmi3GetFloat64`.
///
/// # Safety
/// `c` is an instance this library made; `vr` points to `n` and `value` to `nv` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *mut f64,
    nv: usize,
) -> c_int {
    // SAFETY: the function's contract.
    let (vr, out) = unsafe { (refs(vr, n), output(value, nv)) };
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.get_reals("fmi3GetFloat64", vr, out)) }
}

/// `fmi3SetFloat64`.
///
/// # Safety
/// `c` is an instance this library made; `vr` points to `n` and `value` to `nv` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *const f64,
    nv: usize,
) -> c_int {
    // SAFETY: the function's contract.
    let (vr, vals) = unsafe { (refs(vr, n), input(value, nv)) };
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.set_reals("fmi3SetFloat64", vr, vals)) }
}

/// `fmi3GetBoolean`.
///
/// # Safety
/// `c` is an instance this library made; `vr` points to `n` and `value` to `nv` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *mut bool,
    nv: usize,
) -> c_int {
    // SAFETY: the function's contract.
    let (vr, out) = unsafe { (refs(vr, n), output(value, nv)) };
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.get_booleans(vr, out, |b| b)) }
}

/// `fmi3SetBoolean`: every boolean is an output.
///
/// # Safety
/// `c` is an instance this library made; `vr` points to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    _value: *const bool,
    _nv: usize,
) -> c_int {
    // SAFETY: the function's contract.
    let vr = unsafe { refs(vr, n) };
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.set_booleans(vr)) }
}

/// `fmi3GetString`: the word parameters; the strings live until the next call.
///
/// # Safety
/// `c` is an instance this library made; `vr` points to `n` and `value` to `nv` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *mut *const c_char,
    nv: usize,
) -> c_int {
    // SAFETY: the function's contract.
    let (vr, out) = unsafe { (refs(vr, n), output(value, nv)) };
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.get_strings(vr, out)) }
}

/// `fmi3SetString`: the word parameters, before initialization ends.
///
/// # Safety
/// `c` is an instance this library made; `vr` points to `n` and `value` to
/// `nv` elements, each a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    value: *const *const c_char,
    nv: usize,
) -> c_int {
    // SAFETY: the function's contract.
    let (vr, vals) = unsafe { (refs(vr, n), input(value, nv)) };
    // SAFETY: each value is NUL-terminated (the contract).
    let vals: Vec<Option<String>> = vals
        .iter()
        .map(|&p| unsafe { text(p) }.map(str::to_string))
        .collect();
    // SAFETY: the function's contract.
    unsafe { with(c, |c| c.set_strings(vr, &vals)) }
}

/// `fmi3DoStep`: never returns early, never asks for event handling.
///
/// # Safety
/// `c` is an instance this library made; the out-pointers are null or writable.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3DoStep(
    c: *mut c_void,
    t: f64,
    h: f64,
    _no_set_prior: bool,
    event_handling_needed: *mut bool,
    terminate: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> c_int {
    // SAFETY: the function's contract.
    unsafe {
        with(c, |c| {
            let r = c.inst.do_step(t, h);
            let failed = r.is_err();
            // The out-pointers are null or writable (the function's contract).
            if let Some(p) = event_handling_needed.as_mut() {
                *p = false;
            }
            if let Some(p) = terminate.as_mut() {
                *p = failed;
            }
            if let Some(p) = early_return.as_mut() {
                *p = false;
            }
            if let Some(p) = last_successful_time.as_mut() {
                *p = c.inst.time();
            }
            c.status(r)
        })
    }
}

/// A copy of the instance's evolving state into `*state` (FMI 2.0 and 3.0).
///
/// # Safety
/// `c` is an instance this library made; `state` points to null or to a
/// state [`get_state`] gave for it.
pub unsafe fn get_state(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe {
        with(c, |c| {
            let Some(slot) = state.as_mut() else {
                return c.error(&FmuError::BadValue {
                    name: "FMUstate".into(),
                    reason: "a null pointer".into(),
                });
            };
            let snap = c.inst.snapshot();
            if slot.is_null() {
                *slot = Box::into_raw(Box::new(snap)).cast();
            } else {
                // SAFETY: a state this library boxed (the contract).
                *slot.cast::<Snapshot>() = snap;
            }
            Status::Ok
        })
    }
}

/// Restores a state [`get_state`] gave.
///
/// # Safety
/// `c` is an instance this library made; `state` null or one it gave.
pub unsafe fn set_state(c: *mut c_void, state: *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe {
        with(c, |c| {
            // SAFETY: null or a Snapshot this library boxed (the contract).
            match state.cast::<Snapshot>().as_ref() {
                Some(s) => {
                    c.inst.restore(s);
                    Status::Ok
                }
                None => c.error(&FmuError::BadValue {
                    name: "FMUstate".into(),
                    reason: "a null state".into(),
                }),
            }
        })
    }
}

/// Frees a state [`get_state`] gave and sets `*state` to null.
///
/// # Safety
/// `c` is an instance this library made; `state` points to null or a state it gave.
pub unsafe fn free_state(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe {
        with(c, |_| {
            if let Some(slot) = state.as_mut() {
                if !slot.is_null() {
                    // SAFETY: boxed by get_state and freed once (the contract).
                    drop(Box::from_raw(slot.cast::<Snapshot>()));
                    *slot = std::ptr::null_mut();
                }
            }
            Status::Ok
        })
    }
}

/// `fmi3GetFMUState`.
///
/// # Safety
/// As [`get_state`].
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe { get_state(c, state) }
}

/// `fmi3SetFMUState`.
///
/// # Safety
/// As [`set_state`].
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: *mut c_void, state: *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe { set_state(c, state) }
}

/// `fmi3FreeFMUState`.
///
/// # Safety
/// As [`free_state`].
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    // SAFETY: the function's contract.
    unsafe { free_state(c, state) }
}

macro_rules! refused {
    ($name:ident ( $($arg:ident : $ty:ty),* ), $why:literal) => {
        #[doc = concat!("`", stringify!($name), "`: ", $why, ".")]
        ///
        /// # Safety
        /// `c` is an instance this library made.
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: *mut c_void $(, $arg: $ty)*) -> c_int {
            $( let _ = $arg; )*
            // SAFETY: the function's contract.
            unsafe { with(c, |c| unsupported(c, concat!(stringify!($name), " (", $why, ")"))) }
        }
    };
}

/// Integer and binary getters and setters: this FMU has none of those
/// variables, so a call with value references names the first.
macro_rules! no_variables {
    ($name:ident, $ty:ty, $kind:literal) => {
        #[doc = concat!("`", stringify!($name), "`: this FMU has no ", $kind, " variables.")]
        ///
        /// # Safety
        /// `c` is an instance this library made; `vr` points to `n` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: *mut c_void,
            vr: *const u32,
            n: usize,
            _value: $ty,
            _nv: usize,
        ) -> c_int {
            // SAFETY: the function's contract.
            let vr = unsafe { refs(vr, n) };
            // SAFETY: the function's contract.
            unsafe { with(c, |c| c.none_of(vr, $kind)) }
        }
    };
}

no_variables!(fmi3GetFloat32, *mut f32, "Float32");
no_variables!(fmi3SetFloat32, *const f32, "Float32");
no_variables!(fmi3GetInt8, *mut i8, "Int8");
no_variables!(fmi3SetInt8, *const i8, "Int8");
no_variables!(fmi3GetUInt8, *mut u8, "UInt8");
no_variables!(fmi3SetUInt8, *const u8, "UInt8");
no_variables!(fmi3GetInt16, *mut i16, "Int16");
no_variables!(fmi3SetInt16, *const i16, "Int16");
no_variables!(fmi3GetUInt16, *mut u16, "UInt16");
no_variables!(fmi3SetUInt16, *const u16, "UInt16");
no_variables!(fmi3GetInt32, *mut i32, "Int32");
no_variables!(fmi3SetInt32, *const i32, "Int32");
no_variables!(fmi3GetUInt32, *mut u32, "UInt32");
no_variables!(fmi3SetUInt32, *const u32, "UInt32");
no_variables!(fmi3GetInt64, *mut i64, "Int64");
no_variables!(fmi3SetInt64, *const i64, "Int64");
no_variables!(fmi3GetUInt64, *mut u64, "UInt64");
no_variables!(fmi3SetUInt64, *const u64, "UInt64");

refused!(fmi3GetBinary(vr: *const u32, n: usize, sizes: *mut usize, value: *mut *const u8, nv: usize), "this FMU has no Binary variables");
refused!(fmi3SetBinary(vr: *const u32, n: usize, sizes: *const usize, value: *const *const u8, nv: usize), "this FMU has no Binary variables");
refused!(fmi3GetClock(vr: *const u32, n: usize, value: *mut bool), "this FMU has no clocks");
refused!(fmi3SetClock(vr: *const u32, n: usize, value: *const bool), "this FMU has no clocks");
refused!(fmi3GetNumberOfVariableDependencies(vr: u32, n: *mut usize), "providesPerElementDependencies is false; modelDescription.xml lists the dependencies");
refused!(fmi3GetVariableDependencies(dep: u32, ei: *mut usize, ind: *mut u32, eii: *mut usize, kinds: *mut c_int, n: usize), "providesPerElementDependencies is false; modelDescription.xml lists the dependencies");
refused!(fmi3SerializedFMUStateSize(state: *mut c_void, size: *mut usize), "canSerializeFMUState is false");
refused!(fmi3SerializeFMUState(state: *mut c_void, bytes: *mut u8, size: usize), "canSerializeFMUState is false");
refused!(fmi3DeserializeFMUState(bytes: *const u8, size: usize, state: *mut *mut c_void), "canSerializeFMUState is false");
refused!(fmi3GetDirectionalDerivative(u: *const u32, nu: usize, k: *const u32, nk: usize, seed: *const f64, ns: usize, sens: *mut f64, nsens: usize), "providesDirectionalDerivatives is false");
refused!(fmi3GetAdjointDerivative(u: *const u32, nu: usize, k: *const u32, nk: usize, seed: *const f64, ns: usize, sens: *mut f64, nsens: usize), "providesAdjointDerivatives is false");
refused!(fmi3GetIntervalDecimal(vr: *const u32, n: usize, iv: *mut f64, q: *mut c_int), "this FMU has no clocks");
refused!(fmi3GetIntervalFraction(vr: *const u32, n: usize, c1: *mut u64, r: *mut u64, q: *mut c_int), "this FMU has no clocks");
refused!(fmi3GetShiftDecimal(vr: *const u32, n: usize, s: *mut f64), "this FMU has no clocks");
refused!(fmi3GetShiftFraction(vr: *const u32, n: usize, c1: *mut u64, r: *mut u64), "this FMU has no clocks");
refused!(fmi3SetIntervalDecimal(vr: *const u32, n: usize, iv: *const f64), "this FMU has no clocks");
refused!(fmi3SetIntervalFraction(vr: *const u32, n: usize, c1: *const u64, r: *const u64), "this FMU has no clocks");
refused!(fmi3SetShiftDecimal(vr: *const u32, n: usize, s: *const f64), "this FMU has no clocks");
refused!(fmi3SetShiftFraction(vr: *const u32, n: usize, c1: *const u64, r: *const u64), "this FMU has no clocks");
refused!(fmi3EvaluateDiscreteStates(), "hasEventMode is false");
refused!(fmi3UpdateDiscreteStates(a: *mut bool, b: *mut bool, d: *mut bool, e: *mut bool, f: *mut bool, t: *mut f64), "hasEventMode is false");
refused!(fmi3EnterEventMode(), "hasEventMode is false");
refused!(
    fmi3EnterStepMode(),
    "hasEventMode is false: ExitInitializationMode enters step mode"
);
refused!(
    fmi3EnterContinuousTimeMode(),
    "model exchange is not offered"
);
refused!(fmi3CompletedIntegratorStep(no_set: bool, enter: *mut bool, term: *mut bool), "model exchange is not offered");
refused!(fmi3SetTime(t: f64), "model exchange is not offered");
refused!(fmi3SetContinuousStates(x: *const f64, n: usize), "model exchange is not offered");
refused!(fmi3GetContinuousStateDerivatives(x: *mut f64, n: usize), "model exchange is not offered");
refused!(fmi3GetEventIndicators(x: *mut f64, n: usize), "model exchange is not offered");
refused!(fmi3GetContinuousStates(x: *mut f64, n: usize), "model exchange is not offered");
refused!(fmi3GetNominalsOfContinuousStates(x: *mut f64, n: usize), "model exchange is not offered");
refused!(fmi3GetNumberOfEventIndicators(n: *mut usize), "model exchange is not offered");
refused!(fmi3GetNumberOfContinuousStates(n: *mut usize), "model exchange is not offered");
refused!(fmi3GetOutputDerivatives(vr: *const u32, n: usize, orders: *const i32, value: *mut f64, nv: usize), "maxOutputDerivativeOrder is 0");
refused!(fmi3ActivateModelPartition(clock: u32, t: f64), "scheduled execution is not offered");
