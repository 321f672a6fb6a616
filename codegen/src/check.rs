//! Checks of a [`PlantSpec`] that need no mathematics: sizes, names, and which
//! variables each field may use. Every problem is reported at its span.
//!
//! The checks that need the model evaluated (symmetry, definiteness, rank) run in the
//! CasADi bridge and come back as [`crate::bridge::Diagnostic`]s.

use std::collections::BTreeMap;

use proc_macro2::Ident;
use syn::Error;

use crate::errors::Errors;
use crate::items;
use crate::spec::{Dynamics, Entry, Expr, FieldName, PlantSpec};
use crate::stack;

/// What a declared name stands for.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Coordinate,
    Velocity,
    Parameter,
    /// A definition, and whether it depends on a velocity (directly or through earlier
    /// definitions).
    Definition {
        velocities: bool,
    },
}

impl Kind {
    fn describe(self) -> &'static str {
        match self {
            Kind::Coordinate => "a coordinate",
            Kind::Velocity => "a velocity",
            Kind::Parameter => "a parameter",
            Kind::Definition { .. } => "a definition",
        }
    }
}

/// Reports every problem of `spec`, or nothing.
pub fn check(spec: &PlantSpec) -> Result<(), Error> {
    // Before anything walks the trees: the stack has room for at most this many nodes
    // (stack.rs). Only a spec built by a program gets here with more.
    let nodes = stack::node_count(spec);
    if nodes > stack::MAX_TOKENS {
        return Err(Error::new(
            spec.name.span(),
            format!(
                "the expressions of `{}` have {nodes} nodes, more than the {} a plant may have; declare simpler expressions",
                spec.name,
                stack::MAX_TOKENS
            ),
        ));
    }
    let mut errors = Errors::default();
    let mut names = declared_names(spec, &mut errors);
    check_definitions(spec, &mut names, &mut errors);
    check_sizes(spec, &mut errors);
    check_domain(spec, &names, &mut errors);
    for field in [
        FieldName::Inertia,
        FieldName::Bias,
        FieldName::Kinetic,
        FieldName::Potential,
        FieldName::Forces,
        FieldName::Constraint,
        FieldName::Tangent,
    ] {
        // Only F(q, q'), T(q, q') and Q(q, q') may depend on velocities: M(q), V(q),
        // φ(q) and X2(q) are functions of position (φ is a holonomic constraint,
        // eq. 2).
        let allows_velocities = matches!(
            field,
            FieldName::Bias | FieldName::Kinetic | FieldName::Forces
        );
        for entry in spec.entries(field) {
            check_names(entry, field, allows_velocities, &names, spec, &mut errors);
        }
    }
    errors.finish()
}

fn declared_names(spec: &PlantSpec, errors: &mut Errors) -> BTreeMap<String, Kind> {
    let mut names = BTreeMap::new();
    let declared = spec
        .coordinates
        .value
        .iter()
        .map(|n| (n, Kind::Coordinate))
        .chain(spec.velocities.value.iter().map(|n| (n, Kind::Velocity)))
        .chain(
            spec.parameters
                .value
                .iter()
                .map(|p| (&p.name, Kind::Parameter)),
        );
    for (name, kind) in declared {
        let text = name.to_string();
        if let Some(previous) = names.get(&text) {
            // A URDF's names (its joints', and its links' mass parameters) come after
            // the declared ones: say where the second one comes from.
            let from_urdf = spec.dynamics.robot().is_some_and(|robot| {
                (0..robot.bodies.len()).any(|b| robot.mass_parameter(b) == text)
                    || robot.joints.contains(&text)
            });
            let fix = if from_urdf {
                format!(
                    "the URDF brings in `{text}` (a joint's coordinate, or a link's mass parameter `<link>_mass`); rename the declared one"
                )
            } else {
                "every coordinate, velocity and parameter needs its own name".to_string()
            };
            errors.push(Error::new(
                name.span(),
                format!(
                    "duplicate name `{text}`: already declared as {}; {fix}",
                    Kind::describe(*previous)
                ),
            ));
            continue;
        }
        if let Some(why) = items::reserved(&text) {
            errors.push(Error::new(
                name.span(),
                format!("the name `{text}` is reserved for generated code ({why}); rename it"),
            ));
        }
        names.insert(text, kind);
    }
    names
}

