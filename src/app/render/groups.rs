//! Which model geoms a video draws: the MJCF geom groups chosen with `--groups`, or by
//! default MuJoCo's groups 0, 1 and 2 plus, for a body with no geom in those groups, its
//! collision geoms of any group (MuJoCo Menagerie keeps its collision capsules in group 3;
//! with the visual meshes removed, the default groups would show no robot at all).
use crate::mujoco::Model;

/// MuJoCo's default `mjvOption.geomgroup`: groups 0, 1 and 2 drawn.
pub const DEFAULT_GROUPS: [bool; 6] = [true, true, true, false, false, false];

/// Parses `--groups`: group numbers 0 to 5, comma-separated (`0,1,2`).
pub fn parse_groups(s: &str) -> Result<[bool; 6], String> {
    let mut groups = [false; 6];
    for part in s.split(',') {
        let g = part
            .trim()
            .parse::<usize>()
            .ok()
            .filter(|&g| g < 6)
            .ok_or_else(|| {
                format!(
                    "`{s}`: --groups takes MJCF geom groups 0 to 5, comma-separated (e.g. 0,1,2)"
                )
            })?;
        groups[g] = true;
    }
    Ok(groups)
}

/// Whether a geom collides with anything (its contype or conaffinity is not zero).
fn collides(model: &Model, geom: usize) -> bool {
    let (contype, conaffinity) = model.geom_contact_bits(geom);
    contype != 0 || conaffinity != 0
}

/// Whether a geom's group is one of `groups`.
fn in_groups(model: &Model, geom: usize, groups: &[bool; 6]) -> bool {
    usize::try_from(model.geom_group(geom)).is_ok_and(|g| g < 6 && groups[g])
}

/// The default's geoms, one entry per geom id, when they differ from the default groups'
/// (some body has collision geoms but none in groups 0 to 2); `None` when the default groups
/// alone draw every body.
pub fn default_filter(model: &Model) -> Option<Vec<bool>> {
    let n = model.ngeom();
    let mut body_visible = vec![false; model.nbody()];
    for g in 0..n {
        if in_groups(model, g, &DEFAULT_GROUPS) {
            body_visible[model.geom_body(g)] = true;
        }
    }
    let shown: Vec<bool> = (0..n)
        .map(|g| {
            in_groups(model, g, &DEFAULT_GROUPS)
                || (!body_visible[model.geom_body(g)] && collides(model, g))
        })
        .collect();
    let extra = (0..n).any(|g| shown[g] && !in_groups(model, g, &DEFAULT_GROUPS));
    extra.then_some(shown)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_parse_as_a_list_of_0_to_5() {
        assert_eq!(
            parse_groups("0,2").unwrap(),
            [true, false, true, false, false, false]
        );
        assert!(parse_groups(" 3 ").unwrap()[3]);
        for bad in ["", "6", "0,,1", "a", "-1"] {
            assert!(parse_groups(bad).is_err(), "{bad}");
        }
    }
}
