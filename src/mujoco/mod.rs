//! The safe layer over MuJoCo 2.2: [`Model`], [`Data`], errors, warnings, name lookup and
//! the C error guard. This is the only module (with `mujoco-sys`) that touches raw
//! pointers; every `unsafe` block here says why it is sound.
//!
//! Rules it keeps:
//! - MuJoCo's default error handler (which waits for Enter and exits) never runs: [`init`]
//!   installs the guard's handlers once, and every engine call that can reach `mju_error`
//!   runs under the guard's `setjmp`, so the error comes back as [`Error::Fatal`].
//! - After a trapped error the `Data` is reset before it is used again.
//! - Instability (NaN, `mjWARN_BADQACC`/`BADQPOS`/`BADQVEL`) is [`Error::Unstable`]; a
//!   warning that means the physics is not the model's (`mjWARN_CONTACTFULL`, `CNSTRFULL`,
//!   `INERTIA`, `BADCTRL`) is [`Error::Degraded`]. Each simulating call counts only the
//!   warnings it raised itself, on its own `Data`.
//! - Loading is not guarded: `mj_loadXML` is C++ holding a `std::lock_guard`, and its
//!   compiler traps engine errors with its own thread-local handler (see `csrc/guard.c`).
//!   There is no handler lock: MuJoCo 2.2.2 never writes the global handlers
//!   (`mju_user_error`, `mju_user_warning`) that [`init`] sets, so guarded calls on other
//!   threads are unaffected by a load in progress.
#![allow(unsafe_code)]

mod data;
mod egl;
mod error;
mod ffi;
mod files;
mod keys;
mod model;
mod render;

pub use data::{Contact, Data, State, Warnings};
pub use egl::GlLibraries;
pub use error::{Error, RenderError, Result, Warning};
pub use model::{ActuatorLaw, Field, GeomType, JointType, Model, ObjType};
pub use render::{Camera, Marker, Renderer};

use std::ffi::CStr;
use std::sync::OnceLock;

/// Checks the library version against the header and installs the error handlers; runs
/// once per process, later calls return the first result.
pub fn init() -> Result<()> {
    static INIT: OnceLock<Result<()>> = OnceLock::new();
    INIT.get_or_init(|| {
        let header = mujoco_sys::HEADER_VERSION;
        // SAFETY: mj_version only returns a compiled-in constant.
        let library = unsafe { mujoco_sys::mj_version() };
        if library != header {
            return Err(Error::VersionMismatch { header, library });
        }
        // SAFETY: writes two plain C function pointers, once (OnceLock), before any other
        // MuJoCo call of this crate: a Data needs a Model and Model::from_xml calls init
        // first, and the OnceLock orders this write before every later read. MuJoCo 2.2.2
        // itself never writes them (only mju_clearHandlers does, which we never call).
        unsafe { ffi::crrt_install_handlers() };
        Ok(())
    })
    .clone()
}

/// The MuJoCo library version, e.g. "2.2.2".
pub fn version_string() -> String {
    // SAFETY: mj_versionString returns a pointer to a static NUL-terminated string.
    unsafe { CStr::from_ptr(mujoco_sys::mj_versionString()) }
        .to_string_lossy()
        .into_owned()
}

/// The message of the last MuJoCo error trapped on this thread.
fn last_error() -> String {
    // SAFETY: the guard's buffer is thread-local, always NUL-terminated, and lives as long
    // as the thread; we copy it out at once.
    unsafe { CStr::from_ptr(ffi::crrt_last_error()) }
        .to_string_lossy()
        .trim()
        .to_owned()
}

/// Turns a guard return code into a Result carrying MuJoCo's message.
fn check(rc: i32, call: &'static str) -> Result<()> {
    if rc == 0 {
        Ok(())
    } else {
        Err(Error::Fatal {
            call,
            message: last_error(),
        })
    }
}

// The threading contract, checked at compile time: one Model shared by all workers, one
// Data moved into each.
const _: () = {
    const fn shared<T: Send + Sync>() {}
    const fn movable<T: Send>() {}
    shared::<Model>();
    movable::<Data<'static>>();
};
