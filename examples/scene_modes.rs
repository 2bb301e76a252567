//! Prints the swing modes a scene identifies at load (`Scene::modes`), and the load time:
//! what the real-state search's swing-free transit shapes its legs for.
//!
//! `cargo run --release --example scene_modes -- SCENE...`
use contact_rrt::with_scene;
use contact_rrt::world::scene::{AnyScene, Overrides};

fn main() -> Result<(), String> {
    for path in std::env::args().skip(1) {
        let t = std::time::Instant::now();
        let scene = AnyScene::load(&path, &Overrides::default()).map_err(|e| e.to_string())?;
        let load_s = t.elapsed().as_secs_f64();
        with_scene!(&scene, s => {
            let modes: Vec<String> = s
                .modes
                .iter()
                .map(|m| format!("{:.3} rad/s (period {:.3} s), zeta {:.3}", m.omega, m.damped_period_s(), m.zeta))
                .collect();
            println!("{path}: loaded in {:.1} ms; modes: {}", 1e3 * load_s, if modes.is_empty() { "none".into() } else { modes.join("; ") });
        });
    }
    Ok(())
}
