//! Every model-building error names the file, the line and the element (issue 2, item 1).

use std::path::{Path, PathBuf};

use rigid_body::{ChainSpec, ModelErrorKind, ModelOptions, RobotModel};

const GOOD_INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

/// A two-joint arm `base → l1 → l2`, with `l2_inertial` as link l2's inertial block and
/// `j2_type` as the second joint's type.
fn arm(l2_inertial: &str, j2_type: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="l1">
    {GOOD_INERTIAL}
  </link>
  <link name="l2">
    {l2_inertial}
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="j2" type="{j2_type}">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>
"#
    )
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn load(path: &Path, base: &str, tip: &str) -> Result<RobotModel, rigid_body::ModelError> {
    RobotModel::from_urdf_file(path, &ChainSpec::new(base, tip), &ModelOptions::default())
}

fn inertial(mass: &str, i: [&str; 3]) -> String {
    format!(
        r#"<inertial><mass value="{mass}"/><inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial>"#,
        i[0], i[1], i[2]
    )
}

fn expect_error(text: &str, base: &str, tip: &str, kind: ModelErrorKind, parts: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "bad_robot.urdf", text);
    let err = load(&path, base, tip).expect_err("model should be rejected");
    let msg = err.to_string();
    assert_eq!(err.kind(), kind, "{msg}");
    assert!(msg.starts_with(&path.display().to_string()), "{msg}");
    for part in parts {
        assert!(msg.contains(part), "message {msg:?} lacks {part:?}");
    }
}

#[test]
fn good_arm_loads() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "arm.urdf", &arm(GOOD_INERTIAL, "revolute"));
    let model = load(&path, "base", "l2").unwrap();
    assert_eq!(model.dof(), 2);
    assert_eq!(model.joint_names(), ["j1", "j2"]);
    assert_eq!(model.effort_limits_n_m(), [10.0, 10.0]);
}

#[test]
fn missing_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no_such_robot.urdf");
    let err = load(&path, "base", "l2").unwrap_err();
    assert_eq!(err.kind(), ModelErrorKind::Io);
    assert!(
        err.to_string()
            .starts_with(&format!("{}: cannot read URDF file", path.display())),
        "{err}"
    );
}

#[test]
fn malformed_xml_names_the_line() {
    let text = arm(GOOD_INERTIAL, "revolute").replace("<link name=\"l2\">", "<link name=\"l2\"");
    expect_error(
        &text,
        "base",
        "l2",
        ModelErrorKind::MalformedXml,
        &["bad_robot.urdf:", "malformed XML"],
    );
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "x.urdf",
        "<robot name=\"a\">\n<link name=\"b\">\n</robot>\n",
    );
    let msg = load(&path, "b", "b").unwrap_err().to_string();
    assert!(msg.contains("x.urdf:3: malformed XML"), "{msg}");
}

#[test]
fn no_path_from_base_to_tip() {
    let text = arm(GOOD_INERTIAL, "revolute");
    expect_error(
        &text,
        "base",
        "nowhere",
        ModelErrorKind::NoPath,
        &["tip link \"nowhere\" is not in the URDF"],
    );
    expect_error(
        &text,
        "l2",
        "l1",
        ModelErrorKind::NoPath,
        &["no joint path from base link \"l2\" to tip link \"l1\""],
    );
    let branch = text.replace("</robot>", "<link name=\"side\"/><joint name=\"js\" type=\"fixed\"><parent link=\"base\"/><child link=\"side\"/></joint></robot>");
    expect_error(
        &branch,
        "side",
        "l2",
        ModelErrorKind::NoPath,
        &["no joint path"],
    );
}

#[test]
fn moving_link_without_inertial() {
    expect_error(
        &arm("", "revolute"),
        "base",
        "l2",
        ModelErrorKind::MissingInertial,
        &[
            "bad_robot.urdf:8: link \"l2\"",
            "moved by joint \"j2\"",
            "no <inertial>",
        ],
    );
}

#[test]
fn massless_frame_link_with_mass_attached_is_fine() {
    // l2 has no inertial, but a fixed child carries mass: that is a frame link, not an error.
    let text = arm("", "revolute").replace(
        "</robot>",
        &format!("<link name=\"tool\">{GOOD_INERTIAL}</link><joint name=\"jt\" type=\"fixed\"><parent link=\"l2\"/><child link=\"tool\"/><origin xyz=\"0 0 0.05\"/></joint></robot>"),
    );
    let dir = tempfile::tempdir().unwrap();
    let model = load(&write(dir.path(), "arm.urdf", &text), "base", "l2").unwrap();
    let body = model.body_inertias()[1];
    assert!((body.mass_kg - 1.0).abs() < 1e-15);
    assert!((body.com_m - rigid_body::nalgebra::Vector3::new(0.0, 0.0, 0.15)).norm() < 1e-15);
}

#[test]
fn non_positive_mass() {
    for mass in ["0", "-1.5"] {
        expect_error(
            &arm(&inertial(mass, ["0.01", "0.01", "0.01"]), "revolute"),
            "base",
            "l2",
            ModelErrorKind::NonPositiveMass,
            &[
                "bad_robot.urdf:8: link \"l2\"",
                &format!("mass {mass} kg is not positive"),
            ],
        );
    }
}

