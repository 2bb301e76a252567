//! [`Model`]: an owned, compiled `mjModel`, read-only once loaded.
use super::{ffi, init, Error, Result};
use mujoco_sys as sys;
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int};
use std::path::{Path, PathBuf};
use std::ptr::NonNull;

/// Kinds of named MuJoCo objects (a subset of `mjtObj`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjType {
    /// A body.
    Body,
    /// A joint.
    Joint,
    /// A geom.
    Geom,
    /// A site.
    Site,
    /// An actuator.
    Actuator,
    /// A keyframe (`<key>`).
    Key,
}

impl ObjType {
    fn raw(self) -> c_int {
        (match self {
            ObjType::Body => sys::mjtObj__mjOBJ_BODY,
            ObjType::Joint => sys::mjtObj__mjOBJ_JOINT,
            ObjType::Geom => sys::mjtObj__mjOBJ_GEOM,
            ObjType::Site => sys::mjtObj__mjOBJ_SITE,
            ObjType::Actuator => sys::mjtObj__mjOBJ_ACTUATOR,
            ObjType::Key => sys::mjtObj__mjOBJ_KEY,
        }) as c_int
    }
}

/// Geom shapes (`mjtGeom`) the planner reasons about; others are `Other`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeomType {
    /// Infinite plane.
    Plane,
    /// Sphere, size\[0\] = radius.
    Sphere,
    /// Capsule, size = (radius, half length).
    Capsule,
    /// Cylinder, size = (radius, half length).
    Cylinder,
    /// Box, size = half extents.
    Box,
    /// Ellipsoid, size = radii.
    Ellipsoid,
    /// Mesh (collides as its convex hull).
    Mesh,
    /// Anything else (a height field, or a type this layer does not know), by name.
    Other(&'static str),
}

impl GeomType {
    /// The MJCF name of the shape.
    pub fn name(self) -> &'static str {
        match self {
            GeomType::Plane => "plane",
            GeomType::Sphere => "sphere",
            GeomType::Capsule => "capsule",
            GeomType::Cylinder => "cylinder",
            GeomType::Box => "box",
            GeomType::Ellipsoid => "ellipsoid",
            GeomType::Mesh => "mesh",
            GeomType::Other(n) => n,
        }
    }
}

/// Joint kinds (`mjtJoint`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    /// Free joint (6 dof).
    Free,
    /// Ball joint (3 rotational dof).
    Ball,
    /// Prismatic joint.
    Slide,
    /// Revolute joint.
    Hinge,
}

impl JointType {
    /// The MJCF name of the joint type.
    pub fn name(self) -> &'static str {
        match self {
            JointType::Free => "free",
            JointType::Ball => "ball",
            JointType::Slide => "slide",
            JointType::Hinge => "hinge",
        }
    }
}

/// An actuator's force law: `force = gain * ctrl + bias[0] + bias[1] * length + bias[2] *
/// velocity`, with its dynamics, gain and bias types (`mjtDyn`, `mjtGain`, `mjtBias`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorLaw {
    /// True if the actuator has no activation dynamics (`mjDYN_NONE`).
    pub no_dynamics: bool,
    /// True if the gain is a constant (`mjGAIN_FIXED`).
    pub fixed_gain: bool,
    /// True if the bias is affine in length and velocity (`mjBIAS_AFFINE`).
    pub affine_bias: bool,
    /// gainprm\[0\].
    pub gain: f64,
    /// biasprm\[0..3\].
    pub bias: [f64; 3],
    /// gear\[0\]: actuator length = gear * joint position.
    pub gear: f64,
}

/// A numeric model array that a perturbation may edit (see [`Model::field_mut`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// `geom_friction`: sliding, torsional, rolling per geom (3 per geom).
    GeomFriction,
    /// `pair_friction`: the 5 coefficients of each explicit `<pair>`.
    PairFriction,
    /// `geom_pos`: a geom's position in its body's frame (3 per geom).
    GeomPos,
    /// `body_mass` (1 per body).
    BodyMass,
    /// `body_inertia`: principal moments (3 per body).
    BodyInertia,
    /// `dof_damping` (1 per degree of freedom).
    DofDamping,
    /// `dof_armature` (1 per degree of freedom).
    DofArmature,
    /// `jnt_stiffness` (1 per joint).
    JntStiffness,
    /// `actuator_gainprm` (10 per actuator in 2.2).
    ActuatorGainprm,
    /// `actuator_biasprm` (10 per actuator in 2.2).
    ActuatorBiasprm,
}

