//! A headless OpenGL context for MuJoCo's renderer: EGL on Mesa's surfaceless platform
//! (no GPU, no X server), with libEGL and libOpenGL loaded at run time.
//!
//! Loading at run time (not linking) keeps a machine without the GL packages able to build
//! and plan; only rendering then fails, with [`RenderError::NoEgl`] naming the package.
//! The libraries, once loaded, stay loaded for the life of the process: MuJoCo's GL loader
//! (`mjGladLoadGL`, run once per process by the first `mjr_makeContext`) keeps function
//! pointers into them. libEGL is opened `RTLD_GLOBAL`, so that the loader finds
//! `eglGetProcAddress` in the process's symbol table.
use super::error::RenderError;
use khronos_egl as egl;
use std::marker::PhantomData;
use std::sync::Mutex;

/// The EGL API version this module needs (every call it makes is EGL 1.4).
type Egl = egl::Instance<egl::Dynamic<libloading::Library, egl::EGL1_4>>;

/// Where the GL libraries are found: file names for `dlopen` (or paths).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GlLibraries {
    /// libglvnd's EGL (Debian package `libegl1`); default `libEGL.so.1`.
    pub egl: String,
    /// libglvnd's OpenGL (Debian package `libopengl0`); default `libOpenGL.so.0`.
    pub opengl: String,
}

impl Default for GlLibraries {
    fn default() -> Self {
        GlLibraries {
            egl: "libEGL.so.1".into(),
            opengl: "libOpenGL.so.0".into(),
        }
    }
}

impl GlLibraries {
    /// The defaults, each overridden by an environment variable when set:
    /// `CONTACT_RRT_LIBEGL` and `CONTACT_RRT_LIBOPENGL`.
    pub fn from_env() -> Self {
        let d = GlLibraries::default();
        GlLibraries {
            egl: std::env::var("CONTACT_RRT_LIBEGL").unwrap_or(d.egl),
            opengl: std::env::var("CONTACT_RRT_LIBOPENGL").unwrap_or(d.opengl),
        }
    }
}

/// The loaded libraries, never unloaded (see the module documentation).
struct Loaded {
    egl: Egl,
    _opengl: libloading::Library,
}

/// Opens a library with `RTLD_NOW | RTLD_GLOBAL`.
fn open(name: &str) -> Result<libloading::Library, String> {
    use libloading::os::unix::{Library, RTLD_GLOBAL, RTLD_NOW};
    // SAFETY: loading runs the library's initialisers; libEGL and libOpenGL (libglvnd) have
    // no initialisers with preconditions on the caller. The handle is kept for the life
    // of the process, so no symbol taken from it ever dangles.
    unsafe { Library::open(Some(name), RTLD_NOW | RTLD_GLOBAL) }
        .map(libloading::Library::from)
        .map_err(|e| e.to_string())
}

/// Loads (once per distinct `libs`) and returns the EGL API.
fn load(libs: &GlLibraries) -> Result<&'static Loaded, RenderError> {
    static CACHE: Mutex<Vec<(GlLibraries, &'static Loaded)>> = Mutex::new(Vec::new());
    let mut cache = CACHE.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((_, l)) = cache.iter().find(|(k, _)| k == libs) {
        return Ok(l);
    }
    let no_egl = |message: String| RenderError::NoEgl {
        library: libs.egl.clone(),
        message,
    };
    let egl_lib = open(&libs.egl).map_err(no_egl)?;
    // SAFETY: the library is libEGL (its name says so; a library that is not would fail
    // the symbol lookup or the version check here); its symbols are used only with the
    // EGL API's own signatures, which khronos-egl declares.
    let egl = unsafe { Egl::load_required_from(egl_lib) }.map_err(|e| no_egl(e.to_string()))?;
    let opengl = open(&libs.opengl).map_err(|message| RenderError::NoOpenGl {
        library: libs.opengl.clone(),
        message,
    })?;
    let loaded: &'static Loaded = Box::leak(Box::new(Loaded {
        egl,
        _opengl: opengl,
    }));
    cache.push((libs.clone(), loaded));
    Ok(loaded)
}

/// `EGL_PLATFORM_SURFACELESS_MESA` (EGL_MESA_platform_surfaceless).
const PLATFORM_SURFACELESS_MESA: egl::Enum = 0x31DD;

/// An EGL context on the surfaceless platform, current on the thread that made it. Not
/// `Send`: an EGL context is current on one thread, and MuJoCo's `mjrContext` holds GL
/// object names of it.
pub(super) struct GlContext {
    egl: &'static Egl,
    display: egl::Display,
    context: egl::Context,
    _one_thread: PhantomData<*const ()>,
}