#[test]
fn inertia_not_positive_definite() {
    // A negative principal moment is unphysical for any link.
    expect_error(
        &arm(&inertial("1", ["0.01", "-0.02", "0.01"]), "revolute"),
        "base",
        "l2",
        ModelErrorKind::InertiaNotPositiveDefinite,
        &["bad_robot.urdf:8: link \"l2\": inertia is not positive semi-definite"],
    );
    // A point mass is a physical link, but alone it is a moving body without rotational
    // inertia: refused for the merged body.
    expect_error(
        &arm(&inertial("1", ["0", "0", "0"]), "revolute"),
        "base",
        "l2",
        ModelErrorKind::InertiaNotPositiveDefinite,
        &[
            "bad_robot.urdf:8: link \"l2\": inertia is not positive definite",
            "body moved by joint \"j2\", with the links fixed to it",
        ],
    );
}

/// `arm` with a link `extra` (its inertial block `extra_inertial`) fixed to l2 at 5 cm along z.
fn arm_with_fixed_link(l2_inertial: &str, extra_inertial: &str) -> String {
    arm(l2_inertial, "revolute").replace(
        "</robot>",
        &format!("<link name=\"extra\">{extra_inertial}</link><joint name=\"jx\" type=\"fixed\"><parent link=\"l2\"/><child link=\"extra\"/><origin xyz=\"0 0 0.05\"/></joint></robot>"),
    )
}

#[test]
fn semi_definite_links_are_accepted_when_the_merged_body_is_definite() {
    let dir = tempfile::tempdir().unwrap();
    // A point-mass sensor link (zero inertia tensor, as a force-torque sensor frame in
    // example-robot-data's talos arm) fixed to a moving link: it adds its mass at its place.
    let sensor = arm_with_fixed_link(GOOD_INERTIAL, &inertial("0.2", ["0", "0", "0"]));
    let model = load(&write(dir.path(), "sensor.urdf", &sensor), "base", "l2").unwrap();
    let body = model.body_inertias()[1];
    // 1.0 kg at z = 0.1 and 0.2 kg at z = 0.05: mass and centre of mass to rounding.
    assert!((body.mass_kg - 1.2).abs() < 1e-14, "{}", body.mass_kg);
    assert!((body.com_m.z - (0.1 + 0.2 * 0.05) / 1.2).abs() < 1e-15);
    // A thin rod along z (no moment about its own axis, as finger_edu's lower link) with a
    // solid tip fixed to it: the merged body has inertia about every axis.
    let rod = arm_with_fixed_link(&inertial("0.3", ["0.002", "0.002", "0"]), GOOD_INERTIAL);
    let model = load(&write(dir.path(), "rod.urdf", &rod), "base", "l2").unwrap();
    assert!((model.body_inertias()[1].mass_kg - 1.3).abs() < 1e-14);
    // The rod alone is refused (no inertia about its axis), naming the link and the joint.
    expect_error(
        &arm(&inertial("0.3", ["0.002", "0.002", "0"]), "revolute"),
        "base",
        "l2",
        ModelErrorKind::InertiaNotPositiveDefinite,
        &[
            "link \"l2\": inertia is not positive definite",
            "joint \"j2\"",
        ],
    );
}

#[test]
fn inertia_violates_triangle_inequality() {
    expect_error(
        &arm(&inertial("1", ["0.01", "0.01", "0.03"]), "revolute"),
        "base",
        "l2",
        ModelErrorKind::InertiaTriangleInequality,
        &["bad_robot.urdf:8: link \"l2\": inertia violates the triangle inequality"],
    );
}

#[test]
fn unsupported_joint_type() {
    expect_error(
        &arm(GOOD_INERTIAL, "floating"),
        "base",
        "l2",
        ModelErrorKind::UnsupportedJointType,
        &[
            "bad_robot.urdf:16: joint \"j2\"",
            "unsupported joint type \"floating\"",
        ],
    );
    expect_error(
        &arm(GOOD_INERTIAL, "ball"),
        "base",
        "l2",
        ModelErrorKind::UnsupportedJointType,
        &[
            "bad_robot.urdf:16: joint \"j2\"",
            "unsupported joint type \"ball\"",
        ],
    );
}

#[test]
fn continuous_and_prismatic_joints_and_limits() {
    let dir = tempfile::tempdir().unwrap();
    let text = arm(GOOD_INERTIAL, "prismatic").replace("type=\"revolute\"", "type=\"continuous\"");
    let model = load(&write(dir.path(), "arm.urdf", &text), "base", "l2").unwrap();
    assert_eq!(model.joints()[0].kind, rigid_body::JointKind::Continuous);
    assert_eq!(model.joints()[1].kind, rigid_body::JointKind::Prismatic);
    assert_eq!(model.lower_position_limits_rad()[0], f64::NEG_INFINITY);
    assert_eq!(model.upper_position_limits_rad()[1], 1.0);
    let mut m = model.clone();
    let err = m.set_effort_limits_n_m(&[1.0]).unwrap_err();
    assert!(
        err.to_string()
            .contains("1 values given, the chain has 2 joints"),
        "{err}"
    );
    let err = m.set_effort_limits_n_m(&[1.0, 0.0]).unwrap_err();
    assert!(
        err.to_string()
            .contains("joint \"j2\": effort limit 0 N m is not positive"),
        "{err}"
    );
}

#[test]
fn unknown_shipped_robot() {
    let err =
        RobotModel::shipped("r2d2", Path::new("robots"), &ModelOptions::default()).unwrap_err();
    assert_eq!(err.kind(), ModelErrorKind::UnknownRobot);
    assert_eq!(
        err.to_string(),
        "unknown robot \"r2d2\" (shipped: panda, kinova_gen3, ur10)"
    );
}
