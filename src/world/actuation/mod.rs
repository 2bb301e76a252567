//! How the actuated coordinates X_a drive a model: (x, z) in a plane, or (x, y, z). The
//! planner only calls [`Actuation::place`], [`Actuation::command`] and
//! [`Actuation::measure`]; it does not know which kind of actuation it drives:
//! - [`direct`]: position servos on slide joints along world x and z (the pendulum's
//!   base), or x, y and z (a gantry), X_a being the carrier body's world position;
//! - [`Ik`]: a site's (x, z) in the arm's plane with its y held, or its (x, y, z), its
//!   orientation held, reached by damped least-squares IK on the site's Jacobian (computed
//!   on the arm's own chain of bodies, [`chain`]), the joint targets going to joint
//!   position actuators (the UR5).
use crate::mujoco::{self, Data, GeomType, JointType, Model, ObjType};
use crate::world::geometry::{lift, project, Aabb, Ball, Grid, Point};

pub mod chain;
pub mod direct;
pub mod ik;
pub mod joint;
mod leg;
use direct::{Axis, Servo};
use ik::solve_ik;
pub use ik::Ik;
pub use joint::ActuatedJoint;
use leg::{ForceLimit, JointCaps, JointPath};

/// The actuation of a scene.
#[derive(Debug, Clone)]
pub struct Actuation {
    kind: Kind,
    /// The body whose subtree (itself excluded) is the underactuated part.
    carrier: usize,
    /// qpos of the underactuated part at rest (address, value), set by
    /// [`Actuation::set_rest_posture`].
    rest: Vec<(usize, f64)>,
}

#[derive(Debug, Clone)]
enum Kind {
    Direct(Vec<Axis>),
    Ik(Ik),
}

fn actuated_joint(
    model: &Model,
    actuator: usize,
    name: &str,
) -> Result<(ActuatedJoint, usize), String> {
    let servo = Servo::of(model, actuator, name)?;
    if !servo.is_identity() {
        return Err(format!(
            "actuator `{name}` of `crrt_actuators` is a position servo with a gear or an offset; the IK needs plain <position> actuators (gear 1)"
        ));
    }
    let joint = model
        .actuator_joint(actuator)
        .ok_or_else(|| format!("actuator `{name}` of `crrt_actuators` does not drive a joint"))?;
    let kind = model.joint_type(joint);
    if !matches!(kind, JointType::Hinge | JointType::Slide) {
        return Err(format!(
            "actuator `{name}` of `crrt_actuators` drives `{}`, a {} joint; the IK drives hinge and slide joints",
            model.name(ObjType::Joint, joint).unwrap_or("(unnamed)"),
            kind.name()
        ));
    }
    Ok((
        ActuatedJoint {
            actuator,
            qpos: model.joint_qpos_adr(joint),
            dof: model.joint_dof_adr(joint),
        },
        model.joint_body(joint),
    ))
}

/// Each actuator of `crrt_actuators` listed once, and no two driving the same joint (two
/// servos fighting over one coordinate leave another coordinate undriven).
fn check_distinct(model: &Model, actuators: &[(usize, &str)]) -> Result<(), String> {
    for (k, &(a, name)) in actuators.iter().enumerate() {
        for &(b, other) in &actuators[..k] {
            if a == b {
                return Err(format!(
                    "actuator `{name}` is listed twice in `crrt_actuators`; list each actuator once"
                ));
            }
            let joint = model.actuator_joint(a);
            if joint.is_some() && joint == model.actuator_joint(b) {
                return Err(format!(
                    "actuators `{other}` and `{name}` of `crrt_actuators` both drive joint `{}`; each actuator must drive a joint of its own",
                    joint
                        .and_then(|j| model.name(ObjType::Joint, j))
                        .unwrap_or("(unnamed)")
                ));
            }
        }
    }
    Ok(())
}

