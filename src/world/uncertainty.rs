//! The uncertainty model: how far the real world may differ from the nominal MJCF, as
//! ranges of physical parameters (`crrt_uncertainty`, `--uncertainty`), and the
//! perturbations drawn from it. Pure: no MuJoCo here.
use rand::seq::SliceRandom;
use rand::Rng;
use serde::Serialize;

/// Ranges of the physical parameters a plan must tolerate. Factors multiply the nominal
/// value and are drawn log-uniformly in `[lo, hi]`; the obstacle shift is drawn uniformly
/// in `[-obstacle_mm, obstacle_mm]`, in x and in z separately.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Uncertainty {
    /// Friction of every geom and explicit contact pair. Default 0.5 .. 2.
    pub friction: [f64; 2],
    /// Mass and inertia of the part's bodies. Default 0.8 .. 1.25.
    pub mass: [f64; 2],
    /// Damping of the part's joints. Default 0.1 .. 2.
    pub damping: [f64; 2],
    /// Stiffness of the part's joints. Default 0.5 .. 2.
    pub stiffness: [f64; 2],
    /// Gain (kp) of every actuator. Default 0.9 .. 1.1.
    pub gain: [f64; 2],
    /// Largest shift of the obstacles in x and in z, mm. Default 10.
    pub obstacle_mm: f64,
}

impl Default for Uncertainty {
    fn default() -> Self {
        Uncertainty {
            friction: [0.5, 2.0],
            mass: [0.8, 1.25],
            damping: [0.1, 2.0],
            stiffness: [0.5, 2.0],
            gain: [0.9, 1.1],
            obstacle_mm: 10.0,
        }
    }
}

/// The names `crrt_uncertainty` accepts, each followed by `lo hi` (`obstacle_mm`: one
/// number).
pub const NAMES: [&str; 6] = [
    "friction",
    "mass",
    "damping",
    "stiffness",
    "gain",
    "obstacle_mm",
];

impl Uncertainty {
    /// `self` with the entries written in `text` replaced, e.g.
    /// `"friction 0.7 1.5 damping 0.2 1 obstacle_mm 5"`. `source` names the text in
    /// errors (`crrt_uncertainty` or `--uncertainty`).
    pub fn with(mut self, text: &str, source: &str) -> Result<Uncertainty, String> {
        let mut tokens = text.split_whitespace().peekable();
        let number = |t: Option<&str>, name: &str| -> Result<f64, String> {
            let t = t.ok_or_else(|| format!("`{source}`: `{name}` needs its value(s)"))?;
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("`{source}`: `{t}` after `{name}` is not a finite number"))
        };
        while let Some(name) = tokens.next() {
            if name == "obstacle_mm" {
                let v = number(tokens.next(), name)?;
                if v < 0.0 {
                    return Err(format!("`{source}`: obstacle_mm must be >= 0, got {v}"));
                }
                self.obstacle_mm = v;
                continue;
            }
            let slot = match name {
                "friction" => &mut self.friction,
                "mass" => &mut self.mass,
                "damping" => &mut self.damping,
                "stiffness" => &mut self.stiffness,
                "gain" => &mut self.gain,
                _ => {
                    return Err(format!(
                        "`{source}`: unknown parameter `{name}`; known: {}",
                        NAMES.join(", ")
                    ))
                }
            };
            let lo = number(tokens.next(), name)?;
            let hi = number(tokens.next(), name)?;
            if !(lo > 0.0 && lo <= hi) {
                return Err(format!(
                    "`{source}`: `{name} {lo} {hi}` must be factors with 0 < lo <= hi"
                ));
            }
            *slot = [lo, hi];
        }
        Ok(self)
    }

    /// `k` perturbations by a Latin hypercube on the range ends: each parameter takes `k`
    /// evenly spaced values from its low to its high end (log-spaced for factors), both
    /// ends included, and the seed decides which member gets which value, independently
    /// per parameter. Every end of every range is then some member's (the demanding worlds
    /// are usually there: the UR5's plans that passed four members drawn inside the
    /// strata still failed friction x2), combined with the other parameters at random.
    /// One member (`k` = 1) gets the middle of every range. The obstacles shift in x and z,
    /// and for `dims` = 3 in y too (its column drawn last, so planar draws are as before).
    pub fn draw<R: Rng>(&self, k: usize, rng: &mut R, dims: usize) -> Vec<Perturbation> {
        let strata = |rng: &mut R| -> Vec<f64> {
            let mut order: Vec<usize> = (0..k).collect();
            order.shuffle(rng);
            order
                .into_iter()
                .map(|s| {
                    if k == 1 {
                        0.5
                    } else {
                        s as f64 / (k - 1) as f64
                    }
                })
                .collect()
        };
        let factor = |[lo, hi]: [f64; 2], u: f64| (lo.ln() + u * (hi.ln() - lo.ln())).exp();
        let shift = |u: f64| (2.0 * u - 1.0) * self.obstacle_mm * 1e-3;
        let n = if dims == 3 { 8 } else { 7 };
        let columns: Vec<Vec<f64>> = (0..n).map(|_| strata(rng)).collect();
        (0..k)
            .map(|i| Perturbation {
                friction: factor(self.friction, columns[0][i]),
                mass: factor(self.mass, columns[1][i]),
                damping: factor(self.damping, columns[2][i]),
                stiffness: factor(self.stiffness, columns[3][i]),
                gain: factor(self.gain, columns[4][i]),
                obstacle_shift_m: [shift(columns[5][i]), shift(columns[6][i])],
                obstacle_shift_y_m: columns.get(7).map_or(0.0, |c| shift(c[i])),
            })
            .collect()
    }
}

