//! The `ros2msg` schemas of the messages in `log.mcap`: each the message's own definition
//! and then every definition it depends on, each after a line of 80 `=` and a
//! `MSG: pkg/Type` line, as rosbag2 writes them into its MCAP files, so a reader decodes
//! our messages with no ROS installation (mcap-ros2-support, Foxglove).
//!
//! `safetrack_msgs/Signals` and `Verdicts` are our own; the others are ROS 2's.
//! The definitions are those of ROS 2 Jazzy (the current long-term release; `Marker` gained
//! its texture and mesh-file fields in Iron), comments and constants trimmed except where
//! they name a value we write. Types are spelled with their package everywhere, so a
//! reader need not resolve names relative to the package.

/// Every definition a schema may need, by full name.
const DEFINITIONS: [(&str, &str); 23] = [
    ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"),
    ("builtin_interfaces/Duration", "int32 sec\nuint32 nanosec\n"),
    (
        "std_msgs/Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n",
    ),
    ("std_msgs/String", "string data\n"),
    ("std_msgs/Float64", "float64 data\n"),
    (
        "std_msgs/ColorRGBA",
        "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
    ),
    (
        "sensor_msgs/JointState",
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n\
         float64[] effort\n",
    ),
    (
        "sensor_msgs/CompressedImage",
        "std_msgs/Header header\nstring format\nuint8[] data\n",
    ),
    ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"),
    (
        "geometry_msgs/Quaternion",
        "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
    ),
    (
        "geometry_msgs/Pose",
        "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
    ),
    (
        "geometry_msgs/Transform",
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    ),
    (
        "geometry_msgs/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
    ),
    (
        "geometry_msgs/Wrench",
        "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n",
    ),
    (
        "geometry_msgs/WrenchStamped",
        "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n",
    ),
    (
        "tf2_msgs/TFMessage",
        "geometry_msgs/TransformStamped[] transforms\n",
    ),
    // Ours: the loop's signals (mcap_log::SIGNAL_FIELDS says each one's unit).
    (
        "safetrack_msgs/Signals",
        "std_msgs/Header header\nfloat64 s\nfloat64 fs\nfloat64 normal_force\n\
         float64 tau_ext_norm\nfloat64 tau_low\nfloat64 tau_stop\n",
    ),
    // Ours: the ISO/TS 15066 verdict so far (docs/guide/mcap.md). Forces in N; a limit
    // the region has not is NaN.
    (
        "safetrack_msgs/Verdicts",
        "std_msgs/Header header\nstring overall\nsafetrack_msgs/ObstacleVerdict[] obstacles\n",
    ),
    (
        "safetrack_msgs/ObstacleVerdict",
        "string name\nstring region\nstring verdict\nfloat64 peak_contact_force\n\
         float64 max_mean_contact_force_0_5s\nfloat64 transient_limit\n\
         float64 quasi_static_limit\n",
    ),
    ("visualization_msgs/UVCoordinate", "float32 u\nfloat32 v\n"),
    (
        "visualization_msgs/MeshFile",
        "string filename\nuint8[] data\n",
    ),
    (
        "visualization_msgs/Marker",
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 ADD=0\n\
         int32 DELETE=2\nint32 DELETEALL=3\n\
         std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n\
         geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n\
         builtin_interfaces/Duration lifetime\nbool frame_locked\n\
         geometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\n\
         string texture_resource\nsensor_msgs/CompressedImage texture\n\
         visualization_msgs/UVCoordinate[] uv_coordinates\nstring text\n\
         string mesh_resource\nvisualization_msgs/MeshFile mesh_file\n\
         bool mesh_use_embedded_materials\n",
    ),
];

/// `visualization_msgs/MarkerArray` is defined on its own: it is the one message that
/// `DEFINITIONS` does not need to hold as a dependency.
const MARKER_ARRAY: &str = "visualization_msgs/Marker[] markers\n";

/// The separator rosbag2 puts between concatenated definitions.
const SEPARATOR: &str =
    "================================================================================\n";

fn definition(name: &str) -> &'static str {
    if name == "visualization_msgs/MarkerArray" {
        return MARKER_ARRAY;
    }
    DEFINITIONS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, d)| *d)
        .unwrap_or_else(|| panic!("no definition of {name}"))
}

/// The complex field types a definition names (`pkg/Type`, arrays included), in order.
fn dependencies(text: &str) -> impl DoubleEndedIterator<Item = &str> {
    text.lines().filter_map(|l| {
        let ty = l.split_whitespace().next()?;
        let ty = ty.split('[').next()?;
        ty.contains('/').then_some(ty)
    })
}

/// The schema of the message `name` (`pkg/msg/Type`, the MCAP schema name): its definition,
/// then each definition it needs, depth first, each once.
pub fn schema(name: &str) -> String {
    let short = name.replacen("/msg/", "/", 1);
    let mut text = definition(&short).to_string();
    let mut seen = vec![short.clone()];
    let mut todo: Vec<String> = dependencies(definition(&short))
        .rev()
        .map(String::from)
        .collect();
    while let Some(dep) = todo.pop() {
        if seen.contains(&dep) {
            continue;
        }
        let d = definition(&dep);
        text.push_str(SEPARATOR);
        text.push_str(&format!("MSG: {dep}\n"));
        text.push_str(d);
        todo.extend(dependencies(d).rev().map(String::from));
        seen.push(dep);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_schema_appends_each_dependency_once() {
        let s = schema("sensor_msgs/msg/JointState");
        assert!(
            s.starts_with("std_msgs/Header header\nstring[] name\n"),
            "{s}"
        );
        assert_eq!(s.matches("MSG: std_msgs/Header\n").count(), 1);
        assert_eq!(s.matches("MSG: builtin_interfaces/Time\n").count(), 1);
        assert_eq!(s.matches(SEPARATOR).count(), 2);
        let tf = schema("tf2_msgs/msg/TFMessage");
        for dep in [
            "geometry_msgs/TransformStamped",
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "geometry_msgs/Transform",
            "geometry_msgs/Vector3",
            "geometry_msgs/Quaternion",
        ] {
            assert_eq!(tf.matches(&format!("MSG: {dep}\n")).count(), 1, "{dep}");
        }
        let m = schema("visualization_msgs/msg/MarkerArray");
        assert!(m.contains("MSG: visualization_msgs/MeshFile\n"));
        assert!(m.contains("MSG: sensor_msgs/CompressedImage\n"));
        assert_eq!(schema("std_msgs/msg/Float64"), "float64 data\n");
    }
}
