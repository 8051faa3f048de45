//! A robot's footprint from its URDF: what the costmap inflates by.
//!
//! The footprint comes from the collision geometry of the base link (`--link`, else the first of
//! `base_link` and `base_footprint` with collision geometry), projected on the floor, in the
//! link's frame:
//!
//! - a box: its rectangle (turned by the collision origin's yaw, moved by its x, y); the
//!   inscribed radius is the distance from the link's origin to the nearest edge (as nav2's
//!   `calculateMinAndMaxDistances`), the circumscribed radius to the farthest corner;
//! - a cylinder, sphere or capsule: its circle, r ∓ the offset of its centre;
//! - a mesh: an error asking for an explicit radius (the mesh files are not read).
//!
//! Several collision elements: the largest inscribed and circumscribed radii. A file that still
//! holds xacro (`${…}`, `$(…)`, `xacro:` elements) is rejected with the place of the first one:
//! urdf-rs would read it without complaint and keep link names like `${namespace}base_link`.
//!
//! **What is read.** urdfdom, which ROS uses, reads the elements of the URDF specification and
//! ignores everything else: Gazebo extensions, `<surface>` and `<sensor>` blocks, transmissions,
//! comments. urdf-rs stays the parser, but it refuses some of these (a `<surface>` inside a
//! `<collision>` makes it look for a geometry named after its contents), so the file first
//! goes through [`as_urdfdom_reads`], which keeps only the elements urdfdom knows where it knows
//! them. Malformed XML is reported there, with its line and column.

use super::FormatError;
use serde::Serialize;
use std::path::Path;

/// The footprint radii of a robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Footprint {
    /// The link it was taken from.
    pub link: String,
    /// Radius of the largest circle about the link's origin inside the footprint, metres.
    pub inscribed_radius: f64,
    /// Radius of the smallest circle about the link's origin holding the footprint, metres.
    pub circumscribed_radius: f64,
}

/// Reads the footprint of `link` (or the base link) from a URDF file.
pub fn read_footprint(path: &Path, link: Option<&str>) -> Result<Footprint, FormatError> {
    let file = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|e| FormatError::new(&file, format!("cannot read: {e}")))?;
    footprint_from_str(&text, &file, link)
}

/// [`read_footprint`] from URDF text; `file` names it in errors.
pub fn footprint_from_str(text: &str, file: &str, link: Option<&str>) -> Result<Footprint, FormatError> {
    if let Some((line, column, what)) = unexpanded_xacro(text) {
        return Err(FormatError {
            file: file.into(),
            line,
            column,
            message: format!(
                "unexpanded xacro ({what}): run `xacro` on the file first, or give the robot's radius explicitly"
            ),
        });
    }
    let robot = urdf_rs::read_from_string(&as_urdfdom_reads(text, file)?)
        .map_err(|e| FormatError::new(file, format!("not a valid URDF: {e}")))?;
    let with_collision = |name: &str| robot.links.iter().find(|l| l.name == name && !l.collision.is_empty());
    let chosen = match link {
        Some(name) => robot.links.iter().find(|l| l.name == name).ok_or_else(|| {
            let names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
            FormatError::new(file, format!("no link '{name}' (the robot has: {})", names.join(", ")))
        })?,
        None => with_collision("base_link").or_else(|| with_collision("base_footprint")).ok_or_else(|| {
            FormatError::new(file, "neither base_link nor base_footprint has collision geometry; name the link or give a radius")
        })?,
    };
    if chosen.collision.is_empty() {
        return Err(FormatError::new(
            file,
            format!("link '{}' has no collision geometry; give a radius", chosen.name),
        ));
    }
    let (mut inscribed, mut circumscribed) = (0.0f64, 0.0f64);
    for c in &chosen.collision {
        let (ox, oy, yaw) = (c.origin.xyz[0], c.origin.xyz[1], c.origin.rpy[2]);
        let off = ox.hypot(oy);
        let (i, o) = match &c.geometry {
            urdf_rs::Geometry::Box { size } => {
                let (hx, hy) = (0.5 * size[0], 0.5 * size[1]);
                let (s, co) = yaw.sin_cos();
                let corners: Vec<(f64, f64)> = [(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)]
                    .iter()
                    .map(|&(x, y)| (ox + co * x - s * y, oy + s * x + co * y))
                    .collect();
                let far = corners.iter().map(|(x, y)| x.hypot(*y)).fold(0.0, f64::max);
                let near = (0..4)
                    .map(|k| {
                        let (a, b) = (corners[k], corners[(k + 1) % 4]);
                        crate::geom::point_segment_distance(
                            crate::geom::Point2::default(),
                            crate::geom::Point2::new(a.0, a.1),
                            crate::geom::Point2::new(b.0, b.1),
                        )
                    })
                    .fold(f64::INFINITY, f64::min);
                let inside = ox.abs() <= hx && oy.abs() <= hy; // origin inside the box
                (if inside { near } else { 0.0 }, far)
            }
            urdf_rs::Geometry::Cylinder { radius, .. }
            | urdf_rs::Geometry::Sphere { radius }
            | urdf_rs::Geometry::Capsule { radius, .. } => ((radius - off).max(0.0), radius + off),
            urdf_rs::Geometry::Mesh { filename, .. } => {
                return Err(FormatError::new(
                    file,
                    format!(
                        "link '{}' collides as a mesh ({filename}); give the robot's radius explicitly",
                        chosen.name
                    ),
                ));
            }
        };
        inscribed = inscribed.max(i);
        circumscribed = circumscribed.max(o);
    }
    if !(circumscribed.is_finite() && circumscribed > 0.0) {
        return Err(FormatError::new(file, format!("link '{}' has an empty footprint", chosen.name)));
    }
    Ok(Footprint {
        link: chosen.name.clone(),
        inscribed_radius: inscribed,
        circumscribed_radius: circumscribed,
    })
}

