//! Debug probe: rollouts of hand-picked candidates on a scene.
use contact_rrt::rollout::{rollout, Candidate, RolloutParams};
use contact_rrt::scene::{Overrides, Scene};
use contact_rrt::mujoco::Data;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let g: Vec<f64> = std::env::args().nth(2).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    let scene = Scene::load(&path, &Overrides::default()).unwrap();
    let mut d = Data::new(&scene.model).unwrap();
    for p in [[0.45, 0.45], [0.55, 0.45], [0.65, 0.45], [0.75, 0.4], [0.8, 0.3], [0.2, 0.3], [0.3, 0.45]] {
        for v in [0.1, 0.3] {
            let c = Candidate { p, g: [g[0], g[1]], speed_mps: v };
            let t = std::time::Instant::now();
            let o = rollout(&scene, &mut d, &c, &RolloutParams::default());
            shape(&scene, &d);
            println!("p {p:?} v {v}: tip ({:.3}, {:.3}) base ({:.3}, {:.3}) {:?} steps {} in {:.0} ms", o.tip[0], o.tip[1], o.base[0], o.base[1], o.status, o.steps, t.elapsed().as_secs_f64() * 1e3);
        }
    }
}

/// Prints the strip's shape after a rollout (body positions of seg*).
#[allow(dead_code)]
fn shape(scene: &Scene, d: &Data) {
    use contact_rrt::mujoco::ObjType;
    for i in 0..40 {
        if let Some(b) = scene.model.id(ObjType::Body, &format!("seg{i}")) {
            let p = d.body_xpos(b);
            print!("({:.3},{:.3}) ", p[0], p[2]);
        }
    }
    println!();
}
