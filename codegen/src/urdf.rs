//! URDF robots: the file read with urdf-rs, checked, and turned into the kinematic
//! tree from which the bridge (CasADi) and the raw model (the numeric reference)
//! each compute the energies and the frames.
//!
//! The bodies are the URDF's links, root first, depth-first with each link's child
//! joints in file order; the movable joints (revolute, continuous, prismatic) in that
//! order are the coordinates. Every link with an `<inertial>` gets a mass parameter
//! `<link>_mass`; its centre of mass and rotational inertia stay the URDF's.

use std::path::{Path, PathBuf};

use syn::{Error, LitStr};

/// A robot read from a URDF file.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// The file, as an absolute path (for cargo to track it).
    pub path: PathBuf,
    /// The links, root first, each after its parent.
    pub bodies: Vec<Body>,
    /// The names of the movable joints, in coordinate order.
    pub joints: Vec<String>,
    /// The line of each movable joint in the file, for messages.
    pub joint_lines: Vec<Option<usize>>,
    /// The path as the declaration wrote it, for messages.
    pub written: String,
    /// The path the file was read at, before symbolic links are resolved: a cached
    /// expansion reads it again there, so that a link pointed at another file misses.
    pub read_at: PathBuf,
    /// The SHA-256 of the text read, in hex: a cached expansion is used only while
    /// the file still has it.
    pub sha256: String,
}

/// One link with the joint that attaches it to its parent.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// The link's name.
    pub name: String,
    /// The parent body's index, `None` for the root.
    pub parent: Option<usize>,
    /// The joint from the parent (fixed for the root).
    pub joint: Joint,
    /// The joint's origin in the parent link's frame: rotation (from rpy) and
    /// translation.
    pub origin: Transform,
    /// The joint's unit axis in the joint frame.
    pub axis: [f64; 3],
    /// Mass properties, `None` for a massless link.
    pub inertial: Option<Inertial>,
}

/// A rigid transform `p ↦ R p + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// `R`, row-major.
    pub rotation: [[f64; 3]; 3],
    /// `t`.
    pub translation: [f64; 3],
}

/// How a body moves relative to its parent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Joint {
    /// Rigidly attached.
    Fixed,
    /// Rotates about the axis by coordinate `q[k]` (URDF revolute or continuous).
    Revolute(usize),
    /// Slides along the axis by coordinate `q[k]`.
    Prismatic(usize),
}

/// A link's mass properties in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// The nominal mass (the parameter's default).
    pub mass: f64,
    /// The centre of mass.
    pub com: [f64; 3],
    /// The rotational inertia about the centre of mass, in the link's axes
    /// (`R I Rᵀ` of the `<inertial>` origin's rotation `R`).
    pub inertia: [[f64; 3]; 3],
}

impl Robot {
    /// The index of the body called `name`.
    pub fn body(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The parameter name of body `body`'s mass.
    pub fn mass_parameter(&self, body: usize) -> String {
        format!("{}_mass", self.bodies[body].name)
    }

    /// An error, for a problem with the file, that names the file and `line`.
    pub fn problem(&self, line: Option<usize>, message: &str) -> String {
        match line {
            Some(line) => format!("{}:{line}: {message}", self.written),
            None => format!("{}: {message}", self.written),
        }
    }

    /// The body names, for messages.
    pub fn link_names(&self) -> String {
        let names: Vec<&str> = self.bodies.iter().map(|b| b.name.as_str()).collect();
        names.join(", ")
    }
}

/// Reads and checks the URDF at `literal`, relative to the declaring crate's
/// `CARGO_MANIFEST_DIR`; every problem is an error at the literal.
pub fn load(literal: &LitStr) -> syn::Result<Robot> {
    let fail = |message: String| Error::new(literal.span(), message);
    let relative = literal.value();
    let path = match std::env::var_os("CARGO_MANIFEST_DIR") {
        Some(dir) => Path::new(&dir).join(&relative),
        None => PathBuf::from(&relative),
    };
    let text = std::fs::read_to_string(&path).map_err(|e| {
        fail(format!(
            "cannot read the URDF file `{relative}` ({}): {e}; the path is relative to the declaring crate's directory (CARGO_MANIFEST_DIR)",
            path.display()
        ))
    })?;
    let parsed = urdf_rs::read_from_string(&text)
        .map_err(|e| fail(format!("`{relative}` is not a valid URDF: {e}")))?;
    let canonical = path.canonicalize().unwrap_or_else(|_| path.clone());
    let files = Files {
        canonical: &canonical,
        read_at: &path,
        written: &relative,
    };
    robot(&parsed, &files, &text).map_err(|(line, message)| match line {
        Some(line) => fail(format!("{relative}:{line}: {message}")),
        None => fail(format!("{relative}: {message}")),
    })
}

/// Where a URDF came from: its canonical path (for cargo to track it), the path it was
/// read at, and the path as the declaration wrote it.
struct Files<'a> {
    canonical: &'a Path,
    read_at: &'a Path,
    written: &'a str,
}

