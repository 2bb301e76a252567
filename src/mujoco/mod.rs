//! The safe layer over MuJoCo 2.2: [`Model`], [`Data`], errors, warnings, name lookup and
//! the C error guard. This is the only module (with `mujoco-sys`) that touches raw
//! pointers; every `unsafe` block here says why it is sound.
//!
//! Rules it keeps:
//! - MuJoCo's default error handler (which waits for Enter and exits) never runs: [`init`]
//!   installs the guard's handlers once, and every call that can reach `mju_error` runs
//!   under the guard's `setjmp`, so the error comes back as [`Error::Fatal`].
//! - After a trapped error the `Data` is reset before it is used again.
//! - Instability (NaN, `mjWARN_BADQACC`/`BADQPOS`/`BADQVEL`) is [`Error::Unstable`].
//! - The handlers are process-global and `mj_loadXML` may install its own while it compiles,
//!   so loading takes a write lock that guarded stepping calls share as readers.
#![allow(unsafe_code)]

mod data;
mod error;
mod ffi;
mod model;

pub use data::{Contact, Data, Warnings};
pub use error::{Error, Result};
pub use model::{ActuatorLaw, GeomType, JointType, Model, ObjType};

use std::ffi::CStr;
use std::sync::{OnceLock, RwLock, RwLockReadGuard};

/// Held for writing while a model compiles (MuJoCo may swap the global handlers then), for
/// reading by guarded calls on `Data` that can raise errors.
static HANDLER_LOCK: RwLock<()> = RwLock::new(());

fn handlers_read() -> RwLockReadGuard<'static, ()> {
    // A poisoned lock only means a panic elsewhere; the guarded () carries no state.
    HANDLER_LOCK.read().unwrap_or_else(|e| e.into_inner())
}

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
        // SAFETY: installs two plain C function pointers; done once, before any other
        // MuJoCo call of this crate (every entry point calls init first).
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

/// The text of the last MuJoCo warning on this thread (empty if none yet).
pub fn last_warning() -> String {
    // SAFETY: as for last_error: a thread-local NUL-terminated buffer, copied at once.
    unsafe { CStr::from_ptr(ffi::crrt_last_warning()) }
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
