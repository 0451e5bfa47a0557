//! Mesh files of known shapes, written as text (or bytes) in each format read: what the
//! tests of every crate load (a robot with COLLADA and OBJ meshes is written on the fly,
//! none is shipped).

/// The corners of a box of full edge lengths `size` (m) centred on the origin, corner `i`
/// at (±x, ±y, ±z) by the bits of `i` (bit 0: +x, bit 1: +y, bit 2: +z).
pub fn box_corners(size: [f64; 3]) -> [[f64; 3]; 8] {
    std::array::from_fn(|i| [0, 1, 2].map(|k| if i >> k & 1 == 1 { 0.5 } else { -0.5 } * size[k]))
}

/// The box's 12 triangles (indices into [`box_corners`]), counter-clockwise from outside.
pub const BOX_TRIANGLES: [[usize; 3]; 12] = [
    [0, 2, 1],
    [1, 2, 3],
    [4, 5, 6],
    [5, 7, 6],
    [0, 1, 4],
    [1, 5, 4],
    [2, 6, 3],
    [3, 6, 7],
    [0, 4, 2],
    [2, 4, 6],
    [1, 3, 5],
    [3, 7, 5],
];

/// The box's 6 faces as quads, counter-clockwise from outside (an OBJ's polygons).
const BOX_QUADS: [[usize; 4]; 6] = [
    [0, 2, 3, 1],
    [4, 5, 7, 6],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 4, 6, 2],
    [1, 3, 7, 5],
];

/// A COLLADA 1.4.1 file of the box, its positions written in units of `unit_m` metres
/// (`<unit meter=...>`: 0.001 writes millimetres), one `<triangles>` of 12, placed by the
/// visual scene's one node.
pub fn box_collada(size: [f64; 3], unit_m: f64) -> String {
    let positions: Vec<String> = box_corners(size)
        .iter()
        .flat_map(|c| c.map(|x| format!("{}", x / unit_m)))
        .collect();
    let indices: Vec<String> = BOX_TRIANGLES
        .iter()
        .flatten()
        .map(|i| i.to_string())
        .collect();
    format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset>
    <unit name="unit" meter="{unit_m}"/>
    <up_axis>Z_UP</up_axis>
  </asset>
  <library_geometries>
    <geometry id="box-mesh" name="box">
      <mesh>
        <source id="box-positions">
          <float_array id="box-positions-array" count="24">{positions}</float_array>
          <technique_common>
            <accessor source="#box-positions-array" count="8" stride="3">
              <param name="X" type="float"/>
              <param name="Y" type="float"/>
              <param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="box-vertices">
          <input semantic="POSITION" source="#box-positions"/>
        </vertices>
        <triangles count="12">
          <input semantic="VERTEX" source="#box-vertices" offset="0"/>
          <p>{indices}</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="Scene" name="Scene">
      <node id="box" name="box">
        <instance_geometry url="#box-mesh"/>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene>
    <instance_visual_scene url="#Scene"/>
  </scene>
</COLLADA>
"##,
        positions = positions.join(" "),
        indices = indices.join(" "),
    )
}

/// A Wavefront OBJ file of the box (m): 8 `v` lines and 6 quads (`f`), which the reader
/// splits into 12 triangles. Names a material library that does not exist, as exported
/// files do: it is not read.
pub fn box_obj(size: [f64; 3]) -> String {
    let mut text = String::from("# a box\nmtllib box.mtl\no box\n");
    for c in box_corners(size) {
        text.push_str(&format!("v {} {} {}\n", c[0], c[1], c[2]));
    }
    for q in BOX_QUADS {
        let one_based: Vec<String> = q.iter().map(|i| (i + 1).to_string()).collect();
        text.push_str(&format!("f {}\n", one_based.join(" ")));
    }
    text
}

/// An ASCII STL file of the box (m).
pub fn box_stl_ascii(size: [f64; 3]) -> String {
    let c = box_corners(size);
    let mut text = String::from("solid box\n");
    for t in BOX_TRIANGLES {
        text.push_str("facet normal 0 0 0\nouter loop\n");
        for i in t {
            text.push_str(&format!("vertex {} {} {}\n", c[i][0], c[i][1], c[i][2]));
        }
        text.push_str("endloop\nendfacet\n");
    }
    text.push_str("endsolid box\n");
    text
}

/// A binary STL file of the box (m): 80-byte header, triangle count, 50 bytes a triangle.
pub fn box_stl_binary(size: [f64; 3]) -> Vec<u8> {
    let c = box_corners(size);
    let mut bytes = vec![0u8; 80];
    bytes[..10].copy_from_slice(b"binary box");
    bytes.extend_from_slice(&(BOX_TRIANGLES.len() as u32).to_le_bytes());
    for t in BOX_TRIANGLES {
        bytes.extend_from_slice(&[0u8; 12]);
        for i in t {
            for x in c[i] {
                bytes.extend_from_slice(&(x as f32).to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0u8; 2]);
    }
    bytes
}

/// Edge lengths (m) of each link box of [`write_mesh_arm`]: 0.5 m long along the link's x.
pub const ARM_LINK_BOX: [f64; 3] = [0.5, 0.06, 0.06];

/// Where [`write_mesh_arm`] put its files.
#[derive(Clone, Debug)]
pub struct MeshArm {
    /// The URDF, in a folder of its own (no package is found by searching above it).
    pub urdf: std::path::PathBuf,
    /// The folder holding package `arm_description` (its meshes/ folder has the files).
    pub packages: std::path::PathBuf,
}

/// Writes a planar two-link arm into `dir`: joints `shoulder` and `elbow` about z (so
/// gravity, along -z, loads neither), links `upper` and `fore` each a box of
/// [`ARM_LINK_BOX`] from its joint to the next (visual and collision alike), `upper`'s a
/// COLLADA file written in millimetres, `fore`'s an OBJ of quads, both named
/// `package://arm_description/meshes/...`; frame `tip` at the end of `fore`.
pub fn write_mesh_arm(dir: &std::path::Path) -> std::io::Result<MeshArm> {
    let packages = dir.join("pkgs");
    let meshes = packages.join("arm_description/meshes");
    std::fs::create_dir_all(&meshes)?;
    std::fs::write(meshes.join("upper.dae"), box_collada(ARM_LINK_BOX, 0.001))?;
    std::fs::write(meshes.join("fore.obj"), box_obj(ARM_LINK_BOX))?;
    let link = |name: &str, file: &str| {
        let mesh = format!(
            r#"<origin xyz="0.25 0 0"/><geometry><mesh filename="package://arm_description/meshes/{file}"/></geometry>"#
        );
        format!(
            r#"<link name="{name}"><inertial><origin xyz="0.25 0 0"/><mass value="1.0"/>
  <inertia ixx="0.01" iyy="0.03" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual>{mesh}</visual><collision>{mesh}</collision></link>"#
        )
    };
    let urdf = format!(
        r#"<robot name="mesh_arm">
  <link name="base"/>{}{}<link name="tip"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit effort="50" lower="-3" upper="3" velocity="5"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit effort="50" lower="-3" upper="3" velocity="5"/></joint>
  <joint name="tip_fixed" type="fixed"><parent link="fore"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
</robot>
"#,
        link("upper", "upper.dae"),
        link("fore", "fore.obj")
    );
    let urdf_dir = dir.join("urdf_only");
    std::fs::create_dir_all(&urdf_dir)?;
    let path = urdf_dir.join("mesh_arm.urdf");
    std::fs::write(&path, urdf)?;
    Ok(MeshArm {
        urdf: path,
        packages,
    })
}
