//! How the actuated coordinates X_a = (x, z) drive a model. The planner only calls
//! [`Actuation::place`], [`Actuation::command`] and [`Actuation::measure`]; it does not
//! know which kind of actuation it drives.
use crate::geometry::Point;
use crate::mujoco::{self, Data, Model};

/// The actuation of a scene.
#[derive(Debug, Clone)]
pub enum Actuation {
    /// Two position actuators on slide joints: ctrl is the joint target, X_a the joint
    /// positions (the pendulum's base).
    Direct {
        /// Actuator ids for x and z.
        actuators: [usize; 2],
        /// qpos addresses of their joints.
        qpos: [usize; 2],
        /// The body the two joints move (the last of the chain); what hangs below it is
        /// the underactuated part.
        carrier: usize,
    },
}

impl Actuation {
    /// Direct actuation by two joint position actuators.
    pub fn direct(model: &Model, actuators: [usize; 2]) -> Result<Actuation, String> {
        let mut qpos = [0; 2];
        let mut bodies = [0; 2];
        for (k, &a) in actuators.iter().enumerate() {
            let joint = model.actuator_joint(a).ok_or_else(|| {
                format!("actuator {a} of `crrt_actuators` does not drive a joint")
            })?;
            qpos[k] = model.joint_qpos_adr(joint);
            bodies[k] = model.joint_body(joint);
        }
        // The carrier is the deeper of the two bodies (both joints may sit on one body).
        let depth = |mut b: usize| {
            let mut n = 0;
            while b != 0 {
                b = model.body_parent(b);
                n += 1;
            }
            n
        };
        let carrier = if depth(bodies[0]) >= depth(bodies[1]) {
            bodies[0]
        } else {
            bodies[1]
        };
        Ok(Actuation::Direct {
            actuators,
            qpos,
            carrier,
        })
    }

    /// Resets `data` to the model's reference pose with X_a at `at`, everything at rest and
    /// the actuators commanding `at`; computes positions (mj_forward).
    pub fn place(&self, data: &mut Data, at: Point) -> mujoco::Result<()> {
        data.reset()?;
        match self {
            Actuation::Direct { qpos, .. } => {
                data.qpos_mut()[qpos[0]] = at[0];
                data.qpos_mut()[qpos[1]] = at[1];
            }
        }
        self.command(data, at);
        data.forward()
    }

    /// Sets the controls that drive X_a towards `target`.
    pub fn command(&self, data: &mut Data, target: Point) {
        match self {
            Actuation::Direct { actuators, .. } => {
                let ctrl = data.ctrl_mut();
                ctrl[actuators[0]] = target[0];
                ctrl[actuators[1]] = target[1];
            }
        }
    }

    /// The current X_a.
    pub fn measure(&self, data: &Data) -> Point {
        match self {
            Actuation::Direct { qpos, .. } => [data.qpos()[qpos[0]], data.qpos()[qpos[1]]],
        }
    }

    /// The body that carries the underactuated part.
    pub fn carrier(&self) -> usize {
        match self {
            Actuation::Direct { carrier, .. } => *carrier,
        }
    }

    /// (reach of the underactuated part, radius of the carrier's own geoms), from the
    /// geoms' positions and bounding spheres in `data` (placed at rest).
    pub fn reach(&self, model: &Model, data: &Data) -> (f64, f64) {
        let carrier = self.carrier();
        let origin = data.body_xpos(carrier);
        let below = |mut b: usize| {
            while b != 0 {
                b = model.body_parent(b);
                if b == carrier {
                    return true;
                }
            }
            false
        };
        let (mut reach, mut radius) = (0.0f64, 0.0f64);
        for g in 0..model.ngeom() {
            let p = data.geom_xpos(g);
            let d = ((p[0] - origin[0]).powi(2)
                + (p[1] - origin[1]).powi(2)
                + (p[2] - origin[2]).powi(2))
            .sqrt()
                + model.geom_rbound(g);
            let body = model.geom_body(g);
            if body == carrier {
                radius = radius.max(d);
            } else if below(body) {
                reach = reach.max(d);
            }
        }
        (reach, radius)
    }
}
