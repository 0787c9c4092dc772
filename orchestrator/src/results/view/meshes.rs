//! The shipped robots' visual meshes (robots/meshes/<robot>/, decimated by
//! scripts/decimate_meshes.py, embedded so a view needs neither the repository nor the FMUs),
//! placed in the frames the page moves: the chain's base frame and each moving joint's frame.
//!
//! Each robot's `visuals.toml` names, per mesh, the link of `robots/<robot>.urdf` it is fixed to
//! and its visual origin (a URDF `<visual><origin>`). A link that is not a chain frame itself
//! (UR10's `base_link_inertia`, fixed to `base_link`) is followed up its fixed joints in the URDF.

use super::data::base64;
use super::frames::SHIPPED_URDFS;
use rigid_body::RobotModel;
use rigid_body::nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Embeds `robots/meshes/<robot>/<file>`.
macro_rules! mesh {
    ($robot:literal, $file:literal) => {
        (
            $robot,
            $file,
            include_bytes!(concat!("../../../../robots/meshes/", $robot, "/", $file)).as_slice(),
        )
    };
}

/// Each shipped robot's `visuals.toml`.
const VISUALS: [(&str, &str); 3] = [
    (
        "panda",
        include_str!("../../../../robots/meshes/panda/visuals.toml"),
    ),
    (
        "kinova_gen3",
        include_str!("../../../../robots/meshes/kinova_gen3/visuals.toml"),
    ),
    (
        "ur10",
        include_str!("../../../../robots/meshes/ur10/visuals.toml"),
    ),
];