/// Whether `name` can name a Rust item as written: an identifier, not a keyword, not
/// `_`, not a raw identifier.
pub fn is_identifier(name: &str) -> bool {
    !name.contains('#') && name != "_" && syn::parse_str::<syn::Ident>(name).is_ok()
}

/// The message for a URDF name that must be an identifier and is not: `why` it must be,
/// and `otherwise` another way out, if any.
pub fn not_identifier(kind: &str, name: &str, why: &str, otherwise: &str) -> String {
    format!(
        "the {kind} name `{name}` is not a Rust identifier, and {why}; rename it in the URDF to letters, digits and underscores, not starting with a digit and not a keyword (for example `{}`){otherwise}",
        identifier_like(kind, name)
    )
}

/// A problem in the file: the line it is on (where known) and what is wrong.
type Problem = (Option<usize>, String);

/// The line of the `<element name="...">` called `name` (element `link` or `joint`)
/// in `text`.
fn line_of(text: &str, element: &str, name: &str) -> Option<usize> {
    let opening = format!("<{element}");
    [format!("name=\"{name}\""), format!("name='{name}'")]
        .iter()
        .flat_map(|needle| text.match_indices(needle.as_str()).map(|(at, _)| at))
        .filter(|&at| {
            text[..at]
                .rfind('<')
                .is_some_and(|tag| text[tag..].starts_with(&opening))
        })
        .min()
        .map(|at| text[..at].matches('\n').count() + 1)
}

fn robot(parsed: &urdf_rs::Robot, files: &Files, text: &str) -> Result<Robot, Problem> {
    let link_at = |name: &str, message: String| (line_of(text, "link", name), message);
    let joint_at = |name: &str, message: String| (line_of(text, "joint", name), message);
    if parsed.links.is_empty() {
        return Err((None, "the robot has no links".into()));
    }
    for (index, link) in parsed.links.iter().enumerate() {
        if parsed.links[..index].iter().any(|l| l.name == link.name) {
            return Err(link_at(
                &link.name,
                format!(
                    "two links are named `{}`; give each link its own name",
                    link.name
                ),
            ));
        }
    }
    for (index, joint) in parsed.joints.iter().enumerate() {
        if parsed.joints[..index].iter().any(|j| j.name == joint.name) {
            return Err(joint_at(
                &joint.name,
                format!(
                    "two joints are named `{}`; give each joint its own name",
                    joint.name
                ),
            ));
        }
        if joint.mimic.is_some() {
            return Err(joint_at(
                &joint.name,
                format!(
                    "joint `{}` mimics another joint; vsc does not support `<mimic>` (it would make a coordinate of a joint that is not free); declare the robot without it and tie the two joints with a `constraint`",
                    joint.name
                ),
            ));
        }
    }
    let child_of = |link: &str| {
        parsed
            .joints
            .iter()
            .filter(|j| j.child.link == link)
            .collect::<Vec<_>>()
    };
    for link in &parsed.links {
        if child_of(&link.name).len() > 1 {
            return Err(link_at(
                &link.name,
                format!(
                    "link `{}` is the child of more than one joint; a URDF describes a tree, so each link has one parent joint",
                    link.name
                ),
            ));
        }
    }
    for joint in &parsed.joints {
        for (role, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
            if !parsed.links.iter().any(|l| &l.name == link) {
                return Err(joint_at(
                    &joint.name,
                    format!(
                        "joint `{}` names the {role} link `{link}`, which is not declared",
                        joint.name
                    ),
                ));
            }
        }
    }
    let roots: Vec<&urdf_rs::Link> = parsed
        .links
        .iter()
        .filter(|l| child_of(&l.name).is_empty())
        .collect();
    let root = match roots.as_slice() {
        [root] => *root,
        [] => return Err((None, "the links form a cycle: no link is the root".into())),
        [first, second, ..] => {
            return Err(link_at(
                &second.name,
                format!(
                    "links `{}` and `{}` both have no parent joint; a URDF robot has one root link, so attach every other link to the tree with a joint",
                    first.name, second.name
                ),
            ));
        }
    };
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    // Depth-first from the root, each link's child joints in file order.
    let mut stack: Vec<(usize, &urdf_rs::Joint)> = Vec::new();
    bodies.push(body(root, None, None, &mut joints, text)?);
    fn push_children<'a>(
        parsed: &'a urdf_rs::Robot,
        stack: &mut Vec<(usize, &'a urdf_rs::Joint)>,
        index: usize,
        link: &str,
    ) {
        let children: Vec<&urdf_rs::Joint> = parsed
            .joints
            .iter()
            .filter(|j| j.parent.link == link)
            .collect();
        stack.extend(children.into_iter().rev().map(|j| (index, j)));
    }
    push_children(parsed, &mut stack, 0, &root.name);
    while let Some((parent, joint)) = stack.pop() {
        let link = parsed
            .links
            .iter()
            .find(|l| l.name == joint.child.link)
            .expect("every joint's child link was checked to exist");
        let index = bodies.len();
        bodies.push(body(link, Some(parent), Some(joint), &mut joints, text)?);
        push_children(parsed, &mut stack, index, &link.name);
    }
    if bodies.len() != parsed.links.len() {
        let unreachable: Vec<&str> = parsed
            .links
            .iter()
            .filter(|l| !bodies.iter().any(|b| b.name == l.name))
            .map(|l| l.name.as_str())
            .collect();
        return Err(link_at(
            unreachable[0],
            format!(
                "links {} are not reachable from the root `{}`: their joints form a cycle",
                unreachable.join(", "),
                root.name
            ),
        ));
    }
    if joints.is_empty() {
        return Err((
            None,
            "the robot has no movable joint (revolute, continuous or prismatic), so it has no coordinates".into(),
        ));
    }
    let joint_lines = joints
        .iter()
        .map(|name| line_of(text, "joint", name))
        .collect();
    Ok(Robot {
        path: files.canonical.to_path_buf(),
        bodies,
        joints,
        joint_lines,
        written: files.written.to_string(),
        read_at: files.read_at.to_path_buf(),
        sha256: crate::cache::sha256(text.as_bytes()),
    })
}

