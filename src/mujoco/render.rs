//! [`Renderer`]: MuJoCo's own renderer, offscreen and headless. It owns the GL context
//! ([`GlLibraries`] says where EGL comes from), the abstract scene (`mjvScene`), camera
//! (`mjvCamera`), options (`mjvOption`) and the GPU-side context (`mjrContext`), and draws
//! a [`Data`]'s state plus [`Marker`]s (extra `mjvGeom`s) into RGB pixels.
//!
//! Rules it keeps:
//! - One thread: a Renderer is not `Send` (its EGL context is current on the thread that
//!   made it, and `mjrContext` holds GL object names of that context). Every call makes
//!   its context current first, so several Renderers may live on one thread.
//! - Every `mjv_`/`mjr_` call that can reach `mju_error` runs under the C guard.
//! - The frame size is capped by the model's `<visual><global offwidth offheight>`:
//!   a larger one is [`RenderError::BufferTooLarge`], naming that setting.
use super::egl::{GlContext, GlLibraries};
use super::{check, ffi, Data, Error, Model, RenderError};
use mujoco_sys as sys;
use std::ffi::CString;
use std::mem::MaybeUninit;
use std::os::raw::c_int;

/// A decoration drawn into the scene after the model's own geoms (`mjvGeom`, category
/// decor). Positions in world coordinates (m); colours RGBA in 0..1.
#[derive(Debug, Clone, PartialEq)]
pub enum Marker {
    /// A sphere.
    Sphere {
        /// Centre.
        center: [f64; 3],
        /// Radius.
        radius: f64,
        /// Colour.
        rgba: [f32; 4],
    },
    /// A line from one point to another (`mjGEOM_LINE`: 3 pixels wide, unlit, casts no
    /// shadow).
    Line {
        /// One end.
        from: [f64; 3],
        /// The other end.
        to: [f64; 3],
        /// Colour.
        rgba: [f32; 4],
    },
    /// A text label (white, drawn over everything), at most 99 bytes.
    Label {
        /// Where the text starts.
        at: [f64; 3],
        /// The text.
        text: String,
    },
    /// A thin disc (a flat cylinder) facing along `normal`.
    Disc {
        /// Centre.
        center: [f64; 3],
        /// Unit normal.
        normal: [f64; 3],
        /// Radius.
        radius: f64,
        /// Colour.
        rgba: [f32; 4],
    },
}

/// How the camera is placed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Camera {
    /// A free camera (`mjCAMERA_FREE`) looking at `lookat` from `distance`, with MuJoCo's
    /// azimuth and elevation in degrees (azimuth 90, elevation 0 looks along +y).
    Free {
        /// Point looked at (m).
        lookat: [f64; 3],
        /// Distance from it (m).
        distance: f64,
        /// Azimuth (degrees).
        azimuth_deg: f64,
        /// Elevation (degrees; negative looks down).
        elevation_deg: f64,
    },
    /// A camera of the model (`mjCAMERA_FIXED`), by id.
    Fixed(usize),
}

/// Headless offscreen renderer of one model (see the module documentation). Not `Send`:
///
/// ```compile_fail
/// fn send<T: Send>() {}
/// send::<contact_rrt::mujoco::Renderer<'static>>();
/// ```
pub struct Renderer<'m> {
    model: &'m Model,
    width: usize,
    height: usize,
    scene: Box<sys::mjvScene>,
    con: Box<sys::mjrContext>,
    cam: sys::mjvCamera,
    opt: sys::mjvOption,
    pert: sys::mjvPerturb,
    /// The model geoms drawn, by id, whatever their group ([`Renderer::set_geom_filter`]);
    /// `None`: MuJoCo's geom groups (`mjvOption.geomgroup`) decide.
    shown: Option<Vec<bool>>,
    /// Bottom-up pixels from mjr_readPixels.
    raw_rgb: Vec<u8>,
    /// The same, top-down.
    rgb: Vec<u8>,
    // Declared last: dropped after the scene and context are freed (see Drop).
    gl: GlContext,
}

