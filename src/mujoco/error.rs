//! The MuJoCo layer's errors: [`Error`] for simulation (with the [`Warning`]s that make
//! physics wrong), [`RenderError`] for rendering.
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
    /// The file was refused before or after MuJoCo compiled it: a named file that is not a
    /// regular file (a FIFO would block the loader forever), or a timestep that cannot be
    /// simulated. `message` says which and what to do.
    #[error("cannot load {}: {message}", path.display())]
    Refused {
        /// The scene file given.
        path: PathBuf,
        /// What is wrong.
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
        warning: Warning,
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

/// Why rendering cannot start or go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// libEGL could not be loaded.
    #[error("cannot load {library} ({message}); headless rendering needs EGL: install the Debian packages libegl1 and libegl-mesa0 (apt-get install libegl1 libegl-mesa0 libopengl0 libgl1-mesa-dri)")]
    NoEgl {
        /// The library name tried.
        library: String,
        /// The loader's message.
        message: String,
    },
    /// libOpenGL could not be loaded.
    #[error("cannot load {library} ({message}); install the Debian package libopengl0")]
    NoOpenGl {
        /// The library name tried.
        library: String,
        /// The loader's message.
        message: String,
    },
    /// EGL loaded but offers no surfaceless platform (no Mesa vendor library).
    #[error("EGL offers no surfaceless platform (EGL_MESA_platform_surfaceless is not among its client extensions `{extensions}`); install Mesa's EGL driver, the Debian package libegl-mesa0")]
    NoSurfaceless {
        /// EGL's client extensions.
        extensions: String,
    },
    /// An EGL call failed.
    #[error("{call} failed ({error}); {hint}")]
    Egl {
        /// The EGL function.
        call: &'static str,
        /// EGL's error code.
        error: String,
        /// What to install or change.
        hint: &'static str,
    },
    /// The frame does not fit the model's offscreen buffer.
    #[error("a {width}x{height} frame does not fit the scene's offscreen buffer of {max_width}x{max_height}; raise <visual><global offwidth=\"{width}\" offheight=\"{height}\"/> in the scene, or render smaller frames")]
    BufferTooLarge {
        /// Width asked for, pixels.
        width: usize,
        /// Height asked for, pixels.
        height: usize,
        /// `offwidth`.
        max_width: usize,
        /// `offheight`.
        max_height: usize,
    },
    /// A MuJoCo error (trapped by the guard).
    #[error(transparent)]
    MuJoCo(#[from] Error),
}

/// A MuJoCo warning after which the simulation goes on with physics that is not the
/// model's ([`Error::Degraded`]). `mjWARN_VGEOMFULL` (visualisation only) is not one; the
/// bad-qpos/qvel/qacc warnings are [`Error::Unstable`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Warning {
    /// `mjWARN_CONTACTFULL`: more contacts than `<size nconmax>`; the rest were dropped.
    ContactFull,
    /// `mjWARN_CNSTRFULL`: more constraint rows than `<size njmax>`; the rest were dropped.
    ConstraintFull,
    /// `mjWARN_INERTIA`: a diagonal of the factored inertia matrix below mjMINVAL, raised
    /// to it (the dynamics of that dof are made up).
    Inertia,
    /// `mjWARN_BADCTRL`: a NaN/Inf/huge control; MuJoCo zeroed every control of the step.
    BadCtrl,
}
