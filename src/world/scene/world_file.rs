//! A world file for the closed loop (issue 35): another MJCF of the same robot and part,
//! whose physics or obstacles may differ, read with the task scene's planning metadata
//! (the world's own is not read: the task is the model's). The goal is a place on an
//! obstacle, so the world's goal moves with the obstacle the goal lies on.
use super::{load_error, Custom, Overrides, Scene, SceneError};
use crate::mujoco::Model;
use std::path::Path;

impl<const D: usize> Scene<D> {
    /// The world in `path` under `task`'s planning problem (with `over` as the task was
    /// loaded): refused, naming what differs, unless it has the task's nq, nv and nu, and
    /// the obstacles `task` lists.
    pub fn open_world(
        path: &Path,
        task: &Scene<D>,
        over: &Overrides,
    ) -> Result<Scene<D>, SceneError> {
        let model = Model::from_xml(path).map_err(|e| load_error(path, e))?;
        let (m, w) = (&task.model, &model);
        for (what, ours, theirs) in [
            ("nq", m.nq(), w.nq()),
            ("nv", m.nv(), w.nv()),
            ("nu", m.nu(), w.nu()),
        ] {
            if ours != theirs {
                return Err(SceneError::Invalid {
                    path: path.display().to_string(),
                    message: format!(
                        "the world's {what} is {theirs}, the scene {}'s is {ours}: a world must hold the scene's robot and part",
                        task.path.display()
                    ),
                });
            }
        }
        let custom = Custom::of_model(m);
        let mut world = Scene::parse_and_build(path, model, &custom, over)?;
        let shift = world.goal_obstacle_shift(task);
        for (i, d) in shift.iter().enumerate() {
            world.goal_tip[i] += d;
            world.goal_base[i] += d;
        }
        Ok(world)
    }

    /// How far the obstacle `task`'s goal tip lies on (the nearest) sits from where it is
    /// in `task`, in X_a's coordinates.
    fn goal_obstacle_shift(&self, task: &Scene<D>) -> [f64; D] {
        let nearest = task.obstacles.iter().min_by(|a, b| {
            a.solid
                .distance(task.goal_tip)
                .total_cmp(&b.solid.distance(task.goal_tip))
        });
        let Some(ours) = nearest else {
            return [0.0; D];
        };
        let Some(theirs) = self.obstacles.iter().find(|o| o.name == ours.name) else {
            return [0.0; D];
        };
        let (a, b) = (ours.solid.center(), theirs.solid.center());
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        std::array::from_fn(|i| if D == 2 { [d[0], d[2]][i] } else { d[i] })
    }
}