impl Drop for Renderer<'_> {
    fn drop(&mut self) {
        // mjr_freeContext deletes GL objects, so this context must be current; if it cannot
        // be made current the GL objects go with the context itself.
        if self.gl.make_current().is_ok() {
            // SAFETY: con was initialised by mjr_defaultContext (and maybe mjr_makeContext)
            // with this GL context, now current; freed once, here.
            unsafe { sys::mjr_freeContext(&mut *self.con) };
        }
        // SAFETY: scene was initialised by mjv_defaultScene (and maybe mjv_makeScene);
        // mjv_freeScene frees what mjv_makeScene allocated (nothing for a default scene).
        unsafe { sys::mjv_freeScene(&mut *self.scene) };
    }
}

/// A zeroed heap value of a plain C struct (mjvScene and mjrContext are large).
fn zeroed_box<T>() -> Box<T> {
    // SAFETY: only used for MuJoCo's plain-old-data structs (ints, floats, pointers),
    // for which all-zero bytes are a valid value; they are then initialised by MuJoCo's
    // own mjv_defaultScene / mjr_defaultContext.
    unsafe { Box::<T>::new_zeroed().assume_init() }
}

impl<'m> Renderer<'m> {
    /// A renderer of `width` x `height` pixels, with EGL from [`GlLibraries::from_env`].
    pub fn new(model: &'m Model, width: usize, height: usize) -> Result<Self, RenderError> {
        Self::with_libraries(model, width, height, &GlLibraries::from_env())
    }

    /// The largest frame the model's offscreen buffer holds (`offwidth`, `offheight`).
    pub fn max_size(model: &Model) -> (usize, usize) {
        // SAFETY: model.raw() is a valid compiled model; plain field reads.
        let g = unsafe { &(*model.raw()).vis.global };
        (g.offwidth.max(0) as usize, g.offheight.max(0) as usize)
    }

    /// The model's free-camera vertical field of view (`<visual><global fovy>`), degrees.
    pub fn fovy_deg(model: &Model) -> f64 {
        // SAFETY: as in max_size.
        f64::from(unsafe { (*model.raw()).vis.global.fovy })
    }

    /// The id of a model camera by name.
    pub fn camera_id(model: &Model, name: &str) -> Option<usize> {
        let c = CString::new(name).ok()?;
        // SAFETY: valid model, NUL-terminated name; mj_name2id only reads.
        let id =
            unsafe { sys::mj_name2id(model.raw(), sys::mjtObj__mjOBJ_CAMERA as c_int, c.as_ptr()) };
        (id >= 0).then_some(id as usize)
    }