impl Actuation {
    /// Direct actuation by two slide-joint position servos, one along world x and one
    /// along z, or three along x, y and z, in any order; errors say which actuator is wrong
    /// and why.
    pub fn direct(model: &Model, actuators: &[(usize, &str)]) -> Result<Actuation, String> {
        check_distinct(model, actuators)?;
        let (axes, carrier) = direct::axes(model, actuators)?;
        Ok(Actuation {
            kind: Kind::Direct(axes),
            carrier,
            rest: Vec::new(),
        })
    }

    /// IK actuation of `site` by the joint position actuators `actuators`, orientation held
    /// at its value at `home`; a task of `task_dims` = 2 holds the site's y there too.
    pub fn ik(
        model: &Model,
        site: usize,
        actuators: &[(usize, &str)],
        home: &[f64],
        task_dims: usize,
    ) -> Result<Actuation, String> {
        check_distinct(model, actuators)?;
        if home.len() != actuators.len() {
            return Err(format!(
                "`crrt_home` needs one value per actuator of `crrt_actuators` ({}), found {}",
                actuators.len(),
                home.len()
            ));
        }
        let joints = actuators
            .iter()
            .map(|&(a, n)| actuated_joint(model, a, n).map(|j| j.0))
            .collect::<Result<Vec<_>, _>>()?;
        let data = Data::new(model).map_err(|e| e.to_string())?;
        let chain = chain::Chain::new(model, site, &joints);
        let mut frames = chain::Frames::default();
        chain.pose(&data, home, &mut frames);
        let ik = Ik {
            site,
            joints,
            home: home.to_vec(),
            chain,
            y: frames.site_pos[1],
            rotation: frames.site_mat,
            lambda: 0.02,
            task_dims,
        };
        Ok(Actuation {
            kind: Kind::Ik(ik),
            carrier: model.site_body(site),
            rest: Vec::new(),
        })
    }

    fn joints(&self) -> Vec<ActuatedJoint> {
        match &self.kind {
            Kind::Direct(a) => a.iter().map(|a| a.joint).collect(),
            Kind::Ik(ik) => ik.joints.clone(),
        }
    }

    /// True for an arm (IK actuation).
    pub fn is_arm(&self) -> bool {
        matches!(self.kind, Kind::Ik(_))
    }

    /// (speed, acceleration) limits for each leg of the X_a polyline `points`: `v` and `a`,
    /// lowered for an arm so that its joints stay within 90% of `joint` = (rad/s, rad/s²).
    /// The joint path of each leg is sampled by IK every centimetre, with q' and q'' its
    /// derivatives along the arc length s. Along the leg's rest-to-rest profile s(t),
    /// |dq/dt| = |q'| ṡ and |d²q/dt²| <= |q''| ṡ² + |q'| |s̈|, checked at every sample with
    /// the profile's own ṡ and s̈ there, not with the leg's largest q' and q'' together
    /// (which held arms to half their joint limits and less, and is kept as a fallback). Of
    /// the profiles that fit, the leg gets the (cruise speed <= v, ramp acceleration <= a)
    /// of the shortest. Each joint whose actuator has a `forcerange` also keeps the torque
    /// it needs along the profile (from MuJoCo's inverse dynamics, the part held rigid in
    /// its rest posture: see `leg::torques`) within 90% of it; a leg that no profile of
    /// the ladder fits gets its slowest, and the verifying simulation decides. Direct
    /// actuation keeps (v, a) unless one of its servos has a `forcerange`: then its legs are
    /// timed for the servos' force the same way (q' the axis' sign, q'' = 0).
    pub fn leg_limits<const D: usize>(
        &self,
        data: &mut Data,
        points: &[Point<D>],
        v: f64,
        a: f64,
        joint: (f64, f64),
    ) -> mujoco::Result<Vec<(f64, f64)>> {
        let n = points.len().saturating_sub(1);
        let joints = self.joints();
        let limits = ForceLimit::of(data.model(), &joints);
        let caps = match &self.kind {
            Kind::Ik(_) => JointCaps {
                qd_max: 0.9 * joint.0,
                qdd_max: 0.9 * joint.1,
            },
            Kind::Direct(_) if limits.is_empty() => return Ok(vec![(v, a); n]),
            // Slide servos keep the Cartesian (v, a) themselves; only their force is checked.
            Kind::Direct(_) => JointCaps {
                qd_max: f64::INFINITY,
                qdd_max: f64::INFINITY,
            },
        };
        self.place(data, points[0])?;
        let mut out = Vec::with_capacity(n);
        for w in points.windows(2) {
            let len = crate::world::geometry::dist(w[0], w[1]);
            if len == 0.0 {
                out.push((v, a));
                continue;
            }
            let path = match &self.kind {
                Kind::Ik(ik) => JointPath::sample(ik, data, w[0], w[1], len, &limits)?,
                Kind::Direct(axes) => {
                    let m = JointPath::samples(len);
                    let qs: Vec<Vec<f64>> = (0..=m)
                        .map(|k| {
                            let p = crate::world::geometry::lerp(w[0], w[1], k as f64 / m as f64);
                            axes.iter().zip(&p).map(|(a, &x)| a.q_for(x)).collect()
                        })
                        .collect();
                    JointPath::from_samples(&joints, data, &qs, len, &limits)?
                }
            };
            out.push(path.fastest_fit(v, a, caps));
        }
        Ok(out)
    }

