//! A user's URDF collision elements become capsules on the right frames, each holding its
//! primitive or mesh; a mesh that cannot be read is refused by name.

use rigid_body::nalgebra::Vector3;
use rigid_body::{ChainSpec, MAX_JOINTS, ModelOptions, RobotModel};
use safety::bodies::{BodySettings, RobotBodies};
use safety::geometry::{Capsule, capsule_capsule};
use safety::urdf_collision::collision_capsules;

const INERTIAL: &str = r#"<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>"#;

fn urdf(l1_geometry: &str) -> String {
    format!(
        r#"<robot name="two_link">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="l1">{INERTIAL}<collision><origin xyz="0 0 0.2"/><geometry>{l1_geometry}</geometry></collision></link>
  <link name="l2">{INERTIAL}<collision><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.1 0.05"/></geometry></collision></link>
  <link name="tip">
    <collision><geometry><sphere radius="0.04"/></geometry></collision>
    <collision><geometry><capsule radius="0.02" length="0.1"/></geometry></collision>
  </link>
  <link name="finger">{INERTIAL}<collision><geometry><sphere radius="0.5"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0.3 0 0"/></joint>
  <joint name="finger_joint" type="prismatic"><parent link="tip"/><child link="finger"/><axis xyz="1 0 0"/><limit lower="0" upper="0.1" effort="10" velocity="1"/></joint>
</robot>"#
    )
}

fn model(text: &str) -> RobotModel {
    RobotModel::from_urdf_str(
        text,
        "two_link.urdf",
        &ChainSpec::new("base", "tip"),
        &ModelOptions::default(),
    )
    .unwrap()
}

// Positions of order 1 m through one rotation: rounding only.
const ROUNDING_M: f64 = 1e-12;

#[test]
fn every_primitive_of_the_chain_sits_on_its_frame() {
    let text = urdf(r#"<cylinder radius="0.05" length="0.4"/>"#);
    let m = model(&text);
    let collision = collision_capsules(&text, "two_link.urdf", None, &m).unwrap();
    let names: Vec<&str> = collision.iter().map(|c| c.name.as_str()).collect();
    // The finger hangs off a joint outside the chain: left out.
    assert_eq!(names, ["base", "l1", "l2", "tip#1", "tip#2"]);
    let settings = BodySettings {
        role: "leader".into(),
        link_radii_m: Vec::new(),
        collision,
        tool_radius_m: 0.0,
        device_name: String::new(),
        device_radius_m: 0.0,
    };
    let mut bodies = RobotBodies::new(m, &settings).unwrap();
    let mut q = [0.0; MAX_JOINTS];
    q[0] = std::f64::consts::FRAC_PI_2;
    bodies.update(&q);
    let c = bodies.capsules();
    let v = Vector3::new;
    let expect = [
        (v(-0.1, 0.0, 0.0), v(0.1, 0.0, 0.0), 0.5 * 0.2f64.hypot(0.1)),
        (v(0.0, 0.0, 0.5), v(0.0, 0.0, 0.9), 0.05),
        (v(0.0, 0.3, 0.5), v(0.0, 0.6, 0.5), 0.5 * 0.1f64.hypot(0.05)),
        (v(0.0, 0.6, 0.5), v(0.0, 0.6, 0.5), 0.04),
        (v(0.0, 0.6, 0.45), v(0.0, 0.6, 0.55), 0.02),
    ];
    for (k, (a, b, r)) in expect.iter().enumerate() {
        let got = &c[k];
        let same = |p: &Vector3<f64>, w: &Vector3<f64>| (p - w).norm() < ROUNDING_M;
        assert!(
            (same(&got.a_m, a) && same(&got.b_m, b)) || (same(&got.a_m, b) && same(&got.b_m, a)),
            "{}: {got:?}",
            bodies.names()[k]
        );
        assert!(
            (got.radius_m - r).abs() < ROUNDING_M,
            "{}",
            bodies.names()[k]
        );
    }
    assert_eq!(bodies.names()[1], "leader l1");
    // The box's capsule holds every corner of the box (l2: 0.3 x 0.1 x 0.05 about (0.15, 0.45, 0.5)
    // after the quarter turn, its long edge along world y).
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                let corner = v(0.05 * sy, 0.45 + 0.15 * sx, 0.5 + 0.025 * sz);
                let point = Capsule {
                    a_m: corner,
                    b_m: corner,
                    radius_m: 0.0,
                };
                assert!(capsule_capsule(&c[2], &point) <= ROUNDING_M);
            }
        }
    }
}

#[test]
fn a_mesh_is_held_by_the_capsule_of_its_vertex_box() {
    let dir = tempfile::tempdir().unwrap();
    // An L-shaped, off-centre set of vertices in the mesh frame (m before the 0.5 scale).
    let vertices = [
        [0.1, -0.2, 0.0],
        [0.5, -0.2, 0.1],
        [0.1, 0.3, 0.0],
        [0.3, 0.0, 0.4],
    ];
    let mut obj = String::new();
    for v in vertices {
        obj += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    std::fs::create_dir_all(dir.path().join("meshes")).unwrap();
    std::fs::write(dir.path().join("meshes/l1.obj"), obj).unwrap();
    let text = urdf(r#"<mesh filename="meshes/l1.obj" scale="0.5 0.5 0.5"/>"#);
    let m = model(&text);
    let collision = collision_capsules(&text, "two_link.urdf", Some(dir.path()), &m).unwrap();
    let l1 = collision.iter().find(|c| c.name == "l1").unwrap();
    let segment = Capsule {
        a_m: l1.a_in_frame_m,
        b_m: l1.b_in_frame_m,
        radius_m: 0.0,
    };
    // Every vertex, scaled and placed by the collision origin (0, 0, 0.2) in joint 1's frame,
    // lies inside the capsule: its distance from the axis is at most the radius.
    for v in vertices {
        let p = Vector3::new(0.5 * v[0], 0.5 * v[1], 0.5 * v[2] + 0.2);
        let point = Capsule {
            a_m: p,
            b_m: p,
            radius_m: 0.0,
        };
        let d = capsule_capsule(&segment, &point);
        assert!(
            d <= l1.radius_m + ROUNDING_M,
            "{v:?}: {d} > {}",
            l1.radius_m
        );
    }
    // And no looser than the box's: axis along y (0.25 m long), radius half the x-z diagonal.
    assert!((l1.radius_m - 0.5 * 0.2f64.hypot(0.2)).abs() < ROUNDING_M);
    assert!(((l1.b_in_frame_m - l1.a_in_frame_m).norm() - 0.25).abs() < ROUNDING_M);
}

#[test]
fn a_mesh_that_cannot_be_read_is_refused_with_its_link() {
    let text = urdf(r#"<mesh filename="package://two_link/l1.stl"/>"#);
    let e = collision_capsules(&text, "two_link.urdf", None, &model(&text)).unwrap_err();
    assert!(
        e.contains("two_link.urdf") && e.contains("link 'l1'") && e.contains("package://"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let text = urdf(r#"<mesh filename="l1.stl"/>"#);
    let e =
        collision_capsules(&text, "two_link.urdf", Some(dir.path()), &model(&text)).unwrap_err();
    assert!(e.contains("link 'l1'") && e.contains("l1.stl"), "{e}");
    let text = urdf(r#"<sphere radius="-0.1"/>"#);
    let e = collision_capsules(&text, "two_link.urdf", None, &model(&text)).unwrap_err();
    assert!(e.contains("link 'l1'") && e.contains("> 0"), "{e}");
}