    /// As [`Renderer::new`], loading EGL and OpenGL from `libs`.
    pub fn with_libraries(
        model: &'m Model,
        width: usize,
        height: usize,
        libs: &GlLibraries,
    ) -> Result<Self, RenderError> {
        let (max_width, max_height) = Self::max_size(model);
        if width == 0 || height == 0 || width > max_width || height > max_height {
            return Err(RenderError::BufferTooLarge {
                width,
                height,
                max_width,
                max_height,
            });
        }
        let gl = GlContext::new(libs)?;
        let mut scene = zeroed_box::<sys::mjvScene>();
        let mut con = zeroed_box::<sys::mjrContext>();
        let mut cam = MaybeUninit::<sys::mjvCamera>::zeroed();
        let mut opt = MaybeUninit::<sys::mjvOption>::zeroed();
        let mut pert = MaybeUninit::<sys::mjvPerturb>::zeroed();
        // SAFETY: each default function fully initialises the struct it is given (plain
        // data, no allocation).
        let (cam, opt, pert) = unsafe {
            sys::mjv_defaultScene(&mut *scene);
            sys::mjr_defaultContext(&mut *con);
            sys::mjv_defaultCamera(cam.as_mut_ptr());
            sys::mjv_defaultOption(opt.as_mut_ptr());
            sys::mjv_defaultPerturb(pert.as_mut_ptr());
            (cam.assume_init(), opt.assume_init(), pert.assume_init())
        };
        let mut r = Renderer {
            model,
            width,
            height,
            scene,
            con,
            cam,
            opt,
            pert,
            shown: None,
            raw_rgb: vec![0; 3 * width * height],
            rgb: vec![0; 3 * width * height],
            gl,
        };
        // Room for every model geom and site, MuJoCo's decorations and our markers.
        let maxgeom = (2 * (model.ngeom() + model.nsite()) + 4000).min(i32::MAX as usize) as c_int;
        // SAFETY: valid model; scene defaulted above; guarded (allocation failure).
        let rc = unsafe { ffi::crrt_mjv_make_scene(model.raw(), &mut *r.scene, maxgeom) };
        check(rc, "mjv_makeScene")?;
        // SAFETY: our GL context is current (GlContext::new made it so); con defaulted;
        // guarded: a missing GL feature or a failed allocation is mju_error.
        let rc = unsafe {
            ffi::crrt_mjr_make_context(
                model.raw(),
                &mut *r.con,
                sys::mjtFontScale__mjFONTSCALE_100 as c_int,
            )
        };
        check(rc, "mjr_makeContext")?;
        // SAFETY: con was made above with the current context; guarded.
        let rc = unsafe {
            ffi::crrt_mjr_set_buffer(sys::mjtFramebuffer__mjFB_OFFSCREEN as c_int, &mut *r.con)
        };
        check(rc, "mjr_setBuffer")?;
        if r.con.currentBuffer != sys::mjtFramebuffer__mjFB_OFFSCREEN as c_int {
            return Err(Error::Fatal {
                call: "mjr_setBuffer",
                message: "MuJoCo has no offscreen buffer in this GL context".into(),
            }
            .into());
        }
        Ok(r)
    }

    /// Frame width and height, pixels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Turns shadows on or off (on by default; each light with shadows costs a depth pass
    /// at `<visual><quality shadowsize>`).
    pub fn set_shadows(&mut self, on: bool) {
        self.scene.flags[sys::mjtRndFlag__mjRND_SHADOW as usize] = u8::from(on);
    }

    /// Chooses the MJCF geom groups drawn (`mjvOption.geomgroup`; MuJoCo's default draws
    /// groups 0, 1 and 2); takes effect at the next [`Renderer::update`].
    pub fn set_geom_groups(&mut self, groups: [bool; 6]) {
        for (flag, on) in self.opt.geomgroup.iter_mut().zip(groups) {
            *flag = u8::from(on);
        }
    }

    /// Draws exactly the model geoms whose entry is true (one per geom id), whatever their
    /// group; `None` goes back to the geom groups. Takes effect at the next
    /// [`Renderer::update`]; a mask of the wrong length is refused there.
    pub fn set_geom_filter(&mut self, shown: Option<Vec<bool>>) {
        self.shown = shown;
    }

    /// Places the camera; takes effect at the next [`Renderer::update`].
    pub fn set_camera(&mut self, camera: Camera) {
        match camera {
            Camera::Free {
                lookat,
                distance,
                azimuth_deg,
                elevation_deg,
            } => {
                self.cam.type_ = sys::mjtCamera__mjCAMERA_FREE as c_int;
                self.cam.lookat = lookat;
                self.cam.distance = distance;
                self.cam.azimuth = azimuth_deg;
                self.cam.elevation = elevation_deg;
            }
            Camera::Fixed(id) => {
                self.cam.type_ = sys::mjtCamera__mjCAMERA_FIXED as c_int;
                self.cam.fixedcamid = id.min(c_int::MAX as usize) as c_int;
            }
        }
    }