fn check_sizes(spec: &PlantSpec, errors: &mut Errors) {
    let n = spec.n();
    let m = spec.m();
    if n == 0 {
        errors.at(
            &spec.coordinates.origin,
            "`coordinates` is empty; declare at least two coordinates, like `[q1, q2]`".into(),
        );
    }
    if spec.velocities.value.len() != n {
        errors.at(
            &spec.velocities.origin,
            format!(
                "`velocities` has {} for {}; declare one velocity per coordinate, in the same order",
                count(spec.velocities.value.len(), "name", "names"),
                count(n, "coordinate", "coordinates")
            ),
        );
    }
    match &spec.dynamics {
        Dynamics::Matrices { inertia, bias } => {
            let rows = &inertia.value;
            if rows.len() != n || rows.iter().any(|row| row.len() != n) {
                let lengths: Vec<String> = rows.iter().map(|row| row.len().to_string()).collect();
                let found = match lengths.split_last() {
                    None => String::new(),
                    Some((_, [])) => {
                        format!(", with {}", count(rows[0].len(), "entry", "entries"))
                    }
                    Some((last, init)) => format!(", with {} and {last} entries", init.join(", ")),
                };
                errors.at(
                    &inertia.origin,
                    format!(
                        "`inertia` must be a {n} x {n} matrix (one row of {} per coordinate), found {}{found}",
                        count(n, "entry", "entries"),
                        count(rows.len(), "row", "rows")
                    ),
                );
            }
            if bias.value.len() != n {
                errors.at(
                    &bias.origin,
                    format!(
                        "`bias` has {} for {}; F(q, q') needs one entry per coordinate",
                        count(bias.value.len(), "entry", "entries"),
                        count(n, "coordinate", "coordinates")
                    ),
                );
            }
        }
        Dynamics::Robot { robot, .. } => {
            let joints = &robot.value.joints;
            if spec.coordinates.value.len() != joints.len() {
                errors.at(
                    &spec.coordinates.origin,
                    format!(
                        "`coordinates` renames the URDF's movable joints in order, and it has {} for {} ({}); give one name per joint, or leave `coordinates` out to use the joint names",
                        count(spec.coordinates.value.len(), "name", "names"),
                        count(joints.len(), "joint", "joints"),
                        joints.join(", ")
                    ),
                );
            }
        }
        Dynamics::Energies { .. } => {}
    }
    if let Dynamics::Energies { forces, .. } | Dynamics::Robot { forces, .. } = &spec.dynamics
        && let Some(forces) = forces
        && forces.value.len() != n
    {
        errors.at(
            &forces.origin,
            format!(
                "`forces` has {} for {}; the generalized forces Q(q, q') need one entry per coordinate",
                count(forces.value.len(), "entry", "entries"),
                count(n, "coordinate", "coordinates")
            ),
        );
    }
    if m == 0 {
        errors.at(
            &spec.constraint.origin,
            "`constraint` is empty; a constrained plant needs at least one constraint φ(q) = 0"
                .into(),
        );
    } else if m >= n {
        errors.at(
            &spec.constraint.origin,
            format!(
                "`constraint` has {} for {}; there must be fewer constraints than coordinates, or no motion is left to control",
                count(m, "entry", "entries"),
                count(n, "coordinate", "coordinates")
            ),
        );
    }
    if let Some(tangent) = &spec.tangent
        && m < n
        && tangent.value.len() != n - m
    {
        errors.at(
            &tangent.origin,
            format!(
                "`tangent` has {}, but {} with {} leave {}; give one entry per free coordinate x2",
                count(tangent.value.len(), "entry", "entries"),
                count(n, "coordinate", "coordinates"),
                count(m, "constraint", "constraints"),
                count(n - m, "free coordinate", "free coordinates")
            ),
        );
    }
}

