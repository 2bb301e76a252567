//! Debug probe: tracking of the commanded X_a along a path and during the hold after it.
use contact_rrt::mujoco::Data;
use contact_rrt::scene::{Overrides, Scene};
use contact_rrt::schedule::Schedule;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let scene = Scene::load(&path, &Overrides::default()).unwrap();
    let mut d = Data::new(&scene.model).unwrap();
    let p = [0.716, 0.526];
    scene.actuation.place(&mut d, scene.start).unwrap();
    let s = Schedule::new(vec![scene.start, p], scene.max_speed_mps, scene.max_accel_mps2);
    let dt = scene.model.timestep_s();
    let n = (s.duration_s() / dt) as usize + 600;
    for k in 0..n {
        let t = k as f64 * dt;
        let target = s.at(t);
        scene.actuation.command(&mut d, target).unwrap();
        d.step().unwrap();
        if k % 25 == 0 {
            let m = scene.actuation.measure(&d);
            println!("t {t:.2} target ({:.3},{:.3}) measured ({:.3},{:.3}) ctrl {:?} qpos {:?}", target[0], target[1], m[0], m[1], &d.ctrl()[..6].iter().map(|v| (v * 1000.0).round() / 1000.0).collect::<Vec<_>>(), &d.qpos()[..6].iter().map(|v| (v * 1000.0).round() / 1000.0).collect::<Vec<_>>());
        }
    }
}
