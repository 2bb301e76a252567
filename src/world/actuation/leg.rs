//! Timing one straight leg of an arm: its joint path sampled by IK, and the fastest
//! rest-to-rest trapezoid along it that keeps every joint within its speed and
//! acceleration limits, and every force-limited actuator within its force range
//! ([`super::Actuation::leg_limits`]).
use super::ik::{solve_ik, Ik};
use super::joint::ActuatedJoint;
use crate::mujoco::{self, Data, Model};
use crate::world::geometry::{lerp, lift, Point};
use crate::world::schedule::Trapezoid;

/// An arm leg's joint path: q' and q'' (derivatives along the arc length s) at each of its
/// samples, about one a centimetre, and the torque each force-limited joint needs there.
pub(super) struct JointPath {
    /// The leg's length, m.
    len: f64,
    /// Spacing of the samples, m.
    h: f64,
    /// Samples 0..=m.
    m: usize,
    /// Joints per sample.
    nj: usize,
    /// q' per sample and joint (row-major).
    d1: Vec<f64>,
    /// q'' per sample and joint (row-major).
    d2: Vec<f64>,
    /// The joint values per sample and joint (row-major), kept for the tests.
    #[cfg(test)]
    poses: Vec<f64>,
    /// The force-limited joints.
    limits: Vec<ForceLimit>,
    /// Per sample and force-limited joint (row-major): the joint torque's decomposition.
    torques: Vec<Torque>,
}

/// A joint of the arm whose actuator is force-limited: the joint torque it may ask for,
/// 90% of the actuator's `forcerange` times its gear (N·m or N).
#[derive(Clone, Copy, Debug)]
pub(super) struct ForceLimit {
    /// Index in the actuated joints (`ik.joints`, or a direct actuation's axes).
    pub(super) joint: usize,
    /// Lowest and highest torque allowed.
    pub(super) range: [f64; 2],
}

impl ForceLimit {
    /// The actuated joints whose actuator has a `forcerange`, each with 90% of it as joint
    /// torque (actuator force = torque / gear).
    pub(super) fn of(model: &Model, joints: &[ActuatedJoint]) -> Vec<ForceLimit> {
        joints
            .iter()
            .enumerate()
            .filter_map(|(joint, j)| {
                let [lo, hi] = model.actuator_forcerange(j.actuator)?;
                let gear = model.actuator_law(j.actuator).gear;
                let (a, b) = (0.9 * lo * gear, 0.9 * hi * gear);
                Some(ForceLimit {
                    joint,
                    range: [a.min(b), a.max(b)],
                })
            })
            .collect()
    }
}

/// A torque [`JointPath::fits`] checks: at sample `k`, with its joint's range.
#[derive(Clone, Copy, Debug)]
struct Active {
    k: usize,
    torque: Torque,
    range: [f64; 2],
}

/// The torque one joint needs at one sample of the path, moving along it with speed ṡ and
/// acceleration s̈ (the TOPP decomposition): τ = a s̈ + b ṡ² + c + dm ṡ.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Torque {
    /// Inertia along the path (M q'), N·m per m/s².
    pub(super) a: f64,
    /// Centripetal, Coriolis and path-curvature terms (M q'' + q'ᵀ C q'), N·m per (m/s)².
    pub(super) b: f64,
    /// Gravity and springs: the static torque, N·m.
    pub(super) c: f64,
    /// Joint damping (and any other force linear in the velocity), N·m per m/s.
    pub(super) dm: f64,
}

impl Torque {
    /// τ at speed `sd` and acceleration `sdd` along the path.
    pub(super) fn at(&self, sd: f64, sdd: f64) -> f64 {
        self.a * sdd + self.b * sd * sd + self.c + self.dm * sd
    }
}

/// The joints' limits the leg must keep: (rad/s, rad/s²).
#[derive(Clone, Copy)]
pub(super) struct JointCaps {
    pub(super) qd_max: f64,
    pub(super) qdd_max: f64,
}