    /// Builds the scene from `data`'s poses (call [`Data::kinematics`] or
    /// [`Data::forward`] after a step first; camera and light poses are computed here,
    /// `mj_camlight`) and clears the markers.
    pub fn update(&mut self, data: &mut Data<'_>) -> Result<(), RenderError> {
        if !std::ptr::eq(data.model(), self.model) {
            return Err(Error::Mismatch("Renderer::update: the Data is of another model").into());
        }
        if let Camera::Fixed(id) = self.camera() {
            if id >= self.ncam() {
                return Err(Error::Mismatch("Renderer: camera id out of range").into());
            }
        }
        // SAFETY: valid model and a Data of it (checked); mj_camlight writes only the
        // camera and light poses, which every mj_step recomputes; guarded.
        let rc = unsafe { ffi::crrt_camlight(self.model.raw(), data.raw_mut()) };
        check(rc, "mj_camlight")?;
        if self
            .shown
            .as_ref()
            .is_some_and(|s| s.len() != self.model.ngeom())
        {
            return Err(
                Error::Mismatch("Renderer: the geom filter is not one entry per geom").into(),
            );
        }
        // With a filter every group is built, then the geoms it hides are dropped.
        let mut opt = self.opt;
        if self.shown.is_some() {
            opt.geomgroup = [1; 6];
        }
        // SAFETY: valid model and a Data of it (checked); opt, pert, cam initialised; scene
        // made by mjv_makeScene; guarded (a bad camera id is mju_error).
        let rc = unsafe {
            ffi::crrt_mjv_update_scene(
                self.model.raw(),
                data.raw_mut(),
                &opt,
                &self.pert,
                &mut self.cam,
                sys::mjtCatBit__mjCAT_ALL as c_int,
                &mut *self.scene,
            )
        };
        check(rc, "mjv_updateScene")?;
        self.drop_hidden_geoms();
        Ok(())
    }

    /// Removes the model geoms the filter hides from the scene built by the last update.
    fn drop_hidden_geoms(&mut self) {
        let Some(shown) = &self.shown else { return };
        let n = self.scene.ngeom.max(0) as usize;
        if n == 0 {
            return;
        }
        // SAFETY: mjv_makeScene allocated `maxgeom` mjvGeoms at scene.geoms and
        // mjv_updateScene initialised the first ngeom (<= maxgeom) of them; the scene is
        // borrowed mutably here and nothing else points into the array.
        let geoms = unsafe { std::slice::from_raw_parts_mut(self.scene.geoms, n) };
        let mut kept = 0;
        for i in 0..n {
            let g = &geoms[i];
            let hidden = g.objtype == sys::mjtObj__mjOBJ_GEOM as c_int
                && usize::try_from(g.objid).is_ok_and(|id| id < shown.len() && !shown[id]);
            if !hidden {
                geoms.swap(kept, i);
                kept += 1;
            }
        }
        self.scene.ngeom = kept as c_int;
    }

    fn ncam(&self) -> usize {
        // SAFETY: plain field read of a valid model.
        unsafe { (*self.model.raw()).ncam.max(0) as usize }
    }

    fn camera(&self) -> Camera {
        if self.cam.type_ == sys::mjtCamera__mjCAMERA_FIXED as c_int {
            Camera::Fixed(self.cam.fixedcamid.max(0) as usize)
        } else {
            Camera::Free {
                lookat: self.cam.lookat,
                distance: self.cam.distance,
                azimuth_deg: self.cam.azimuth,
                elevation_deg: self.cam.elevation,
            }
        }
    }

