//! `/robot_description`: the URDF text of the robot the run simulated. It is the file's
//! own text, byte for byte, but for two edits that make it the model *as loaded*:
//!
//! - the links `robot.remove_bodies` removed (the Sawyer's `head` and its subtree, by
//!   default) and the joints leading to them are cut out, so a viewer draws the robot
//!   that ran and finds a `/tf` frame for every link it draws (a verbatim text had the
//!   head drawn nowhere, and a missing-transform warning for each of its links);
//! - each `<mesh filename="...">` the model resolves (`package://`, relative or absolute)
//!   names the file it found as a `file://` URL, which Foxglove and RViz open without a
//!   package path set up. A name it cannot resolve is kept as written.
//!
//! Everything else (comments, `<gazebo>`, `<transmission>`, formatting) is kept as is.

use std::collections::HashSet;

use dynamics::Model;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// A cut or a replacement of `text[start..end]`.
struct Edit {
    start: usize,
    end: usize,
    with: String,
}

/// The `robot`'s top-level element being read, from its `<` on.
struct Open {
    start: usize,
    kind: Kind,
    depth: usize,
}

#[derive(PartialEq)]
enum Kind {
    Link,
    Joint,
}

fn name_of(e: &BytesStart) -> Option<String> {
    e.try_get_attribute("name")
        .ok()
        .flatten()
        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
}

/// `text` (the URDF `model` was loaded from) edited as the module says. Text that does
/// not parse as XML is returned whole (the model was loaded from it, so it does).
pub fn robot_description(text: &str, model: &Model) -> String {
    let links: HashSet<&str> = model.links().iter().map(|l| l.name.as_str()).collect();
    let joints: HashSet<&str> = model.all_joints().iter().map(|j| j.name.as_str()).collect();
    let mut edits: Vec<Edit> = Vec::new();
    let mut reader = Reader::from_str(text);
    let mut depth = 0usize;
    let mut open: Option<Open> = None;
    loop {
        let start = reader.buffer_position() as usize;
        let event = match reader.read_event() {
            Ok(Event::Eof) | Err(_) => break,
            Ok(e) => e,
        };
        let end = reader.buffer_position() as usize;
        let (element, empty) = match &event {
            Event::Start(e) => (Some(e), false),
            Event::Empty(e) => (Some(e), true),
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                if let Some(o) = open.take_if(|o| o.depth == depth) {
                    close(text, &o, end, &links, &joints, &mut edits);
                }
                continue;
            }
            _ => (None, false),
        };
        let Some(e) = element else { continue };
        if depth == 1 && open.is_none() {
            let kind = match e.name().as_ref() {
                b"link" => Some(Kind::Link),
                b"joint" => Some(Kind::Joint),
                _ => None,
            };
            if let Some(kind) = kind {
                let o = Open { start, kind, depth };
                if empty {
                    close(text, &o, end, &links, &joints, &mut edits);
                } else {
                    open = Some(o);
                }
            }
        }
        if e.name().as_ref() == b"mesh" {
            if let Some(edit) = mesh_url(text, start, end, e, model) {
                edits.push(edit);
            }
        }
        if !empty {
            depth += 1;
        }
    }
    apply(text, edits)
}