impl JointPath {
    /// Samples the leg from `from` to `to` (`len` apart, > 0) by IK, each solve warm-started
    /// from the one before in `data`, and the torque decomposition of each joint of
    /// `limits` at every sample ([`torques`]).
    pub(super) fn sample<const D: usize>(
        ik: &Ik,
        data: &mut Data,
        from: Point<D>,
        to: Point<D>,
        len: f64,
        limits: &[ForceLimit],
    ) -> mujoco::Result<JointPath> {
        let m = Self::samples(len);
        let mut qs = Vec::with_capacity(m + 1);
        for k in 0..=m {
            solve_ik(
                ik,
                data,
                lift(lerp(from, to, k as f64 / m as f64), ik.y),
                10,
                1e-9,
            );
            qs.push(ik.joints.iter().map(|j| data.ctrl()[j.actuator]).collect());
        }
        Self::from_samples(&ik.joints, data, &qs, len, limits)
    }

    /// The path through the joint values `qs` (0..=m, evenly spaced over `len` > 0, one
    /// value per joint of `joints` each), with the torque decomposition of each joint of
    /// `limits` at every sample ([`torques`], in `data`).
    pub(super) fn from_samples(
        joints: &[ActuatedJoint],
        data: &mut Data,
        qs: &[Vec<f64>],
        len: f64,
        limits: &[ForceLimit],
    ) -> mujoco::Result<JointPath> {
        let m = qs.len() - 1;
        let h = len / m as f64;
        let nj = joints.len();
        let (d1, d2) = derivatives(qs, m, nj, h);
        let mut path = JointPath {
            len,
            h,
            m,
            nj,
            d1,
            d2,
            #[cfg(test)]
            poses: qs.iter().flatten().copied().collect(),
            limits: limits.to_vec(),
            torques: Vec::new(),
        };
        if !limits.is_empty() {
            path.torques = torques(joints, data, qs, &path)?;
        }
        Ok(path)
    }

    /// The number of samples past the first of a leg `len` long: one a centimetre, at
    /// least 4.
    pub(super) fn samples(len: f64) -> usize {
        (len / 0.01).ceil().max(4.0) as usize
    }

    /// True if the joints keep `caps` at every sample on the profile with cruise speed vc
    /// and ramps at ac (at a ramp's end s̈ jumps; the sample takes the ramp's ac), and every
    /// torque of `active` keeps its range there with the profile's own ṡ and s̈ (+ac on
    /// the first ramp, -ac on the last, 0 cruising; a sample within half a spacing of where
    /// s̈ jumps is checked with both values: τ is affine in s̈).
    fn fits(&self, vc: f64, ac: f64, caps: JointCaps, active: &[Active]) -> bool {
        let (len, h, nj) = (self.len, self.h, self.nj);
        let profile = Trapezoid::new(len, vc, ac);
        let ramp = profile.ramp();
        (0..=self.m).all(|k| {
            let s = k as f64 * h;
            let sd = profile.speed_at(s);
            let on_ramp = s <= ramp + 0.5 * h || s >= len - ramp - 0.5 * h;
            let sdd = if on_ramp { ac } else { 0.0 };
            (0..nj).all(|j| {
                let (q1, q2) = (self.d1[k * nj + j].abs(), self.d2[k * nj + j].abs());
                q1 * sd <= caps.qd_max && q2 * sd * sd + q1 * sdd <= caps.qdd_max
            })
        }) && active.iter().all(|e| {
            let s = e.k as f64 * h;
            let sd = profile.speed_at(s);
            [
                (s <= ramp + 0.5 * h).then_some(ac),
                (s >= len - ramp - 0.5 * h).then_some(-ac),
                (s >= ramp - 0.5 * h && s <= len - ramp + 0.5 * h).then_some(0.0),
            ]
            .into_iter()
            .flatten()
            .all(|sdd| {
                let tau = e.torque.at(sd, sdd);
                tau >= e.range[0] && tau <= e.range[1]
            })
        })
    }

    /// The (sample, torque) pairs that some profile with ṡ <= v and |s̈| <= a could take
    /// out of their range (bounded term by term): the only ones [`JointPath::fits`] needs
    /// to check under (v, a). Most joints and samples of a leg are far from their limit.
    fn active(&self, v: f64, a: f64) -> Vec<Active> {
        let n = self.limits.len();
        let mut out = Vec::new();
        for (i, t) in self.torques.iter().enumerate() {
            let range = self.limits[i % n].range;
            let swing = t.a.abs() * a + t.b.abs() * v * v + t.dm.abs() * v;
            if t.c + swing > range[1] || t.c - swing < range[0] {
                out.push(Active {
                    k: i / n,
                    torque: *t,
                    range,
                });
            }
        }
        out
    }

