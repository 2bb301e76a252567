//! Perturbed copies of a scene's model: `mj_copyModel`, then the fields a [`Perturbation`]
//! names edited in place, then `mj_setConst`. No reload: every id, name and index of the
//! scene stays valid for the copy.
use super::{Perturbation, Uncertainty};
use crate::mujoco::{self, Data, Field, Model};
use crate::sim::Deadline;
use crate::sim::{rollout, Outcome, Row};
use crate::world::scene::Scene;
use rand::Rng;

/// One ensemble member: its parameters and its model.
#[derive(Debug)]
pub struct Member {
    /// The parameters.
    pub perturbation: Perturbation,
    /// The perturbed copy of the scene's model.
    pub model: Model,
}

impl Member {
    /// The scene's model with `perturbation` applied (see [`perturbed_model`]).
    pub fn new<const D: usize>(
        scene: &Scene<D>,
        perturbation: Perturbation,
    ) -> mujoco::Result<Member> {
        Ok(Member {
            model: perturbed_model(scene, &perturbation)?,
            perturbation,
        })
    }
}

/// K perturbed models, drawn once per plan and kept for all of it.
#[derive(Debug, Default)]
pub struct Ensemble {
    /// The members, in draw order.
    pub members: Vec<Member>,
}

impl Ensemble {
    /// `k` members drawn from `uncertainty` with `rng`.
    pub fn draw<R: Rng, const D: usize>(
        scene: &Scene<D>,
        uncertainty: &Uncertainty,
        k: usize,
        rng: &mut R,
    ) -> mujoco::Result<Ensemble> {
        let members = uncertainty
            .draw(k, rng, D)
            .into_iter()
            .map(|p| Member::new(scene, p))
            .collect::<mujoco::Result<_>>()?;
        Ok(Ensemble { members })
    }

    /// Number of members.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// True if there are none.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }
}

/// The scene's model with `p` applied: friction of every geom and `<pair>` scaled; mass and
/// inertia of the part's bodies scaled; damping and stiffness of the part's joints scaled;
/// every actuator's gain scaled (kp of a position servo: gainprm\[0\] and -biasprm\[1\]);
/// every obstacle geom moved by the shift in world x and z (and y).
pub fn perturbed_model<const D: usize>(
    scene: &Scene<D>,
    p: &Perturbation,
) -> mujoco::Result<Model> {
    let nominal = &scene.model;
    let mut m = nominal.try_clone()?;
    let part_bodies: Vec<usize> = (1..nominal.nbody())
        .filter(|&b| scene.actuation.in_part(nominal, b))
        .collect();
    for f in m.field_mut(Field::GeomFriction) {
        *f *= p.friction;
    }
    for f in m.field_mut(Field::PairFriction) {
        *f *= p.friction;
    }
    for &b in &part_bodies {
        m.field_mut(Field::BodyMass)[b] *= p.mass;
        for i in m.field_mut(Field::BodyInertia)[3 * b..3 * b + 3].iter_mut() {
            *i *= p.mass;
        }
        for j in nominal.body_joints(b) {
            m.field_mut(Field::JntStiffness)[j] *= p.stiffness;
            let dofs = match nominal.joint_type(j) {
                mujoco::JointType::Free => 6,
                mujoco::JointType::Ball => 3,
                _ => 1,
            };
            let adr = nominal.joint_dof_adr(j);
            for d in m.field_mut(Field::DofDamping)[adr..adr + dofs].iter_mut() {
                *d *= p.damping;
            }
        }
    }
    for a in 0..nominal.nu() {
        m.field_mut(Field::ActuatorGainprm)[10 * a] *= p.gain;
        m.field_mut(Field::ActuatorBiasprm)[10 * a + 1] *= p.gain;
    }
    if p.obstacle_shift_m != [0.0, 0.0] || p.obstacle_shift_y_m != 0.0 {
        // geom_pos is in the body's frame: rotate the world shift into it.
        let mut data = Data::new(nominal)?;
        data.kinematics()?;
        let ([dx, dz], dy) = (p.obstacle_shift_m, p.obstacle_shift_y_m);
        for o in &scene.obstacles {
            let r = data.body_xmat(nominal.geom_body(o.geom));
            let local = [0, 1, 2].map(|c| r[c] * dx + r[3 + c] * dy + r[6 + c] * dz);
            for (k, v) in local.iter().enumerate() {
                m.field_mut(Field::GeomPos)[3 * o.geom + k] += v;
            }
        }
    }
    m.set_const()?;
    Ok(m)
}

