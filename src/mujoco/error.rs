//! The one error type of the MuJoCo layer.
use std::path::PathBuf;

/// What went wrong inside MuJoCo or at the boundary to it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// `mj_loadXML` rejected the file; `message` is MuJoCo's own text (with line numbers).
    #[error("cannot load {}: {message}", path.display())]
    Load {
        /// The scene file given.
        path: PathBuf,
        /// MuJoCo's parser or compiler message.
        message: String,
    },
    /// MuJoCo raised a fatal error (`mju_error`) inside a guarded call.
    #[error("MuJoCo error in {call}: {message}")]
    Fatal {
        /// The guarded MuJoCo function.
        call: &'static str,
        /// MuJoCo's message.
        message: String,
    },
    /// The simulation diverged: NaN state or a bad-qpos/qvel/qacc warning.
    #[error("simulation unstable: {reason}")]
    Unstable {
        /// Simulated time at the start of the step that diverged (MuJoCo resets the data
        /// when it finds a bad qpos/qvel/qacc).
        time_s: f64,
        /// Which check fired, and where (the dof), from the diverging call only.
        reason: String,
    },
    /// MuJoCo raised a warning that means the simulated physics is not the model's:
    /// contacts or constraint rows dropped for want of room (`mjWARN_CONTACTFULL`,
    /// `mjWARN_CNSTRFULL`), a (near) singular inertia matrix patched (`mjWARN_INERTIA`),
    /// or the controls zeroed because one was NaN or huge (`mjWARN_BADCTRL`). `message`
    /// names the MJCF setting to change.
    #[error("MuJoCo warning at t = {time_s:.4} s: {message}")]
    Degraded {
        /// Which warning.
        warning: crate::mujoco::Warning,
        /// Simulated time when it was noticed (after the step that raised it).
        time_s: f64,
        /// What MuJoCo did and what to change in the scene.
        message: String,
    },
    /// The system library and the header the bindings came from disagree.
    #[error("MuJoCo library version {library} does not match header version {header}; reinstall libmujoco-dev")]
    VersionMismatch {
        /// `mjVERSION_HEADER` of the header at build time.
        header: i32,
        /// `mj_version()` of the library loaded at run time.
        library: i32,
    },
    /// Two `Data` of different models were mixed.
    #[error("{0}")]
    Mismatch(&'static str),
}

/// Result with the MuJoCo layer's error.
pub type Result<T> = std::result::Result<T, Error>;