/// `name` with every character that cannot be in an identifier replaced by `_`,
/// prefixed by `kind` if that is not enough.
fn identifier_like(kind: &str, name: &str) -> String {
    let mut out: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if out.is_empty()
        || out.starts_with(|c: char| c.is_ascii_digit())
        || syn::parse_str::<syn::Ident>(&out).is_err()
    {
        out.insert_str(0, &format!("{kind}_"));
    }
    out
}

fn body(
    link: &urdf_rs::Link,
    parent: Option<usize>,
    joint: Option<&urdf_rs::Joint>,
    joints: &mut Vec<String>,
    text: &str,
) -> Result<Body, Problem> {
    let (kind, origin, axis) = match joint {
        None => (Joint::Fixed, identity(), [1.0, 0.0, 0.0]),
        Some(joint) => {
            let at = |message: String| (line_of(text, "joint", &joint.name), message);
            let finite = |v: &[f64; 3]| v.iter().all(|x| x.is_finite());
            if !(finite(&joint.origin.xyz) && finite(&joint.origin.rpy) && finite(&joint.axis.xyz))
            {
                return Err(at(format!(
                    "joint `{}` has a number that is not finite in its origin or axis",
                    joint.name
                )));
            }
            let coordinate = joints.len();
            let kind = match &joint.joint_type {
                urdf_rs::JointType::Fixed => Joint::Fixed,
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    Joint::Revolute(coordinate)
                }
                urdf_rs::JointType::Prismatic => Joint::Prismatic(coordinate),
                other => {
                    return Err(at(format!(
                        "joint `{}` is {}; vsc supports revolute, continuous, prismatic and fixed joints (a free or planar base is not a constrained plant's coordinate; model it as a chain of prismatic and revolute joints)",
                        joint.name,
                        format!("{other:?}").to_lowercase()
                    )));
                }
            };
            let axis = *joint.axis.xyz;
            let norm = axis.iter().map(|a| a * a).sum::<f64>().sqrt();
            if kind != Joint::Fixed && !(norm.is_finite() && norm > 1e-12) {
                return Err(at(format!(
                    "joint `{}` has the zero axis; give `<axis xyz=\"...\"/>` a nonzero direction",
                    joint.name
                )));
            }
            if kind != Joint::Fixed {
                joints.push(joint.name.clone());
            }
            let axis = if kind == Joint::Fixed {
                [1.0, 0.0, 0.0]
            } else {
                axis.map(|a| a / norm)
            };
            (kind, pose(&joint.origin), axis)
        }
    };
    Ok(Body {
        name: link.name.clone(),
        parent,
        joint: kind,
        origin,
        axis,
        inertial: inertial(link, text)?,
    })
}

