//! Prints a scene's reachability grid as ASCII (`#` reachable, `.` not), top row first.
use contact_rrt::world::scene::{Overrides, Scene};
fn main() {
    let path = std::env::args().nth(1).expect("usage: reach_map SCENE");
    let t = std::time::Instant::now();
    let scene = Scene::load(&path, &Overrides::default()).expect("scene loads");
    println!("loaded in {:.0} ms", t.elapsed().as_secs_f64() * 1e3);
    let Some(g) = &scene.region.reachable else {
        println!("direct actuation: everything in bounds is reachable");
        return;
    };
    let [nx, nz] = g.n;
    for iz in (0..nz).rev().step_by(2) {
        let row: String = (0..nx)
            .step_by(2)
            .map(|ix| if g.ok[g.index([ix, iz])] { '#' } else { '.' })
            .collect();
        println!("{:6.2} {row}", g.center([0, iz])[1]);
    }
    println!(
        "reachable: {}/{}",
        g.ok.iter().filter(|&&o| o).count(),
        g.ok.len()
    );
}