/// A compiled MuJoCo model. Read-only after loading, so it is shared by reference across
/// threads, each with its own [`Data`](super::Data).
pub struct Model {
    raw: NonNull<sys::mjModel>,
    /// The files it was compiled from (the XML, its includes, its assets); empty for a
    /// copy.
    files: Vec<PathBuf>,
}

// SAFETY: the Model owns its mjModel exclusively; MuJoCo never writes to an mjModel during
// simulation (mj_step and friends take `const mjModel*`), and the only mutating methods
// here take `&mut self`, so shared references only ever read it.
unsafe impl Send for Model {}
// SAFETY: see Send: concurrent readers of an immutable mjModel are what MuJoCo's own
// multi-threading guidance prescribes (one mjData per thread, one shared mjModel).
unsafe impl Sync for Model {}

impl Drop for Model {
    fn drop(&mut self) {
        // SAFETY: raw came from mj_loadXML, is owned by us and is freed exactly once; no
        // Data outlives the Model (Data borrows it).
        unsafe { sys::mj_deleteModel(self.raw.as_ptr()) };
    }
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Model")
            .field("nq", &self.nq())
            .field("nv", &self.nv())
            .field("nu", &self.nu())
            .finish()
    }
}

impl Model {
    /// Loads and compiles an MJCF (or URDF) file. A parse or compile failure is
    /// [`Error::Load`] with MuJoCo's message.
    ///
    /// Before MuJoCo opens anything, the file and every file it names (includes, meshes,
    /// height fields, textures, skins; see `src/mujoco/files.rs`) must be regular files where they
    /// exist: opening a FIFO or a device would block forever ([`Error::Refused`]). After
    /// compiling, `<option timestep>` must be positive and finite.
    ///
    /// A model in which no geom's contype meets any geom's conaffinity can have no dynamic
    /// contact, only its explicit `<pair>`s: it is switched to `collision="predefined"`
    /// (mjCOL_PAIR), which makes the same contacts in the same order and skips 2.2's
    /// broadphase. Scenes state pair-only collision that way (contype = conaffinity = 0),
    /// which 3.0 and later read the same; 2.x's `collision` attribute is gone from them.
    pub fn from_xml(path: impl AsRef<Path>) -> Result<Model> {
        init()?;
        let path = path.as_ref();
        let refused = |message: String| Error::Refused {
            path: path.to_path_buf(),
            message,
        };
        let files = super::files::check(path).map_err(refused)?;
        let mut model = Model::load_xml(path)?;
        model.files = files;
        let dt = model.timestep_s();
        if !(dt.is_finite() && dt > 0.0) {
            return Err(refused(format!(
                "<option timestep> is {dt}; it must be a positive number of seconds (e.g. 0.002)"
            )));
        }
        model.skip_empty_broadphase();
        Ok(model)
    }

    /// `collision="predefined"` when the default mode's dynamic half can make no contact:
    /// no geom's contype meets any geom's conaffinity, so every body pair the broadphase
    /// finds is dropped by the bitmask filter and only the explicit pairs collide.
    fn skip_empty_broadphase(&mut self) {
        let ngeom = self.ngeom();
        let types = self.array(self.m().geom_contype, ngeom);
        let affinities = self.array(self.m().geom_conaffinity, ngeom);
        let any_type = types.iter().fold(0, |acc, &t| acc | t);
        let any_affinity = affinities.iter().fold(0, |acc, &a| acc | a);
        if self.m().opt.collision as u32 == sys::mjtCollision__mjCOL_ALL
            && any_type & any_affinity == 0
        {
            // SAFETY: &mut self proves no Data borrows this model; writing a plain field.
            unsafe { self.raw.as_mut().opt.collision = sys::mjtCollision__mjCOL_PAIR as _ };
        }
    }