    /// Adds markers to the scene built by the last [`Renderer::update`]; returns how many
    /// fitted (the scene holds a fixed number of geoms).
    pub fn add_markers(&mut self, markers: &[Marker]) -> usize {
        let mut added = 0;
        for m in markers {
            let n = self.scene.ngeom;
            if n < 0 || n >= self.scene.maxgeom {
                break;
            }
            // SAFETY: geoms has maxgeom entries (mjv_makeScene) and 0 <= n < maxgeom.
            let g = unsafe { &mut *self.scene.geoms.add(n as usize) };
            let (rgba, kind, size, pos, mat) = match m {
                Marker::Sphere {
                    center,
                    radius,
                    rgba,
                } => (
                    *rgba,
                    sys::mjtGeom__mjGEOM_SPHERE,
                    [*radius; 3],
                    *center,
                    identity(),
                ),
                Marker::Label { at, .. } => (
                    [1.0; 4],
                    sys::mjtGeom__mjGEOM_LABEL,
                    [0.0; 3],
                    *at,
                    identity(),
                ),
                Marker::Disc {
                    center,
                    normal,
                    radius,
                    rgba,
                } => (
                    *rgba,
                    sys::mjtGeom__mjGEOM_CYLINDER,
                    [*radius, *radius, 0.001],
                    *center,
                    frame_with_z(*normal),
                ),
                Marker::Line { rgba, .. } => (
                    *rgba,
                    sys::mjtGeom__mjGEOM_LINE,
                    [0.0; 3],
                    [0.0; 3],
                    identity(),
                ),
            };
            // SAFETY: g points at a scene geom slot (above); the arrays have the lengths
            // mjv_initGeom reads (3, 3, 9, 4).
            unsafe {
                sys::mjv_initGeom(
                    g,
                    kind as c_int,
                    size.as_ptr(),
                    pos.as_ptr(),
                    mat.as_ptr(),
                    rgba.as_ptr(),
                )
            };
            if let Marker::Label { text, .. } = m {
                let n = text.len().min(g.label.len() - 1);
                for (dst, &b) in g.label.iter_mut().zip(&text.as_bytes()[..n]) {
                    *dst = b as std::os::raw::c_char;
                }
                g.label[n] = 0;
            }
            if let Marker::Line { from, to, .. } = *m {
                // SAFETY: g was initialised just above, as mjv_makeConnector requires.
                unsafe {
                    sys::mjv_makeConnector(
                        g,
                        kind as c_int,
                        0.0,
                        from[0],
                        from[1],
                        from[2],
                        to[0],
                        to[1],
                        to[2],
                    )
                };
            }
            g.category = sys::mjtCatBit__mjCAT_DECOR as c_int;
            g.transparent = u8::from(rgba[3] < 1.0);
            g.emission = 0.3;
            self.scene.ngeom = n + 1;
            added += 1;
        }
        added
    }

    /// Renders the scene and returns its pixels: RGB, 8 bits each, rows top-down.
    pub fn render(&mut self) -> Result<&[u8], RenderError> {
        self.gl.make_current()?;
        let viewport = sys::mjrRect {
            left: 0,
            bottom: 0,
            width: self.width as c_int,
            height: self.height as c_int,
        };
        // SAFETY: our context is current; scene made and updated; con made with this
        // context and set to the offscreen buffer, whose size covers the viewport (checked
        // in with_libraries); guarded.
        let rc = unsafe { ffi::crrt_mjr_render(viewport, &mut *self.scene, &*self.con) };
        check(rc, "mjr_render")?;
        // SAFETY: raw_rgb holds 3 * width * height bytes, what mjr_readPixels writes for
        // this viewport; guarded.
        let rc =
            unsafe { ffi::crrt_mjr_read_pixels(self.raw_rgb.as_mut_ptr(), viewport, &*self.con) };
        check(rc, "mjr_readPixels")?;
        let row = 3 * self.width;
        for (y, dst) in self.rgb.chunks_exact_mut(row).enumerate() {
            let src = (self.height - 1 - y) * row;
            dst.copy_from_slice(&self.raw_rgb[src..src + row]);
        }
        Ok(&self.rgb)
    }