/// The element `o` ends at `end`: cut out (with its line, when it is alone on it) if the
/// model has no link or joint of its name.
fn close(
    text: &str,
    o: &Open,
    end: usize,
    links: &HashSet<&str>,
    joints: &HashSet<&str>,
    edits: &mut Vec<Edit>,
) {
    let mut reader = Reader::from_str(&text[o.start..end]);
    let name = match reader.read_event() {
        Ok(Event::Start(e) | Event::Empty(e)) => name_of(&e),
        _ => None,
    };
    let kept = match (&o.kind, name.as_deref()) {
        (Kind::Link, Some(n)) => links.contains(n),
        (Kind::Joint, Some(n)) => joints.contains(n),
        (_, None) => true,
    };
    if kept {
        return;
    }
    // Drop edits inside the cut (a mesh of a removed link).
    edits.retain(|e| e.end <= o.start || e.start >= end);
    let line_start = text[..o.start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[end..].find('\n').map_or(text.len(), |i| end + i + 1);
    let alone =
        text[line_start..o.start].trim().is_empty() && text[end..line_end].trim().is_empty();
    let (start, end) = if alone {
        (line_start, line_end)
    } else {
        (o.start, end)
    };
    edits.push(Edit {
        start,
        end,
        with: String::new(),
    });
}

/// The edit giving the `filename` of the `<mesh>` at `text[start..end]` as a `file://` URL
/// of the file the model resolves it to.
fn mesh_url(text: &str, start: usize, end: usize, e: &BytesStart, model: &Model) -> Option<Edit> {
    let name = e.try_get_attribute("filename").ok()??;
    let value = name.unescape_value().ok()?;
    let path = model.resolve_mesh(&value).ok()?;
    let path = std::fs::canonicalize(&path).unwrap_or(path);
    let raw = std::str::from_utf8(&name.value).ok()?;
    // The attribute's value in the element's text: after `filename`, `=` and a quote.
    let element = &text[start..end];
    let at = element.find("filename")?;
    let rest = &element[at + "filename".len()..];
    let eq = rest.find('=')?;
    let after = &rest[eq + 1..];
    let quote_at = after.find(['"', '\''])?;
    let value_start = start + at + "filename".len() + eq + 1 + quote_at + 1;
    if !text[value_start..].starts_with(raw) {
        return None;
    }
    let url = format!("file://{}", path.display());
    Some(Edit {
        start: value_start,
        end: value_start + raw.len(),
        with: quick_xml::escape::escape(&url).into_owned(),
    })
}

fn apply(text: &str, mut edits: Vec<Edit>) -> String {
    edits.sort_by_key(|e| e.start);
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for e in edits {
        if e.start < at {
            continue;
        }
        out.push_str(&text[at..e.start]);
        out.push_str(&e.with);
        at = e.end;
    }
    out.push_str(&text[at..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = r#"<?xml version="1.0"?>
<!-- a comment kept -->
<robot name="r">
  <link name="base"/>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="head">
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
  </link>
  <joint name="head_pan" type="fixed"><parent link="arm"/><child link="head"/></joint>
  <gazebo reference="head"/>
</robot>
"#;

    #[test]
    fn removed_bodies_are_cut_and_the_rest_is_kept_verbatim() {
        let mut model = Model::from_urdf_str(URDF, "t.urdf", None).unwrap();
        // Unedited, the text comes back as it is.
        assert_eq!(robot_description(URDF, &model), URDF);
        model.remove_body("head").unwrap();
        let out = robot_description(URDF, &model);
        let expected = URDF
            .replace(
                "  <link name=\"head\">\n    <visual><geometry><box size=\"0.1 0.1 0.1\"/></geometry></visual>\n  </link>\n",
                "",
            )
            .replace(
                "  <joint name=\"head_pan\" type=\"fixed\"><parent link=\"arm\"/><child link=\"head\"/></joint>\n",
                "",
            );
        assert_ne!(expected, URDF);
        assert_eq!(out, expected);
        // What is left loads as the model that ran.
        let again = Model::from_urdf_str(&out, "t.urdf", None).unwrap();
        assert_eq!(again.links().len(), model.links().len());
        assert_eq!(again.all_joints().len(), model.all_joints().len());
    }

    #[test]
    fn a_mesh_the_model_resolves_is_named_by_its_file_url() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("meshes")).unwrap();
        std::fs::write(dir.path().join("meshes/a b.stl"), b"").unwrap();
        let text = URDF.replace(
            "<box size=\"0.1 0.1 0.1\"/>",
            "<mesh filename=\"meshes/a b.stl\" scale=\"1 1 1\"/></geometry></visual>\
             <visual><geometry><mesh filename='nowhere.stl'/>",
        );
        let urdf = dir.path().join("r.urdf");
        let model = Model::from_urdf_str(
            &text,
            &urdf.to_string_lossy(),
            Some(dir.path().to_path_buf()),
        )
        .unwrap();
        let out = robot_description(&text, &model);
        let file = std::fs::canonicalize(dir.path().join("meshes/a b.stl")).unwrap();
        assert!(
            out.contains(&format!(
                "<mesh filename=\"file://{}\" scale=\"1 1 1\"/>",
                file.display()
            )),
            "{out}"
        );
        assert!(out.contains("<mesh filename='nowhere.stl'/>"), "{out}");
    }
}
