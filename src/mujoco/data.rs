//! [`Data`]: the simulation state of one [`Model`], owned by one thread at a time.
use super::{check, ffi, Error, JointType, Model, Result, Warning};
use mujoco_sys as sys;
use std::ptr::NonNull;

/// MuJoCo's warning counters (`mjData.warning[..].number`) as the latest simulating call
/// ([`Data::step`], [`Data::step_n`], [`Data::forward`]) left them: each call clears them
/// first, so they count that call's warnings only (`mj_resetData` clears them too).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Warnings {
    /// `mjWARN_BADQPOS`: NaN/Inf/huge value in qpos.
    pub bad_qpos: i32,
    /// `mjWARN_BADQVEL`: NaN/Inf/huge value in qvel.
    pub bad_qvel: i32,
    /// `mjWARN_BADQACC`: NaN/Inf/huge value in qacc.
    pub bad_qacc: i32,
    /// `mjWARN_CONTACTFULL`: contact buffer full (`<size nconmax>`), contacts dropped.
    pub contact_full: i32,
    /// `mjWARN_CNSTRFULL`: constraint buffer full (`<size njmax>`), constraints dropped.
    pub constraint_full: i32,
    /// `mjWARN_INERTIA`: (near) singular inertia matrix, its diagonal patched.
    pub inertia: i32,
    /// `mjWARN_BADCTRL`: NaN/Inf/huge control, all controls zeroed for the step.
    pub bad_ctrl: i32,
}

impl Warnings {
    /// True if any counter that means divergence is non-zero.
    pub fn unstable(&self) -> bool {
        self.bad_qpos > 0 || self.bad_qvel > 0 || self.bad_qacc > 0
    }
}

/// One active contact (see [`Data::contacts`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// First geom.
    pub geom1: usize,
    /// Second geom.
    pub geom2: usize,
    /// Signed distance, m (negative: penetration).
    pub dist: f64,
}

/// A [`Data`]'s simulation state ([`Data::state`]), to go on from later.
#[derive(Debug, Clone, PartialEq)]
pub struct State(Vec<f64>);

/// Simulation state tied to its [`Model`]. `Send` (move it to a worker) but not `Sync`:
/// every method that changes it takes `&mut self`.
pub struct Data<'m> {
    raw: NonNull<sys::mjData>,
    model: &'m Model,
    /// The model has ball or free joints, whose quaternions kinematics renormalizes.
    quaternions: bool,
}

// SAFETY: the mjData is owned exclusively by this value and only reached through it; MuJoCo
// keeps no thread-affine state in it (the guard's jump buffer is thread-local and set per
// call), so moving it to another thread is sound. Not Sync: mutation needs &mut self.
unsafe impl Send for Data<'_> {}

impl Drop for Data<'_> {
    fn drop(&mut self) {
        // SAFETY: raw came from mj_makeData, is owned by us and freed exactly once.
        unsafe { sys::mj_deleteData(self.raw.as_ptr()) };
    }
}

impl std::fmt::Debug for Data<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Data")
            .field("time", &self.time_s())
            .finish()
    }
}