/// Whether urdfdom reads an element `name` inside `parent` (`None`: the document's root).
fn known(parent: Option<&[u8]>, name: &[u8]) -> bool {
    matches!(
        (parent, name),
        (None, b"robot")
            | (Some(b"robot"), b"link" | b"joint" | b"material")
            | (Some(b"link"), b"inertial" | b"visual" | b"collision")
            | (Some(b"inertial"), b"origin" | b"mass" | b"inertia")
            | (Some(b"visual"), b"origin" | b"geometry" | b"material")
            | (Some(b"collision"), b"origin" | b"geometry")
            | (Some(b"geometry"), b"box" | b"cylinder" | b"sphere" | b"mesh" | b"capsule")
            | (Some(b"material"), b"color" | b"texture")
            | (
                Some(b"joint"),
                b"origin"
                    | b"parent"
                    | b"child"
                    | b"axis"
                    | b"calibration"
                    | b"dynamics"
                    | b"limit"
                    | b"mimic"
                    | b"safety_controller"
            )
    )
}

/// The URDF as urdfdom reads it: the elements of the specification where it expects them and
/// their attributes, with everything else (and every comment and text) left out. Malformed XML
/// is an error at its line and column.
pub fn as_urdfdom_reads(text: &str, file: &str) -> Result<String, FormatError> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut out = quick_xml::Writer::new(Vec::new());
    // The kept elements open around the current one, and how deep the current skipped subtree is.
    let mut open: Vec<Vec<u8>> = Vec::new();
    let mut skipping = 0usize;
    let place = |offset: u64| {
        let before = &text[..(offset as usize).min(text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, column)
    };
    let malformed = |offset: u64, what: String| {
        let (line, column) = place(offset);
        FormatError { file: file.into(), line, column, message: format!("not well-formed XML: {what}") }
    };
    loop {
        let event = reader.read_event().map_err(|e| malformed(reader.error_position(), e.to_string()))?;
        let write_failed = |e: std::io::Error| FormatError::new(file, format!("cannot filter the URDF: {e}"));
        match event {
            Event::Eof => break,
            Event::Start(e) => {
                let name = e.name().as_ref().to_vec();
                if skipping > 0 || !known(open.last().map(Vec::as_slice), &name) {
                    skipping += 1;
                } else {
                    out.write_event(Event::Start(e)).map_err(write_failed)?;
                    open.push(name);
                }
            }
            Event::Empty(e) if skipping == 0 && known(open.last().map(Vec::as_slice), e.name().as_ref()) => {
                out.write_event(Event::Empty(e)).map_err(write_failed)?;
            }
            Event::Empty(_) => {}
            Event::End(e) => {
                if skipping > 0 {
                    skipping -= 1;
                } else {
                    open.pop();
                    out.write_event(Event::End(e)).map_err(write_failed)?;
                }
            }
            Event::Decl(e) => out.write_event(Event::Decl(e)).map_err(write_failed)?,
            // Text, comments, processing instructions: nothing urdfdom reads.
            _ => {}
        }
    }
    if !open.is_empty() {
        return Err(malformed(
            text.len() as u64,
            format!("<{}> is never closed", String::from_utf8_lossy(&open[open.len() - 1])),
        ));
    }
    String::from_utf8(out.into_inner()).map_err(|e| FormatError::new(file, format!("not UTF-8: {e}")))
}