    /// True if some actuator of X_a has a `forcerange`: then even direct actuation needs a
    /// Data for its time law ([`Actuation::leg_limits`]).
    pub fn force_limited(&self, model: &Model) -> bool {
        !ForceLimit::of(model, &self.joints()).is_empty()
    }

    /// The body whose subtree (itself excluded) is the underactuated part.
    pub fn carrier(&self) -> usize {
        self.carrier
    }

    /// Checks that the actuators can hold X_a = p (ctrlrange and joint range, direct
    /// actuation only; an arm's reach is its grid); p's coordinates are named in the
    /// message as `{key} {axis}{suffix}` ("crrt_bounds x_min").
    pub fn check_holds<const D: usize>(
        &self,
        model: &Model,
        p: Point<D>,
        key: &str,
        suffix: &str,
    ) -> Result<(), String> {
        match &self.kind {
            Kind::Direct(axes) => {
                for (axis, &v) in axes.iter().zip(&p) {
                    axis.check(model, v, &format!("{key} {}{suffix}", axis.axis))?;
                }
                Ok(())
            }
            Kind::Ik(_) => Ok(()),
        }
    }

    /// Resets `data` to the model's reference pose with X_a at `at`, the underactuated part
    /// in its rest posture, everything at rest and the actuators holding `at`; computes
    /// positions (mj_forward).
    pub fn place<const D: usize>(&self, data: &mut Data, at: Point<D>) -> mujoco::Result<()> {
        data.reset()?;
        for &(adr, v) in &self.rest {
            data.qpos_mut()[adr] = v;
        }
        match &self.kind {
            Kind::Direct(axes) => {
                for (k, a) in axes.iter().enumerate() {
                    data.qpos_mut()[a.joint.qpos] = a.q_for(at[k]);
                }
            }
            Kind::Ik(ik) => {
                for (j, &q) in ik.joints.iter().zip(&ik.home) {
                    data.ctrl_mut()[j.actuator] = q;
                }
                // Converge from home, then start the arm where its targets are.
                solve_ik(ik, data, lift(at, ik.y), 200, 1e-9);
                for j in &ik.joints {
                    let q = data.ctrl()[j.actuator];
                    data.qpos_mut()[j.qpos] = q;
                }
            }
        }
        self.command(data, at)?;
        data.forward()
    }