    /// `mj_loadXML` on `path`, its errors as [`Error::Load`].
    fn load_xml(path: &Path) -> Result<Model> {
        let load_err = |message: String| Error::Load {
            path: path.to_path_buf(),
            message,
        };
        let c_path = CString::new(path.as_os_str().as_encoded_bytes())
            .map_err(|_| load_err("path contains a NUL byte".into()))?;
        let mut err = vec![0 as c_char; 1024];
        let mut raw: *mut sys::mjModel = std::ptr::null_mut();
        // Unguarded, and under no lock of ours: see csrc/guard.c. MuJoCo serialises loads
        // itself (a mutex in mj_loadXML) and reports parse and compile errors, engine errors
        // while compiling included, through `err`.
        // SAFETY: c_path is NUL-terminated, err is a writable buffer of the length we pass
        // (MuJoCo NUL-terminates what it writes), raw is a valid out-pointer.
        unsafe { ffi::crrt_load_xml(c_path.as_ptr(), &mut raw, err.as_mut_ptr(), 1024) };
        match NonNull::new(raw) {
            Some(raw) => Ok(Model {
                raw,
                files: Vec::new(),
            }),
            None => {
                // SAFETY: MuJoCo NUL-terminates the error buffer it was given.
                let msg = unsafe { CStr::from_ptr(err.as_ptr()) }.to_string_lossy();
                let msg = msg.trim();
                Err(load_err(if msg.is_empty() {
                    "MuJoCo gave no message".into()
                } else {
                    msg.replace('\n', " ")
                }))
            }
        }
    }

    /// The files the model was compiled from: the XML file, its includes and the asset
    /// files it names that exist (empty for a copy, or a model not loaded from a file).
    pub fn source_files(&self) -> &[PathBuf] {
        &self.files
    }

    pub(super) fn raw(&self) -> *const sys::mjModel {
        self.raw.as_ptr()
    }

    fn m(&self) -> &sys::mjModel {
        // SAFETY: raw is non-null, owned, and valid for our lifetime; we only read.
        unsafe { self.raw.as_ref() }
    }

    /// A deep copy that still names the files it was compiled from (a scene's copy, where
    /// [`Model::try_clone`] makes a perturbed model's).
    pub fn try_clone_named(&self) -> Result<Model> {
        let mut m = self.try_clone()?;
        m.files = self.files.clone();
        Ok(m)
    }

    /// A deep copy (`mj_copyModel`), for editing without touching the original.
    pub fn try_clone(&self) -> Result<Model> {
        let mut raw: *mut sys::mjModel = std::ptr::null_mut();
        // SAFETY: self.raw is a valid compiled model, raw a valid out-pointer; the guard
        // traps an allocation error.
        let rc = unsafe { ffi::crrt_copy_model(self.raw(), &mut raw) };
        super::check(rc, "mj_copyModel")?;
        let raw = NonNull::new(raw).ok_or(Error::Fatal {
            call: "mj_copyModel",
            message: "returned no model".into(),
        })?;
        Ok(Model {
            raw,
            files: Vec::new(),
        })
    }

    /// Recomputes the derived constants (`mj_setConst`: subtree masses, inverse weights,
    /// actuator lengths at qpos0) after fields were edited with [`Model::field_mut`], as
    /// compiling the edited MJCF would.
    pub fn set_const(&mut self) -> Result<()> {
        // SAFETY: &mut self proves no Data borrows this model; the guard frees its scratch
        // Data on every path and traps engine errors.
        let rc = unsafe { ffi::crrt_set_const(self.raw.as_ptr()) };
        super::check(rc, "mj_setConst")
    }

    fn field_ptr(&self, f: Field) -> (*mut f64, usize) {
        let m = self.m();
        let (ngeom, nbody, nu) = (self.ngeom(), self.nbody(), self.nu());
        match f {
            Field::GeomFriction => (m.geom_friction, 3 * ngeom),
            Field::PairFriction => (m.pair_friction, 5 * m.npair as usize),
            Field::GeomPos => (m.geom_pos, 3 * ngeom),
            Field::BodyMass => (m.body_mass, nbody),
            Field::BodyInertia => (m.body_inertia, 3 * nbody),
            Field::DofDamping => (m.dof_damping, self.nv()),
            Field::DofArmature => (m.dof_armature, self.nv()),
            Field::JntStiffness => (m.jnt_stiffness, self.njnt()),
            Field::ActuatorGainprm => (m.actuator_gainprm, 10 * nu),
            Field::ActuatorBiasprm => (m.actuator_biasprm, 10 * nu),
        }
    }

