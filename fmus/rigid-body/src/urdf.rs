//! URDF → [`RobotModel`]: urdf-rs reads the values, roxmltree tells what the file really says
//! (an absent `<inertial>` or `<limit>`, which urdf-rs fills with defaults) and where (line).

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::error::{ModelError, ModelErrorKind};
use crate::model::{BodyInertia, Joint, JointKind, RobotModel, validate_options};
use crate::options::{ChainSpec, ModelOptions};

/// What roxmltree tells about one `<link>` / `<joint>` element.
struct ElementInfo {
    line: u32,
    has_inertial: bool,
    limit: Option<LimitAttributes>,
}

#[derive(Default)]
struct LimitAttributes {
    lower: Option<f64>,
    upper: Option<f64>,
    effort: Option<f64>,
    velocity: Option<f64>,
}

const URDF_JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

struct Loader<'a> {
    source: &'a str,
    links: HashMap<String, ElementInfo>,
    joints: HashMap<String, ElementInfo>,
}

impl Loader<'_> {
    fn at(&self, line: Option<u32>) -> String {
        match line {
            Some(l) => format!("{}:{l}", self.source),
            None => self.source.to_string(),
        }
    }

    fn link_error(
        &self,
        kind: ModelErrorKind,
        link: &str,
        what: impl std::fmt::Display,
    ) -> ModelError {
        let line = self.links.get(link).map(|e| e.line);
        ModelError::new(kind, format!("{}: link \"{link}\": {what}", self.at(line)))
    }

    fn joint_error(
        &self,
        kind: ModelErrorKind,
        joint: &str,
        what: impl std::fmt::Display,
    ) -> ModelError {
        let line = self.joints.get(joint).map(|e| e.line);
        ModelError::new(
            kind,
            format!("{}: joint \"{joint}\": {what}", self.at(line)),
        )
    }
}

fn parse_attr_f64(
    source: &str,
    doc: &roxmltree::Document,
    node: roxmltree::Node,
    attr: &str,
) -> Result<Option<f64>, ModelError> {
    match node.attribute(attr) {
        None => Ok(None),
        Some(text) => text.trim().parse::<f64>().map(Some).map_err(|_| {
            let line = doc.text_pos_at(node.range().start).row;
            ModelError::new(
                ModelErrorKind::MalformedXml,
                format!(
                    "{source}:{line}: <{}> attribute {attr}=\"{text}\" is not a number",
                    node.tag_name().name()
                ),
            )
        }),
    }
}

/// Scan the XML: elements, lines, presence of `<inertial>`/`<limit>`, joint types.
fn scan_xml<'a>(urdf_xml: &str, source: &'a str) -> Result<Loader<'a>, ModelError> {
    let doc = roxmltree::Document::parse(urdf_xml).map_err(|e| {
        let pos = e.pos();
        ModelError::new(
            ModelErrorKind::MalformedXml,
            format!("{source}:{}: malformed XML: {e}", pos.row),
        )
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(ModelError::new(
            ModelErrorKind::MalformedXml,
            format!(
                "{source}:{}: root element is <{}>, a URDF needs <robot>",
                doc.text_pos_at(root.range().start).row,
                root.tag_name().name()
            ),
        ));
    }
    let mut links = HashMap::new();
    let mut joints = HashMap::new();
    for node in root.children().filter(|n| n.is_element()) {
        let line = doc.text_pos_at(node.range().start).row;
        let name = node.attribute("name").unwrap_or("").to_string();
        match node.tag_name().name() {
            "link" => {
                let has_inertial = node.children().any(|c| c.has_tag_name("inertial"));
                links.insert(
                    name,
                    ElementInfo {
                        line,
                        has_inertial,
                        limit: None,
                    },
                );
            }
            "joint" => {
                let ty = node.attribute("type").unwrap_or("");
                if !URDF_JOINT_TYPES.contains(&ty) {
                    return Err(ModelError::new(
                        ModelErrorKind::UnsupportedJointType,
                        format!(
                            "{source}:{line}: joint \"{name}\": unsupported joint type \"{ty}\" (supported: revolute, continuous, prismatic, fixed)"
                        ),
                    ));
                }
                let limit = match node.children().find(|c| c.has_tag_name("limit")) {
                    None => None,
                    Some(l) => Some(LimitAttributes {
                        lower: parse_attr_f64(source, &doc, l, "lower")?,
                        upper: parse_attr_f64(source, &doc, l, "upper")?,
                        effort: parse_attr_f64(source, &doc, l, "effort")?,
                        velocity: parse_attr_f64(source, &doc, l, "velocity")?,
                    }),
                };
                joints.insert(
                    name,
                    ElementInfo {
                        line,
                        has_inertial: false,
                        limit,
                    },
                );
            }
            _ => {}
        }
    }
    Ok(Loader {
        source,
        links,
        joints,
    })
}

