//! A streaming pass over URDF text before `urdf-rs` sees it.
//!
//! `urdf-rs` builds a full RustyXML tree first (about 1.2 KB of heap per element, whatever
//! the element: 330 MB for a 4.8 MB file of `<visual>` elements), formats it back to text
//! and parses that again with serde-xml-rs; RustyXML's `Display`, `Drop` and urdf-rs' own
//! walk recurse once per nesting level, so 12 000 nested elements overflow the stack. This
//! pass (quick-xml's pull reader: no tree, no recursion, memory independent of the input)
//! refuses such input first, with a cap on the nesting depth and on the number of elements
//! and attributes, so that urdf-rs' memory stays bounded (~1.2 KB × [`MAX_NODES`]).
//!
//! It also checks what urdf-rs lets through silently: a second `<robot>`, text outside it,
//! links and joints without a name, numbers that are not numbers (urdf-rs drops tokens of
//! a vector it cannot parse: `xyz="0 ${a} 1"` reads as `0 1`... and then errs or not), and
//! non-finite joint limits (which urdf-rs reads as "no limit" for URDF 1.2 files).

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::error::{clip, clip_quotes, ErrorKind, ModelError};

/// Largest URDF text accepted (bytes). The Sawyer is 19 KB.
pub(crate) const MAX_BYTES: u64 = 64 << 20;
/// Deepest element nesting accepted. A URDF needs five levels (robot, link, visual,
/// geometry, box); the cap leaves room for `<gazebo>` extensions and keeps every recursive
/// walk inside urdf-rs far from the stack's end.
pub(crate) const MAX_DEPTH: usize = 256;
/// Most elements (plus comments, CDATA and processing instructions) accepted: ~250 Sawyers.
/// Bounds urdf-rs' tree at about 120 MB.
pub(crate) const MAX_NODES: usize = 100_000;
/// Most attributes accepted (RustyXML keeps each in a hash map entry of three strings).
pub(crate) const MAX_ATTRIBUTES: usize = 400_000;

/// The elements whose place in the tree decides which attributes are numbers.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Tag {
    Robot,
    Link,
    Joint,
    Material,
    Inertial,
    Visual,
    Collision,
    Geometry,
    Other,
}

/// How an attribute is checked: `count` numbers (1 for a scalar); `finite` when NaN and
/// infinities are refused here (the inertial values are checked later, with the mass).
struct NumAttr {
    name: &'static str,
    count: usize,
    finite: bool,
}

const fn num(name: &'static str, count: usize, finite: bool) -> NumAttr {
    NumAttr {
        name,
        count,
        finite,
    }
}

const ORIGIN: &[NumAttr] = &[num("xyz", 3, true), num("rpy", 3, true)];
const AXIS: &[NumAttr] = &[num("xyz", 3, true)];
const LIMIT: &[NumAttr] = &[
    num("lower", 1, true),
    num("upper", 1, true),
    num("effort", 1, true),
    num("velocity", 1, true),
];
const DYNAMICS: &[NumAttr] = &[num("damping", 1, true), num("friction", 1, true)];
const MIMIC: &[NumAttr] = &[num("multiplier", 1, true), num("offset", 1, true)];
const MASS: &[NumAttr] = &[num("value", 1, false)];
const INERTIA: &[NumAttr] = &[
    num("ixx", 1, false),
    num("ixy", 1, false),
    num("ixz", 1, false),
    num("iyy", 1, false),
    num("iyz", 1, false),
    num("izz", 1, false),
];
const BOX: &[NumAttr] = &[num("size", 3, true)];
const ROUND: &[NumAttr] = &[num("radius", 1, true), num("length", 1, true)];
const SPHERE: &[NumAttr] = &[num("radius", 1, true)];
const MESH: &[NumAttr] = &[num("scale", 3, true)];
const COLOR: &[NumAttr] = &[num("rgba", 4, true)];

/// The numeric attributes of element `name` under `parent` (inside a link, joint or
/// material; elements of `<gazebo>` and other extensions are not checked).
fn numeric_attrs(parent: Tag, name: &[u8]) -> &'static [NumAttr] {
    match (parent, name) {
        (Tag::Joint | Tag::Inertial | Tag::Visual | Tag::Collision, b"origin") => ORIGIN,
        (Tag::Joint, b"axis") => AXIS,
        (Tag::Joint, b"limit") => LIMIT,
        (Tag::Joint, b"dynamics") => DYNAMICS,
        (Tag::Joint, b"mimic") => MIMIC,
        (Tag::Inertial, b"mass") => MASS,
        (Tag::Inertial, b"inertia") => INERTIA,
        (Tag::Geometry, b"box") => BOX,
        (Tag::Geometry, b"cylinder" | b"capsule") => ROUND,
        (Tag::Geometry, b"sphere") => SPHERE,
        (Tag::Geometry, b"mesh") => MESH,
        (Tag::Material, b"color") => COLOR,
        _ => &[],
    }
}

