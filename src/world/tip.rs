//! The tip: the point of the underactuated part that must reach the goal. A scene names it
//! by exactly one of three metadata keys: a site (`crrt_tip_site`), a body's frame origin
//! plus an optional offset in its frame (`crrt_tip_body`, `crrt_tip_offset`), or a geom's
//! centre or one end along its long axis (`crrt_tip_geom`, `crrt_tip_geom_end`). The name
//! ([`TipSpec`]) is resolved against the model once, at load, into a [`Tip`]: a frame and a
//! fixed point in it, so that [`Tip::position`], which runs every simulated step, is one
//! rotation and one addition.
use crate::mujoco::{Data, GeomType, Model, ObjType};
use serde::Serialize;
use std::fmt;

/// Which end of a geom is the tip (`crrt_tip_geom_end`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeomEnd {
    /// The geom's centre (its frame origin): `center`, the default.
    Center,
    /// The surface point on the + side of its long axis: `+`.
    Plus,
    /// The surface point on the - side of its long axis: `-`.
    Minus,
}

impl GeomEnd {
    /// Parses `center`, `+` or `-`.
    pub fn parse(s: &str) -> Option<GeomEnd> {
        match s.trim() {
            "center" | "centre" => Some(GeomEnd::Center),
            "+" => Some(GeomEnd::Plus),
            "-" => Some(GeomEnd::Minus),
            _ => None,
        }
    }

    /// The keyword, as `crrt_tip_geom_end` and plan.json write it.
    pub fn keyword(self) -> &'static str {
        match self {
            GeomEnd::Center => "center",
            GeomEnd::Plus => "+",
            GeomEnd::Minus => "-",
        }
    }
}

/// The tip by name, before it meets a model.
#[derive(Debug, Clone, PartialEq)]
pub enum TipSpec {
    /// A site's position (`crrt_tip_site`).
    Site(String),
    /// A body's frame origin plus `offset` in its frame, m (`crrt_tip_body`,
    /// `crrt_tip_offset`, default 0 0 0).
    Body {
        /// The body's name.
        name: String,
        /// The offset in the body's frame, m.
        offset: [f64; 3],
    },
    /// A geom's centre or end (`crrt_tip_geom`, `crrt_tip_geom_end`, default `center`).
    Geom {
        /// The geom's name.
        name: String,
        /// Which point of it.
        end: GeomEnd,
    },
}

impl TipSpec {
    /// The object's name.
    pub fn name(&self) -> &str {
        match self {
            TipSpec::Site(n) | TipSpec::Body { name: n, .. } | TipSpec::Geom { name: n, .. } => n,
        }
    }

    /// The metadata key that names it.
    pub fn key(&self) -> &'static str {
        match self {
            TipSpec::Site(_) => "crrt_tip_site",
            TipSpec::Body { .. } => "crrt_tip_body",
            TipSpec::Geom { .. } => "crrt_tip_geom",
        }
    }

    /// The MuJoCo object kind it names, and its word.
    pub fn kind(&self) -> (ObjType, &'static str) {
        match self {
            TipSpec::Site(_) => (ObjType::Site, "site"),
            TipSpec::Body { .. } => (ObjType::Body, "body"),
            TipSpec::Geom { .. } => (ObjType::Geom, "geom"),
        }
    }
}

impl fmt::Display for TipSpec {
    /// "tip site `tip`", "tip body `B9` (offset 0 0 0.05)", "tip geom `G9` (its + end)".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (_, word) = self.kind();
        write!(f, "tip {word} `{}`", self.name())?;
        match self {
            TipSpec::Site(_) => Ok(()),
            TipSpec::Body { offset, .. } if *offset == [0.0; 3] => Ok(()),
            TipSpec::Body { offset: o, .. } => write!(f, " (offset {} {} {})", o[0], o[1], o[2]),
            TipSpec::Geom {
                end: GeomEnd::Center,
                ..
            } => Ok(()),
            TipSpec::Geom { end, .. } => write!(f, " (its {} end)", end.keyword()),
        }
    }
}

/// The frame a tip is fixed in.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Frame {
    Site(usize),
    Body(usize),
    Geom(usize),
}

/// A tip resolved against a model: a frame and the tip's fixed point in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Tip {
    spec: TipSpec,
    frame: Frame,
    /// The point in the frame, m (zero for a site).
    local: [f64; 3],
    /// The body it moves with.
    body: usize,
}

/// How plan.json describes a body or geom tip (a site tip keeps `tip_site` alone).
#[derive(Debug, Clone, Serialize)]
pub struct TipJson {
    /// `body` or `geom`.
    pub kind: &'static str,
    /// The body's or geom's name.
    pub name: String,
    /// A body tip's offset in the body's frame, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offset: Option<[f64; 3]>,
    /// A geom tip's point: `center`, `+` or `-`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end: Option<&'static str>,
    /// The tip in the body's or geom's frame, m (a geom end resolved to its point).
    pub local_point: [f64; 3],
}

