//! The evidence behind the sampler's trail order (`src/planner/sampler.rs`): rolls out the
//! first batches of SEEDS seeds in the order drawn (no trail order, full settles) and
//! counts, by the cosine between where each candidate's contact phase comes from (seen from
//! X_a(g)) and the goal tip's direction from X_a(g), how many were accepted.
//!
//! `cargo run --release --example trail_evidence -- SCENE SEEDS [BATCHES]`
use contact_rrt::planner::sampler::{Sampler, SamplerParams};
use contact_rrt::sim::batch::rollout_batch;
use contact_rrt::sim::Deadline;
use contact_rrt::sim::RolloutParams;
use contact_rrt::world::scene::{Overrides, Scene};
use rand::SeedableRng;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(path), Some(seeds)) = (args.first(), args.get(1)) else {
        return Err("usage: trail_evidence SCENE SEEDS [BATCHES]".into());
    };
    let seeds: u64 = seeds.parse().map_err(|e| format!("SEEDS: {e}"))?;
    let batches: usize = match args.get(2) {
        Some(b) => b.parse().map_err(|e| format!("BATCHES: {e}"))?,
        None => 1,
    };
    let scene: Scene = Scene::load(path, &Overrides::default()).map_err(|e| e.to_string())?;
    let tol = scene.tolerance_m;
    let full = RolloutParams {
        decisive: None,
        ..RolloutParams::default()
    };
    let g = scene.goal_base;
    let bins = [-1.0, -0.5, 0.0, 0.5, 1.0 + 1e-9];
    let mut counts = [[0usize; 2]; 4];
    for seed in 0..seeds {
        let mut params = SamplerParams::default();
        params.speed_range_mps = params
            .speed_range_mps
            .map(|v| v.min(scene.limits.max_speed_mps));
        // Scored by the sampler's own trail score, drawn and run in the order drawn.
        params.trail_first = false;
        let mut sampler = Sampler::new(params, g).with_trail(scene.goal_tip);
        // The planner's sampler stream.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        for _ in 0..batches {
            let Some(batch) = sampler.next_batch(&scene.region, &mut rng) else {
                break;
            };
            let out = rollout_batch(&scene, &batch, &full, 2, Deadline::NONE)
                .map_err(|e| e.to_string())?;
            for (c, o) in batch.iter().zip(&out) {
                let cos = sampler.trail_score(c);
                let k = (0..4).find(|&k| cos < bins[k + 1]).unwrap_or(3);
                counts[k][0] += 1;
                counts[k][1] += usize::from(o.within(tol, tol));
            }
            sampler.update(&batch, &out, tol, false);
        }
    }
    println!("{path}: {seeds} seeds, {batches} batch(es) each, full settles");
    println!("| cosine | candidates | accepted |\n|---|---|---|");
    for k in 0..4 {
        println!(
            "| {:.1} .. {:.1} | {} | {} |",
            bins[k],
            bins[k + 1].min(1.0),
            counts[k][0],
            counts[k][1]
        );
    }
    Ok(())
}