    fn duration(&self, vc: f64, ac: f64) -> f64 {
        Trapezoid::new(self.len, vc, ac).duration
    }

    /// The bound of the leg's largest q' and q'' together, under (v, a): it always fits.
    fn largest_derivatives_bound(&self, v: f64, a: f64, caps: JointCaps) -> (f64, f64) {
        let (q1, q2) = (
            self.d1.iter().fold(1e-9f64, |x, &y| x.max(y.abs())),
            self.d2.iter().fold(1e-9f64, |x, &y| x.max(y.abs())),
        );
        let mut vl = v.min(caps.qd_max / q1);
        if q2 * vl * vl > 0.5 * caps.qdd_max {
            vl = (0.5 * caps.qdd_max / q2).sqrt();
        }
        (vl, a.min((caps.qdd_max - q2 * vl * vl) / q1))
    }

    /// The (cruise speed <= v, ramp acceleration <= a) of the shortest profile that fits:
    /// for each cruise speed of a geometric ladder below v, the largest ramp acceleration
    /// that fits (bisection: fitting only gets harder as either grows, for the joint limits;
    /// for the torques nearly so, gravity aside, and a bisected value is one that was
    /// checked); the bound of the largest derivatives if none is shorter and it fits. If
    /// nothing fits (the arm cannot hold the path against gravity within its force limits,
    /// or only far slower than the ladder goes), the slowest profile of the ladder: the
    /// verifying simulation then decides.
    pub(super) fn fastest_fit(&self, v: f64, a: f64, caps: JointCaps) -> (f64, f64) {
        let mut best = self.largest_derivatives_bound(v, a, caps);
        let active = self.active(v, a);
        // Without a torque to check the bound fits by construction (and is not re-checked,
        // so that such plans stay exactly as they were).
        let mut found = active.is_empty() || self.fits(best.0, best.1, caps, &active);
        let slowest = (best.0.min(v * 0.92f64.powi(39)), best.1);
        for i in 0..40 {
            let vc = v * 0.92f64.powi(i);
            let lo = self.largest_fitting_accel(vc, a, caps, &active);
            if lo > 0.0 && (!found || self.duration(vc, lo) < self.duration(best.0, best.1)) {
                best = (vc, lo);
                found = true;
            }
        }
        if found {
            best
        } else {
            slowest
        }
    }

    /// The largest ramp acceleration <= a that fits at cruise speed vc: a itself, or
    /// bisected (0 if none is found).
    fn largest_fitting_accel(&self, vc: f64, a: f64, caps: JointCaps, active: &[Active]) -> f64 {
        let (mut lo, mut hi) = (0.0, a);
        if self.fits(vc, a, caps, active) {
            lo = a;
        } else {
            for _ in 0..20 {
                let mid = 0.5 * (lo + hi);
                if self.fits(vc, mid, caps, active) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
        }
        lo
    }
}

/// q' and q'' at each of the samples `qs` (0..=m, `h` apart, `nj` joints each):
/// central differences inside, one-sided at the ends.
fn derivatives(qs: &[Vec<f64>], m: usize, nj: usize, h: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut d1, mut d2) = (vec![0.0; (m + 1) * nj], vec![0.0; (m + 1) * nj]);
    for k in 0..=m {
        let (k0, k1, kc) = (k.saturating_sub(1), (k + 1).min(m), k.clamp(1, m - 1));
        for j in 0..nj {
            d1[k * nj + j] = (qs[k1][j] - qs[k0][j]) / ((k1 - k0) as f64 * h);
            d2[k * nj + j] = (qs[kc + 1][j] - 2.0 * qs[kc][j] + qs[kc - 1][j]) / (h * h);
        }
    }
    (d1, d2)
}

