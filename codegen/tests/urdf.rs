//! Reading URDF robots (`urdf:` in a declaration): the tree, its order, its names and
//! parameters, and every problem with the file as an error at the path literal that
//! names its line.

use std::path::PathBuf;
use std::str::FromStr;

use proc_macro2::TokenStream;
use vsc_codegen::spec::{Dynamics, Joint, PlantSpec};

/// A two-link arm with a branch, in the form the cases below alter.
const ARM: &str = r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <axis xyz="0 2 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="zeta" type="prismatic">
    <parent link="upper"/>
    <child link="slider"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" effort="10" velocity="1"/>
  </joint>
  <link name="slider">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="alpha" type="continuous">
    <parent link="upper"/>
    <child link="wheel"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="slider"/>
    <child link="tool"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
"#;

/// Writes `urdf` to a file of its own and returns its absolute path.
fn file(name: &str, urdf: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vsc-urdf-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("the temporary directory is writable");
    let path = dir.join(format!("{name}.urdf"));
    std::fs::write(&path, urdf).expect("the URDF is written");
    path
}

/// The declaration `struct P { urdf: "<path>", <fields> }`, parsed and checked.
fn declare(path: &str, fields: &str) -> syn::Result<PlantSpec> {
    let source = format!("pub struct P {{\n    urdf: {path:?},\n    {fields}\n}}");
    let spec = vsc_codegen::parse(TokenStream::from_str(&source).expect("tokens"))?;
    vsc_codegen::check(&spec)?;
    Ok(spec)
}

/// The error of declaring `urdf` (as a file) with `fields`, which must point at the
/// path literal (line 2, column 10 of the declaration).
fn error(name: &str, urdf: &str, fields: &str) -> String {
    let path = file(name, urdf);
    let error = declare(&path.display().to_string(), fields).expect_err("the declaration fails");
    let start = error.span().start();
    assert_eq!(
        (start.line, start.column),
        (2, 10),
        "{error} points at the path"
    );
    error.to_string()
}

#[test]
fn tree_order_names_and_parameters() {
    let path = file("arm", ARM);
    let spec = declare(&path.display().to_string(), "constraint: [tool.z],").expect("it declares");
    let names = |v: &[proc_macro2::Ident]| v.iter().map(ToString::to_string).collect::<Vec<_>>();
    // Depth-first, children in file order: `zeta` before `alpha` (Pinocchio would
    // take `alpha` first: it orders siblings by name).
    assert_eq!(
        names(&spec.coordinates.value),
        ["shoulder", "zeta", "alpha"]
    );
    assert_eq!(
        names(&spec.velocities.value),
        ["dshoulder", "dzeta", "dalpha"]
    );
    let parameters: Vec<(String, f64)> = spec
        .parameters
        .value
        .iter()
        .map(|p| (p.name.to_string(), p.nominal))
        .collect();
    let expected = [
        ("upper_mass", 1.5),
        ("slider_mass", 0.5),
        ("wheel_mass", 0.2),
    ];
    assert_eq!(parameters, expected.map(|(n, m)| (n.to_string(), m)));
    let Dynamics::Robot { robot, gravity, .. } = &spec.dynamics else {
        panic!("a URDF plant");
    };
    assert_eq!(*gravity, [0.0, 0.0, -9.81]);
    let bodies: Vec<(&str, Option<usize>, Joint)> = robot
        .value
        .bodies
        .iter()
        .map(|b| (b.name.as_str(), b.parent, b.joint))
        .collect();
    assert_eq!(
        bodies,
        [
            ("base", None, Joint::Fixed),
            ("upper", Some(0), Joint::Revolute(0)),
            ("slider", Some(1), Joint::Prismatic(1)),
            ("tool", Some(2), Joint::Fixed),
            ("wheel", Some(1), Joint::Revolute(2)),
        ]
    );
    // The axis is normalised; a massless link has no inertial.
    assert_eq!(robot.value.bodies[1].axis, [0.0, 1.0, 0.0]);
    assert!(robot.value.bodies[3].inertial.is_none());
}

#[test]
fn renamed_coordinates_and_gravity() {
    let path = file("renamed", ARM);
    let spec = declare(
        &path.display().to_string(),
        "coordinates: [a, b, c], gravity: [0.0, -9.81, 0.0], constraint: [tool.x - 1.0],",
    )
    .expect("it declares");
    let velocities: Vec<String> = spec
        .velocities
        .value
        .iter()
        .map(ToString::to_string)
        .collect();
    assert_eq!(velocities, ["da", "db", "dc"]);
    let Dynamics::Robot { gravity, .. } = spec.dynamics else {
        panic!("a URDF plant");
    };
    assert_eq!(gravity, [0.0, -9.81, 0.0]);
}