    /// The camera of the last [`Renderer::update`] (the average of MuJoCo's two eye
    /// cameras, as `mjr_render` uses): position, forward and up directions.
    pub fn camera_frame(&self) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let (a, b) = (&self.scene.camera[0], &self.scene.camera[1]);
        let avg =
            |x: [f32; 3], y: [f32; 3]| [0, 1, 2].map(|i| 0.5 * (f64::from(x[i]) + f64::from(y[i])));
        (
            avg(a.pos, b.pos),
            normalize(avg(a.forward, b.forward)),
            normalize(avg(a.up, b.up)),
        )
    }

    /// How wide one pixel of the last rendered frame is, m, at the depth of world point `p`
    /// (0 at or behind the camera).
    pub fn pixel_size_at(&self, p: [f64; 3]) -> f64 {
        let (pos, forward, _) = self.camera_frame();
        let c = &self.scene.camera[0];
        let z = dot([p[0] - pos[0], p[1] - pos[1], p[2] - pos[2]], forward).max(0.0);
        let height = f64::from(c.frustum_top) - f64::from(c.frustum_bottom);
        height / f64::from(c.frustum_near) * z / self.height as f64
    }

    /// Where a world point appears in the last rendered frame: pixel (x to the right, y
    /// down, from the top-left corner), or `None` behind the camera. The projection is
    /// `mjr_render`'s (glFrustum of the scene camera, widened to the frame's aspect).
    pub fn project(&self, p: [f64; 3]) -> Option<[f64; 2]> {
        let (pos, forward, up) = self.camera_frame();
        let c = &self.scene.camera[0];
        let (center, bottom, top, near) = (
            f64::from(c.frustum_center),
            f64::from(c.frustum_bottom),
            f64::from(c.frustum_top),
            f64::from(c.frustum_near),
        );
        let right = normalize(cross(forward, up));
        let up = cross(right, forward);
        let v = [p[0] - pos[0], p[1] - pos[1], p[2] - pos[2]];
        let z = dot(v, forward);
        if z <= 0.0 {
            return None;
        }
        let (x, y) = (near * dot(v, right) / z, near * dot(v, up) / z);
        let half_width = 0.5 * self.width as f64 / self.height as f64 * (top - bottom);
        let ndc_x = (x - center) / half_width;
        let ndc_y = (y - 0.5 * (top + bottom)) / (0.5 * (top - bottom));
        Some([
            0.5 * (ndc_x + 1.0) * self.width as f64,
            0.5 * (1.0 - ndc_y) * self.height as f64,
        ])
    }
}

fn identity() -> [f64; 9] {
    [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    if n > 0.0 {
        a.map(|x| x / n)
    } else {
        a
    }
}

/// A rotation (row-major, columns = local axes in world) whose z axis is `n`.
fn frame_with_z(n: [f64; 3]) -> [f64; 9] {
    let z = normalize(n);
    let helper = if z[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let x = normalize(cross(helper, z));
    let y = cross(z, x);
    [x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]]
}

impl Model {
    /// Sets the shadow map's size (`<visual><quality shadowsize>`, pixels; MuJoCo's
    /// default 4096), read when a [`Renderer`] is made. Takes `&mut self`: no Renderer or
    /// Data can be using the model.
    pub fn set_shadow_size(&mut self, px: usize) {
        let px = px.clamp(16, 16384) as c_int;
        // SAFETY: &mut self proves that nothing else borrows the model; a plain field write.
        unsafe { (*(self.raw() as *mut sys::mjModel)).vis.quality.shadowsize = px };
    }
}

impl Model {
    /// Sets the offscreen buffer's multisampling (`<visual><quality offsamples>`;
    /// MuJoCo's default 4), read when a [`Renderer`] is made. Takes `&mut self`, as
    /// [`Model::set_shadow_size`].
    pub fn set_offscreen_samples(&mut self, samples: usize) {
        let n = samples.min(16) as c_int;
        // SAFETY: &mut self proves that nothing else borrows the model; a plain field write.
        unsafe { (*(self.raw() as *mut sys::mjModel)).vis.quality.offsamples = n };
    }
}
