//! How the actuated coordinates X_a = (x, z) drive a model. The planner only calls
//! [`Actuation::place`], [`Actuation::command`] and [`Actuation::measure`]; it does not
//! know which kind of actuation it drives:
//! - direct: two position actuators on slide joints (the pendulum's base);
//! - [`Ik`]: a site's (x, z) in the arm's plane with its y and orientation held,
//!   reached by damped least-squares IK on MuJoCo's site Jacobian, the joint targets going
//!   to joint position actuators (the UR5).
use crate::geometry::{Aabb, Disc, Grid, Point};
use crate::mujoco::{self, Data, Model};

pub mod ik;
use ik::solve_ik;
pub use ik::Ik;

/// One actuated joint: its position actuator and where it sits in qpos and qvel.
#[derive(Debug, Clone, Copy)]
pub struct ActuatedJoint {
    /// Actuator id (its ctrl is the joint target).
    pub actuator: usize,
    /// qpos address.
    pub qpos: usize,
    /// dof address.
    pub dof: usize,
}

/// The actuation of a scene.
#[derive(Debug, Clone)]
pub struct Actuation {
    kind: Kind,
    /// The body whose subtree (itself excluded) is the underactuated part.
    carrier: usize,
    /// qpos of the underactuated part at rest (address, value), set by [`Actuation::settle_rest`].
    rest: Vec<(usize, f64)>,
}

#[derive(Debug, Clone)]
enum Kind {
    Direct([ActuatedJoint; 2]),
    Ik(Ik),
}

fn actuated_joint(
    model: &Model,
    actuator: usize,
    name: &str,
) -> Result<(ActuatedJoint, usize), String> {
    let joint = model
        .actuator_joint(actuator)
        .ok_or_else(|| format!("actuator `{name}` of `crrt_actuators` does not drive a joint"))?;
    Ok((
        ActuatedJoint {
            actuator,
            qpos: model.joint_qpos_adr(joint),
            dof: model.joint_dof_adr(joint),
        },
        model.joint_body(joint),
    ))
}

fn depth(model: &Model, mut b: usize) -> usize {
    let mut n = 0;
    while b != 0 {
        b = model.body_parent(b);
        n += 1;
    }
    n
}

impl Actuation {
    /// Direct actuation by two joint position actuators (x, z).
    pub fn direct(model: &Model, actuators: [(usize, &str); 2]) -> Result<Actuation, String> {
        let (x, bx) = actuated_joint(model, actuators[0].0, actuators[0].1)?;
        let (z, bz) = actuated_joint(model, actuators[1].0, actuators[1].1)?;
        // The carrier is the deeper of the two bodies (both joints may sit on one body).
        let carrier = if depth(model, bx) >= depth(model, bz) {
            bx
        } else {
            bz
        };
        Ok(Actuation {
            kind: Kind::Direct([x, z]),
            carrier,
            rest: Vec::new(),
        })
    }

    /// IK actuation of `site` by the joint position actuators `actuators`, orientation and
    /// out-of-plane position held at their values at `home`.
    pub fn ik(
        model: &Model,
        site: usize,
        actuators: &[(usize, &str)],
        home: &[f64],
    ) -> Result<Actuation, String> {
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
        let mut data = Data::new(model).map_err(|e| e.to_string())?;
        for (j, &q) in joints.iter().zip(home) {
            data.qpos_mut()[j.qpos] = q;
        }
        data.kinematics().map_err(|e| e.to_string())?;
        let p = data.site_xpos(site);
        let ik = Ik {
            site,
            joints,
            home: home.to_vec(),
            y: p[1],
            rotation: data.site_xmat(site),
            lambda: 0.02,
        };
        Ok(Actuation {
            kind: Kind::Ik(ik),
            carrier: model.site_body(site),
            rest: Vec::new(),
        })
    }

    fn joints(&self) -> &[ActuatedJoint] {
        match &self.kind {
            Kind::Direct(j) => j,
            Kind::Ik(ik) => &ik.joints,
        }
    }

    /// Resets `data` to the model's reference pose with X_a at `at`, the underactuated part
    /// in its rest posture, everything at rest and the actuators holding `at`; computes
    /// positions (mj_forward).
    pub fn place(&self, data: &mut Data, at: Point) -> mujoco::Result<()> {
        data.reset()?;
        for &(adr, v) in &self.rest {
            data.qpos_mut()[adr] = v;
        }
        match &self.kind {
            Kind::Direct([x, z]) => {
                data.qpos_mut()[x.qpos] = at[0];
                data.qpos_mut()[z.qpos] = at[1];
            }
            Kind::Ik(ik) => {
                for (j, &q) in ik.joints.iter().zip(&ik.home) {
                    data.ctrl_mut()[j.actuator] = q;
                }
                // Converge from home, then start the arm where its targets are.
                solve_ik(ik, data, at, 200, 1e-9)?;
                for j in &ik.joints {
                    let q = data.ctrl()[j.actuator];
                    data.qpos_mut()[j.qpos] = q;
                }
            }
        }
        self.command(data, at)?;
        data.forward()
    }

