//! The contact-rrt command line (for now: a model summary).
use contact_rrt::mujoco::Model;
use std::process::ExitCode;

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: contact-rrt <SCENE.xml>");
        return ExitCode::from(2);
    };
    match Model::from_xml(&path) {
        Ok(m) => {
            println!(
                "{path}: nq={} nv={} nu={} timestep={} s",
                m.nq(),
                m.nv(),
                m.nu(),
                m.timestep_s()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
