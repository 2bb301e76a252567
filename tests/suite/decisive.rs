//! The decisive-outcome rule (src/decisive.rs) never rejects a rollout that, left to run,
//! would have been accepted: 1,000+ rollouts over the pendulum, the double pendulum, the
//! UR5 strip and a rope, each simulated with the rule and without it, real MuJoCo.
use crate::common;

use common::repo;
use contact_rrt::planner::sampler::{Sampler, SamplerParams};
use contact_rrt::sim::batch::rollout_batch;
use contact_rrt::sim::Deadline;
use contact_rrt::sim::{Outcome, RolloutParams, Status};
use contact_rrt::world::scene::{Overrides, Scene};
use rand::SeedableRng;

/// Rolls out `batches` refined batches of `seeds` seeds on `path` with and without the
/// rule; returns (rollouts, accepted without the rule, stopped early by the rule).
fn compare(path: &str, seeds: u64, batches: usize) -> (usize, usize, usize) {
    let scene = Scene::load(repo(path), &Overrides::default()).expect("scene");
    let tol = scene.tolerance_m;
    let with = RolloutParams::default();
    let without = RolloutParams {
        decisive: None,
        ..RolloutParams::default()
    };
    let (mut n, mut accepted, mut stopped) = (0, 0, 0);
    for seed in 0..seeds {
        let mut params = SamplerParams::default();
        params.speed_range_mps = params
            .speed_range_mps
            .map(|v| v.min(scene.limits.max_speed_mps));
        let mut sampler = Sampler::new(params, scene.goal_base);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..batches {
            let Some(batch) = sampler.next_batch(&scene.region, &mut rng) else {
                break;
            };
            let full: Vec<Outcome> =
                rollout_batch(&scene, &batch, &without, 2, Deadline::NONE).unwrap();
            let ruled: Vec<Outcome> =
                rollout_batch(&scene, &batch, &with, 2, Deadline::NONE).unwrap();
            for (k, (f, r)) in full.iter().zip(&ruled).enumerate() {
                n += 1;
                let ok = f.within(tol, tol);
                accepted += usize::from(ok);
                if ok {
                    // Never stopped: the very same rollout, to the bit.
                    assert_eq!(
                        r, f,
                        "{path} seed {seed} candidate {k}: an accepted rollout changed"
                    );
                }
                if let Status::StoppedAway(why) = &r.status {
                    stopped += 1;
                    assert!(
                        !ok,
                        "{path} seed {seed} candidate {k}: wrongly rejected ({why})"
                    );
                    assert!(r.steps < f.steps, "stopping early saved no step");
                }
                // The rule only ever rejects: its verdict equals the full run's.
                assert_eq!(r.within(tol, tol), ok, "{path} seed {seed} candidate {k}");
            }
            sampler.update(&batch, &full, tol, false);
        }
    }
    (n, accepted, stopped)
}

#[test]
fn the_rule_never_rejects_a_rollout_that_would_have_been_accepted() {
    let runs = [
        (
            "models/pendulum_shelf.xml",
            compare("models/pendulum_shelf.xml", 20, 3),
        ),
        (
            "tests/scenes/double_pendulum.xml",
            compare("tests/scenes/double_pendulum.xml", 16, 3),
        ),
        (
            "models/ur5_paper_shelf.xml",
            compare("models/ur5_paper_shelf.xml", 8, 3),
        ),
        (
            "tests/scenes/rope_dwell.xml",
            compare("tests/scenes/rope_dwell.xml", 6, 3),
        ),
    ];
    let total: usize = runs.iter().map(|(_, (n, _, _))| n).sum();
    assert!(total >= 1000, "only {total} rollouts");
    for (path, (n, accepted, stopped)) in runs {
        eprintln!("{path}: {n} rollouts, {accepted} accepted, {stopped} stopped early");
        // The comparison means something only if both kinds occur.
        assert!(
            accepted > 0 && stopped > 0,
            "{path}: {accepted} accepted, {stopped} stopped"
        );
    }
}