#[test]
fn missing_file() {
    let source = "pub struct P {\n    urdf: \"no/such/robot.urdf\",\n    constraint: [tool.z],\n}";
    let error = vsc_codegen::parse(TokenStream::from_str(source).expect("tokens"))
        .expect_err("the file is missing");
    let start = error.span().start();
    assert_eq!((start.line, start.column), (2, 10));
    let message = error.to_string();
    assert!(
        message.starts_with("cannot read the URDF file `no/such/robot.urdf` (")
            && message.contains("relative to the declaring crate's directory (CARGO_MANIFEST_DIR)"),
        "{message}"
    );
}

#[test]
fn xml_error_names_the_line() {
    let broken = ARM.replace("<link name=\"wheel\">", "<link name=\"wheel\"");
    let message = error("broken", &broken, "constraint: [tool.z],");
    assert!(
        message.contains("is not a valid URDF") && message.contains("Line: 38"),
        "{message}"
    );
}

#[test]
fn unsupported_joints() {
    for kind in ["floating", "planar"] {
        let urdf = ARM.replace(
            r#"name="zeta" type="prismatic""#,
            &format!(r#"name="zeta" type="{kind}""#),
        );
        let message = error(kind, &urdf, "constraint: [tool.z],");
        assert!(
            message.contains(&format!(":17: joint `zeta` is {kind}; vsc supports revolute, continuous, prismatic and fixed joints")),
            "{message}"
        );
    }
}

#[test]
fn names_that_are_not_identifiers() {
    // A massive link's name becomes a parameter name.
    let urdf = ARM.replace("\"slider\"", "\"slider-2\"");
    let message = error("dash", &urdf, "constraint: [tool.z],");
    assert!(
        message.contains(":24: the link name `slider-2` is not a Rust identifier, and its mass becomes the parameter `slider-2_mass`")
            && message.contains("(for example `slider_2`)"),
        "{message}"
    );
    // A movable joint's name becomes a coordinate's, unless `coordinates` renames it.
    let urdf = ARM.replace("\"alpha\"", "\"type\"");
    let message = error("keyword", &urdf, "constraint: [tool.z],");
    assert!(
        message.contains(":30: the joint name `type` is not a Rust identifier, and it names a coordinate; rename it in the URDF"),
        "{message}"
    );
    let path = file("keyword", &urdf);
    declare(
        &path.display().to_string(),
        "coordinates: [a, b, c], constraint: [tool.z],",
    )
    .expect("renamed coordinates need no joint names");
    let urdf = ARM.replace("\"alpha\"", "\"r#alpha\"");
    let message = error("raw", &urdf, "constraint: [tool.z],");
    assert!(
        message.contains("the joint name `r#alpha` is not a Rust identifier"),
        "{message}"
    );
    // Fixed joints and massless links need no Rust name (UR's `base_link-base_fixed_joint`).
    let urdf = ARM
        .replace("\"tool_mount\"", "\"slider-tool_fixed_joint\"")
        .replace("\"base\"", "\"base-link\"");
    let path = file("fixed_names", &urdf);
    declare(&path.display().to_string(), "constraint: [tool.z],")
        .expect("only used names must be identifiers");
}

#[test]
fn unsupported_elements() {
    let urdf = ARM.replace(
        "<axis xyz=\"1 0 0\"/>",
        "<axis xyz=\"1 0 0\"/>\n    <mimic joint=\"shoulder\" multiplier=\"1\"/>",
    );
    let message = error("mimic", &urdf, "constraint: [tool.z],");
    assert!(
        message.contains(":17: joint `zeta` mimics another joint; vsc does not support `<mimic>`"),
        "{message}"
    );
    let urdf = ARM.replace(
        "<origin xyz=\"1 0 0\" rpy=\"0 0 0\"/>",
        "<origin xyz=\"1 0 inf\" rpy=\"0 0 0\"/>",
    );
    let message = error("infinite", &urdf, "constraint: [tool.z],");
    assert!(
        message.contains(":17: joint `zeta` has a number that is not finite"),
        "{message}"
    );
}

#[test]
fn duplicate_names() {
    let urdf = ARM.replace(
        "<link name=\"tool\"/>",
        "<link name=\"tool\"/>\n  <link name=\"wheel\"/>",
    );
    let message = error("duplicate_link", &urdf, "constraint: [tool.z],");
    assert!(message.contains("two links are named `wheel`"), "{message}");
    let urdf = ARM.replace("name=\"alpha\"", "name=\"zeta\"");
    let message = error("duplicate_joint", &urdf, "constraint: [tool.z],");
    assert!(
        message.contains(":17: two joints are named `zeta`"),
        "{message}"
    );
}

#[test]
fn bad_mass_properties() {
    let urdf = ARM.replace("<mass value=\"1.5\"/>", "<mass value=\"-1.5\"/>");
    let message = error("negative_mass", &urdf, "constraint: [tool.z],");
    assert!(
        message.contains(":10: link `upper` has mass -1.5; a link's mass must be positive"),
        "{message}"
    );
    let urdf = ARM.replace(
        "iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"",
        "iyy=\"-0.1\" iyz=\"0\" izz=\"0.1\"",
    );
    let message = error("indefinite", &urdf, "constraint: [tool.z],");
    assert!(
        message.contains("the inertia tensor of link `upper`")
            && message.contains("has a negative principal moment"),
        "{message}"
    );
    // A point mass (zero rotational inertia) and a thin rod are real bodies.
    let urdf = ARM
        .replace(
            "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"",
            "ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"",
        )
        .replace(
            "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"",
            "ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"",
        );
    let path = file("point_mass", &urdf);
    declare(&path.display().to_string(), "constraint: [tool.z],")
        .expect("a point mass and a rod are accepted");
    // Rotated: the triangle inequality holds in principal axes, not entry by entry.
    let urdf = ARM.replace(
        "ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.002\"",
        "ixx=\"0.0015\" ixy=\"0.0005\" ixz=\"0\" iyy=\"0.0015\" iyz=\"0\" izz=\"0.001\"",
    );
    let path = file("rotated_flat", &urdf);
    declare(&path.display().to_string(), "constraint: [tool.z],")
        .expect("a rotated flat disc is accepted");
    let urdf = ARM.replace(
        "ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.002\"",
        "ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.003\"",
    );
    let message = error("triangle", &urdf, "constraint: [tool.z],");
    assert!(
        message.contains("the inertia tensor of link `wheel` violates the triangle inequality"),
        "{message}"
    );
}

#[test]
fn not_one_tree() {
    let urdf = ARM.replace(
        "<link name=\"tool\"/>",
        "<link name=\"tool\"/>\n  <link name=\"stray\"/>",
    );
    let message = error("two_roots", &urdf, "constraint: [tool.z],");
    assert!(
        message.contains("links `base` and `stray` both have no parent joint"),
        "{message}"
    );
}

#[test]
fn frames_and_fields() {
    let path = file("fields", ARM);
    let path = path.display().to_string();
    let message = |fields: &str| declare(&path, fields).expect_err("it fails").to_string();
    assert_eq!(
        message("constraint: [hand.z],"),
        "unknown link `hand` in `constraint`; the URDF's links are base, upper, slider, tool, wheel"
    );
    assert!(
        message("constraint: [tool.w],").starts_with("unsupported field access in `constraint`")
    );
    assert!(message("coordinates: [a, b], constraint: [tool.z],").starts_with(
        "`coordinates` renames the URDF's movable joints in order, and it has 2 names for 3 joints (shoulder, zeta, alpha)"
    ));
    assert!(
        message("inertia: [[1.0]], constraint: [tool.z],")
            .starts_with("`inertia` cannot be used with `urdf`")
    );
    let without = "pub struct P { coordinates: [x, y], velocities: [dx, dy], kinetic: 0.5 * (dx * dx + dy * dy), potential: 0.0, constraint: [tool.z] }";
    let spec =
        vsc_codegen::parse(TokenStream::from_str(without).expect("tokens")).expect("it parses");
    let error = vsc_codegen::check(&spec).expect_err("frames need a URDF");
    assert!(
        error
            .to_string()
            .starts_with("`tool.z` reads a frame of a URDF link, but `P` declares no `urdf`"),
        "{error}"
    );
}

#[test]
fn a_joint_that_moves_no_mass() {
    // Without the wheel's mass nothing moves with `alpha`: M is singular.
    let urdf = ARM.replace(
        "<mass value=\"0.2\"/>\n      <inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.002\"/>",
        "<mass value=\"0\"/>\n      <inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>",
    );
    let path = file("massless_wheel", &urdf);
    let spec = declare(&path.display().to_string(), "constraint: [tool.z - 0.1],")
        .expect("the declaration is well formed");
    let error =
        vsc_codegen::derive(&spec, &vsc_codegen::Settings::from_env()).expect_err("M is singular");
    let start = error.span().start();
    assert_eq!(
        (start.line, start.column),
        (2, 10),
        "{error} points at the path"
    );
    assert!(
        error
            .to_string()
            .starts_with("the inertia ∂²T/∂q'² of `urdf` is not positive definite")
            && error
                .to_string()
                .contains("the coordinate `alpha` moves no mass"),
        "{error}"
    );
}