impl<'m> Data<'m> {
    /// Allocates a Data for `model`. Allocation failure (e.g. a `<size nstack>` too large)
    /// is [`Error::Fatal`] with MuJoCo's message.
    pub fn new(model: &'m Model) -> Result<Data<'m>> {
        let mut raw: *mut sys::mjData = std::ptr::null_mut();
        // SAFETY: model is a valid compiled model; raw is a valid out-pointer; the guard
        // traps mju_error from the allocation.
        let rc = unsafe { ffi::crrt_make_data(model.raw(), &mut raw) };
        check(rc, "mj_makeData")?;
        let raw = NonNull::new(raw).ok_or(Error::Fatal {
            call: "mj_makeData",
            message: "returned no data".into(),
        })?;
        let quaternions = (0..model.njnt())
            .any(|j| matches!(model.joint_type(j), JointType::Ball | JointType::Free));
        Ok(Data {
            raw,
            model,
            quaternions,
        })
    }

    /// The model this Data simulates.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// The raw mjData, for the renderer (`mjv_updateScene` takes it mutably).
    pub(super) fn raw_mut(&mut self) -> *mut sys::mjData {
        self.raw.as_ptr()
    }

    fn d(&self) -> &sys::mjData {
        // SAFETY: raw is non-null, owned, valid while self lives.
        unsafe { self.raw.as_ref() }
    }

    fn array<T>(&self, ptr: *const T, len: usize) -> &[T] {
        if len == 0 {
            return &[];
        }
        // SAFETY: MuJoCo allocates each mjData array once in mj_makeData with the length
        // given in mjdata.h (callers pass exactly that), and never moves it afterwards.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }

    fn array_mut<T>(&mut self, ptr: *mut T, len: usize) -> &mut [T] {
        if len == 0 {
            return &mut [];
        }
        // SAFETY: as in `array`; &mut self guarantees the only live reference.
        unsafe { std::slice::from_raw_parts_mut(ptr, len) }
    }

    /// Resets to the model's reference state (qpos0, zero velocity, time 0, no warnings).
    pub fn reset(&mut self) -> Result<()> {
        // SAFETY: valid model and data of that model; guarded.
        let rc = unsafe { ffi::crrt_reset_data(self.model.raw(), self.raw.as_ptr()) };
        check(rc, "mj_resetData")
    }

    /// One `mj_step`, then the checks: [`Error::Unstable`] if it diverged,
    /// [`Error::Degraded`] if MuJoCo warned that it dropped or patched physics.
    pub fn step(&mut self) -> Result<()> {
        let t_start = self.time_s();
        // SAFETY: valid model and data of that model; guarded.
        let rc = unsafe { ffi::crrt_step(self.model.raw(), self.raw.as_ptr()) };
        self.after_guarded(rc, "mj_step")?;
        self.check_warnings(t_start, true)
    }

    /// `n` steps under one guard (cheaper than `n` calls of [`Data::step`]); stops at the
    /// first step that raises a warning [`Data::step`] would fail on, with that error.
    /// Returns the steps done.
    pub fn step_n(&mut self, n: usize) -> Result<usize> {
        let mut done = 0;
        let mut t_last = self.time_s();
        let n = i32::try_from(n).unwrap_or(i32::MAX);
        // SAFETY: valid model and data of that model, `done` and `t_last` valid
        // out-pointers; guarded.
        let rc = unsafe {
            ffi::crrt_step_n(
                self.model.raw(),
                self.raw.as_ptr(),
                n,
                &mut done,
                &mut t_last,
            )
        };
        self.after_guarded(rc, "mj_step")?;
        self.check_warnings(t_last, true)?;
        Ok(done as usize)
    }

    /// `mj_forward`: positions, velocities, contacts and accelerations for the current
    /// state, without integrating. [`Error::Degraded`] if MuJoCo warned that it dropped
    /// or patched physics.
    pub fn forward(&mut self) -> Result<()> {
        let t_start = self.time_s();
        // SAFETY: valid model and data of that model; guarded.
        let rc = unsafe { ffi::crrt_forward(self.model.raw(), self.raw.as_ptr()) };
        self.after_guarded(rc, "mj_forward")?;
        self.check_warnings(t_start, false)
    }

    /// `mj_inverse`: the generalized force that produces the current qacc at the current
    /// qpos and qvel (gravity, joint damping, springs, armature, Coriolis and the active
    /// constraints included), read with [`Data::qfrc_inverse`]. [`Error::Degraded`] if
    /// MuJoCo warned that it dropped or patched physics.
    pub fn inverse(&mut self) -> Result<()> {
        self.inverse_stage(0)
    }

    /// [`Data::inverse`] reusing the position stage of the previous [`Data::inverse`]
    /// (`mj_inverseSkip` from `mjSTAGE_POS`): for new qvel and qacc at the same qpos.
    /// After anything that changed qpos it computes with stale positions: call
    /// [`Data::inverse`] first.
    pub fn inverse_same_position(&mut self) -> Result<()> {
        self.inverse_stage(1)
    }

    fn inverse_stage(&mut self, same_pos: i32) -> Result<()> {
        let t_start = self.time_s();
        // SAFETY: valid model and data of that model; guarded. Skipping the position stage
        // reads the position quantities an earlier call left in the Data's own arrays
        // (allocated once, always in bounds), so at worst the result is stale, not unsound.
        let rc = unsafe { ffi::crrt_inverse(self.model.raw(), self.raw.as_ptr(), same_pos) };
        self.after_guarded(rc, "mj_inverse")?;
        self.check_warnings(t_start, false)
    }

    /// The simulation state a step depends on (time, qpos, qvel, act, ctrl, the
    /// constraint solver's warm start, mocap poses): restored by [`Data::set_state`], the
    /// next steps are bit for bit those of the Data it was taken from. Applied forces are
    /// not kept: nothing here sets them.
    pub fn state(&self) -> State {
        let d = self.d();
        let [nq, nv, nu, na, nm] = self.state_sizes();
        let mut v = Vec::with_capacity(1 + nq + 2 * nv + na + nu + 7 * nm);
        v.push(d.time);
        v.extend_from_slice(self.array(d.qpos, nq));
        v.extend_from_slice(self.array(d.qvel, nv));
        v.extend_from_slice(self.array(d.act, na));
        v.extend_from_slice(self.array(d.ctrl, nu));
        v.extend_from_slice(self.array(d.qacc_warmstart, nv));
        v.extend_from_slice(self.array(d.mocap_pos, 3 * nm));
        v.extend_from_slice(self.array(d.mocap_quat, 4 * nm));
        State(v)
    }

    /// nq, nv, nu, na, nmocap: the lengths a [`State`] is made of.
    fn state_sizes(&self) -> [usize; 5] {
        let m = self.model;
        [m.nq(), m.nv(), m.nu(), m.na(), m.nmocap()]
    }

    /// Restores a [`Data::state`] taken from a Data of the same model.
    pub fn set_state(&mut self, s: &State) -> Result<()> {
        let [nq, nv, nu, na, nm] = self.state_sizes();
        if s.0.len() != 1 + nq + 2 * nv + na + nu + 7 * nm {
            return Err(Error::Mismatch(
                "set_state: the state was taken from another model",
            ));
        }
        let d = self.d();
        let (qpos, qvel, act, ctrl, warm, mpos, mquat) = (
            d.qpos,
            d.qvel,
            d.act,
            d.ctrl,
            d.qacc_warmstart,
            d.mocap_pos,
            d.mocap_quat,
        );
        let mut rest = &s.0[1..];
        let mut take = |n: usize| {
            let (a, b) = rest.split_at(n);
            rest = b;
            a
        };
        self.array_mut(qpos, nq).copy_from_slice(take(nq));
        self.array_mut(qvel, nv).copy_from_slice(take(nv));
        self.array_mut(act, na).copy_from_slice(take(na));
        self.array_mut(ctrl, nu).copy_from_slice(take(nu));
        self.array_mut(warm, nv).copy_from_slice(take(nv));
        self.array_mut(mpos, 3 * nm).copy_from_slice(take(3 * nm));
        self.array_mut(mquat, 4 * nm).copy_from_slice(take(4 * nm));
        // SAFETY: raw is non-null, owned and valid while self lives; &mut self is the only
        // reference to it.
        unsafe { self.raw.as_mut().time = s.0[0] };
        Ok(())
    }

    /// Copies the whole state of `src` (a Data of the same model) into self.
    pub fn copy_from(&mut self, src: &Data<'_>) -> Result<()> {
        if !std::ptr::eq(self.model, src.model) {
            return Err(Error::Mismatch(
                "copy_from: the two Data belong to different models",
            ));
        }
        // SAFETY: both Data belong to the same Model (checked above).
        unsafe { self.copy_unchecked(src) }
    }

    /// `mj_copyData` without the same-model check.
    ///
    /// # Safety
    ///
    /// `src` must be a Data of a model with the same sizes as `self`'s (in practice the
    /// same model), or at least one whose mjData buffer or stack differs in size from
    /// `self`'s. MuJoCo 2.2.2's `mj_copyData` compares only `nbuffer` and `nstack` (a
    /// mismatch is a fatal error, trapped, before anything is written); with equal totals
    /// but another layout it copies `self`'s model's array lengths out of `src` and takes
    /// `src`'s `ncon`/`nefc`, reading and later indexing out of bounds.
    unsafe fn copy_unchecked(&mut self, src: &Data<'_>) -> Result<()> {
        // SAFETY: both pointers valid; sizes as the caller promises (see # Safety); guarded.
        let rc =
            unsafe { ffi::crrt_copy_data(self.raw.as_ptr(), self.model.raw(), src.raw.as_ptr()) };
        self.after_guarded(rc, "mj_copyData")
    }

    /// On a trapped error the Data may hold a half-updated state and a marked stack:
    /// reset it so it can be reused, then return the error (naming `<size nstack>` when
    /// the stack overflowed).
    fn after_guarded(&mut self, rc: i32, call: &'static str) -> Result<()> {
        let result = check(rc, call);
        if result.is_err() {
            // SAFETY: valid model and data; mj_resetData itself cannot fail (no allocation).
            let _ = unsafe { ffi::crrt_reset_data(self.model.raw(), self.raw.as_ptr()) };
        }
        result.map_err(|e| match e {
            Error::Fatal { call, message } if message.contains("Stack overflow") => Error::Fatal {
                call,
                message: format!(
                    "{message} (the Data's stack of {} mjtNums is too small; raise <size nstack=\"...\"> in the scene)",
                    self.model.nstack()
                ),
            },
            other => other,
        })
    }

    /// The checks after a simulating call, on the warnings that call raised (the guard
    /// cleared the counters before it) and, for steps, on the state. `t_start` is the time
    /// at the start of the last step (MuJoCo resets the time with the state when it
    /// finds bad numbers).
    fn check_warnings(&self, t_start: f64, check_state: bool) -> Result<()> {
        let w = &self.d().warning;
        let info = |k: u32| w[k as usize].lastinfo;
        let unstable = |reason: String| {
            Err(Error::Unstable {
                time_s: t_start,
                reason,
            })
        };
        let bad = |what: &str, k: u32, name: &str| {
            unstable(format!(
                "NaN, Inf or huge value in {what}[{}] ({name}) at t = {t_start:.4} s; MuJoCo reset the data",
                info(k)
            ))
        };
        let on = |k: u32| w[k as usize].number > 0;
        if on(sys::mjtWarning__mjWARN_BADQACC) {
            return bad("qacc", sys::mjtWarning__mjWARN_BADQACC, "mjWARN_BADQACC");
        }
        if on(sys::mjtWarning__mjWARN_BADQVEL) {
            return bad("qvel", sys::mjtWarning__mjWARN_BADQVEL, "mjWARN_BADQVEL");
        }
        if on(sys::mjtWarning__mjWARN_BADQPOS) {
            return bad("qpos", sys::mjtWarning__mjWARN_BADQPOS, "mjWARN_BADQPOS");
        }
        if check_state && !self.qpos().iter().chain(self.qvel()).all(|v| v.is_finite()) {
            return unstable(format!(
                "non-finite qpos/qvel at t = {:.4} s",
                self.time_s()
            ));
        }
        let m = self.model;
        let degraded = if on(sys::mjtWarning__mjWARN_CONTACTFULL) {
            Some((
                Warning::ContactFull,
                format!(
                    "the contact buffer is full (mjWARN_CONTACTFULL): MuJoCo dropped every contact beyond nconmax = {0}, so the simulated physics is wrong; raise <size nconmax=\"...\"> in the scene above {0}",
                    m.nconmax()
                ),
            ))
        } else if on(sys::mjtWarning__mjWARN_CNSTRFULL) {
            Some((
                Warning::ConstraintFull,
                format!(
                    "the constraint buffer is full (mjWARN_CNSTRFULL): MuJoCo dropped every constraint row (contacts, limits, equalities) beyond njmax = {0}, so the simulated physics is wrong; raise <size njmax=\"...\"> in the scene above {0}",
                    m.njmax()
                ),
            ))
        } else if on(sys::mjtWarning__mjWARN_INERTIA) {
            let dof = usize::try_from(info(sys::mjtWarning__mjWARN_INERTIA)).unwrap_or(0);
            let joint = (dof < m.nv())
                .then(|| m.name(super::ObjType::Joint, m.dof_joint(dof)))
                .flatten()
                .map(|n| format!(" (joint `{n}`)"))
                .unwrap_or_default();
            Some((
                Warning::Inertia,
                format!(
                    "the inertia matrix is (near) singular at dof {dof}{joint} (mjWARN_INERTIA): MuJoCo patched it, so the simulated dynamics are wrong; give the bodies that dof moves mass and inertia (<inertial>, geom mass) or the joint <joint armature=\"...\">"
                ),
            ))
        } else if on(sys::mjtWarning__mjWARN_BADCTRL) {
            let act = usize::try_from(info(sys::mjtWarning__mjWARN_BADCTRL)).unwrap_or(0);
            let name = m
                .name(super::ObjType::Actuator, act)
                .map(|n| format!("`{n}`"))
                .unwrap_or_else(|| format!("#{act}"));
            Some((
                Warning::BadCtrl,
                format!(
                    "the control of actuator {name} is NaN, infinite or huge (mjWARN_BADCTRL): MuJoCo zeroed every control for the step, so the commanded motion did not happen"
                ),
            ))
        } else {
            None
        };
        match degraded {
            None => Ok(()),
            Some((warning, message)) => Err(Error::Degraded {
                warning,
                time_s: self.time_s(),
                message,
            }),
        }
    }

    /// The warning counters of the latest simulating call (see [`Warnings`]).
    pub fn warnings(&self) -> Warnings {
        let w = &self.d().warning;
        let n = |k: u32| w[k as usize].number;
        Warnings {
            bad_qpos: n(sys::mjtWarning__mjWARN_BADQPOS),
            bad_qvel: n(sys::mjtWarning__mjWARN_BADQVEL),
            bad_qacc: n(sys::mjtWarning__mjWARN_BADQACC),
            contact_full: n(sys::mjtWarning__mjWARN_CONTACTFULL),
            constraint_full: n(sys::mjtWarning__mjWARN_CNSTRFULL),
            inertia: n(sys::mjtWarning__mjWARN_INERTIA),
            bad_ctrl: n(sys::mjtWarning__mjWARN_BADCTRL),
        }
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.d().time
    }
    /// Generalized positions (nq).
    pub fn qpos(&self) -> &[f64] {
        self.array(self.d().qpos, self.model.nq())
    }
    /// Generalized positions, writable.
    pub fn qpos_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.d().qpos, self.model.nq());
        self.array_mut(p, n)
    }
    /// The force (or torque) each actuator applied in the last step (nu), after its
    /// forcerange clamp.
    pub fn actuator_force(&self) -> &[f64] {
        self.array(self.d().actuator_force, self.model.nu())
    }
    /// Generalized velocities (nv).
    pub fn qvel(&self) -> &[f64] {
        self.array(self.d().qvel, self.model.nv())
    }
    /// Generalized velocities, writable.
    pub fn qvel_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.d().qvel, self.model.nv());
        self.array_mut(p, n)
    }
    /// Generalized accelerations (nv), writable: the input of [`Data::inverse`].
    pub fn qacc_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.d().qacc, self.model.nv());
        self.array_mut(p, n)
    }
    /// The generalized force of the last [`Data::inverse`] (nv).
    pub fn qfrc_inverse(&self) -> &[f64] {
        self.array(self.d().qfrc_inverse, self.model.nv())
    }
    /// Controls (nu).
    pub fn ctrl(&self) -> &[f64] {
        self.array(self.d().ctrl, self.model.nu())
    }
    /// Controls, writable.
    pub fn ctrl_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.d().ctrl, self.model.nu());
        self.array_mut(p, n)
    }
    /// World position of a site (after forward or step).
    pub fn site_xpos(&self, site: usize) -> [f64; 3] {
        let a = self.array(self.d().site_xpos, 3 * self.model.nsite());
        [a[3 * site], a[3 * site + 1], a[3 * site + 2]]
    }
    /// World position of a geom's frame.
    pub fn geom_xpos(&self, geom: usize) -> [f64; 3] {
        let a = self.array(self.d().geom_xpos, 3 * self.model.ngeom());
        [a[3 * geom], a[3 * geom + 1], a[3 * geom + 2]]
    }
    /// World orientation of a geom as a row-major 3x3 matrix.
    pub fn geom_xmat(&self, geom: usize) -> [f64; 9] {
        let a = self.array(self.d().geom_xmat, 9 * self.model.ngeom());
        let mut m = [0.0; 9];
        m.copy_from_slice(&a[9 * geom..9 * geom + 9]);
        m
    }
    /// Position of a mocap body (index from [`Model::body_mocap`]).
    pub fn mocap_pos(&self, mocap: usize) -> [f64; 3] {
        let a = self.array(self.d().mocap_pos, 3 * self.model.nmocap());
        [a[3 * mocap], a[3 * mocap + 1], a[3 * mocap + 2]]
    }
    /// Orientation of a mocap body (quaternion w, x, y, z; kinematics normalizes it).
    pub fn mocap_quat(&self, mocap: usize) -> [f64; 4] {
        let a = self.array(self.d().mocap_quat, 4 * self.model.nmocap());
        [
            a[4 * mocap],
            a[4 * mocap + 1],
            a[4 * mocap + 2],
            a[4 * mocap + 3],
        ]
    }
    /// Positions of all mocap bodies (3 each), writable: kinematics places them there.
    pub fn mocap_pos_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.d().mocap_pos, 3 * self.model.nmocap());
        self.array_mut(p, n)
    }
    /// Orientations of all mocap bodies (4 each), writable.
    pub fn mocap_quat_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.d().mocap_quat, 4 * self.model.nmocap());
        self.array_mut(p, n)
    }
    /// World position of a body's frame.
    pub fn body_xpos(&self, body: usize) -> [f64; 3] {
        let a = self.array(self.d().xpos, 3 * self.model.nbody());
        [a[3 * body], a[3 * body + 1], a[3 * body + 2]]
    }
    /// World orientation of a body's frame as a row-major 3x3 matrix.
    pub fn body_xmat(&self, body: usize) -> [f64; 9] {
        let a = self.array(self.d().xmat, 9 * self.model.nbody());
        let mut m = [0.0; 9];
        m.copy_from_slice(&a[9 * body..9 * body + 9]);
        m
    }
    /// Number of active contacts.
    pub fn ncon(&self) -> usize {
        self.d().ncon as usize
    }

    /// The active contacts of the last step or forward: the two geoms and the distance.
    pub fn contacts(&self) -> impl Iterator<Item = Contact> + '_ {
        // ncon never exceeds the buffer MuJoCo allocated for contacts (nconmax).
        let list = self.array(self.d().contact, self.ncon());
        list.iter().map(|c| Contact {
            geom1: c.geom1 as usize,
            geom2: c.geom2 as usize,
            dist: c.dist,
        })
    }

    /// The normal force of active contact `i` (N), from `mj_contactForce`; 0 if out of range.
    pub fn contact_normal_force(&self, i: usize) -> f64 {
        if i >= self.ncon() {
            return 0.0;
        }
        let mut f = [0.0f64; 6];
        // SAFETY: i < ncon (checked), f holds the 6 numbers mj_contactForce writes; it only
        // reads the model and the data of the last step and raises no MuJoCo error.
        unsafe {
            sys::mj_contactForce(
                self.model.raw(),
                self.raw.as_ptr(),
                i as i32,
                f.as_mut_ptr(),
            )
        };
        f[0]
    }

    /// A joint's axis in world coordinates (after forward or kinematics).
    pub fn joint_xaxis(&self, joint: usize) -> [f64; 3] {
        let a = self.array(self.d().xaxis, 3 * self.model.njnt());
        [a[3 * joint], a[3 * joint + 1], a[3 * joint + 2]]
    }

    /// `mj_kinematics` + `mj_comPos`: body, geom and site poses and what Jacobians need,
    /// for the current qpos, without dynamics. `mj_step` recomputes all of it.
    pub fn kinematics(&mut self) -> Result<()> {
        // SAFETY: valid model and data of that model; guarded.
        let rc = unsafe { ffi::crrt_kinematics(self.model.raw(), self.raw.as_ptr()) };
        self.after_guarded(rc, "mj_kinematics")
    }

    /// The poses of the current state (`mj_kinematics`) without changing the state:
    /// MuJoCo 2.2's kinematics normalizes ball and free joints' quaternions in qpos in
    /// place, so a run that looks at its poses between steps would otherwise drift, in the
    /// last bits, from a replay that only steps.
    pub fn poses(&mut self) -> Result<()> {
        if !self.quaternions {
            return self.kinematics();
        }
        let saved = self.qpos().to_vec();
        let r = self.kinematics();
        self.qpos_mut().copy_from_slice(&saved);
        r
    }

    /// World orientation of a site as a row-major 3x3 matrix.
    pub fn site_xmat(&self, site: usize) -> [f64; 9] {
        let a = self.array(self.d().site_xmat, 9 * self.model.nsite());
        let mut m = [0.0; 9];
        m.copy_from_slice(&a[9 * site..9 * site + 9]);
        m
    }

    /// Site Jacobians, each 3 x nv row-major: translational into `jacp`, rotational into
    /// `jacr` (both resized). Uses the poses of the last forward/kinematics.
    pub fn jac_site(&self, site: usize, jacp: &mut Vec<f64>, jacr: &mut Vec<f64>) -> Result<()> {
        let nv = self.model.nv();
        jacp.resize(3 * nv, 0.0);
        jacr.resize(3 * nv, 0.0);
        if site >= self.model.nsite() {
            return Err(Error::Mismatch("site id out of range"));
        }
        // SAFETY: jacp and jacr hold 3*nv doubles each as mj_jacSite requires; site is in
        // range (checked above, and nsite fits in int); guarded.
        let rc = unsafe {
            ffi::crrt_jac_site(
                self.model.raw(),
                self.raw.as_ptr(),
                jacp.as_mut_ptr(),
                jacr.as_mut_ptr(),
                site as i32,
            )
        };
        check(rc, "mj_jacSite")
    }
}