fn vec3(v: &urdf_rs::Vec3) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// URDF `rpy` (fixed-axis roll about x, then pitch about y, then yaw about z).
fn rpy_rotation(rpy: &urdf_rs::Vec3) -> Matrix3<f64> {
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner()
}

/// A rigid transform as (rotation, translation) with composition.
#[derive(Clone, Copy)]
struct Frame {
    r: Matrix3<f64>,
    p: Vector3<f64>,
}

impl Frame {
    fn identity() -> Self {
        Self {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        }
    }
    fn of_pose(pose: &urdf_rs::Pose) -> Self {
        Self {
            r: rpy_rotation(&pose.rpy),
            p: vec3(&pose.xyz),
        }
    }
    fn then(&self, child: &Frame) -> Frame {
        Frame {
            r: self.r * child.r,
            p: self.r * child.p + self.p,
        }
    }
}

/// A principal moment below this fraction of the largest counts as zero (rounding of the
/// eigen-decomposition and of the URDF's decimals), dimensionless.
const SEMI_DEFINITE_TOLERANCE: f64 = 1e-12;

/// Eigenvalues of a symmetric 3×3 inertia tensor, ascending (kg m²).
fn principal_moments(tensor: &Matrix3<f64>) -> [f64; 3] {
    let mut eig: [f64; 3] = tensor.symmetric_eigenvalues().into();
    eig.sort_by(f64::total_cmp);
    eig
}

/// Check one link's `<inertial>` and return it as a body in the link frame (None if absent).
fn link_inertia(
    loader: &Loader,
    link: &urdf_rs::Link,
    moved_directly: bool,
) -> Result<Option<BodyInertia>, ModelError> {
    let has = loader.links.get(&link.name).is_some_and(|e| e.has_inertial);
    if !has {
        return Ok(None);
    }
    let inertial = &link.inertial;
    let m = inertial.mass.value;
    let i = &inertial.inertia;
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let err = |kind, what: String| Err(loader.link_error(kind, &link.name, what));
    if !m.is_finite() || m < 0.0 || (m == 0.0 && moved_directly) {
        return err(
            ModelErrorKind::NonPositiveMass,
            format!("mass {m} kg is not positive"),
        );
    }
    if m == 0.0 {
        if tensor.abs().max() > 0.0 {
            return err(
                ModelErrorKind::NonPositiveMass,
                "mass is 0 kg but the inertia is not zero".to_string(),
            );
        }
        return Ok(None);
    }
    if !tensor.iter().all(|x| x.is_finite()) {
        return err(
            ModelErrorKind::InertiaNotPositiveDefinite,
            "inertia is not finite".to_string(),
        );
    }
    // Positive semi-definite is physical for one link (a point mass, a thin rod): the moving
    // body it belongs to is checked for positive definiteness after merging (model_from_urdf_str).
    let eig = principal_moments(&tensor);
    if eig[0] < -SEMI_DEFINITE_TOLERANCE * eig[2].abs() {
        return err(
            ModelErrorKind::InertiaNotPositiveDefinite,
            format!(
                "inertia is not positive semi-definite (principal moments {:.6e}, {:.6e}, {:.6e} kg m²)",
                eig[0], eig[1], eig[2]
            ),
        );
    }
    if eig[0] + eig[1] < eig[2] * (1.0 - 1e-9) {
        return err(
            ModelErrorKind::InertiaTriangleInequality,
            format!(
                "inertia violates the triangle inequality: principal moments {:.6e} + {:.6e} < {:.6e} kg m²",
                eig[0], eig[1], eig[2]
            ),
        );
    }
    let origin = Frame::of_pose(&inertial.origin);
    Ok(Some(BodyInertia {
        mass_kg: m,
        com_m: origin.p,
        inertia_about_com_kg_m2: origin.r * tensor * origin.r.transpose(),
    }))
}

