//! [`Scene::build`]: a spec against a compiled model, stage by stage. Each stage decides
//! one thing and refuses the scene with its own message; the stages run in a fixed order,
//! so a bad scene always reports the same first error.
use super::{
    describe_touch, ContactWatch, Escape, GeomRole, Obstacle, Scene, SceneError, SceneSpec, Unseen,
};
use crate::mujoco::{self, Data, Field, Model, ObjType};
use crate::world::actuation::Actuation;
use crate::world::geometry::{fmt_point, Aabb, Point};
use crate::world::region::Region;
use crate::world::rest::{Rest, RestWatch};
use crate::world::shape::Solid;
use crate::world::tip::Tip;
use std::path::PathBuf;

/// Deepest a point of the part may sit inside an obstacle in the initial state, m: resting
/// contact sinks a few millimetres into soft MuJoCo contacts; more means it started inside.
const PENETRATION_LIMIT_M: f64 = 0.01;

/// What every stage reads: the scene file's name (for errors), the model and the spec.
struct Stages<'a, const D: usize> {
    path: &'a str,
    model: &'a Model,
    spec: &'a SceneSpec<D>,
}

impl<const D: usize> Scene<D> {
    /// Builds a scene from a compiled model and a spec (no `<custom>` needed).
    pub fn build(path: PathBuf, model: Model, spec: SceneSpec<D>) -> Result<Scene<D>, SceneError> {
        let p = path.display().to_string();
        let st = Stages {
            path: &p,
            model: &model,
            spec: &spec,
        };
        st.check_buffers()?;
        st.check_joint_parameters()?;
        let mut actuation = st.actuation()?;
        let tip = st.tip()?;
        st.check_tip_on_part(&actuation, &tip)?;
        let obstacle_names =
            st.resolve("crrt_obstacles", ObjType::Geom, "geom", &spec.obstacles)?;
        let b = spec.bounds;
        actuation
            .check_holds(&model, b.min, "crrt_bounds", "_min")
            .and_then(|_| actuation.check_holds(&model, b.max, "crrt_bounds", "_max"))
            .map_err(|m| st.invalid(m))?;

        // Where an arm reaches, then the geometry at the start.
        let mut data = Data::new(&model).map_err(|e| st.mj(e))?;
        let reachable = actuation
            .reachability(&mut data, &b, 0.02)
            .map_err(|e| st.mj(e))?;
        let start = spec.start;
        actuation.place(&mut data, start).map_err(|e| st.mj(e))?;
        let plane_y = actuation.anchor(&data)[1];
        let obstacles = st.measure_obstacles(&data, obstacle_names, plane_y)?;
        let contacts = st.contact_watch(&data, &actuation, &obstacles, plane_y);
        let (_, carrier) = actuation.reach(&model, &data);
        let mut region = Region {
            bounds: b,
            obstacles: obstacles.iter().map(|o| o.solid.clone()).collect(),
            reach_m: 0.0,
            carrier,
            reachable,
            part: Vec::new(),
        };
        st.check_start_free(&actuation, &region)?;

        // The initial state: the part let go from the model's reference pose at the start.
        st.settle_at_start(&mut data, &mut actuation)?;
        st.check_start_held(&data, &actuation, &contacts)?;
        st.check_part_outside_obstacles(&data, &contacts, &obstacles, &tip)?;
        let initial_qpos = data.qpos().to_vec();
        actuation.set_rest_posture(&initial_qpos);
        actuation.place(&mut data, start).map_err(|e| st.mj(e))?;
        region.reach_m = st.part_reach(&data, &actuation)?;
        region.part = actuation.part_balls(&model, &data);
        drop(data);

        let nv = model.nv();
        let mut scene = Scene {
            path,
            tip,
            model,
            actuation,
            obstacles,
            region,
            start,
            initial_qvel: vec![0.0; nv],
            initial_qpos,
            measured_start: false,
            escape: None,
            goal_tip: spec.goal_tip,
            goal_base: spec.goal_base,
            tolerance_m: spec.tolerance_m,
            limits: spec.limits,
            uncertainty: spec.uncertainty,
            plane_y,
            contacts,
            modes: Vec::new(),
        };
        if scene.region.in_contact_region(start) {
            scene.leave_contact_region().map_err(|e| match e {
                Escape::Mujoco(error) => SceneError::Mujoco {
                    path: p.clone(),
                    error,
                },
                Escape::None(why) => SceneError::Invalid {
                    path: p.clone(),
                    message: why,
                },
            })?;
        }
        scene.modes = scene.identify_modes().map_err(|error| SceneError::Mujoco {
            path: p.clone(),
            error,
        })?;
        Ok(scene)
    }
}