/// `text` with every XML comment blanked out (newlines kept, so places stay right).
fn blank_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find("<!--") {
        out.push_str(&rest[..start]);
        let body = &rest[start..];
        let end = body.find("-->").map_or(body.len(), |e| e + 3);
        out.extend(body[..end].chars().map(|c| if c == '\n' { '\n' } else { ' ' }));
        rest = &body[end..];
    }
    out.push_str(rest);
    out
}

/// The first unexpanded xacro construct outside comments: (line, column, what).
fn unexpanded_xacro(text: &str) -> Option<(usize, usize, String)> {
    let text = blank_comments(text);
    for (i, line) in text.lines().enumerate() {
        for pat in ["${", "$(", "<xacro:"] {
            if let Some(c) = line.find(pat) {
                let end =
                    line[c..].find(['}', ')', '>', ' ']).map_or(line.len(), |e| (c + e + 1).min(line.len()));
                return Some((i + 1, line[..c].chars().count() + 1, line[c..end].to_string()));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOX: &str = r#"<robot name="r"><link name="base_footprint"/>
<link name="base_link"><collision><origin xyz="-0.032 0 0.07" rpy="0 0 0"/><geometry><box size="0.14 0.14 0.143"/></geometry></collision></link></robot>"#;

    #[test]
    fn box_and_cylinder_footprints() {
        let f = footprint_from_str(BOX, "r.urdf", None).unwrap();
        assert_eq!(f.link, "base_link");
        assert!((f.inscribed_radius - 0.038).abs() < 1e-12, "{f:?}");
        assert!((f.circumscribed_radius - 0.102f64.hypot(0.07)).abs() < 1e-12);
        let cyl = r#"<robot name="c"><link name="base_link"><collision><geometry><cylinder radius="0.25" length="0.3"/></geometry></collision></link></robot>"#;
        let f = footprint_from_str(cyl, "c.urdf", None).unwrap();
        assert_eq!((f.inscribed_radius, f.circumscribed_radius), (0.25, 0.25));
    }

    #[test]
    fn xacro_meshes_and_missing_links_are_errors() {
        let x = "<robot name=\"r\"><!-- $(find x) -->\n  <link name=\"${namespace}base_link\"/>\n</robot>";
        let e = footprint_from_str(x, "x.urdf", None).unwrap_err();
        assert_eq!((e.line, e.column), (2, 15), "{e}");
        assert!(e.message.contains("${namespace}"), "{e}");
        let mesh = r#"<robot name="m"><link name="base_link"><collision><geometry><mesh filename="package://a/b.stl"/></geometry></collision></link></robot>"#;
        assert!(footprint_from_str(mesh, "m.urdf", None).unwrap_err().message.contains("mesh"));
        let e = footprint_from_str(BOX, "r.urdf", Some("wheel")).unwrap_err();
        assert!(e.message.contains("no link 'wheel'"), "{e}");
        assert!(footprint_from_str("<robot", "bad.urdf", None).is_err());
    }

    /// Gazebo blocks, `<surface>` in a collision and unknown attributes are ignored, as urdfdom
    /// ignores them; malformed XML names its line and column.
    #[test]
    fn what_urdfdom_ignores_is_ignored() {
        let gazebo = r#"<?xml version="1.0"?>
<robot name="g">
  <link name="base_link">
    <collision name="c" extra="1">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.2" length="0.1"/></geometry>
      <surface><friction><ode><mu>10</mu></ode></friction></surface>
    </collision>
    <sensor name="lidar"><ray/></sensor>
  </link>
  <gazebo reference="base_link"><material>Gazebo/Grey</material></gazebo>
  <transmission name="t"><type>x</type></transmission>
</robot>"#;
        let f = footprint_from_str(gazebo, "g.urdf", None).unwrap();
        assert_eq!(f.inscribed_radius, 0.2);
        let e = footprint_from_str("<robot name=\"r\">\n  <link name=\"a\">\n  </robot>", "bad.urdf", None)
            .unwrap_err();
        assert!(e.message.contains("well-formed"), "{e}");
        assert_eq!(e.line, 3, "{e}");
        assert!(e.to_string().starts_with("bad.urdf:3:"), "{e}");
    }
}