/// Every interval of `domain` names a coordinate, each at most once (the bounds are
/// checked by the parser).
fn check_domain(spec: &PlantSpec, names: &BTreeMap<String, Kind>, errors: &mut Errors) {
    let mut seen = std::collections::BTreeSet::new();
    let coordinates = || {
        spec.coordinates
            .value
            .iter()
            .map(Ident::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    };
    for interval in &spec.domain.value {
        let text = interval.coordinate.to_string();
        let message = match names.get(&text) {
            Some(Kind::Coordinate) if !seen.insert(text.clone()) => format!(
                "the domain of `{text}` is given twice in `domain`; keep one interval per coordinate"
            ),
            Some(Kind::Coordinate) => continue,
            Some(kind) => format!(
                "`domain` gives intervals of coordinates, and `{text}` is {}; the coordinates are {}",
                kind.describe(),
                coordinates()
            ),
            None => format!(
                "unknown coordinate `{text}` in `domain`; the coordinates are {}",
                coordinates()
            ),
        };
        errors.push(Error::new(interval.coordinate.span(), message));
    }
}

/// `count` followed by the singular or plural noun, for messages: "1 entry", "2 entries".
fn count(count: usize, one: &str, many: &str) -> String {
    format!("{count} {}", if count == 1 { one } else { many })
}

/// The definitions in order: each may use coordinates, velocities, parameters and
/// earlier definitions (binding in order is what rules out cycles); each joins `names`
/// once checked, with whether it depends on a velocity.
fn check_definitions(spec: &PlantSpec, names: &mut BTreeMap<String, Kind>, errors: &mut Errors) {
    let definitions = &spec.definitions.value;
    // Definitions are inlined, so one that uses an earlier one k times copies it k
    // times: a chain of doublings grows exponentially. Refuse what would not fit the
    // default operation budget rather than build it.
    let mut sizes: BTreeMap<String, u64> = BTreeMap::new();
    // The first one over is the one to fix; the ones built on it follow.
    let mut too_large = false;
    for (index, definition) in definitions.iter().enumerate() {
        let own = definition.name.to_string();
        if let Some(previous) = names.get(&own) {
            errors.push(Error::new(
                definition.name.span(),
                format!(
                    "duplicate name `{own}`: already declared as {}; every coordinate, velocity, parameter and definition needs its own name",
                    Kind::describe(*previous)
                ),
            ));
            continue;
        }
        if let Some(why) = items::reserved(&own) {
            errors.push(Error::new(
                definition.name.span(),
                format!("the name `{own}` is reserved for generated code ({why}); rename it"),
            ));
        }
        check_frames(&definition.entry, FieldName::Definitions, spec, errors);
        let mut velocities = false;
        definition.entry.expr.for_each_name(&mut |name: &Ident| {
            let text = name.to_string();
            let later = definitions[index..].iter().position(|d| d.name == text);
            match (names.get(&text), later) {
                (_, Some(0)) => errors.push(Error::new(
                    name.span(),
                    format!("definition `{own}` uses itself; a definition may use only coordinates, velocities, parameters and earlier definitions"),
                )),
                (None, Some(_)) => errors.push(Error::new(
                    name.span(),
                    format!("definition `{own}` uses `{text}`, which is defined after it; definitions bind in order, so move `{text}` before `{own}`"),
                )),
                (None, None) => errors.push(Error::new(
                    name.span(),
                    format!("unknown name `{text}` in definition `{own}`; {}", declared_list(spec)),
                )),
                (Some(Kind::Velocity | Kind::Definition { velocities: true }), _) => velocities = true,
                (Some(_), _) => {}
            }
        });
        let size = inlined_size(&definition.entry.expr, &sizes);
        if size > MAX_INLINED_SIZE && !too_large {
            too_large = true;
            errors.at(
                &definition.entry.origin,
                format!(
                    "definition `{own}` inlines to more than {MAX_INLINED_SIZE} operations (definitions are copied into each use, and this one uses earlier ones that already are large); use each large definition once, or declare the quantity as a parameter"
                ),
            );
        }
        sizes.insert(own.clone(), size);
        names.insert(own, Kind::Definition { velocities });
    }
}

/// The most operations one inlined definition may have: the default operation budget
/// of a generated function (`VSC_MAX_OPERATIONS`).
const MAX_INLINED_SIZE: u64 = crate::DEFAULT_MAX_OPERATIONS as u64;

/// The number of nodes of `expr` with every definition in `sizes` counted at its own
/// inlined size, saturating.
fn inlined_size(expr: &Expr, sizes: &BTreeMap<String, u64>) -> u64 {
    let go = |e: &Expr| inlined_size(e, sizes);
    match expr {
        Expr::Literal(_) | Expr::Frame(..) => 1,
        Expr::Name(name) => sizes.get(&name.to_string()).copied().unwrap_or(1),
        Expr::Neg(a) | Expr::Powi(a, _) => go(a).saturating_add(1),
        Expr::Binary(_, a, b) | Expr::Powf(a, b) => go(a).saturating_add(go(b)).saturating_add(1),
        Expr::Call(_, args) => args.iter().fold(1, |n, a| n.saturating_add(go(a))),
    }
}

fn check_names(
    entry: &Entry,
    field: FieldName,
    allows_velocities: bool,
    names: &BTreeMap<String, Kind>,
    spec: &PlantSpec,
    errors: &mut Errors,
) {
    check_frames(entry, field, spec, errors);
    entry.expr.for_each_name(&mut |name: &Ident| {
        let text = name.to_string();
        match names.get(&text) {
            None => errors.push(Error::new(
                name.span(),
                format!(
                    "unknown name `{text}` in `{}`; {}",
                    field.as_str(),
                    declared_list(spec)
                ),
            )),
            Some(Kind::Velocity) if !allows_velocities => errors.push(Error::new(
                name.span(),
                format!(
                    "`{}` may not depend on the velocity `{text}`: it is a function of the coordinates q only; velocity terms belong in {}",
                    field.as_str(),
                    velocity_fields(spec)
                ),
            )),
            Some(Kind::Definition { velocities: true }) if !allows_velocities => {
                errors.push(Error::new(
                    name.span(),
                    format!(
                        "`{}` may not use the definition `{text}`, which depends on a velocity: `{}` is a function of the coordinates q only; velocity terms belong in {}",
                        field.as_str(),
                        field.as_str(),
                        velocity_fields(spec)
                    ),
                ))
            }
            Some(_) => {}
        }
    });
}

/// Every `link.x` of `entry` names a link of the plant's URDF.
fn check_frames(entry: &Entry, field: FieldName, spec: &PlantSpec, errors: &mut Errors) {
    entry.expr.for_each_frame(&mut |link: &Ident, component| {
        let text = link.to_string();
        let message = match spec.dynamics.robot() {
            None => format!(
                "`{text}.{}` reads a frame of a URDF link, but `{}` declares no `urdf`; frames are available to plants declared with `urdf: \"robot.urdf\"`",
                component.name(),
                spec.name
            ),
            Some(robot) if robot.body(&text).is_none() => format!(
                "unknown link `{text}` in `{}`; the URDF's links are {}",
                field.as_str(),
                robot.link_names()
            ),
            Some(_) => return,
        };
        errors.push(Error::new(link.span(), message));
    });
}

/// The fields of `spec` that may use velocities, for messages.
fn velocity_fields(spec: &PlantSpec) -> &'static str {
    match spec.dynamics {
        Dynamics::Matrices { .. } => "`bias`",
        Dynamics::Energies { .. } => "`kinetic` (or `forces`)",
        Dynamics::Robot { .. } => "`forces`",
    }
}

fn declared_list(spec: &PlantSpec) -> String {
    let join = |names: &mut dyn Iterator<Item = String>| names.collect::<Vec<_>>().join(", ");
    let coordinates = join(&mut spec.coordinates.value.iter().map(Ident::to_string));
    let velocities = join(&mut spec.velocities.value.iter().map(Ident::to_string));
    let parameters = join(&mut spec.parameters.value.iter().map(|p| p.name.to_string()));
    let parameters = if parameters.is_empty() {
        "no parameters".to_string()
    } else {
        format!("parameters {parameters}")
    };
    let definitions = join(&mut spec.definitions.value.iter().map(|d| d.name.to_string()));
    let definitions = if definitions.is_empty() {
        String::new()
    } else {
        format!(", definitions {definitions}")
    };
    format!(
        "declared are coordinates {coordinates}, velocities {velocities}, {parameters}{definitions}"
    )
}