/// The link's mass properties; `None` for a link without `<inertial>` (urdf-rs reads
/// it as zero mass and zero inertia, which is what it means).
fn inertial(link: &urdf_rs::Link, text: &str) -> Result<Option<Inertial>, Problem> {
    let at = |message: String| (line_of(text, "link", &link.name), message);
    let i = &link.inertial.inertia;
    let tensor = [
        [i.ixx, i.ixy, i.ixz],
        [i.ixy, i.iyy, i.iyz],
        [i.ixz, i.iyz, i.izz],
    ];
    let mass = link.inertial.mass.value;
    let all_zero = tensor.iter().flatten().all(|v| *v == 0.0);
    if mass == 0.0 && all_zero {
        return Ok(None);
    }
    let name = &link.name;
    if !is_identifier(name) {
        return Err(at(not_identifier(
            "link",
            name,
            &format!("its mass becomes the parameter `{name}_mass`"),
            "",
        )));
    }
    if !(mass.is_finite() && mass > 0.0) {
        return Err(at(format!(
            "link `{name}` has mass {mass}; a link's mass must be positive (remove the `<inertial>` of a massless link)"
        )));
    }
    let origin = &link.inertial.origin;
    let finite = |v: &[f64; 3]| v.iter().all(|x| x.is_finite());
    if !(tensor.iter().flatten().all(|v| v.is_finite())
        && finite(&origin.xyz)
        && finite(&origin.rpy))
    {
        return Err(at(format!(
            "link `{name}` has a number that is not finite in its `<inertial>`"
        )));
    }
    // The principal moments I1 ≤ I2 ≤ I3: a real body has I1 ≥ 0 (a point mass or a
    // thin rod has zero moments) and I1 + I2 ≥ I3 (the triangle inequality), up to
    // rounding relative to the largest.
    let [i1, i2, i3] = symmetric_eigenvalues(&tensor);
    let tolerance = 1e-9 * i3.abs().max(f64::MIN_POSITIVE);
    if i1 < -tolerance {
        return Err(at(format!(
            "the inertia tensor of link `{name}` (ixx = {}, iyy = {}, izz = {}, ixy = {}, ixz = {}, iyz = {}) has a negative principal moment ({i1:.3e}); check the signs of the products of inertia (URDF's ixy, ixz, iyz are the tensor's entries, not their negatives) and the units",
            i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz
        )));
    }
    if i1 + i2 < i3 - tolerance {
        return Err(at(format!(
            "the inertia tensor of link `{name}` violates the triangle inequality: its principal moments {i1:.4e}, {i2:.4e}, {i3:.4e} must satisfy I1 + I2 ≥ I3, as every real body's do (check the diagonal entries ixx = {}, iyy = {}, izz = {})",
            i.ixx, i.iyy, i.izz
        )));
    }
    let origin = pose(origin);
    let r = origin.rotation;
    // R I Rᵀ
    let inertia = core::array::from_fn(|a| {
        core::array::from_fn(|b| {
            (0..3)
                .flat_map(|k| (0..3).map(move |l| (k, l)))
                .map(|(k, l)| r[a][k] * tensor[k][l] * r[b][l])
                .sum()
        })
    });
    Ok(Some(Inertial {
        mass,
        com: origin.translation,
        inertia,
    }))
}

/// The eigenvalues of the symmetric 3 x 3 matrix `a`, ascending (the closed form of
/// Smith, 1961: the roots of the characteristic polynomial by the trigonometric
/// method).
fn symmetric_eigenvalues(a: &[[f64; 3]; 3]) -> [f64; 3] {
    let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    let mut values = if off == 0.0 {
        [a[0][0], a[1][1], a[2][2]]
    } else {
        let mean = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
        let d: [f64; 3] = core::array::from_fn(|i| a[i][i] - mean);
        let spread = ((d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + 2.0 * off) / 6.0).sqrt();
        // B = (A − mean I) / spread; its eigenvalues are 2 cos(φ + 2πk/3).
        let b = |i: usize, j: usize| (a[i][j] - if i == j { mean } else { 0.0 }) / spread;
        let det_b = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1))
            - b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0))
            + b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
        let phi = (det_b / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
        let third = 2.0 * std::f64::consts::PI / 3.0;
        [0.0, 1.0, 2.0].map(|k| mean + 2.0 * spread * (phi + k * third).cos())
    };
    values.sort_by(f64::total_cmp);
    values
}

fn identity() -> Transform {
    Transform {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    }
}

/// The transform of a URDF `<origin xyz rpy>`: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
fn pose(pose: &urdf_rs::Pose) -> Transform {
    let [roll, pitch, yaw] = *pose.rpy;
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Transform {
        rotation: [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ],
        translation: *pose.xyz,
    }
}
