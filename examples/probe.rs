//! Debug probe: the first batch of a seed's outcomes.
use contact_rrt::planner::PlanConfig;
use contact_rrt::pseudo_goal::Sampler;
use contact_rrt::region::Region;
use contact_rrt::rollout::rollout_batch;
use contact_rrt::scene::{Overrides, Scene};
use rand::SeedableRng;
fn main() {
    let seed: u64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let scene = Scene::load("models/pendulum_shelf.xml", &Overrides::default()).unwrap();
    let cfg = PlanConfig::default();
    let region = Region::of(&scene);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    let s = Sampler::new(cfg.sampler.clone(), scene.goal_base);
    let b = s.next_batch(&region, &mut rng).unwrap();
    for (c, o) in b
        .iter()
        .zip(rollout_batch(&scene, &b, &cfg.rollout, 1).unwrap())
    {
        println!(
            "{:?} -> tip_err {:.4} base_err {:.4} {:?} steps {}",
            c, o.tip_error_m, o.base_error_m, o.status, o.steps
        );
    }
}