impl Uncertainty {
    /// One world drawn at random from the ranges: each factor log-uniform in its range,
    /// each obstacle shift uniform (y only for `dims` = 3). For `execute
    /// --world-uncertainty`: a world, not an ensemble member.
    pub fn sample<R: Rng>(&self, rng: &mut R, dims: usize) -> Perturbation {
        let mut factor = |[lo, hi]: [f64; 2]| {
            let u: f64 = rng.gen();
            (lo.ln() + u * (hi.ln() - lo.ln())).exp()
        };
        let (friction, mass, damping, stiffness, gain) = (
            factor(self.friction),
            factor(self.mass),
            factor(self.damping),
            factor(self.stiffness),
            factor(self.gain),
        );
        let mut shift = || (2.0 * rng.gen::<f64>() - 1.0) * self.obstacle_mm * 1e-3;
        let obstacle_shift_m = [shift(), shift()];
        let obstacle_shift_y_m = if dims == 3 { shift() } else { 0.0 };
        Perturbation {
            friction,
            mass,
            damping,
            stiffness,
            gain,
            obstacle_shift_m,
            obstacle_shift_y_m,
        }
    }
}

/// One perturbed world: factors on the nominal parameters and a shift of the obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Perturbation {
    /// Friction factor (every geom and pair).
    pub friction: f64,
    /// Mass and inertia factor of the part's bodies.
    pub mass: f64,
    /// Damping factor of the part's joints.
    pub damping: f64,
    /// Stiffness factor of the part's joints.
    pub stiffness: f64,
    /// Gain factor of every actuator (kp of a position servo).
    pub gain: f64,
    /// Shift of every obstacle in world x and z, m.
    pub obstacle_shift_m: [f64; 2],
    /// Shift of every obstacle in world y, m (3-D scenes; absent from JSON when 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub obstacle_shift_y_m: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Default for Perturbation {
    fn default() -> Self {
        Perturbation {
            friction: 1.0,
            mass: 1.0,
            damping: 1.0,
            stiffness: 1.0,
            gain: 1.0,
            obstacle_shift_m: [0.0, 0.0],
            obstacle_shift_y_m: 0.0,
        }
    }
}

impl Perturbation {
    /// "friction x0.5", "obstacle z +10 mm", or the factors that differ from nominal.
    pub fn label(&self) -> String {
        let mut parts = Vec::new();
        for (name, v) in [
            ("friction", self.friction),
            ("mass", self.mass),
            ("damping", self.damping),
            ("stiffness", self.stiffness),
            ("gain", self.gain),
        ] {
            if v != 1.0 {
                let v = format!("{v:.3}");
                parts.push(format!(
                    "{name} x{}",
                    v.trim_end_matches('0').trim_end_matches('.')
                ));
            }
        }
        let [x, z] = self.obstacle_shift_m;
        for (axis, v) in [("x", x), ("y", self.obstacle_shift_y_m), ("z", z)] {
            if v != 0.0 {
                parts.push(format!("obstacle {axis} {:+.0} mm", v * 1e3));
            }
        }
        if parts.is_empty() {
            "nominal".into()
        } else {
            parts.join(", ")
        }
    }