    /// A numeric model array, whole.
    pub fn field(&self, f: Field) -> &[f64] {
        let (p, n) = self.field_ptr(f);
        self.array(p, n)
    }

    /// A numeric model array, for editing. Takes `&mut self`: no Data can be simulating
    /// this model meanwhile. Call [`Model::set_const`] after editing masses or inertias.
    pub fn field_mut(&mut self, f: Field) -> &mut [f64] {
        let (p, n) = self.field_ptr(f);
        if n == 0 || p.is_null() {
            return &mut [];
        }
        // SAFETY: as in `array` (the length is the one mjmodel.h documents for the
        // array); &mut self makes this the only live reference into the model.
        unsafe { std::slice::from_raw_parts_mut(p, n) }
    }

    /// Borrows `len` elements of a model array. Callers pass the array's documented length
    /// (from mjmodel.h, since bindgen does not translate mjxmacro.h; mjNGAIN = mjNBIAS = 10
    /// and 6 gear values per actuator in 2.2).
    fn array<T>(&self, ptr: *const T, len: usize) -> &[T] {
        if len == 0 || ptr.is_null() {
            return &[];
        }
        // SAFETY: MuJoCo allocates each model array with the length given in mjmodel.h;
        // every caller below passes exactly that length, and the memory lives (unchanged)
        // as long as the Model.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }

    /// Number of generalized coordinates.
    pub fn nq(&self) -> usize {
        self.m().nq as usize
    }
    /// Number of mocap bodies.
    pub fn nmocap(&self) -> usize {
        self.m().nmocap as usize
    }
    /// Number of degrees of freedom.
    pub fn nv(&self) -> usize {
        self.m().nv as usize
    }
    /// Number of actuators.
    pub fn nu(&self) -> usize {
        self.m().nu as usize
    }
    /// Number of actuator activations.
    pub fn na(&self) -> usize {
        self.m().na as usize
    }
    /// Number of bodies (world included).
    pub fn nbody(&self) -> usize {
        self.m().nbody as usize
    }
    /// Number of joints.
    pub fn njnt(&self) -> usize {
        self.m().njnt as usize
    }
    /// Number of geoms.
    pub fn ngeom(&self) -> usize {
        self.m().ngeom as usize
    }
    /// Number of sites.
    pub fn nsite(&self) -> usize {
        self.m().nsite as usize
    }
    /// `<size nconmax>`: the most contacts MuJoCo keeps per step.
    pub fn nconmax(&self) -> usize {
        self.m().nconmax as usize
    }
    /// `<size njmax>`: the most constraint rows MuJoCo keeps per step.
    pub fn njmax(&self) -> usize {
        self.m().njmax as usize
    }
    /// `<size nstack>`: the size of each Data's stack, in mjtNums.
    pub fn nstack(&self) -> usize {
        self.m().nstack as usize
    }
    /// The joint a degree of freedom belongs to.
    pub fn dof_joint(&self, dof: usize) -> usize {
        self.array(self.m().dof_jntid, self.nv())[dof] as usize
    }
    /// Simulation timestep in seconds.
    pub fn timestep_s(&self) -> f64 {
        self.m().opt.timestep
    }
    /// `<option gravity>`, m/s².
    pub fn gravity_mps2(&self) -> [f64; 3] {
        self.m().opt.gravity
    }

    /// Sets the timestep (seconds). Takes `&mut self`: no Data can be simulating.
    pub fn set_timestep_s(&mut self, dt: f64) {
        // SAFETY: &mut self proves no Data borrows this model; writing a plain field.
        unsafe { self.raw.as_mut().opt.timestep = dt };
    }

    /// The id of a named object, or `None`.
    pub fn id(&self, kind: ObjType, name: &str) -> Option<usize> {
        let c = CString::new(name).ok()?;
        // SAFETY: model valid, c NUL-terminated; mj_name2id only reads and returns -1
        // when the name is absent.
        let id = unsafe { sys::mj_name2id(self.raw(), kind.raw(), c.as_ptr()) };
        (id >= 0).then_some(id as usize)
    }

    /// The name of an object, or `None` if it is unnamed or out of range.
    pub fn name(&self, kind: ObjType, id: usize) -> Option<&str> {
        let id = c_int::try_from(id).ok()?;
        // SAFETY: mj_id2name bounds-checks id and returns NULL or a pointer into the
        // model's NUL-terminated name buffer, which lives as long as the Model.
        let p = unsafe { sys::mj_id2name(self.raw(), kind.raw(), id) };
        if p.is_null() {
            return None;
        }
        // SAFETY: p points at a NUL-terminated string inside the model (see above).
        let s = unsafe { CStr::from_ptr(p) }.to_str().ok()?;
        (!s.is_empty()).then_some(s)
    }

    fn names_of(&self, adr: *const c_int, count: usize, i: usize) -> &str {
        let adr = self.array(adr, count)[i] as usize;
        let m = self.m();
        let names = self.array(m.names as *const u8, m.nnames as usize);
        let end = names[adr..].iter().position(|&b| b == 0).unwrap_or(0);
        std::str::from_utf8(&names[adr..adr + end]).unwrap_or("")
    }

    /// A custom `<numeric>` field by name.
    pub fn numeric(&self, name: &str) -> Option<&[f64]> {
        let m = self.m();
        let n = m.nnumeric as usize;
        let i = (0..n).find(|&i| self.names_of(m.name_numericadr, n, i) == name)?;
        let adr = self.array(m.numeric_adr, n)[i] as usize;
        let size = self.array(m.numeric_size, n)[i] as usize;
        Some(&self.array(m.numeric_data, m.nnumericdata as usize)[adr..adr + size])
    }

    /// A custom `<text>` field by name.
    pub fn text(&self, name: &str) -> Option<&str> {
        let m = self.m();
        let n = m.ntext as usize;
        let i = (0..n).find(|&i| self.names_of(m.name_textadr, n, i) == name)?;
        let adr = self.array(m.text_adr, n)[i] as usize;
        let size = self.array(m.text_size, n)[i] as usize; // strlen + 1
        let bytes = self.array(m.text_data as *const u8, m.ntextdata as usize);
        std::str::from_utf8(&bytes[adr..adr + size.saturating_sub(1)]).ok()
    }

    /// The shape of a geom.
    pub fn geom_type(&self, geom: usize) -> GeomType {
        let t = self.array(self.m().geom_type, self.ngeom())[geom] as u32;
        match t {
            sys::mjtGeom__mjGEOM_PLANE => GeomType::Plane,
            sys::mjtGeom__mjGEOM_SPHERE => GeomType::Sphere,
            sys::mjtGeom__mjGEOM_CAPSULE => GeomType::Capsule,
            sys::mjtGeom__mjGEOM_CYLINDER => GeomType::Cylinder,
            sys::mjtGeom__mjGEOM_BOX => GeomType::Box,
            sys::mjtGeom__mjGEOM_ELLIPSOID => GeomType::Ellipsoid,
            sys::mjtGeom__mjGEOM_MESH => GeomType::Mesh,
            sys::mjtGeom__mjGEOM_HFIELD => GeomType::Other("height field"),
            _ => GeomType::Other("unknown geom type"),
        }
    }
    /// A geom's size parameters (meaning per type, see [`GeomType`]).
    pub fn geom_size(&self, geom: usize) -> [f64; 3] {
        let s = self.array(self.m().geom_size, 3 * self.ngeom());
        [s[3 * geom], s[3 * geom + 1], s[3 * geom + 2]]
    }
    /// The bounding-sphere radius MuJoCo computed for a geom (m).
    pub fn geom_rbound(&self, geom: usize) -> f64 {
        self.array(self.m().geom_rbound, self.ngeom())[geom]
    }
    /// A geom's contact type and affinity bitmasks: MuJoCo collides two geoms only if
    /// `contype1 & conaffinity2` or `contype2 & conaffinity1` is non-zero.
    pub fn geom_contact_bits(&self, geom: usize) -> (i32, i32) {
        (
            self.array(self.m().geom_contype, self.ngeom())[geom],
            self.array(self.m().geom_conaffinity, self.ngeom())[geom],
        )
    }
    /// A geom's MJCF visual group (`group`, 0 .. 5 drawn or hidden as a set).
    pub fn geom_group(&self, geom: usize) -> i32 {
        self.array(self.m().geom_group, self.ngeom())[geom]
    }
    /// Whether MuJoCo 2.2's collision detection ever makes contacts between two geoms of
    /// different bodies, by the rules of `mj_collision` and `mj_collideGeoms`: an explicit
    /// `<pair>` (unless `<option collision="dynamic">`), or else, unless
    /// `collision="predefined"`, the dynamic rules: bodies not in an `<exclude>`, the
    /// contype/conaffinity bits meeting, different weld bodies, and (`filterparent` on,
    /// neither welded to the world) neither weld body the other's parent. Shapes with no
    /// collision function (plane-plane, plane or height field with a height field) never
    /// collide. Where the two lie is not considered.
    pub fn geoms_collide(&self, g1: usize, g2: usize) -> bool {
        let m = self.m();
        let (ngeom, nbody) = (self.ngeom(), self.nbody());
        let ty = self.array(m.geom_type, ngeom);
        let flat = |t: i32| {
            t as u32 == sys::mjtGeom__mjGEOM_PLANE || t as u32 == sys::mjtGeom__mjGEOM_HFIELD
        };
        if flat(ty[g1]) && flat(ty[g2]) {
            return false;
        }
        let mode = m.opt.collision as u32;
        let npair = m.npair as usize;
        if mode != sys::mjtCollision__mjCOL_DYNAMIC {
            let (p1, p2) = (
                self.array(m.pair_geom1, npair),
                self.array(m.pair_geom2, npair),
            );
            let (a, b) = (g1 as i32, g2 as i32);
            if p1
                .iter()
                .zip(p2)
                .any(|(&x, &y)| (x, y) == (a, b) || (x, y) == (b, a))
            {
                return true;
            }
        }
        if mode == sys::mjtCollision__mjCOL_PAIR {
            return false;
        }
        let body = self.array(m.geom_bodyid, ngeom);
        let (b1, b2) = (body[g1].min(body[g2]), body[g1].max(body[g2]));
        let signature = ((b1 + 1) << 16) + b2 + 1;
        let nexclude = m.nexclude as usize;
        if self
            .array(m.exclude_signature, nexclude)
            .contains(&signature)
        {
            return false;
        }
        let (ct1, ca1) = self.geom_contact_bits(g1);
        let (ct2, ca2) = self.geom_contact_bits(g2);
        if ct1 & ca2 == 0 && ct2 & ca1 == 0 {
            return false;
        }
        let weld = self.array(m.body_weldid, nbody);
        let parent = self.array(m.body_parentid, nbody);
        let (w1, w2) = (weld[body[g1] as usize], weld[body[g2] as usize]);
        if w1 == w2 {
            return false;
        }
        let filterparent = m.opt.disableflags & sys::mjtDisableBit__mjDSBL_FILTERPARENT as i32 == 0;
        let weldparent = |w: i32| weld[parent[w as usize] as usize];
        !(filterparent && w1 != 0 && w2 != 0 && (w1 == weldparent(w2) || w2 == weldparent(w1)))
    }
    /// The body a geom belongs to.
    pub fn geom_body(&self, geom: usize) -> usize {
        self.array(self.m().geom_bodyid, self.ngeom())[geom] as usize
    }
    /// The body a site belongs to.
    pub fn site_body(&self, site: usize) -> usize {
        self.array(self.m().site_bodyid, self.nsite())[site] as usize
    }
    /// A body's parent body (the world is its own parent).
    pub fn body_parent(&self, body: usize) -> usize {
        self.array(self.m().body_parentid, self.nbody())[body] as usize
    }
    /// The joint an actuator drives, if it drives a joint.
    pub fn actuator_joint(&self, actuator: usize) -> Option<usize> {
        let trntype = self.array(self.m().actuator_trntype, self.nu())[actuator] as u32;
        let ids = self.array(self.m().actuator_trnid, 2 * self.nu());
        (trntype == sys::mjtTrn__mjTRN_JOINT).then_some(ids[2 * actuator] as usize)
    }
    /// An actuator's control range, if it is limited.
    pub fn actuator_ctrlrange(&self, actuator: usize) -> Option<[f64; 2]> {
        let limited = self.array(self.m().actuator_ctrllimited, self.nu())[actuator] != 0;
        let r = self.array(self.m().actuator_ctrlrange, 2 * self.nu());
        limited.then_some([r[2 * actuator], r[2 * actuator + 1]])
    }
    /// The force an actuator can give, [lo, hi]: its forcerange if force-limited; for a
    /// motor (fixed gain, no bias, no dynamics) its ctrlrange times its gain; else None.
    pub fn actuator_force_limits(&self, actuator: usize) -> Option<[f64; 2]> {
        if let Some(r) = self.actuator_forcerange(actuator) {
            return Some(r);
        }
        let law = self.actuator_law(actuator);
        let motor = law.no_dynamics
            && law.fixed_gain
            && self.array(self.m().actuator_biastype, self.nu())[actuator] as u32
                == sys::mjtBias__mjBIAS_NONE;
        let [lo, hi] = self.actuator_ctrlrange(actuator)?;
        let g = law.gain;
        (motor && g != 0.0).then(|| [(lo * g).min(hi * g), (lo * g).max(hi * g)])
    }
    /// An actuator's force range, if it is force-limited (`forcelimited` with a
    /// `forcerange`): MuJoCo clamps its force to it.
    pub fn actuator_forcerange(&self, actuator: usize) -> Option<[f64; 2]> {
        let limited = self.array(self.m().actuator_forcelimited, self.nu())[actuator] != 0;
        let r = self.array(self.m().actuator_forcerange, 2 * self.nu());
        limited.then_some([r[2 * actuator], r[2 * actuator + 1]])
    }
    /// Address of a joint's first coordinate in qpos.
    pub fn joint_qpos_adr(&self, joint: usize) -> usize {
        self.array(self.m().jnt_qposadr, self.njnt())[joint] as usize
    }
    /// Address of a joint's first degree of freedom in qvel.
    pub fn joint_dof_adr(&self, joint: usize) -> usize {
        self.array(self.m().jnt_dofadr, self.njnt())[joint] as usize
    }
    /// The body a joint moves.
    pub fn joint_body(&self, joint: usize) -> usize {
        self.array(self.m().jnt_bodyid, self.njnt())[joint] as usize
    }
    /// A body's position in its parent's frame.
    pub fn body_pos(&self, body: usize) -> [f64; 3] {
        vec3(self.array(self.m().body_pos, 3 * self.nbody()), body)
    }
    /// A body's orientation in its parent's frame (unit quaternion w, x, y, z).
    pub fn body_quat(&self, body: usize) -> [f64; 4] {
        vec4(self.array(self.m().body_quat, 4 * self.nbody()), body)
    }
    /// A body's mocap index, if it is a mocap body (its pose then comes from the Data).
    pub fn body_mocap(&self, body: usize) -> Option<usize> {
        usize::try_from(self.array(self.m().body_mocapid, self.nbody())[body]).ok()
    }
    /// A joint's anchor in its body's frame.
    pub fn joint_pos(&self, joint: usize) -> [f64; 3] {
        vec3(self.array(self.m().jnt_pos, 3 * self.njnt()), joint)
    }
    /// A joint's axis in its body's frame (unit).
    pub fn joint_axis(&self, joint: usize) -> [f64; 3] {
        vec3(self.array(self.m().jnt_axis, 3 * self.njnt()), joint)
    }
    /// The reference configuration (`qpos0`) at a qpos address: hinge and slide
    /// displacements are measured from it.
    pub fn qpos0(&self, adr: usize) -> f64 {
        self.array(self.m().qpos0, self.nq())[adr]
    }
    /// A site's position in its body's frame.
    pub fn site_pos(&self, site: usize) -> [f64; 3] {
        vec3(self.array(self.m().site_pos, 3 * self.nsite()), site)
    }
    /// A site's orientation in its body's frame (unit quaternion w, x, y, z).
    pub fn site_quat(&self, site: usize) -> [f64; 4] {
        vec4(self.array(self.m().site_quat, 4 * self.nsite()), site)
    }

    /// The vertices of a mesh geom in the geom's own frame (MuJoCo's compiler moves mesh
    /// vertices into the geom frame), or `None` if the geom is not a mesh.
    pub fn geom_mesh_vertices(&self, geom: usize) -> Option<Vec<[f64; 3]>> {
        if self.geom_type(geom) != GeomType::Mesh {
            return None;
        }
        let m = self.m();
        let mesh = self.array(m.geom_dataid, self.ngeom())[geom];
        let nmesh = m.nmesh as usize;
        let mesh = usize::try_from(mesh).ok().filter(|&i| i < nmesh)?;
        let adr = self.array(m.mesh_vertadr, nmesh)[mesh] as usize;
        let num = self.array(m.mesh_vertnum, nmesh)[mesh] as usize;
        let v = self.array(m.mesh_vert, 3 * m.nmeshvert as usize);
        Some(
            (adr..adr + num)
                .map(|i| [v[3 * i] as f64, v[3 * i + 1] as f64, v[3 * i + 2] as f64])
                .collect(),
        )
    }
    /// The body a body is welded to (0: it is part of the static world).
    pub fn body_weld(&self, body: usize) -> usize {
        self.array(self.m().body_weldid, self.nbody())[body] as usize
    }
    /// The joints of a body (ids).
    pub fn body_joints(&self, body: usize) -> std::ops::Range<usize> {
        let n = self.array(self.m().body_jntnum, self.nbody())[body] as usize;
        let adr = self.array(self.m().body_jntadr, self.nbody())[body];
        match usize::try_from(adr) {
            Ok(a) => a..a + n,
            Err(_) => 0..0,
        }
    }
    /// A joint's kind.
    pub fn joint_type(&self, joint: usize) -> JointType {
        match self.array(self.m().jnt_type, self.njnt())[joint] as u32 {
            sys::mjtJoint__mjJNT_FREE => JointType::Free,
            sys::mjtJoint__mjJNT_BALL => JointType::Ball,
            sys::mjtJoint__mjJNT_SLIDE => JointType::Slide,
            _ => JointType::Hinge,
        }
    }
    /// A joint's range, if it is limited.
    pub fn joint_range(&self, joint: usize) -> Option<[f64; 2]> {
        let limited = self.array(self.m().jnt_limited, self.njnt())[joint] != 0;
        let r = self.array(self.m().jnt_range, 2 * self.njnt());
        limited.then_some([r[2 * joint], r[2 * joint + 1]])
    }
    /// An actuator's force law.
    pub fn actuator_law(&self, actuator: usize) -> ActuatorLaw {
        let (m, nu) = (self.m(), self.nu());
        let gain = self.array(m.actuator_gainprm, 10 * nu);
        let bias = self.array(m.actuator_biasprm, 10 * nu);
        let gear = self.array(m.actuator_gear, 6 * nu);
        ActuatorLaw {
            no_dynamics: self.array(m.actuator_dyntype, nu)[actuator] as u32
                == sys::mjtDyn__mjDYN_NONE,
            fixed_gain: self.array(m.actuator_gaintype, nu)[actuator] as u32
                == sys::mjtGain__mjGAIN_FIXED,
            affine_bias: self.array(m.actuator_biastype, nu)[actuator] as u32
                == sys::mjtBias__mjBIAS_AFFINE,
            gain: gain[10 * actuator],
            bias: [
                bias[10 * actuator],
                bias[10 * actuator + 1],
                bias[10 * actuator + 2],
            ],
            gear: gear[6 * actuator],
        }
    }
}

/// Element `i` of an array of 3-vectors.
fn vec3(a: &[f64], i: usize) -> [f64; 3] {
    [a[3 * i], a[3 * i + 1], a[3 * i + 2]]
}

/// Element `i` of an array of quaternions.
fn vec4(a: &[f64], i: usize) -> [f64; 4] {
    [a[4 * i], a[4 * i + 1], a[4 * i + 2], a[4 * i + 3]]
}