impl Tip {
    /// Resolves `spec`: the object must exist (else `Err(None)`: the caller names the
    /// unknown object), and a geom end needs a shape with a long axis (else `Err(Some(why))`).
    pub fn resolve(model: &Model, spec: &TipSpec) -> Result<Tip, Option<String>> {
        let (kind, _) = spec.kind();
        let id = model.id(kind, spec.name()).ok_or(None)?;
        let (frame, local, body) = match spec {
            TipSpec::Site(_) => (Frame::Site(id), [0.0; 3], model.site_body(id)),
            TipSpec::Body { offset, .. } => (Frame::Body(id), *offset, id),
            TipSpec::Geom { end, .. } => {
                let local =
                    geom_end(model, id, *end).map_err(|why| Some(format!("{spec} {why}")))?;
                (Frame::Geom(id), local, model.geom_body(id))
            }
        };
        Ok(Tip {
            spec: spec.clone(),
            frame,
            local,
            body,
        })
    }

    /// The tip's world position in `data` (its poses computed: after a step, forward or
    /// kinematics).
    #[inline]
    pub fn position(&self, data: &Data) -> [f64; 3] {
        let (origin, r) = match self.frame {
            Frame::Site(s) => return data.site_xpos(s),
            Frame::Body(b) if self.local == [0.0; 3] => return data.body_xpos(b),
            Frame::Body(b) => (data.body_xpos(b), data.body_xmat(b)),
            Frame::Geom(g) if self.local == [0.0; 3] => return data.geom_xpos(g),
            Frame::Geom(g) => (data.geom_xpos(g), data.geom_xmat(g)),
        };
        // As MuJoCo computes a site's position: the offset rotated, then the origin added.
        let l = self.local;
        let v: [f64; 3] =
            std::array::from_fn(|i| r[3 * i] * l[0] + r[3 * i + 1] * l[1] + r[3 * i + 2] * l[2]);
        [origin[0] + v[0], origin[1] + v[1], origin[2] + v[2]]
    }

    /// The body the tip moves with.
    pub fn body(&self) -> usize {
        self.body
    }

    /// What the scene named.
    pub fn spec(&self) -> &TipSpec {
        &self.spec
    }

    /// The site's name, for a site tip (plan.json's `tip_site`).
    pub fn site_name(&self) -> Option<&str> {
        match &self.spec {
            TipSpec::Site(n) => Some(n),
            _ => None,
        }
    }

    /// plan.json's `tip_frame` for a body or geom tip; `None` for a site tip.
    pub fn json(&self) -> Option<TipJson> {
        let (kind, offset, end) = match &self.spec {
            TipSpec::Site(_) => return None,
            TipSpec::Body { offset, .. } => ("body", Some(*offset), None),
            TipSpec::Geom { end, .. } => ("geom", None, Some(end.keyword())),
        };
        Some(TipJson {
            kind,
            name: self.spec.name().to_string(),
            offset,
            end,
            local_point: self.local,
        })
    }
}

impl fmt::Display for Tip {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.spec.fmt(f)
    }
}

/// A geom's point in its own frame: the origin for `center`; for an end, the surface point
/// on its long axis: a capsule's cap at half-length + radius along local z, a cylinder's
/// end face centre at half-length, a box's or ellipsoid's face or pole along its longest
/// local axis (the first of equal ones).
fn geom_end(model: &Model, geom: usize, end: GeomEnd) -> Result<[f64; 3], String> {
    let sign = match end {
        GeomEnd::Center => return Ok([0.0; 3]),
        GeomEnd::Plus => 1.0,
        GeomEnd::Minus => -1.0,
    };
    let s = model.geom_size(geom);
    let (axis, half) = match model.geom_type(geom) {
        GeomType::Capsule => (2, s[1] + s[0]),
        GeomType::Cylinder => (2, s[1]),
        GeomType::Box | GeomType::Ellipsoid => {
            let axis = (0..3).fold(0, |a, i| if s[i] > s[a] { i } else { a });
            (axis, s[axis])
        }
        other => {
            return Err(format!(
                "is a {}, which has no long axis; use crrt_tip_geom_end center, or a capsule, cylinder, box or ellipsoid",
                other.name()
            ))
        }
    };
    let mut p = [0.0; 3];
    p[axis] = sign * half;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geom_end_keywords_parse_and_print() {
        for e in [GeomEnd::Center, GeomEnd::Plus, GeomEnd::Minus] {
            assert_eq!(GeomEnd::parse(e.keyword()), Some(e));
        }
        assert_eq!(GeomEnd::parse("top"), None);
    }

    #[test]
    fn tip_specs_name_themselves() {
        let s = TipSpec::Geom {
            name: "g".into(),
            end: GeomEnd::Minus,
        };
        assert_eq!(s.to_string(), "tip geom `g` (its - end)");
        let b = TipSpec::Body {
            name: "B9".into(),
            offset: [0.0, 0.0, 0.05],
        };
        assert_eq!(b.to_string(), "tip body `B9` (offset 0 0 0.05)");
        assert_eq!(TipSpec::Site("tip".into()).to_string(), "tip site `tip`");
    }
}