pub(crate) fn model_from_urdf_str(
    urdf_xml: &str,
    source_name: &str,
    chain: &ChainSpec,
    options: &ModelOptions,
) -> Result<RobotModel, ModelError> {
    validate_options(source_name, options)?;
    let loader = scan_xml(urdf_xml, source_name)?;
    let robot = urdf_rs::read_from_string(urdf_xml).map_err(|e| {
        ModelError::new(
            ModelErrorKind::MalformedXml,
            format!("{source_name}: not a readable URDF: {e}"),
        )
    })?;
    let link_by_name: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut child_joints: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        if parent_joint.insert(j.child.link.as_str(), j).is_some() {
            return Err(loader.link_error(
                ModelErrorKind::MalformedXml,
                &j.child.link,
                "is the child of more than one joint",
            ));
        }
        child_joints
            .entry(j.parent.link.as_str())
            .or_default()
            .push(j);
    }
    for (role, name) in [("base", &chain.base_link), ("tip", &chain.tip_link)] {
        if !link_by_name.contains_key(name.as_str()) {
            return Err(ModelError::new(
                ModelErrorKind::NoPath,
                format!("{source_name}: {role} link \"{name}\" is not in the URDF"),
            ));
        }
    }
    // Path from tip up to base.
    let mut path: Vec<&urdf_rs::Joint> = Vec::new();
    let mut link = chain.tip_link.as_str();
    while link != chain.base_link {
        match parent_joint.get(link) {
            Some(j) if path.len() <= robot.joints.len() => {
                path.push(j);
                link = j.parent.link.as_str();
            }
            _ => {
                return Err(ModelError::new(
                    ModelErrorKind::NoPath,
                    format!(
                        "{source_name}: no joint path from base link \"{}\" to tip link \"{}\" (link \"{}\" has no parent towards the base)",
                        chain.base_link, chain.tip_link, link
                    ),
                ));
            }
        }
    }
    path.reverse();
    for j in &path {
        if matches!(
            j.joint_type,
            urdf_rs::JointType::Floating
                | urdf_rs::JointType::Planar
                | urdf_rs::JointType::Spherical
        ) {
            return Err(loader.joint_error(
                ModelErrorKind::UnsupportedJointType,
                &j.name,
                format!(
                    "unsupported joint type \"{}\" on the chain (supported: revolute, continuous, prismatic, fixed)",
                    format!("{:?}", j.joint_type).to_lowercase()
                ),
            ));
        }
    }
    let moving: Vec<usize> = path
        .iter()
        .enumerate()
        .filter(|(_, j)| j.joint_type != urdf_rs::JointType::Fixed)
        .map(|(k, _)| k)
        .collect();
    if moving.is_empty() {
        return Err(ModelError::new(
            ModelErrorKind::NoPath,
            format!(
                "{source_name}: no moving joint between base link \"{}\" and tip link \"{}\"",
                chain.base_link, chain.tip_link
            ),
        ));
    }

    let mut joints = Vec::new();
    let mut bodies = Vec::new();
    let (mut lower, mut upper, mut velocity, mut effort) = (vec![], vec![], vec![], vec![]);
    // Frame of the previous moving joint (base for the first) → accumulated fixed transforms.
    let mut since_previous = Frame::identity();
    let mut flange = Frame::identity();
    for (slot, &k) in moving.iter().enumerate() {
        // Fixed joints between the previous moving joint (exclusive) and this one.
        let start = if slot == 0 { 0 } else { moving[slot - 1] + 1 };
        for j in &path[start..k] {
            since_previous = since_previous.then(&Frame::of_pose(&j.origin));
        }
        let j = path[k];
        let placement = since_previous.then(&Frame::of_pose(&j.origin));
        since_previous = Frame::identity();
        let raw_axis = vec3(&j.axis.xyz);
        let norm = raw_axis.norm();
        if !norm.is_finite() || norm <= 1e-12 {
            return Err(loader.joint_error(ModelErrorKind::InvalidValue, &j.name, "axis is zero"));
        }
        let axis = raw_axis / norm;
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            _ => JointKind::Prismatic,
        };
        let limit = loader.joints.get(&j.name).and_then(|e| e.limit.as_ref());
        let (lo, hi) = match (kind, limit) {
            (JointKind::Continuous, _) | (_, None) => (f64::NEG_INFINITY, f64::INFINITY),
            (_, Some(l)) => (l.lower.unwrap_or(0.0), l.upper.unwrap_or(0.0)),
        };
        if lo > hi {
            return Err(loader.joint_error(
                ModelErrorKind::InvalidValue,
                &j.name,
                format!("lower limit {lo} is above upper limit {hi}"),
            ));
        }
        lower.push(lo);
        upper.push(hi);
        velocity.push(limit.and_then(|l| l.velocity).unwrap_or(f64::INFINITY));
        effort.push(limit.and_then(|l| l.effort).unwrap_or(f64::INFINITY));
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            axis,
            axis_is_z: axis == Vector3::z(),
            placement_rotation: placement.r,
            placement_translation_m: placement.p,
        });

        // Body: the child link and everything rigidly attached, except the next chain joint.
        let next_chain_joint = moving.get(slot + 1).map(|&n| path[n].name.as_str());
        let mut body = BodyInertia::ZERO;
        let mut stack: Vec<(&str, Frame, bool)> =
            vec![(j.child.link.as_str(), Frame::identity(), true)];
        while let Some((link_name, frame, direct)) = stack.pop() {
            if link_name == chain.tip_link {
                flange = frame;
            }
            if let Some(link) = link_by_name.get(link_name)
                && let Some(b) = link_inertia(&loader, link, direct)?
            {
                body = body.combined(&b.transformed(&frame.r, &frame.p));
            }
            for cj in child_joints
                .get(link_name)
                .map(Vec::as_slice)
                .unwrap_or(&[])
            {
                if Some(cj.name.as_str()) == next_chain_joint {
                    continue;
                }
                stack.push((
                    cj.child.link.as_str(),
                    frame.then(&Frame::of_pose(&cj.origin)),
                    false,
                ));
            }
        }
        if body.mass_kg <= 0.0 {
            return Err(loader.link_error(
                ModelErrorKind::MissingInertial,
                &j.child.link,
                format!(
                    "moved by joint \"{}\" but has no <inertial>, and no link rigidly attached to it has mass",
                    j.name
                ),
            ));
        }
        // The moving body (the link and the links fixed to it) must resist rotation about
        // every axis: semi-definite links are fine only when the merge makes it definite.
        let eig = principal_moments(&body.inertia_about_com_kg_m2);
        if !(eig[2] > 0.0 && eig[0] > SEMI_DEFINITE_TOLERANCE * eig[2]) {
            return Err(loader.link_error(
                ModelErrorKind::InertiaNotPositiveDefinite,
                &j.child.link,
                format!(
                    "inertia is not positive definite (principal moments {:.6e}, {:.6e}, {:.6e} kg m² about the centre of mass of the body moved by joint \"{}\", with the links fixed to it)",
                    eig[0], eig[1], eig[2], j.name
                ),
            ));
        }
        bodies.push(body);
    }

    let joint_names = joints.iter().map(|j| j.name.clone()).collect();
    let mut model = RobotModel {
        source_name: source_name.to_string(),
        chain: chain.clone(),
        joints,
        joint_names,
        urdf_bodies: bodies.clone(),
        bodies,
        flange_rotation: flange.r,
        flange_translation_m: flange.p,
        tool_rotation: flange.r,
        tool_translation_m: flange.p,
        lower_limits: lower,
        upper_limits: upper,
        velocity_limits: velocity,
        effort_limits: effort,
        options: options.clone(),
        gravity_in_base_m_s2: Vector3::zeros(),
    };
    model.set_options(options)?;
    Ok(model)
}

/// Largest URDF file read (bytes): the shipped ones are tens of kB.
pub const MAX_URDF_BYTES: u64 = 64 << 20;

pub(crate) fn model_from_urdf_file(
    path: &Path,
    chain: &ChainSpec,
    options: &ModelOptions,
) -> Result<RobotModel, ModelError> {
    let source = path.display().to_string();
    let text = crate::user_file::read_regular_file(path, MAX_URDF_BYTES, "MAX_URDF_BYTES")
        .map_err(|e| {
            ModelError::new(
                ModelErrorKind::Io,
                format!("{source}: cannot read URDF file: {e}"),
            )
        })?;
    model_from_urdf_str(&text, &source, chain, options)
}