    /// Sets the controls that drive X_a towards `target`. For IK this runs a few damped
    /// least-squares iterations warm-started from the current joint targets; it moves the
    /// derived poses of `data` (not its state), which the next `mj_step` recomputes.
    pub fn command(&self, data: &mut Data, target: Point) -> mujoco::Result<()> {
        match &self.kind {
            Kind::Direct([x, z]) => {
                let ctrl = data.ctrl_mut();
                ctrl[x.actuator] = target[0];
                ctrl[z.actuator] = target[1];
                Ok(())
            }
            Kind::Ik(ik) => solve_ik(ik, data, target, 4, 1e-8).map(|_| ()),
        }
    }

    /// The current X_a (after a forward or step).
    pub fn measure(&self, data: &Data) -> Point {
        match &self.kind {
            Kind::Direct([x, z]) => [data.qpos()[x.qpos], data.qpos()[z.qpos]],
            Kind::Ik(ik) => {
                let p = data.site_xpos(ik.site);
                [p[0], p[2]]
            }
        }
    }

    /// Which cells of `bounds` the actuation can reach: for IK, see [`ik::reachability`];
    /// direct actuation reaches everything: `None`.
    pub fn reachability(
        &self,
        data: &mut Data,
        bounds: &Aabb,
        cell_m: f64,
    ) -> mujoco::Result<Option<Grid>> {
        match &self.kind {
            Kind::Ik(ik) => ik::reachability(ik, data, bounds, cell_m).map(Some),
            Kind::Direct(_) => Ok(None),
        }
    }

    /// The world point X_a refers to: the carrier's origin, or the IK site.
    fn anchor(&self, data: &Data) -> [f64; 3] {
        match &self.kind {
            Kind::Direct(_) => data.body_xpos(self.carrier),
            Kind::Ik(ik) => data.site_xpos(ik.site),
        }
    }

    /// True if a qpos address belongs to an actuated joint.
    fn is_actuated(&self, adr: usize) -> bool {
        self.joints().iter().any(|j| j.qpos == adr)
    }

    /// Finds the rest posture of the underactuated part: places at `at`, holds until
    /// every |qvel| < `rest_speed` (at most `max_s`), and keeps the part's qpos for every
    /// later [`Actuation::place`]. Returns false if it never came to rest.
    pub fn settle_rest(
        &mut self,
        data: &mut Data,
        at: Point,
        rest_speed: f64,
        max_s: f64,
    ) -> mujoco::Result<bool> {
        self.rest.clear();
        self.place(data, at)?;
        let n = (max_s / data.model().timestep_s()).ceil() as usize;
        let mut calm = 0;
        let mut rested = false;
        for _ in 0..n {
            data.step()?;
            calm = if data.qvel().iter().any(|v| v.abs() > rest_speed) {
                0
            } else {
                calm + 1
            };
            if calm >= 20 {
                rested = true;
                break;
            }
        }
        let nq = data.model().nq();
        let q = data.qpos().to_vec();
        self.rest = (0..nq)
            .filter(|&a| !self.is_actuated(a))
            .map(|a| (a, q[a]))
            .collect();
        self.place(data, at)?;
        Ok(rested)
    }

    /// The reach of the underactuated part from the X_a point, and the carrier's own geoms
    /// as discs around it, from geom positions and bounding spheres in `data` (placed at
    /// rest).
    pub fn reach(&self, model: &Model, data: &Data) -> (f64, Vec<Disc>) {
        let carrier = self.carrier;
        let origin = self.anchor(data);
        let below = |mut b: usize| {
            while b != 0 {
                b = model.body_parent(b);
                if b == carrier {
                    return true;
                }
            }
            false
        };
        let mut reach = 0.0f64;
        let mut discs = Vec::new();
        for g in 0..model.ngeom() {
            let p = data.geom_xpos(g);
            let body = model.geom_body(g);
            if body == carrier {
                let offset = [p[0] - origin[0], p[2] - origin[2]];
                discs.push(Disc {
                    offset,
                    radius: model.geom_rbound(g),
                });
            } else if below(body) {
                let d = (0..3)
                    .map(|k| (p[k] - origin[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                reach = reach.max(d + model.geom_rbound(g));
            }
        }
        (reach, discs)
    }
}