/// The torque decomposition of each joint of `path.limits` at each sample `qs`, from
/// MuJoCo's inverse dynamics (the model's inertia and armature, gravity, joint damping,
/// springs, Coriolis terms and active constraints), with the arm at the sample's joint
/// values, moving along the path:
/// c = inv(q, 0, 0); a = inv(q, 0, q') - c; inv(q, q', q'') - c = b + dm and
/// inv(q, 2q', 4q'') - c = 4b + 2dm give b and dm.
///
/// The model of the load: everything not actuated (the underactuated part below
/// the carrier) is held in the posture `data` has (the rest posture
/// [`super::Actuation::place`] puts it in) with zero qvel and qacc, so its weight and
/// inertia load the arm as a rigid payload; its swing is not modelled. `data`'s qpos and
/// qvel are restored afterwards.
fn torques(
    joints: &[ActuatedJoint],
    data: &mut Data,
    qs: &[Vec<f64>],
    path: &JointPath,
) -> mujoco::Result<Vec<Torque>> {
    let saved = (data.qpos().to_vec(), data.qvel().to_vec());
    let nj = path.nj;
    let dofs: Vec<usize> = path.limits.iter().map(|l| joints[l.joint].dof).collect();
    let mut out = Vec::with_capacity(qs.len() * dofs.len());
    data.qvel_mut().fill(0.0);
    data.qacc_mut().fill(0.0);
    for (k, q) in qs.iter().enumerate() {
        for (joint, &v) in joints.iter().zip(q) {
            data.qpos_mut()[joint.qpos] = v;
            data.qvel_mut()[joint.dof] = 0.0;
            data.qacc_mut()[joint.dof] = 0.0;
        }
        data.inverse()?;
        let c: Vec<f64> = dofs.iter().map(|&d| data.qfrc_inverse()[d]).collect();
        // Accelerating along the path from rest: qacc = q'.
        for (j, joint) in joints.iter().enumerate() {
            data.qacc_mut()[joint.dof] = path.d1[k * nj + j];
        }
        data.inverse_same_position()?;
        let a: Vec<f64> = dofs.iter().map(|&d| data.qfrc_inverse()[d]).collect();
        let e1 = moving_inverse(joints, data, path, k, 1.0, &dofs)?;
        let e2 = moving_inverse(joints, data, path, k, 2.0, &dofs)?;
        for i in 0..dofs.len() {
            let (e1, e2) = (e1[i] - c[i], e2[i] - c[i]);
            let b = 0.5 * (e2 - 2.0 * e1);
            out.push(Torque {
                a: a[i] - c[i],
                b,
                c: c[i],
                dm: e1 - b,
            });
        }
    }
    data.qpos_mut().copy_from_slice(&saved.0);
    data.qvel_mut().copy_from_slice(&saved.1);
    data.qacc_mut().fill(0.0);
    Ok(out)
}