impl GlContext {
    /// Loads the libraries, opens the surfaceless display and makes a new OpenGL
    /// (compatibility) context current on this thread, with no surface.
    pub(super) fn new(libs: &GlLibraries) -> Result<GlContext, RenderError> {
        let egl = &load(libs)?.egl;
        let failed = |call: &'static str, hint: &'static str| {
            let error = egl
                .get_error()
                .map(|e| format!("{e:?}"))
                .unwrap_or_else(|| "no EGL error".into());
            RenderError::Egl { call, error, hint }
        };
        let extensions = egl
            .query_string(None, egl::EXTENSIONS)
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        if !extensions
            .split_whitespace()
            .any(|e| e == "EGL_MESA_platform_surfaceless")
        {
            return Err(RenderError::NoSurfaceless { extensions });
        }
        let display = get_surfaceless_display(egl)
            .ok_or_else(|| failed("eglGetPlatformDisplay", HINT_MESA))?;
        let call_failed = |call: &'static str, e: egl::Error| RenderError::Egl {
            call,
            error: format!("{e:?}"),
            hint: HINT_DRI,
        };
        egl.initialize(display)
            .map_err(|e| call_failed("eglInitialize", e))?;
        egl.bind_api(egl::OPENGL_API)
            .map_err(|e| call_failed("eglBindAPI(EGL_OPENGL_API)", e))?;
        let attributes = [
            egl::RED_SIZE,
            8,
            egl::GREEN_SIZE,
            8,
            egl::BLUE_SIZE,
            8,
            egl::ALPHA_SIZE,
            8,
            egl::DEPTH_SIZE,
            24,
            egl::STENCIL_SIZE,
            8,
            egl::RENDERABLE_TYPE,
            egl::OPENGL_BIT,
            // The default, EGL_WINDOW_BIT, matches nothing on a surfaceless display.
            egl::SURFACE_TYPE,
            egl::PBUFFER_BIT,
            egl::NONE,
        ];
        let config = egl
            .choose_first_config(display, &attributes)
            .map_err(|e| call_failed("eglChooseConfig", e))?
            .ok_or_else(|| {
                failed(
                    "eglChooseConfig (no RGBA8, depth 24 OpenGL config)",
                    HINT_DRI,
                )
            })?;
        let context = egl
            .create_context(display, config, None, &[egl::NONE])
            .map_err(|e| call_failed("eglCreateContext", e))?;
        let gl = GlContext {
            egl,
            display,
            context,
            _one_thread: PhantomData,
        };
        gl.make_current()?;
        Ok(gl)
    }

    /// Makes this context current on the calling thread (no surface).
    pub(super) fn make_current(&self) -> Result<(), RenderError> {
        self.egl
            .make_current(self.display, None, None, Some(self.context))
            .map_err(|e| RenderError::Egl {
                call: "eglMakeCurrent",
                error: format!("{e:?}"),
                hint: HINT_DRI,
            })
    }
}

impl Drop for GlContext {
    fn drop(&mut self) {
        // The display is shared by every context of the process (EGL returns one display
        // per platform), so it is never terminated; only this context is destroyed.
        if self.egl.get_current_context() == Some(self.context) {
            let _ = self.egl.make_current(self.display, None, None, None);
        }
        let _ = self.egl.destroy_context(self.display, self.context);
    }
}

const HINT_MESA: &str = "install Mesa's EGL driver, the Debian package libegl-mesa0";
const HINT_DRI: &str =
    "Mesa's software renderer may be missing: install the Debian package libgl1-mesa-dri";

/// The surfaceless display: `eglGetPlatformDisplay` (EGL 1.5) or, on an EGL 1.4 library,
/// `eglGetPlatformDisplayEXT`.
fn get_surfaceless_display(egl: &Egl) -> Option<egl::Display> {
    if let Some(egl15) = egl.upcast::<egl::EGL1_5>() {
        // SAFETY: the surfaceless platform takes EGL_DEFAULT_DISPLAY (null) as its native
        // display, and the attribute list is terminated.
        return unsafe {
            egl15.get_platform_display(
                PLATFORM_SURFACELESS_MESA,
                egl::DEFAULT_DISPLAY,
                &[egl::ATTRIB_NONE],
            )
        }
        .ok();
    }
    type GetPlatformDisplayExt = unsafe extern "system" fn(
        egl::Enum,
        *mut std::ffi::c_void,
        *const egl::Int,
    ) -> egl::EGLDisplay;
    let f = egl.get_proc_address("eglGetPlatformDisplayEXT")?;
    // SAFETY: EGL_EXT_platform_base defines eglGetPlatformDisplayEXT with exactly this
    // signature; get_proc_address returned it for that name.
    let f: GetPlatformDisplayExt = unsafe { std::mem::transmute(f) };
    let none = [egl::NONE];
    // SAFETY: null native display (EGL_DEFAULT_DISPLAY) and a terminated attribute list,
    // as the surfaceless platform requires.
    let d = unsafe {
        f(
            PLATFORM_SURFACELESS_MESA,
            std::ptr::null_mut(),
            none.as_ptr(),
        )
    };
    // SAFETY: a non-null EGLDisplay returned by EGL.
    (!d.is_null()).then(|| unsafe { egl::Display::from_ptr(d) })
}