fn tag_of(parent: Option<Tag>, name: &[u8]) -> Tag {
    match (parent, name) {
        (None, b"robot") => Tag::Robot,
        (Some(Tag::Robot), b"link") => Tag::Link,
        (Some(Tag::Robot), b"joint") => Tag::Joint,
        (Some(Tag::Robot | Tag::Visual), b"material") => Tag::Material,
        (Some(Tag::Link), b"inertial") => Tag::Inertial,
        (Some(Tag::Link), b"visual") => Tag::Visual,
        (Some(Tag::Link), b"collision") => Tag::Collision,
        (Some(Tag::Visual | Tag::Collision), b"geometry") => Tag::Geometry,
        _ => Tag::Other,
    }
}

struct Scan<'a> {
    text: &'a str,
    source: &'a str,
    /// Tags of the open elements, root first.
    stack: Vec<Tag>,
    nodes: usize,
    attributes: usize,
    roots: usize,
    links: usize,
    joints: usize,
    /// The link, joint or material being read, as messages name it.
    owner: String,
}

/// Checks `text` (which starts with '<') as described in the module documentation.
pub(crate) fn scan(text: &str, source: &str) -> Result<(), ModelError> {
    let mut s = Scan {
        text,
        source,
        stack: Vec::new(),
        nodes: 0,
        attributes: 0,
        roots: 0,
        links: 0,
        joints: 0,
        owner: String::new(),
    };
    let mut reader = Reader::from_str(text);
    loop {
        let pos = reader.buffer_position();
        let event = match reader.read_event() {
            Ok(e) => e,
            Err(e) => {
                let line = s.line(reader.error_position());
                return Err(s.err(
                    ErrorKind::Xml,
                    "file",
                    format!(
                        "is not a valid URDF: {} (line {line})",
                        clip_quotes(&e.to_string())
                    ),
                ));
            }
        };
        match event {
            Event::Start(e) => {
                s.start(&e, pos)?;
            }
            Event::Empty(e) => {
                s.start(&e, pos)?;
                s.stack.pop();
            }
            Event::End(_) => {
                s.stack.pop();
            }
            Event::Text(t) if s.stack.is_empty() => {
                if let Some(i) = t.iter().position(|b| !b.is_ascii_whitespace()) {
                    return Err(s.outside(pos + i as u64));
                }
            }
            Event::GeneralRef(_) | Event::CData(_) if s.stack.is_empty() => {
                return Err(s.outside(pos));
            }
            Event::Comment(_) | Event::CData(_) | Event::PI(_) => s.count_node(pos)?,
            Event::Eof if !s.stack.is_empty() => {
                return Err(s.err(
                    ErrorKind::Xml,
                    "file",
                    format!(
                        "is not a valid URDF: it ends with {} element(s) still open",
                        s.stack.len()
                    ),
                ));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if s.roots == 0 {
        return Err(s.err(
            ErrorKind::NoRobot,
            "file",
            "has no <robot> element; a URDF describes one robot in <robot name=\"...\">".into(),
        ));
    }
    Ok(())
}

impl Scan<'_> {
    fn err(&self, kind: ErrorKind, element: &str, message: String) -> ModelError {
        ModelError::new(kind, self.source, element, message)
    }

    fn line(&self, pos: u64) -> usize {
        let end = usize::try_from(pos)
            .unwrap_or(usize::MAX)
            .min(self.text.len());
        1 + self.text.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
    }

    fn outside(&self, pos: u64) -> ModelError {
        self.err(
            ErrorKind::Xml,
            "file",
            format!(
                "has text outside the <robot> element (line {}); a URDF file holds one <robot> and nothing else",
                self.line(pos)
            ),
        )
    }

    fn count_node(&mut self, pos: u64) -> Result<(), ModelError> {
        self.nodes += 1;
        if self.nodes > MAX_NODES {
            return Err(self.err(
                ErrorKind::TooLarge,
                "file",
                format!(
                    "has more than {MAX_NODES} elements (line {}); the loader refuses more to keep its memory bounded",
                    self.line(pos)
                ),
            ));
        }
        Ok(())
    }

    fn start(&mut self, e: &BytesStart<'_>, pos: u64) -> Result<(), ModelError> {
        self.count_node(pos)?;
        let name = e.name().into_inner();
        if self.stack.len() >= MAX_DEPTH {
            return Err(self.err(
                ErrorKind::TooLarge,
                "file",
                format!(
                    "elements nest more than {MAX_DEPTH} levels deep (line {}); a URDF needs five",
                    self.line(pos)
                ),
            ));
        }
        let parent = self.stack.last().copied();
        if parent.is_none() {
            self.roots += 1;
            let shown = String::from_utf8_lossy(name);
            if self.roots > 1 {
                return Err(self.err(
                    ErrorKind::Xml,
                    "file",
                    format!(
                        "has a second top-level element <{}> (line {}); a URDF file holds one <robot>",
                        clip(&shown),
                        self.line(pos)
                    ),
                ));
            }
            if name != b"robot" {
                return Err(self.err(
                    ErrorKind::NoRobot,
                    "file",
                    format!(
                        "has no <robot> element (the top element is <{}>); a URDF describes one robot in <robot name=\"...\">",
                        clip(&shown)
                    ),
                ));
            }
        }
        let tag = tag_of(parent, name);
        self.stack.push(tag);

        let mut found: [Option<std::borrow::Cow<'_, str>>; 6] = Default::default();
        let wanted = parent.map_or(&[][..], |p| numeric_attrs(p, name));
        // Top-level links, joints and materials own what is inside them, for messages.
        let named = parent == Some(Tag::Robot) && tag != Tag::Other;
        let mut own_name = None;
        for attr in e.attributes().with_checks(false) {
            self.attributes += 1;
            if self.attributes > MAX_ATTRIBUTES {
                return Err(self.err(
                    ErrorKind::TooLarge,
                    "file",
                    format!(
                        "has more than {MAX_ATTRIBUTES} attributes (line {}); the loader refuses more to keep its memory bounded",
                        self.line(pos)
                    ),
                ));
            }
            let attr = attr.map_err(|err| self.bad_xml(&err.to_string(), pos))?;
            let key = attr.key.into_inner();
            let slot = wanted.iter().position(|w| w.name.as_bytes() == key);
            if slot.is_none() && !(named && key == b"name") {
                continue;
            }
            let value = attr
                .unescape_value()
                .map_err(|err| self.bad_xml(&err.to_string(), pos))?;
            match slot {
                Some(i) => found[i] = Some(value),
                None => own_name = Some(value),
            }
        }
        if named {
            self.name_owner(tag, own_name.as_deref(), pos)?;
        }
        for (w, value) in wanted.iter().zip(&found) {
            if let Some(value) = value {
                self.check_number(tag_name(name), w, value, pos)?;
            }
        }
        Ok(())
    }

    fn bad_xml(&self, what: &str, pos: u64) -> ModelError {
        self.err(
            ErrorKind::Xml,
            "file",
            format!(
                "is not a valid URDF: {} (line {})",
                clip_quotes(what),
                self.line(pos)
            ),
        )
    }

    /// Remembers the link, joint or material now open, for messages; links and joints need
    /// a name (frames and joint vectors are looked up by it).
    fn name_owner(&mut self, tag: Tag, name: Option<&str>, pos: u64) -> Result<(), ModelError> {
        let (what, n) = match tag {
            Tag::Link => {
                self.links += 1;
                ("link", self.links)
            }
            Tag::Joint => {
                self.joints += 1;
                ("joint", self.joints)
            }
            _ => ("material", 0),
        };
        match name {
            Some(name) if !name.trim().is_empty() => {
                self.owner = format!("{what} \"{}\"", clip(name));
                Ok(())
            }
            _ if tag == Tag::Material => {
                self.owner = "material".into();
                Ok(())
            }
            given => Err(self.err(
                ErrorKind::NoName,
                &format!("{what} #{n} (line {})", self.line(pos)),
                format!(
                    "has {} name; every {what} needs one",
                    if given.is_some() { "an empty" } else { "no" }
                ),
            )),
        }
    }

    fn check_number(
        &self,
        element: &str,
        attr: &NumAttr,
        value: &str,
        pos: u64,
    ) -> Result<(), ModelError> {
        let kind = if matches!(element, "limit" | "dynamics") {
            ErrorKind::BadLimit
        } else {
            ErrorKind::BadNumber
        };
        let fail = |message: String| {
            self.err(
                kind,
                &self.owner,
                format!("<{element}> {message} (line {})", self.line(pos)),
            )
        };
        let shown = clip(value);
        let mut count = 0;
        for token in value.split_whitespace() {
            count += 1;
            let Ok(x) = token.parse::<f64>() else {
                return Err(fail(if attr.count == 1 || token == value.trim() {
                    format!("{} is \"{shown}\", not a number", attr.name)
                } else {
                    format!(
                        "{} \"{shown}\": \"{}\" is not a number",
                        attr.name,
                        clip(token)
                    )
                }));
            };
            if attr.finite && !x.is_finite() {
                return Err(fail(if attr.count == 1 {
                    format!("{} is \"{shown}\"; it must be a finite number", attr.name)
                } else {
                    format!(
                        "{} \"{shown}\": \"{}\" is not finite; all {} numbers must be",
                        attr.name,
                        clip(token),
                        attr.count
                    )
                }));
            }
        }
        if count != attr.count {
            return Err(fail(if attr.count == 1 {
                format!("{} is \"{shown}\", not one number", attr.name)
            } else {
                format!(
                    "{} \"{shown}\" has {count} numbers; it needs {}",
                    attr.name, attr.count
                )
            }));
        }
        Ok(())
    }
}

/// The name of an element that has numeric attributes (always ASCII, from the tables).
fn tag_name(name: &[u8]) -> &str {
    std::str::from_utf8(name).unwrap_or("?")
}
