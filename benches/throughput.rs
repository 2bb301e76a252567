#![allow(missing_docs)] // criterion_group! generates an undocumented pub fn
//! Throughput benchmarks: on the pendulum scene, raw `mj_step` against the safe layer,
//! batched rollouts at 1 and 2 threads against raw replays of their steps, RRT alone, and a
//! whole plan; batched rollouts against raw replays on the UR5 scene too.
//! Run with `cargo bench --bench throughput`; criterion prints elements (MuJoCo steps) per
//! second for the step and rollout groups, so their ratio is read off one run.
use contact_rrt::mujoco::{Data, Model};
use contact_rrt::planner::rrt::{self, RrtParams};
use contact_rrt::planner::sampler::{Sampler, SamplerParams};
use contact_rrt::planner::{plan, Method, PlanConfig};
use contact_rrt::sim::batch::rollout_batch;
use contact_rrt::sim::Deadline;
use contact_rrt::sim::{RolloutParams, Sim};
use contact_rrt::world::region::Keepout;
use contact_rrt::world::scene::{Overrides, Scene};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

const STEPS: u64 = 1000;
const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/pendulum_shelf.xml");
const UR5: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/ur5_paper_shelf.xml");

/// A Data with the pendulum pressed against the shelf top, so every step has contact.
fn in_contact(m: &Model) -> Data<'_> {
    let mut d = Data::new(m).unwrap();
    d.qpos_mut()[..2].copy_from_slice(&[0.6, 1.4]);
    for i in 0..1000 {
        let k = (i as f64 / 200.0).min(1.0);
        d.ctrl_mut()[0] = 0.6 - 0.2214 * k;
        d.ctrl_mut()[1] = 1.4 - 0.217 * k;
        d.step().unwrap();
    }
    assert!(d.ncon() > 0, "the bench state must be in contact");
    d
}

fn steps_and_rollouts(c: &mut Criterion) {
    let scene = Scene::load(SCENE, &Overrides::default()).unwrap();
    let m = &scene.model;
    let start = in_contact(m);
    let mut d = Data::new(m).unwrap();
    // The steps the raw benchmark takes, once through the safe layer: they raise no error.
    d.copy_from(&start).unwrap();
    d.step_n(STEPS as usize).unwrap();
    let mut g = c.benchmark_group("steps");
    g.throughput(Throughput::Elements(STEPS));
    g.bench_function("raw_mj_step_in_contact", |b| {
        b.iter(|| {
            d.copy_from(&start).unwrap();
            for _ in 0..STEPS {
                // SAFETY: these are the STEPS steps from `start` that the safe layer took
                // without a MuJoCo error just above the group; MuJoCo is deterministic, so
                // they raise none here either.
                #[allow(unsafe_code)]
                unsafe {
                    d.step_unguarded()
                };
            }
            black_box(d.qpos()[2])
        })
    });
    g.bench_function("safe_step_in_contact", |b| {
        b.iter(|| {
            d.copy_from(&start).unwrap();
            for _ in 0..STEPS {
                d.step().unwrap();
            }
            black_box(d.qpos()[2])
        })
    });
    g.bench_function("safe_step_n_in_contact", |b| {
        b.iter(|| {
            d.copy_from(&start).unwrap();
            d.step_n(STEPS as usize).unwrap();
            black_box(d.qpos()[2])
        })
    });
    g.finish();

    rollouts(c, "rollouts", &scene, 64, 20);
    let ur5 = Scene::load(UR5, &Overrides::default()).unwrap();
    rollouts(c, "rollouts_ur5", &ur5, 16, 10);
}

