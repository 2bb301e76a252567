//! The evidence behind the wait at p for a part that will not rest (issue 24): plans seeds
//! 0..SEEDS of a scene and prints, per seed, success, plan time and the plan's wait at p
//! (the dwell of its whole-plan simulation), then the successes, the median plan time and
//! the median wait.
//!
//! `cargo run --release --example swing_evidence -- SCENE SEEDS`
use contact_rrt::planner::{plan, Method, PlanConfig};
use contact_rrt::world::scene::{Overrides, Scene};

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(path), Some(seeds)) = (args.first(), args.get(1)) else {
        return Err("usage: swing_evidence SCENE SEEDS".into());
    };
    let seeds: u64 = seeds.parse().map_err(|e| format!("SEEDS: {e}"))?;
    let scene: Scene = Scene::load(path, &Overrides::default()).map_err(|e| e.to_string())?;
    let dt = scene.model.timestep_s();
    let (mut ok, mut times, mut waits) = (0, Vec::new(), Vec::new());
    for seed in 0..seeds {
        let cfg = PlanConfig {
            method: Method::Underactuated,
            seed,
            threads: 2,
            ..PlanConfig::default()
        };
        let p = plan(&scene, &cfg).map_err(|e| e.to_string())?;
        let wait = p.stats.last_verify_phases.dwell as f64 * dt;
        let t = p.timings.total_s;
        println!(
            "seed {seed}: {} in {t:.3} s, wait at p {wait:.2} s, {} verifications{}",
            if p.success { "verified" } else { "no plan" },
            p.stats.verifications,
            p.failure.map(|f| format!(": {f}")).unwrap_or_default()
        );
        if p.success {
            ok += 1;
            waits.push(wait);
        }
        times.push(t);
    }
    println!(
        "{path}: {ok}/{seeds} verified, median plan time {:.3} s, median wait at p {:.2} s (verified plans)",
        median(times),
        median(waits)
    );
    Ok(())
}