/// Every mesh file the `visuals.toml` files name (a test checks the two lists agree).
const MESH_FILES: [(&str, &str, &[u8]); 23] = [
    mesh!("panda", "panda_link0.stl"),
    mesh!("panda", "panda_link1.stl"),
    mesh!("panda", "panda_link2.stl"),
    mesh!("panda", "panda_link3.stl"),
    mesh!("panda", "panda_link4.stl"),
    mesh!("panda", "panda_link5.stl"),
    mesh!("panda", "panda_link6.stl"),
    mesh!("panda", "panda_link7.stl"),
    mesh!("kinova_gen3", "base_link.stl"),
    mesh!("kinova_gen3", "shoulder_link.stl"),
    mesh!("kinova_gen3", "half_arm_1_link.stl"),
    mesh!("kinova_gen3", "half_arm_2_link.stl"),
    mesh!("kinova_gen3", "forearm_link.stl"),
    mesh!("kinova_gen3", "spherical_wrist_1_link.stl"),
    mesh!("kinova_gen3", "spherical_wrist_2_link.stl"),
    mesh!("kinova_gen3", "bracelet_link.stl"),
    mesh!("ur10", "base_link_inertia.stl"),
    mesh!("ur10", "shoulder_link.stl"),
    mesh!("ur10", "upper_arm_link.stl"),
    mesh!("ur10", "forearm_link.stl"),
    mesh!("ur10", "wrist_1_link.stl"),
    mesh!("ur10", "wrist_2_link.stl"),
    mesh!("ur10", "wrist_3_link.stl"),
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Visuals {
    robot: String,
    urdf: String,
    visual: Vec<Visual>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // the provenance fields are read by people, not by the view
struct Visual {
    link: String,
    mesh: String,
    origin_xyz: [f64; 3],
    origin_rpy: [f64; 3],
    source: String,
    source_sha256: String,
    source_faces: usize,
    faces: usize,
}

/// One link's mesh in the page: indexed triangles in one of the frames the page moves.
#[derive(Serialize, Debug)]
pub struct MeshData {
    /// The URDF link the mesh belongs to.
    pub link: String,
    /// 0: the robot's base frame; k (1..=dof): joint k's frame (its child link's frame).
    pub frame: usize,
    /// x y z per vertex, m, in `frame`: base64 Float32.
    pub positions: String,
    /// Three vertex indices per triangle: base64 Uint16 (`index_bytes` 2) or Uint32 (4).
    pub indices: String,
    pub index_bytes: usize,
    pub triangles: usize,
}

/// A binary STL's triangles as indexed vertices (exact duplicates merged), m.
fn read_stl(name: &str, bytes: &[u8]) -> Result<(Vec<[f32; 3]>, Vec<u32>), String> {
    let count = bytes
        .get(80..84)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
        .ok_or_else(|| format!("{name}: not a binary STL (shorter than 84 bytes)"))?;
    if bytes.len() != 84 + 50 * count {
        return Err(format!(
            "{name}: {} bytes, a binary STL of {count} triangles has {}",
            bytes.len(),
            84 + 50 * count
        ));
    }
    let mut vertices = Vec::new();
    let mut index_of: HashMap<[u32; 3], u32> = HashMap::new();
    let mut indices = Vec::with_capacity(3 * count);
    for t in 0..count {
        let record = &bytes[84 + 50 * t..84 + 50 * (t + 1)];
        for v in 0..3 {
            let at = 12 + 12 * v;
            let coordinate = |k: usize| {
                let b = &record[at + 4 * k..at + 4 * k + 4];
                f32::from_le_bytes([b[0], b[1], b[2], b[3]])
            };
            let p = [coordinate(0), coordinate(1), coordinate(2)];
            if p.iter().any(|c| !c.is_finite()) {
                return Err(format!("{name}: triangle {t} has a non-finite vertex"));
            }
            let key = p.map(f32::to_bits);
            let next = vertices.len() as u32;
            let i = *index_of.entry(key).or_insert_with(|| {
                vertices.push(p);
                next
            });
            indices.push(i);
        }
    }
    Ok((vertices, indices))
}

/// Where `link` sits: the chain frame it is fixed to (0 base, k joint k) and its pose in it,
/// following fixed joints of the URDF up from the link.
fn link_in_chain_frame(
    urdf: &roxmltree::Document<'_>,
    model: &RobotModel,
    link: &str,
) -> Result<(usize, Isometry3<f64>), String> {
    let mut pose = Isometry3::identity();
    let mut current = link.to_string();
    for _ in 0..64 {
        if current == model.chain().base_link {
            return Ok((0, pose));
        }
        let joint = urdf
            .descendants()
            .filter(|n| n.has_tag_name("joint"))
            .find(|j| {
                j.children()
                    .any(|c| c.has_tag_name("child") && c.attribute("link") == Some(&current))
            })
            .ok_or_else(|| format!("link \"{current}\" is neither the base nor a joint's child"))?;
        let name = joint.attribute("name").unwrap_or_default();
        if joint.attribute("type") != Some("fixed") {
            let k = model
                .joint_names()
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| {
                    format!("joint \"{name}\" above link \"{link}\" is not in the chain")
                })?;
            return Ok((k + 1, pose));
        }
        let origin = joint.children().find(|c| c.has_tag_name("origin"));
        let numbers = |attribute: &str| -> Result<[f64; 3], String> {
            let text = origin
                .and_then(|o| o.attribute(attribute))
                .unwrap_or("0 0 0");
            let v: Vec<f64> = text
                .split_whitespace()
                .map(str::parse)
                .collect::<Result<_, _>>()
                .map_err(|e| format!("joint \"{name}\": origin {attribute} \"{text}\": {e}"))?;
            <[f64; 3]>::try_from(v)
                .map_err(|_| format!("joint \"{name}\": origin {attribute} \"{text}\""))
        };
        pose = xyz_rpy(numbers("xyz")?, numbers("rpy")?) * pose;
        current = joint
            .children()
            .find(|c| c.has_tag_name("parent"))
            .and_then(|p| p.attribute("link"))
            .ok_or_else(|| format!("joint \"{name}\" has no parent link"))?
            .to_string();
    }
    Err(format!(
        "link \"{link}\": more than 64 fixed joints above it"
    ))
}

/// A URDF origin: translation, then roll-pitch-yaw about the fixed axes.
fn xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// The meshes of a shipped robot (`None` for a user's URDF or a robot without meshes), each in
/// the chain frame of `model` it moves with.
pub fn robot_meshes(robot: &str, model: &RobotModel) -> Result<Option<Vec<MeshData>>, String> {
    let Some((_, text)) = VISUALS.iter().find(|(n, _)| *n == robot) else {
        return Ok(None);
    };
    let source = format!("robots/meshes/{robot}/visuals.toml");
    let visuals: Visuals = toml::from_str(text).map_err(|e| format!("{source}: {e}"))?;
    if visuals.robot != robot || visuals.urdf != format!("robots/{robot}.urdf") {
        return Err(format!("{source}: robot \"{}\"", visuals.robot));
    }
    let urdf_text = SHIPPED_URDFS
        .iter()
        .find(|(n, _)| *n == robot)
        .map(|(_, t)| *t)
        .ok_or_else(|| format!("{source}: no robots/{robot}.urdf"))?;
    let urdf =
        roxmltree::Document::parse(urdf_text).map_err(|e| format!("robots/{robot}.urdf: {e}"))?;
    let mut out = Vec::new();
    for v in &visuals.visual {
        let name = format!("robots/meshes/{robot}/{}", v.mesh);
        let bytes = MESH_FILES
            .iter()
            .find(|(r, f, _)| *r == robot && *f == v.mesh)
            .map(|(_, _, b)| *b)
            .ok_or_else(|| format!("{source}: {name} is not embedded"))?;
        let (frame, link_pose) = link_in_chain_frame(&urdf, model, &v.link)
            .map_err(|e| format!("{source}: robots/{robot}.urdf: {e}"))?;
        let pose = link_pose * xyz_rpy(v.origin_xyz, v.origin_rpy);
        let (vertices, indices) = read_stl(&name, bytes)?;
        let positions: Vec<f32> = vertices
            .iter()
            .flat_map(|p| {
                let q = pose * Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
                [q.x as f32, q.y as f32, q.z as f32]
            })
            .collect();
        let (index_bytes, index_data): (usize, Vec<u8>) = if vertices.len() <= usize::from(u16::MAX)
        {
            (
                2,
                indices
                    .iter()
                    .flat_map(|&i| (i as u16).to_le_bytes())
                    .collect(),
            )
        } else {
            (4, indices.iter().flat_map(|&i| i.to_le_bytes()).collect())
        };
        out.push(MeshData {
            link: v.link.clone(),
            frame,
            positions: super::data::base64_f32(positions),
            indices: base64(&index_data),
            index_bytes,
            triangles: indices.len() / 3,
        });
    }
    Ok(Some(out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::view::frames::robot_model;
    use crate::results::view::input::ViewRobot;

    fn robot(name: &str) -> ViewRobot {
        ViewRobot {
            component: "leader_plant".into(),
            label: "leader".into(),
            robot: name.into(),
            urdf_path: String::new(),
            base_link: String::new(),
            tip_link: String::new(),
            base_p_world_m: [0.0; 3],
            base_rpy_world_rad: [0.0; 3],
            tool_p_flange_m: [0.0; 3],
            tool_rpy_flange_rad: [0.0; 3],
            safety: None,
        }
    }

    #[test]
    fn every_visual_names_an_embedded_mesh_and_every_mesh_is_named() {
        let mut named = Vec::new();
        for (robot, text) in VISUALS {
            let visuals: Visuals = toml::from_str(text).unwrap();
            assert_eq!(visuals.robot, robot);
            for v in visuals.visual {
                named.push((robot, v.mesh.clone()));
                let (_, _, bytes) = MESH_FILES
                    .iter()
                    .find(|(r, f, _)| *r == robot && *f == v.mesh)
                    .unwrap_or_else(|| panic!("{robot}/{} not embedded", v.mesh));
                let (_, indices) = read_stl(&v.mesh, bytes).unwrap();
                assert_eq!(indices.len() / 3, v.faces, "{robot}/{}", v.mesh);
                // Decimated, but not to nothing.
                assert!(v.faces >= 500 && v.faces <= 2500, "{robot}/{}", v.mesh);
            }
        }
        let mut embedded: Vec<_> = MESH_FILES
            .iter()
            .map(|(r, f, _)| (*r, f.to_string()))
            .collect();
        named.sort();
        embedded.sort();
        assert_eq!(named, embedded);
    }

    #[test]
    fn meshes_sit_in_their_link_frames() {
        // Panda: every link is a joint's child (link0 the base), visual origins identity.
        let model = robot_model(&robot("panda")).unwrap();
        let meshes = robot_meshes("panda", &model).unwrap().unwrap();
        let frames: Vec<usize> = meshes.iter().map(|m| m.frame).collect();
        assert_eq!(frames, (0..8).collect::<Vec<_>>());
        // UR10: the base mesh is on base_link_inertia, fixed to base_link (frame 0) with a half
        // turn about z, and its visual origin turns it back: identity in base_link.
        let model = robot_model(&robot("ur10")).unwrap();
        let urdf = roxmltree::Document::parse(SHIPPED_URDFS[2].1).unwrap();
        let (frame, pose) = link_in_chain_frame(&urdf, &model, "base_link_inertia").unwrap();
        assert_eq!(frame, 0);
        let turned_back = pose * xyz_rpy([0.0; 3], [0.0, 0.0, std::f64::consts::PI]);
        assert!(turned_back.rotation.angle() < 1e-12);
        let meshes = robot_meshes("ur10", &model).unwrap().unwrap();
        assert_eq!(
            meshes.iter().map(|m| m.frame).collect::<Vec<_>>(),
            (0..7).collect::<Vec<_>>()
        );
        let kinova = robot_model(&robot("kinova_gen3")).unwrap();
        let meshes = robot_meshes("kinova_gen3", &kinova).unwrap().unwrap();
        assert_eq!(meshes.len(), 8);
        assert!(robot_meshes("my_robot", &kinova).unwrap().is_none());
    }

    #[test]
    fn a_short_or_cut_stl_is_refused() {
        assert!(
            read_stl("x.stl", b"solid")
                .unwrap_err()
                .contains("84 bytes")
        );
        let mut cut = vec![0u8; 84 + 49];
        cut[80] = 1;
        let e = read_stl("x.stl", &cut).unwrap_err();
        assert!(e.contains("133 bytes") && e.contains("has 134"), "{e}");
    }
}