/// qfrc_inverse at `dofs` with the arm at sample `k` moving along the path at speed `sd`,
/// not accelerating along it: qvel = q' sd, qacc = q'' sd². The position stage is the
/// previous [`Data::inverse`]'s.
fn moving_inverse(
    joints: &[ActuatedJoint],
    data: &mut Data,
    path: &JointPath,
    k: usize,
    sd: f64,
    dofs: &[usize],
) -> mujoco::Result<Vec<f64>> {
    let nj = path.nj;
    for (j, joint) in joints.iter().enumerate() {
        data.qvel_mut()[joint.dof] = sd * path.d1[k * nj + j];
        data.qacc_mut()[joint.dof] = sd * sd * path.d2[k * nj + j];
    }
    data.inverse_same_position()?;
    Ok(dofs.iter().map(|&d| data.qfrc_inverse()[d]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::geometry::dist;
    use crate::world::scene::{Overrides, Scene};

    /// The largest |τ| / (90% of the limit) over the joints of `limits` at the samples of
    /// `path` on the profile (vc, ac), each from one mj_inverse with the arm's qvel = q' ṡ
    /// and qacc = q'' ṡ² + q' s̈ (no decomposition), s̈ = +ac on the first ramp, -ac on the
    /// last and 0 cruising (both sides within half a spacing of a jump).
    fn worst_torque_ratio(
        ik: &Ik,
        data: &mut Data,
        path: &JointPath,
        limits: &[ForceLimit],
        (vc, ac): (f64, f64),
    ) -> f64 {
        let (q0, nj, h) = (data.qpos().to_vec(), path.nj, path.h);
        let profile = Trapezoid::new(path.len, vc, ac);
        let ramp = profile.ramp();
        let mut worst = 0.0f64;
        for k in 0..=path.m {
            let s = k as f64 * h;
            let sd = profile.speed_at(s);
            let sdds = [
                (s <= ramp + 0.5 * h).then_some(ac),
                (s >= path.len - ramp - 0.5 * h).then_some(-ac),
                (s >= ramp - 0.5 * h && s <= path.len - ramp + 0.5 * h).then_some(0.0),
            ];
            for sdd in sdds.into_iter().flatten() {
                data.qpos_mut().copy_from_slice(&q0);
                data.qvel_mut().fill(0.0);
                data.qacc_mut().fill(0.0);
                for (j, joint) in ik.joints.iter().enumerate() {
                    let (q1, q2) = (path.d1[k * nj + j], path.d2[k * nj + j]);
                    data.qvel_mut()[joint.dof] = q1 * sd;
                    data.qacc_mut()[joint.dof] = q2 * sd * sd + q1 * sdd;
                }
                set_sample_pose(ik, data, path, k);
                data.inverse().unwrap();
                for l in limits {
                    let tau = data.qfrc_inverse()[ik.joints[l.joint].dof];
                    let side = if tau >= 0.0 { l.range[1] } else { l.range[0] };
                    worst = worst.max(tau / side);
                }
            }
        }
        data.qpos_mut().copy_from_slice(&q0);
        worst
    }

    /// The arm's joints at sample `k` of `path`, from its recorded poses.
    fn set_sample_pose(ik: &Ik, data: &mut Data, path: &JointPath, k: usize) {
        for (j, joint) in ik.joints.iter().enumerate() {
            data.qpos_mut()[joint.qpos] = path.poses[k * path.nj + j];
        }
    }

    /// On the damped arm of tests/scenes/ur_damped.xml (joint damping 200 N·m·s/rad,
    /// forcerange 150 N·m), a leg from the start to a pseudo goal over the shelf: timed
    /// blind to force (as before issue 24), its shoulder or elbow needs more than 90% of
    /// 150 N·m; timed by the law, every joint torque at every sample is within 90% of its
    /// forcerange, by MuJoCo's inverse dynamics on the profile's own ṡ and s̈.
    #[test]
    fn a_timed_leg_of_the_damped_arm_keeps_every_torque_within_90_percent_of_its_forcerange() {
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scenes/ur_damped.xml");
        let scene: Scene = Scene::load(file, &Overrides::default()).unwrap();
        let ik = scene.actuation.as_ik().unwrap();
        let mut data = Data::new(&scene.model).unwrap();
        let limits = ForceLimit::of(&scene.model, &ik.joints);
        assert_eq!(limits.len(), 6, "every joint of the arm is force-limited");
        assert_eq!(limits[1].range, [-135.0, 135.0]);
        let (from, to) = (scene.start, [0.75, 0.5]);
        let (v, a) = (scene.limits.max_speed_mps, scene.limits.max_accel_mps2);
        let j = scene.limits.joint();
        let caps = JointCaps {
            qd_max: 0.9 * j.0,
            qdd_max: 0.9 * j.1,
        };
        let timed = |data: &mut Data, limits: &[ForceLimit]| {
            scene.actuation.place(data, from).unwrap();
            let path = JointPath::sample(ik, data, from, to, dist(from, to), limits).unwrap();
            let fit = path.fastest_fit(v, a, caps);
            (path, fit)
        };
        let (blind_path, blind) = timed(&mut data, &[]);
        let (path, fit) = timed(&mut data, &limits);
        let ratio_blind = worst_torque_ratio(ik, &mut data, &blind_path, &limits, blind);
        let ratio = worst_torque_ratio(ik, &mut data, &path, &limits, fit);
        assert!(
            ratio_blind > 1.05,
            "blind to force, the leg needs only {ratio_blind} of 90% of forcerange"
        );
        assert!(
            ratio <= 1.0 + 1e-6,
            "timed at {fit:?}, a joint needs {ratio} of 90% of its forcerange"
        );
        assert!(fit.0 < blind.0 || fit.1 < blind.1, "{fit:?} vs {blind:?}");
        // Not slowed more than it needs: close to the limit somewhere.
        assert!(
            ratio > 0.8,
            "timed at {fit:?}, the largest torque ratio is {ratio}"
        );
    }
}