    /// The held-out grid of the robustness benchmark: one parameter changed at a time
    /// (17 cells; 19 for `dims` = 3, whose obstacles also shift in y). None of these is
    /// drawn for planning (draws are continuous).
    pub fn held_out_grid(dims: usize) -> Vec<Perturbation> {
        let one = |f: &dyn Fn(&mut Perturbation)| {
            let mut p = Perturbation::default();
            f(&mut p);
            p
        };
        let mut grid = Vec::new();
        for v in [0.5, 0.7, 1.3, 2.0] {
            grid.push(one(&|p| p.friction = v));
        }
        for v in [0.8, 1.2] {
            grid.push(one(&|p| p.mass = v));
        }
        for v in [0.1, 0.5, 2.0] {
            grid.push(one(&|p| p.damping = v));
        }
        for v in [0.5, 0.8, 1.25, 2.0] {
            grid.push(one(&|p| p.stiffness = v));
        }
        for axis in 0..2 {
            for v in [-0.01, 0.01] {
                grid.push(one(&|p| p.obstacle_shift_m[axis] = v));
            }
        }
        if dims == 3 {
            for v in [-0.01, 0.01] {
                grid.push(one(&|p| p.obstacle_shift_y_m = v));
            }
        }
        grid
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn parses_and_rejects() {
        let u = Uncertainty::default()
            .with("friction 0.7 1.5 obstacle_mm 5", "t")
            .unwrap();
        assert_eq!(u.friction, [0.7, 1.5]);
        assert_eq!(u.obstacle_mm, 5.0);
        assert_eq!(u.mass, Uncertainty::default().mass);
        for bad in [
            "friction 2 1",
            "friction 0 1",
            "friction 1",
            "mass nan 2",
            "speed 1 2",
            "obstacle_mm -1",
        ] {
            let e = Uncertainty::default()
                .with(bad, "crrt_uncertainty")
                .unwrap_err();
            assert!(e.starts_with("`crrt_uncertainty`"), "{bad}: {e}");
        }
    }

    #[test]
    fn the_hypercube_holds_both_ends_of_every_range() {
        let u = Uncertainty::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let k = 5;
        let members = u.draw(k, &mut rng, 2);
        assert_eq!(members.len(), k);
        let mut steps: Vec<usize> = members
            .iter()
            .map(|m| {
                let [lo, hi] = u.damping;
                let s = (m.damping.ln() - lo.ln()) / (hi.ln() - lo.ln());
                (s * (k - 1) as f64).round() as usize
            })
            .collect();
        steps.sort();
        assert_eq!(steps, (0..k).collect::<Vec<_>>());
        let frictions: Vec<f64> = members.iter().map(|m| m.friction).collect();
        assert!(frictions.iter().any(|&f| (f - 0.5).abs() < 1e-12));
        assert!(frictions.iter().any(|&f| (f - 2.0).abs() < 1e-12));
        // The seed decides the pairing: parameters are not all low together.
        assert!(
            members
                .iter()
                .any(|m| (m.friction - 0.5).abs() < 1e-12 && m.damping > 0.1 + 1e-9)
                || members
                    .iter()
                    .any(|m| (m.friction - 2.0).abs() < 1e-12 && m.damping < 2.0 - 1e-9)
        );
        for m in &members {
            assert!(m.obstacle_shift_m.iter().all(|s| s.abs() <= 0.01));
            assert!((0.9..=1.1).contains(&m.gain));
        }
    }

    #[test]
    fn grid_changes_one_parameter_per_cell() {
        let g = Perturbation::held_out_grid(2);
        assert_eq!(g.len(), 17);
        assert!(g
            .iter()
            .all(|p| p.label() != "nominal" && !p.label().contains(", ")));
        assert_eq!(g[0].label(), "friction x0.5");
        assert_eq!(g[16].label(), "obstacle z +10 mm");
    }
}