/// `n` sampled pseudo-goal candidates of `scene`, each rolled out in full (rest, p -> g,
/// settle): batched at 1 and 2 threads, and their exact steps replayed with bare `mj_step`
/// (the raw cost of this step mix, part free flight, part contact), for the parallel ratio.
fn rollouts(c: &mut Criterion, group: &str, scene: &Scene, n: usize, samples: usize) {
    let m = &scene.model;
    let region = &scene.region;
    let params = SamplerParams {
        batch_size: n,
        ..SamplerParams::default()
    };
    let batch = Sampler::new(params, scene.goal_base)
        .next_batch(region, &mut ChaCha8Rng::seed_from_u64(1))
        .unwrap();
    // Full settles, so that the replay below takes exactly the rollouts' steps (the
    // decisive rule stops some settles early at a point the replay cannot know).
    let rp = RolloutParams {
        decisive: None,
        ..RolloutParams::default()
    };
    let steps: usize = rollout_batch(scene, &batch, &rp, 1, Deadline::NONE)
        .unwrap()
        .iter()
        .map(|o| o.steps)
        .sum();
    // The same rollouts recorded: their controls (an arm's IK included) step by step.
    let recorded: Vec<(Vec<f64>, Vec<Vec<f64>>)> = batch
        .iter()
        .map(|c| {
            let mut d = Data::new(m).unwrap();
            let mut sim = Sim::start(scene, &mut d, c.p, Deadline::NONE)
                .unwrap()
                .recorded();
            let q0 = sim.data.qpos().to_vec();
            sim.hold_until_rest(c.p, scene.limits.max_dwell_s, &rp.rest)
                .unwrap();
            sim.follow(&c.contact_phase_law(scene).unwrap()).unwrap();
            sim.hold_until_rest(c.g, scene.limits.max_settle_s, &rp.rest)
                .unwrap();
            (
                q0,
                sim.into_rows()
                    .unwrap()
                    .into_iter()
                    .map(|r| r.ctrl)
                    .collect(),
            )
        })
        .collect();
    assert_eq!(recorded.iter().map(|r| r.1.len()).sum::<usize>(), steps);
    let mut d = Data::new(m).unwrap();
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(steps as u64));
    g.sample_size(samples);
    g.bench_function(format!("raw_mj_step_replay_of_batch{n}_threads1"), |b| {
        b.iter(|| {
            for (q0, ctrls) in &recorded {
                d.reset().unwrap();
                d.qpos_mut().copy_from_slice(q0);
                for ctrl in ctrls {
                    d.ctrl_mut().copy_from_slice(ctrl);
                    // SAFETY: these are exactly the steps the safe layer took (without a
                    // MuJoCo error) when the rollouts were recorded above, from the same
                    // state with the same controls; MuJoCo is deterministic.
                    #[allow(unsafe_code)]
                    unsafe {
                        d.step_unguarded()
                    };
                }
            }
            black_box(d.qpos()[2])
        })
    });
    for threads in [1, 2] {
        g.bench_function(format!("batch{n}_threads{threads}"), |b| {
            b.iter(|| {
                black_box(rollout_batch(scene, &batch, &rp, threads, Deadline::NONE).unwrap())
            })
        });
    }
    g.finish();
}

fn rrt_and_plan(c: &mut Criterion) {
    let scene = Scene::load(SCENE, &Overrides::default()).unwrap();
    let region = &scene.region;
    let free = |a, b| region.segment_free(a, b, Keepout::ContactRegion);
    let params = RrtParams::default();
    let mut seed = 0u64;
    c.bench_function("rrt_start_to_pseudo_goal", |b| {
        b.iter(|| {
            seed += 1;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            black_box(
                rrt::plan(
                    scene.start,
                    [0.9, 1.45],
                    &region.bounds,
                    &free,
                    &params,
                    &mut rng,
                    Deadline::NONE,
                )
                .unwrap(),
            )
        })
    });
    let mut g = c.benchmark_group("whole_plan");
    g.sample_size(30);
    for threads in [1, 2] {
        let mut seed = 0u64;
        g.bench_function(format!("underactuated_threads{threads}"), |b| {
            b.iter(|| {
                seed += 1;
                let cfg = PlanConfig {
                    method: Method::Underactuated,
                    seed,
                    threads,
                    ..PlanConfig::default()
                };
                let p = plan(&scene, &cfg).unwrap();
                assert!(p.success);
                black_box(p)
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default();
    targets = steps_and_rollouts, rrt_and_plan
}
criterion_main!(benches);