    /// Sets the controls that hold the robot where `data`'s state has it (X_a `at`): an
    /// arm's joint targets start from its joint positions, so that the IK that follows
    /// stays on the branch the robot is on, not the one nearest the home pose.
    pub fn hold<const D: usize>(&self, data: &mut Data, at: Point<D>) -> mujoco::Result<()> {
        if let Kind::Ik(ik) = &self.kind {
            for j in &ik.joints {
                let q = data.qpos()[j.qpos];
                data.ctrl_mut()[j.actuator] = q;
            }
        }
        self.command(data, at)
    }

    /// Sets the controls that drive X_a towards `target`. For IK this runs a few damped
    /// least-squares iterations warm-started from the current joint targets; only the ctrl
    /// of `data` changes (its state and poses are only read).
    pub fn command<const D: usize>(&self, data: &mut Data, target: Point<D>) -> mujoco::Result<()> {
        match &self.kind {
            Kind::Direct(axes) => {
                let ctrl = data.ctrl_mut();
                for (k, a) in axes.iter().enumerate() {
                    ctrl[a.joint.actuator] = a.servo.ctrl_for(a.q_for(target[k]));
                }
                Ok(())
            }
            Kind::Ik(ik) => {
                solve_ik(ik, data, lift(target, ik.y), 4, 1e-8);
                Ok(())
            }
        }
    }

    /// The current X_a (after a forward or step).
    pub fn measure<const D: usize>(&self, data: &Data) -> Point<D> {
        match &self.kind {
            // From qpos, which mj_step has already advanced (poses lag one step).
            Kind::Direct(axes) => {
                let q = data.qpos();
                std::array::from_fn(|k| axes[k].offset + axes[k].sign * q[axes[k].joint.qpos])
            }
            Kind::Ik(ik) => project(data.site_xpos(ik.site)),
        }
    }

    /// Which cells of `bounds` the actuation can reach: for IK, see [`ik::reachability`];
    /// direct actuation reaches everything: `None`.
    pub fn reachability<const D: usize>(
        &self,
        data: &mut Data,
        bounds: &Aabb<D>,
        cell_m: f64,
    ) -> mujoco::Result<Option<Grid<D>>> {
        match &self.kind {
            Kind::Ik(ik) => ik::reachability(ik, data, bounds, cell_m).map(Some),
            Kind::Direct(_) => Ok(None),
        }
    }

    /// The world point X_a refers to: the carrier's origin, or the IK site.
    pub fn anchor(&self, data: &Data) -> [f64; 3] {
        match &self.kind {
            Kind::Direct(_) => data.body_xpos(self.carrier),
            Kind::Ik(ik) => data.site_xpos(ik.site),
        }
    }

    /// The qpos addresses of the actuated joints.
    pub fn actuated_qpos(&self) -> Vec<usize> {
        self.joints().iter().map(|j| j.qpos).collect()
    }

    /// Keeps the underactuated part's coordinates of `qpos` (every qpos address that no
    /// actuated joint owns) as its rest posture for every later [`Actuation::place`].
    pub fn set_rest_posture(&mut self, qpos: &[f64]) {
        let actuated = self.actuated_qpos();
        self.rest = (0..qpos.len())
            .filter(|a| !actuated.contains(a))
            .map(|a| (a, qpos[a]))
            .collect();
    }

    /// Forgets the rest posture: [`Actuation::place`] then leaves the part at qpos0.
    pub fn clear_rest_posture(&mut self) {
        self.rest.clear();
    }