impl<const D: usize> Stages<'_, D> {
    fn mj(&self, error: mujoco::Error) -> SceneError {
        SceneError::Mujoco {
            path: self.path.to_string(),
            error,
        }
    }

    fn invalid(&self, message: String) -> SceneError {
        SceneError::Invalid {
            path: self.path.to_string(),
            message,
        }
    }

    /// The ids of `names`, objects of `kind` (`what` in the message) named by `key`.
    fn resolve(
        &self,
        key: &'static str,
        kind: ObjType,
        what: &'static str,
        names: &[String],
    ) -> Result<Vec<(usize, String)>, SceneError> {
        names
            .iter()
            .map(|n| {
                self.model
                    .id(kind, n)
                    .map(|id| (id, n.clone()))
                    .ok_or_else(|| SceneError::UnknownName {
                        path: self.path.to_string(),
                        key,
                        kind: what,
                        name: n.clone(),
                    })
            })
            .collect()
    }

    /// The tip resolved: its object must exist (and a geom end have a long axis).
    fn tip(&self) -> Result<Tip, SceneError> {
        let spec = &self.spec.tip;
        Tip::resolve(self.model, spec).map_err(|why| match why {
            Some(message) => self.invalid(message),
            None => SceneError::UnknownName {
                path: self.path.to_string(),
                key: spec.key(),
                kind: spec.kind().1,
                name: spec.name().to_string(),
            },
        })
    }

    /// Joint damping, armature and stiffness must not be negative (MuJoCo 2.2 compiles
    /// them): negative damping feeds energy in, negative armature can make the inertia
    /// matrix singular, negative stiffness pushes a joint away from its spring position.
    fn check_joint_parameters(&self) -> Result<(), SceneError> {
        let model = self.model;
        let joint_name = |j: usize| model.name(ObjType::Joint, j).unwrap_or("(unnamed)");
        let per_dof = [
            (Field::DofDamping, "damping"),
            (Field::DofArmature, "armature"),
        ];
        let per_joint = [(Field::JntStiffness, "stiffness")];
        let negative = per_dof
            .iter()
            .flat_map(|&(f, what)| {
                let values = model.field(f);
                (0..model.nv()).map(move |d| (model.dof_joint(d), what, values[d]))
            })
            .chain(per_joint.iter().flat_map(|&(f, what)| {
                let values = model.field(f);
                (0..model.njnt()).map(move |j| (j, what, values[j]))
            }))
            .find(|&(_, _, v)| v < 0.0 || !v.is_finite());
        match negative {
            None => Ok(()),
            Some((joint, what, v)) => Err(self.invalid(format!(
                "joint `{}` has {what}=\"{v}\"; joint damping, armature and stiffness must be zero or positive",
                joint_name(joint)
            ))),
        }
    }

    /// The tip must move with the underactuated part: a tip on the robot (its carrier, a
    /// body welded to it, the arm) or on the world body is never placed by the part.
    fn check_tip_on_part(&self, actuation: &Actuation, tip: &Tip) -> Result<(), SceneError> {
        let model = self.model;
        let body = tip.body();
        if actuation.in_part(model, body) {
            return Ok(());
        }
        let name = |b: usize| model.name(ObjType::Body, b).unwrap_or("(unnamed)");
        let carrier = actuation.carrier();
        let on = if body == 0 {
            "on the world body, which never moves".to_string()
        } else if body == carrier {
            format!(
                "on body `{}`, the robot body that carries the part",
                name(body)
            )
        } else if actuation.rigid_with_carrier(model, body) {
            format!(
                "on body `{}`, welded to the robot body `{}` that carries the part",
                name(body),
                name(carrier)
            )
        } else {
            format!(
                "on body `{}`, which is not below the robot body `{}` that carries the part",
                name(body),
                name(carrier)
            )
        };
        Err(self.invalid(format!(
            "{tip} ({}) is {on}; the tip must be on the underactuated part (a body below `{}` that moves on joints of its own)",
            tip.spec().key(),
            name(carrier)
        )))
    }

    /// MuJoCo 2.2 skips collision (or constraints) entirely at a zero buffer size.
    fn check_buffers(&self) -> Result<(), SceneError> {
        let model = self.model;
        for (n, what) in [(model.nconmax(), "nconmax"), (model.njmax(), "njmax")] {
            if n == 0 {
                return Err(self.invalid(format!(
                    "<size {what}=\"0\"> makes MuJoCo 2.2 skip every contact; raise it (or leave it out)"
                )));
            }
        }
        Ok(())
    }

    /// The actuators resolved and checked: direct slides, or an arm's IK on its site.
    fn actuation(&self) -> Result<Actuation, SceneError> {
        let (model, spec) = (self.model, self.spec);
        let actuators = self.resolve(
            "crrt_actuators",
            ObjType::Actuator,
            "actuator",
            &spec.actuators,
        )?;
        let named: Vec<(usize, &str)> = actuators.iter().map(|(i, n)| (*i, n.as_str())).collect();
        match &spec.arm {
            Some(arm) => {
                let site = self.resolve(
                    "crrt_ik_site",
                    ObjType::Site,
                    "site",
                    std::slice::from_ref(&arm.site),
                )?;
                Actuation::ik(model, site[0].0, &named, &arm.home, D)
            }
            None => Actuation::direct(model, &named),
        }
        .map_err(|m| self.invalid(m))
    }

    /// The obstacles' solids at their poses in `data`; an obstacle must be static.
    fn measure_obstacles(
        &self,
        data: &Data,
        names: Vec<(usize, String)>,
        plane_y: f64,
    ) -> Result<Vec<Obstacle>, SceneError> {
        let model = self.model;
        let mut obstacles = Vec::new();
        for (geom, name) in names {
            let body = model.geom_body(geom);
            if model.body_weld(body) != 0 {
                return Err(self.invalid(format!(
                    "obstacle geom `{name}` moves (its body `{}` has joints); obstacles must be static",
                    model.name(ObjType::Body, body).unwrap_or("(unnamed)")
                )));
            }
            let solid = Solid::of_geom(model, data, geom, plane_y)
                .map_err(|why| self.invalid(format!("obstacle geom `{name}` {why}")))?;
            obstacles.push(Obstacle { geom, name, solid });
        }
        Ok(obstacles)
    }

    /// Each geom's role, and the robot geoms MuJoCo never collides with some obstacle,
    /// which the watch then checks geometrically.
    fn contact_watch(
        &self,
        data: &Data,
        actuation: &Actuation,
        obstacles: &[Obstacle],
        plane_y: f64,
    ) -> ContactWatch {
        let model = self.model;
        let roles: Vec<GeomRole> = (0..model.ngeom())
            .map(|g| {
                let body = model.geom_body(g);
                if obstacles.iter().any(|o| o.geom == g) {
                    GeomRole::Obstacle
                } else if actuation.in_part(model, body) {
                    GeomRole::Part
                } else if model.body_weld(body) != 0 {
                    GeomRole::Robot
                } else {
                    GeomRole::Other
                }
            })
            .collect();
        let mut unseen = Vec::new();
        for g in (0..model.ngeom()).filter(|&g| roles[g] == GeomRole::Robot) {
            let hidden: Vec<(usize, Solid)> = obstacles
                .iter()
                .filter(|o| !model.geoms_collide(g, o.geom))
                .map(|o| (o.geom, o.solid.clone()))
                .collect();
            if hidden.is_empty() {
                continue;
            }
            // A shape the planner cannot measure (a height field) stays unchecked.
            let Ok((_, local)) = crate::world::shape::local_shape(model, g) else {
                continue;
            };
            let Ok(solid) = Solid::of_geom(model, data, g, plane_y) else {
                continue;
            };
            unseen.push(Unseen {
                geom: g,
                solid,
                local,
                obstacles: hidden,
            });
        }
        ContactWatch { roles, unseen }
    }

    /// The start lies in bounds, in the arm's reach, off the obstacles, and the actuators
    /// can hold it.
    fn check_start_free(
        &self,
        actuation: &Actuation,
        region: &Region<D>,
    ) -> Result<(), SceneError> {
        let start = self.spec.start;
        let bad_start = |why: &str| {
            self.invalid(format!(
                "the start X_a = {} is {why}; move it (crrt_start)",
                fmt_point(start)
            ))
        };
        let b: Aabb<D> = self.spec.bounds;
        if !b.contains(start) {
            return Err(bad_start("outside crrt_bounds"));
        }
        if !region.in_bounds(start) {
            return Err(bad_start("out of the arm's reach"));
        }
        if region.in_obstacle(start) {
            return Err(bad_start("inside an obstacle"));
        }
        actuation
            .check_holds(self.model, start, "crrt_start", "")
            .map_err(|m| self.invalid(m))
    }

    /// Lets the part go from the model's reference pose at the start (no rest posture) and
    /// waits, at most the dwell limit and at least 5 s, for it to come to rest. The wait
    /// takes at most `MAX_STEPS` steps: a timestep too small for even 5 s of it is refused
    /// before the first step, and a dwell limit longer than the steps allow is cut to them.
    fn settle_at_start(
        &self,
        data: &mut Data,
        actuation: &mut Actuation,
    ) -> Result<(), SceneError> {
        /// Most steps of the wait: 2*10^6 (5 s at a timestep of 2.5 µs, 4000 s at 2 ms).
        const MAX_STEPS: f64 = 2e6;
        let (model, start) = (self.model, self.spec.start);
        let rest = Rest::default();
        let settle_s = self.spec.limits.max_dwell_s.max(5.0);
        let dt = model.timestep_s();
        if 5.0 / dt > MAX_STEPS {
            return Err(self.invalid(format!(
                "<option timestep> {dt} s is too small: the wait of at least 5 s for the part to come to rest at the start would take {:.3e} steps, more than the {MAX_STEPS:.0} allowed; raise the timestep",
                5.0 / dt
            )));
        }
        let needed = (settle_s / dt).ceil();
        actuation.clear_rest_posture();
        actuation.place(data, start).map_err(|e| self.mj(e))?;
        let mut watch = rest.watch(dt);
        let steps = needed.min(MAX_STEPS) as usize;
        let mut rested = false;
        for _ in 0..steps {
            data.step().map_err(|e| self.mj(e))?;
            if watch.update(data.qvel()) {
                rested = true;
                break;
            }
        }
        if !rested {
            let waited = if needed > MAX_STEPS {
                format!("{MAX_STEPS:.0} steps ({} s, the most a wait may take; crrt_max_dwell asks for {settle_s} s)", MAX_STEPS * dt)
            } else {
                format!("{settle_s} s")
            };
            return Err(self.invalid(format!(
                "the underactuated part does not come to rest within {waited} at the start {}; still moving at {:.3} (crrt_max_dwell sets how long to wait)",
                fmt_point(start),
                RestWatch::fastest(data.qvel())
            )));
        }
        Ok(())
    }

    /// At rest at the start, the robot touches no obstacle and the servos hold X_a at the
    /// start: a part stuck in an obstacle props the robot up.
    fn check_start_held(
        &self,
        data: &Data,
        actuation: &Actuation,
        contacts: &ContactWatch,
    ) -> Result<(), SceneError> {
        let start = self.spec.start;
        if let Some(t) = contacts.touch(data) {
            return Err(self.invalid(format!(
                "at the start the robot touches an obstacle ({}); move the start (crrt_start)",
                describe_touch(self.model, &t)
            )));
        }
        let held: Point<D> = actuation.measure(data);
        let off = crate::world::geometry::dist(held, start);
        if off > self.spec.tolerance_m {
            return Err(self.invalid(format!(
                "at the start {} the part, let go from the model's pose, pushes X_a to {}, {off:.3} m away (it starts inside or on an obstacle); move the start (crrt_start)",
                fmt_point(start),
                fmt_point(held)
            )));
        }
        Ok(())
    }

    /// A part let go inside an obstacle can stay stuck there (MuJoCo's contact depth
    /// saturates at a geom's radius), so look at the part's own points: its geom centres
    /// and tip, measured against the exact solids.
    fn check_part_outside_obstacles(
        &self,
        data: &Data,
        contacts: &ContactWatch,
        obstacles: &[Obstacle],
        tip: &Tip,
    ) -> Result<(), SceneError> {
        let model = self.model;
        let mut points: Vec<(String, [f64; 3])> = Vec::new();
        for g in 0..model.ngeom() {
            if contacts.roles[g] == GeomRole::Part {
                let name = model.name(ObjType::Geom, g).unwrap_or("(unnamed)");
                points.push((format!("geom `{name}`"), data.geom_xpos(g)));
            }
        }
        points.push((tip.to_string(), tip.position(data)));
        for (what, p) in &points {
            let q = parry3d_f64::math::Point::new(p[0], p[1], p[2]);
            for o in obstacles {
                let depth = -o.solid.signed_distance_3d(q);
                if depth > PENETRATION_LIMIT_M {
                    return Err(self.invalid(format!(
                        "at the start {} the part's {what} rests {depth:.3} m deep inside obstacle `{}`; move the start (crrt_start) so the part hangs free or rests on the surface",
                        fmt_point(self.spec.start),
                        o.name
                    )));
                }
            }
        }
        Ok(())
    }

    /// The part's reach from X_a in `data`: there must be a part, with geoms.
    fn part_reach(&self, data: &Data, actuation: &Actuation) -> Result<f64, SceneError> {
        let (reach_m, _) = actuation.reach(self.model, data);
        if reach_m <= 0.0 {
            return Err(
                self.invalid("the actuated body carries no underactuated part with geoms".into())
            );
        }
        Ok(reach_m)
    }
}