/// The scene as it would be in the world `p` describes: its model perturbed
/// ([`perturbed_model`]), and the obstacles' solids, the goal tip and the goal base moved
/// with the obstacles, since the goal is a place on an obstacle. The closed loop plans on
/// it once it has estimated `p`; the part's modes stay the nominal's.
pub fn perturbed_scene<const D: usize>(
    scene: &Scene<D>,
    p: &Perturbation,
) -> mujoco::Result<Scene<D>> {
    let mut s = scene.try_clone()?;
    s.model = perturbed_model(scene, p)?;
    let ([dx, dz], dy) = (p.obstacle_shift_m, p.obstacle_shift_y_m);
    let d = [dx, dy, dz];
    for o in &mut s.obstacles {
        o.solid = o.solid.translated(d);
    }
    for o in &mut s.region.obstacles {
        *o = o.translated(d);
    }
    s.contacts = s.contacts.translated(d);
    // X_a's coordinates: (x, z) in a plane, (x, y, z) in space.
    let shift: [f64; D] = std::array::from_fn(|i| if D == 2 { [dx, dz][i] } else { d[i] });
    for (i, d) in shift.iter().enumerate() {
        s.goal_tip[i] += d;
        s.goal_base[i] += d;
    }
    // The task moved with the obstacles: so does the side of the bounds they moved towards
    // (a shelf 6 cm lower puts X_a(g) 6 cm lower too), and an arm's reach is mapped anew.
    let b = &mut s.region.bounds;
    let before = *b;
    for (i, d) in shift.iter().enumerate() {
        b.min[i] += d.min(0.0);
        b.max[i] += d.max(0.0);
    }
    if *b != before {
        if let Some(cell) = s.region.reachable.as_ref().map(|g| g.cell_m) {
            let mut data = Data::new(&s.model)?;
            let bounds = s.region.bounds;
            s.region.reachable = s.actuation.reachability(&mut data, &bounds, cell)?;
        }
    }
    Ok(s)
}

/// How to run a check on the members: in which order, and when to stop.
#[derive(Debug, Clone, Copy)]
pub struct Screen<'o> {
    /// Member indices in the order to simulate them (the likeliest to fail first; empty:
    /// none).
    pub order: &'o [usize],
    /// Stop once more members than this have missed.
    pub allowed_misses: usize,
    /// Tip and base tolerance, m.
    pub tolerance_m: f64,
    /// A member's tip must be within this when the commanded motion ends, m (the funnel
    /// rule holds in every world, not just the nominal one).
    pub arrival_tolerance_m: f64,
    /// Worker threads.
    pub threads: usize,
}

impl Screen<'_> {
    /// A member landed: settled within tolerance, and in the funnel when the motion ended
    /// (NaN: not measured, as for a replay stopped early).
    pub fn lands<const D: usize>(&self, o: &Outcome<D>) -> bool {
        let tol = self.tolerance_m;
        o.within(tol, tol)
            && (o.arrival_tip_error_m.is_nan() || o.arrival_tip_error_m <= self.arrival_tolerance_m)
    }
}

/// `rows` replayed open loop on each member's model, over `threads` workers.
pub fn replay_on<const D: usize>(
    scene: &Scene<D>,
    members: &[Member],
    rows: &[Row<D>],
    threads: usize,
    deadline: Deadline,
) -> mujoco::Result<Vec<Outcome<D>>> {
    crate::sim::pool::map(members.len(), threads, |i| {
        let mut data = Data::new(&members[i].model)?;
        Ok(rollout::replay(scene, &mut data, rows, deadline))
    })
    .into_iter()
    .collect()
}