impl Data<'_> {
    /// A bare `mj_step`: no guard, no warning or instability check. Only for measuring what
    /// the safe layer costs (`cargo bench`); never use it to plan.
    ///
    /// # Safety
    ///
    /// The step must not raise a MuJoCo error (`mju_error`: a stack overflow, an invalid
    /// integrator, ...). With no guard to jump to, the error handler aborts the process
    /// (`abort()`, no unwinding); that is not undefined behaviour, but it is a way for a
    /// safe-looking call to end the process, which the safe layer otherwise never allows.
    /// A state the safe [`Data::step`] has just stepped without error, stepped again with
    /// the same controls, meets this (MuJoCo is deterministic). The warning counters are
    /// not cleared, so [`Data::warnings`] then accumulates.
    #[doc(hidden)]
    pub unsafe fn step_unguarded(&mut self) {
        // SAFETY: valid model and a Data of that model; that no mju_error is raised is the
        // caller's promise (see # Safety).
        unsafe { sys::mj_step(self.model.raw(), self.raw.as_ptr()) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(rel: &str) -> Model {
        Model::from_xml(format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))).unwrap()
    }

    /// MuJoCo's own size check in mj_copyData is trapped like any fatal error.
    #[test]
    fn copy_data_size_mismatch_is_trapped() {
        let a = load("models/pendulum_shelf.xml");
        let b = load("tests/fixtures/stack_overflow.xml");
        let mut da = Data::new(&a).unwrap();
        let db = Data::new(&b).unwrap();
        assert!(matches!(da.copy_from(&db), Err(Error::Mismatch(_))));
        assert_ne!(
            (da.d().nbuffer, da.d().nstack),
            (db.d().nbuffer, db.d().nstack)
        );
        // SAFETY: the two buffers or stacks differ in size (asserted just above), so
        // mj_copyData raises its size error (trapped) before it writes anything.
        match unsafe { da.copy_unchecked(&db) } {
            Err(Error::Fatal { call, message }) => {
                assert_eq!(call, "mj_copyData");
                assert!(message.contains("different size"), "{message}");
            }
            other => panic!("expected a trapped mj_copyData error, got {other:?}"),
        }
        da.step().unwrap();
    }
}