    /// The reach of the underactuated part from the X_a point, and the carrier's own geoms
    /// as balls around it, from geom positions and bounding spheres in `data`.
    pub fn reach(&self, model: &Model, data: &Data) -> (f64, Vec<Ball>) {
        let origin = self.anchor(data);
        let mut reach = 0.0f64;
        let mut discs = Vec::new();
        for g in 0..model.ngeom() {
            let p = data.geom_xpos(g);
            let body = model.geom_body(g);
            if self.rigid_with_carrier(model, body) {
                let offset = [p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]];
                discs.push(Ball {
                    offset,
                    radius: model.geom_rbound(g),
                });
            } else if self.in_part(model, body) {
                let d = (0..3)
                    .map(|k| (p[k] - origin[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                reach = reach.max(d + model.geom_rbound(g));
            }
        }
        (reach, discs)
    }

    /// The part's colliding geoms in `data`'s pose (its rest posture, hanging) as balls
    /// around X_a: a capsule or cylinder as balls along its axis, a box or ellipsoid along
    /// its longest axis, anything else as its bounding sphere. The balls, spaced at most
    /// their radius apart, cover the geom: a leg swept with them keeps the hanging part
    /// off the obstacles (the contact phase's corridor, `Keepout::Part`).
    pub fn part_balls(&self, model: &Model, data: &Data) -> Vec<Ball> {
        let origin = self.anchor(data);
        let mut balls = Vec::new();
        for g in 0..model.ngeom() {
            let (contype, conaffinity) = model.geom_contact_bits(g);
            if !self.in_part(model, model.geom_body(g)) || (contype | conaffinity) == 0 {
                continue;
            }
            let (half, radius, axis) = geom_axis(model, data, g);
            let (half, radius) = if radius > 0.0 {
                (half, radius)
            } else {
                (0.0, model.geom_rbound(g))
            };
            let c = data.geom_xpos(g);
            // A ball of radius r spaced s apart covers the radius sqrt(r^2 - s^2/4):
            // spaced r apart, inflated by 1/cos(30°) to cover r; a long thin geom gets at
            // most MAX_BALLS_PER_GEOM, spaced wider and inflated to cover it.
            let n = (2.0 * half / radius)
                .ceil()
                .clamp(0.0, MAX_BALLS_PER_GEOM as f64) as usize;
            let spacing = if n == 0 { 0.0 } else { 2.0 * half / n as f64 };
            let radius = radius.max(spacing);
            for i in 0..=n {
                let s = if n == 0 {
                    0.0
                } else {
                    -half + 2.0 * half * i as f64 / n as f64
                };
                balls.push(Ball {
                    offset: std::array::from_fn(|k| c[k] + s * axis[k] - origin[k]),
                    radius: radius * 1.155,
                });
            }
        }
        balls
    }

    /// True if `body` is below the carrier in the tree.
    fn below_carrier(&self, model: &Model, mut body: usize) -> bool {
        while body != 0 {
            body = model.body_parent(body);
            if body == self.carrier {
                return true;
            }
        }
        false
    }

    /// True if `body` is the carrier or welded to it (a jointless child: a finger, a tool):
    /// it moves with the carrier and is robot, not part.
    pub fn rigid_with_carrier(&self, model: &Model, body: usize) -> bool {
        body == self.carrier
            || (self.below_carrier(model, body)
                && model.body_weld(body) == model.body_weld(self.carrier))
    }

    /// True if `body` belongs to the underactuated part: below the carrier and moving on
    /// joints of its own.
    pub fn in_part(&self, model: &Model, body: usize) -> bool {
        self.below_carrier(model, body) && !self.rigid_with_carrier(model, body)
    }
}

/// The most balls [`Actuation::part_balls`] gives one geom.
pub const MAX_BALLS_PER_GEOM: usize = 32;

/// Geom `g`'s half length along its long axis, the radius around that axis, and the axis
/// in the world (see [`Actuation::part_balls`]).
fn geom_axis(model: &Model, data: &Data, g: usize) -> (f64, f64, [f64; 3]) {
    let size = model.geom_size(g);
    let m = data.geom_xmat(g);
    // Local axis k in the world: column k of the row-major rotation.
    let column = |k: usize| [m[k], m[3 + k], m[6 + k]];
    match model.geom_type(g) {
        GeomType::Capsule | GeomType::Cylinder => (size[1], size[0], column(2)),
        GeomType::Box | GeomType::Ellipsoid => {
            let k = (0..3).fold(0, |best, j| if size[j] > size[best] { j } else { best });
            let across = (0..3)
                .filter(|&j| j != k)
                .map(|j| size[j] * size[j])
                .sum::<f64>();
            (size[k], across.sqrt(), column(k))
        }
        GeomType::Sphere => (0.0, size[0], [0.0, 0.0, 1.0]),
        _ => (0.0, model.geom_rbound(g), [0.0, 0.0, 1.0]),
    }
}

impl Actuation {
    /// The IK of an arm's actuation; `None` for direct actuation.
    pub fn as_ik(&self) -> Option<&Ik> {
        match &self.kind {
            Kind::Ik(ik) => Some(ik),
            Kind::Direct(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::mujoco::Data;
    use crate::world::scene::{Overrides, Scene};

    /// The pendulum's slide servos given a forcerange of 60 N: against the slides' damping
    /// of 140 N·s/m, a leg along x at the scene's speed limit needs more than 90% of it;
    /// timed by the law, the x servo's force from MuJoCo's inverse dynamics stays within
    /// 90% of 60 N cruising and when starting from rest at the ramp's acceleration.
    #[test]
    fn a_force_limited_slide_servo_slows_a_leg_within_its_force() {
        let repo = env!("CARGO_MANIFEST_DIR");
        let xml = std::fs::read_to_string(format!("{repo}/models/pendulum_shelf.xml")).unwrap();
        let edit = r#"<position name="act_x" joint="x" kp="5000" ctrlrange="-1 1.6"/>"#;
        assert!(xml.contains(edit));
        let xml = xml.replace(
            edit,
            r#"<position name="act_x" joint="x" kp="5000" ctrlrange="-1 1.6" forcerange="-60 60"/>"#,
        );
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("pendulum_weak_x.xml");
        std::fs::write(&file, xml).unwrap();
        let scene: Scene = Scene::load(&file, &Overrides::default()).unwrap();
        let (v, a) = (scene.limits.max_speed_mps, scene.limits.max_accel_mps2);
        assert!(scene.actuation.force_limited(&scene.model));
        assert!(
            140.0 * v > 54.0,
            "the test needs a speed limit the force cannot keep"
        );
        let mut data = Data::new(&scene.model).unwrap();
        let from = scene.start;
        let to = [from[0] + 1.0, from[1]];
        let legs = scene
            .actuation
            .leg_limits(&mut data, &[from, to], v, a, scene.limits.joint())
            .unwrap();
        let (vc, ac) = legs[0];
        assert!(vc < v, "{vc} vs {v}");
        let ax = scene.model.actuator_joint(0).unwrap();
        let dof = scene.model.joint_dof_adr(ax);
        for (qvel, qacc) in [(vc, 0.0), (0.0, ac)] {
            scene.actuation.place(&mut data, from).unwrap();
            data.qvel_mut()[dof] = qvel;
            data.qacc_mut().fill(0.0);
            data.qacc_mut()[dof] = qacc;
            data.inverse().unwrap();
            let f = data.qfrc_inverse()[dof];
            assert!(f.abs() <= 54.0 + 1e-6, "{f} N at ({qvel}, {qacc})");
        }
        // Without a forcerange the law is as before: (v, a).
        let plain = Scene::load(
            format!("{repo}/models/pendulum_shelf.xml"),
            &Overrides::default(),
        )
        .unwrap();
        assert!(!plain.actuation.force_limited(&plain.model));
        let mut d = Data::new(&plain.model).unwrap();
        let legs = plain
            .actuation
            .leg_limits(&mut d, &[from, to], v, a, plain.limits.joint())
            .unwrap();
        assert_eq!(legs, vec![(v, a)]);
    }
}
