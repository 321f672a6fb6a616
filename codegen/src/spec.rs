//! The plant specification: what a `plant!` declaration says, with the spans of the
//! source it came from.
//!
//! The same type is produced by the macro's parser ([`crate::parse`](fn@crate::parse)) and by
//! programmatic builders, and drives the whole pipeline.

use proc_macro2::{Ident, Span, TokenStream};

pub use crate::functions::Function;
pub use crate::urdf::{Body, Inertial, Joint, Robot, Transform};

/// A plant `M(q) q'' + F(q, q') = u + Jᵀ λ`, `φ(q) = 0` (eq. 1-2), optionally with free
/// coordinates `x2 = X2(q)` for the transformed model (eq. 8-12).
#[derive(Clone, Debug)]
pub struct PlantSpec {
    /// Doc comment lines of the declaration, without the `///`.
    pub docs: Vec<String>,
    /// Visibility of the generated struct.
    pub vis: syn::Visibility,
    /// Name of the generated struct.
    pub name: Ident,
    /// Generalized coordinates q, in order.
    pub coordinates: Field<Vec<Ident>>,
    /// Their velocities q', in the same order.
    pub velocities: Field<Vec<Ident>>,
    /// Parameters, which become public fields of the struct.
    pub parameters: Field<Vec<Parameter>>,
    /// `definitions: { name: expr, ... }`: named subexpressions, in order (empty when
    /// absent).
    pub definitions: Field<Vec<Definition>>,
    /// How M(q) and F(q, q') are declared.
    pub dynamics: Dynamics,
    /// Constraint φ(q).
    pub constraint: Field<Vec<Entry>>,
    /// Free coordinates X2(q) of the transformed model, if declared.
    pub tangent: Option<Field<Vec<Entry>>>,
    /// `domain: { q1: [0.1, 2.0], ... }`: the interval of each coordinate named there
    /// where the model is defined and checked (empty when absent); every other
    /// coordinate is checked on [`DEFAULT_INTERVAL`].
    pub domain: Field<Vec<Interval>>,
}

/// The interval the model checks sample a coordinate from when `domain` does not name it.
pub const DEFAULT_INTERVAL: [f64; 2] = [-1.0, 1.0];

/// One entry of `domain`: `q1: [lo, hi]`.
#[derive(Clone, Debug)]
pub struct Interval {
    /// The coordinate.
    pub coordinate: Ident,
    /// Its lower and upper bound, finite, `lo < hi` once checked.
    pub bounds: [f64; 2],
    /// The tokens of `[lo, hi]`, for errors about the interval.
    pub origin: TokenStream,
}

/// How the dynamics `M(q) q'' + F(q, q') = u + Jᵀ λ` (eq. 1) are declared.
#[derive(Clone, Debug)]
pub enum Dynamics {
    /// `inertia` and `bias`: M and F written out.
    Matrices {
        /// Inertia M(q), row by row.
        inertia: Field<Vec<Vec<Entry>>>,
        /// Bias F(q, q').
        bias: Field<Vec<Entry>>,
    },
    /// `kinetic`, `potential` and optionally `forces`: CasADi derives
    /// `M = ∂²T/∂q'²` and `F = (∂²T/∂q'∂q) q' − ∂T/∂q + ∂V/∂q − Q` (Lagrange's
    /// equations).
    Energies {
        /// Kinetic energy T(q, q'), quadratic in q'.
        kinetic: Field<Entry>,
        /// Potential energy V(q).
        potential: Field<Entry>,
        /// Non-conservative generalized forces Q(q, q'), if declared.
        forces: Option<Field<Vec<Entry>>>,
    },
    /// `urdf` (with `gravity` and optionally `forces`): T and V of the robot's links
    /// (`T = Σ ½ m |v_c|² + ½ ωᵀ I ω`, `V = −Σ m g·p_c`), then Lagrange's equations as
    /// for [`Dynamics::Energies`].
    Robot {
        /// The robot, with the tokens of the path literal.
        robot: Field<Robot>,
        /// The gravity vector in the world (root) frame, m/s².
        gravity: [f64; 3],
        /// Non-conservative generalized forces Q(q, q'), if declared.
        forces: Option<Field<Vec<Entry>>>,
    },
}

impl Dynamics {
    /// The robot whose frames expressions may use, if the dynamics come from a URDF.
    pub fn robot(&self) -> Option<&Robot> {
        match self {
            Dynamics::Robot { robot, .. } => Some(&robot.value),
            Dynamics::Matrices { .. } | Dynamics::Energies { .. } => None,
        }
    }
}

/// A field of the declaration: its value and where it was written.
#[derive(Clone, Debug)]
pub struct Field<T> {
    /// The parsed value.
    pub value: T,
    /// The tokens of the value, for errors that point at the whole field.
    pub origin: TokenStream,
}

impl<T> Field<T> {
    /// A field made by a program rather than parsed: errors point at the call site.
    pub fn synthetic(value: T) -> Self {
        Field {
            value,
            origin: TokenStream::new(),
        }
    }
}

/// A named subexpression of `definitions`: `name: expr`.
#[derive(Clone, Debug)]
pub struct Definition {
    /// The name fields and later definitions use.
    pub name: Ident,
    /// Its expression, which may use coordinates, velocities, parameters and earlier
    /// definitions.
    pub entry: Entry,
}

/// A parameter with its nominal value.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// The parameter's name, also the name of the struct field.
    pub name: Ident,
    /// The nominal value, given by `Default`.
    pub nominal: f64,
}

/// One entry of a vector or matrix field: an expression and its source tokens.
#[derive(Clone, Debug)]
pub struct Entry {
    /// The expression.
    pub expr: Expr,
    /// The tokens it was parsed from, for errors that point at the entry.
    pub origin: TokenStream,
}

impl Entry {
    /// An entry made by a program rather than parsed.
    pub fn synthetic(expr: Expr) -> Self {
        Entry {
            expr,
            origin: TokenStream::new(),
        }
    }
}

/// An expression of the declaration's small Rust-syntax language.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A finite constant.
    Literal(f64),
    /// A coordinate, velocity or parameter.
    Name(Ident),
    /// `-a`.
    Neg(Box<Expr>),
    /// `a + b`, `a - b`, `a * b`, `a / b`.
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// `a.powi(n)`.
    Powi(Box<Expr>, i32),
    /// `a.powf(b)`.
    Powf(Box<Expr>, Box<Expr>),
    /// `a.sqrt()`, `y.atan2(x)`, ... (or `sqrt(a)`, `atan2(y, x)`): a function of
    /// the language's table (`codegen/src/functions.rs`) on its arguments, the receiver
    /// first.
    Call(&'static Function, Vec<Expr>),
    /// `link.x`, `link.r01`, ...: a coordinate of a URDF link's frame in the world
    /// frame, a function of q.
    Frame(Ident, FrameComponent),
}

/// What `link.<component>` reads of a link's frame in the world frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameComponent {
    /// `x`, `y`, `z`: the origin's position, index 0, 1, 2.
    Position(usize),
    /// `r<i><j>`: entry (i, j) of the rotation from the link's frame to the world's.
    Rotation(usize, usize),
}

impl FrameComponent {
    /// The component called `name` (`x`, `y`, `z`, `r00` ... `r22`).
    pub fn from_name(name: &str) -> Option<FrameComponent> {
        match name.as_bytes() {
            [b'x'] => Some(FrameComponent::Position(0)),
            [b'y'] => Some(FrameComponent::Position(1)),
            [b'z'] => Some(FrameComponent::Position(2)),
            [b'r', i @ b'0'..=b'2', j @ b'0'..=b'2'] => Some(FrameComponent::Rotation(
                usize::from(i - b'0'),
                usize::from(j - b'0'),
            )),
            _ => None,
        }
    }

    /// The component's name as written.
    pub fn name(self) -> String {
        match self {
            FrameComponent::Position(k) => ["x", "y", "z"][k].to_string(),
            FrameComponent::Rotation(i, j) => format!("r{i}{j}"),
        }
    }
}

/// A binary arithmetic operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

impl Expr {
    /// A name made by a program rather than parsed.
    pub fn name(name: &str) -> Expr {
        Expr::Name(Ident::new(name, Span::call_site()))
    }

    /// Calls `visit` on every name the expression uses, in order of appearance.
    pub fn for_each_name<'a>(&'a self, visit: &mut impl FnMut(&'a Ident)) {
        match self {
            Expr::Literal(_) | Expr::Frame(..) => {}
            Expr::Name(name) => visit(name),
            Expr::Neg(a) | Expr::Powi(a, _) => a.for_each_name(visit),
            Expr::Call(_, args) => args.iter().for_each(|a| a.for_each_name(visit)),
            Expr::Binary(_, a, b) | Expr::Powf(a, b) => {
                a.for_each_name(visit);
                b.for_each_name(visit);
            }
        }
    }
}

impl Expr {
    /// Calls `visit` on each direct subexpression, in order.
    pub fn for_each_child<'a>(&'a self, mut visit: impl FnMut(&'a Expr)) {
        match self {
            Expr::Literal(_) | Expr::Name(_) | Expr::Frame(..) => {}
            Expr::Neg(a) | Expr::Powi(a, _) => visit(a),
            Expr::Binary(_, a, b) | Expr::Powf(a, b) => {
                visit(a);
                visit(b);
            }
            Expr::Call(_, args) => args.iter().for_each(visit),
        }
    }

    /// Moves the direct subexpressions out into `into`, leaving literals in their place.
    fn take_children(&mut self, into: &mut Vec<Expr>) {
        let mut take =
            |a: &mut Box<Expr>| into.push(std::mem::replace(&mut **a, Expr::Literal(0.0)));
        match self {
            Expr::Literal(_) | Expr::Name(_) | Expr::Frame(..) => {}
            Expr::Neg(a) | Expr::Powi(a, _) => take(a),
            Expr::Binary(_, a, b) | Expr::Powf(a, b) => {
                take(a);
                take(b);
            }
            Expr::Call(_, args) => into.append(args),
        }
    }
}

/// Dropping without recursion: a chain `a + b + ...` is a tree as deep as it has terms,
/// and the drop the compiler derives would take a stack frame per level.
impl Drop for Expr {
    fn drop(&mut self) {
        let mut pending = Vec::new();
        self.take_children(&mut pending);
        while let Some(mut expr) = pending.pop() {
            expr.take_children(&mut pending);
        }
    }
}

impl Expr {
    /// Calls `visit` on every frame the expression uses (`link.x`, ...), in order of
    /// appearance.
    pub fn for_each_frame<'a>(&'a self, visit: &mut impl FnMut(&'a Ident, FrameComponent)) {
        match self {
            Expr::Literal(_) | Expr::Name(_) => {}
            Expr::Frame(link, component) => visit(link, *component),
            Expr::Neg(a) | Expr::Powi(a, _) => a.for_each_frame(visit),
            Expr::Call(_, args) => args.iter().for_each(|a| a.for_each_frame(visit)),
            Expr::Binary(_, a, b) | Expr::Powf(a, b) => {
                a.for_each_frame(visit);
                b.for_each_frame(visit);
            }
        }
    }
}

/// Which field of the declaration something belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldName {
    /// `coordinates`
    Coordinates,
    /// `velocities`
    Velocities,
    /// `parameters`
    Parameters,
    /// `definitions`
    Definitions,
    /// `inertia`
    Inertia,
    /// `bias`
    Bias,
    /// `kinetic`
    Kinetic,
    /// `potential`
    Potential,
    /// `forces`
    Forces,
    /// `urdf`
    Urdf,
    /// `gravity`
    Gravity,
    /// `constraint`
    Constraint,
    /// `tangent`
    Tangent,
    /// `domain`
    Domain,
}

impl FieldName {
    /// Every field, in declaration order.
    pub const ALL: [FieldName; 14] = [
        FieldName::Coordinates,
        FieldName::Velocities,
        FieldName::Parameters,
        FieldName::Definitions,
        FieldName::Inertia,
        FieldName::Bias,
        FieldName::Kinetic,
        FieldName::Potential,
        FieldName::Forces,
        FieldName::Urdf,
        FieldName::Gravity,
        FieldName::Constraint,
        FieldName::Tangent,
        FieldName::Domain,
    ];

    /// The field's name as written.
    pub fn as_str(self) -> &'static str {
        match self {
            FieldName::Coordinates => "coordinates",
            FieldName::Velocities => "velocities",
            FieldName::Parameters => "parameters",
            FieldName::Definitions => "definitions",
            FieldName::Inertia => "inertia",
            FieldName::Bias => "bias",
            FieldName::Kinetic => "kinetic",
            FieldName::Potential => "potential",
            FieldName::Forces => "forces",
            FieldName::Urdf => "urdf",
            FieldName::Gravity => "gravity",
            FieldName::Constraint => "constraint",
            FieldName::Tangent => "tangent",
            FieldName::Domain => "domain",
        }
    }

    /// The field called `name`, if any.
    pub fn from_name(name: &str) -> Option<FieldName> {
        FieldName::ALL.into_iter().find(|f| f.as_str() == name)
    }
}

impl PlantSpec {
    /// Every declared name: coordinates, velocities, parameters and definitions.
    pub fn declared_names(&self) -> std::collections::BTreeSet<String> {
        self.coordinates
            .value
            .iter()
            .chain(&self.velocities.value)
            .chain(self.parameters.value.iter().map(|p| &p.name))
            .chain(self.definitions.value.iter().map(|d| &d.name))
            .map(ToString::to_string)
            .collect()
    }

    /// The spec with every use of a definition replaced by its expression (definitions
    /// inlined into later ones first), and no definitions left: what the bridge and
    /// the raw model see. Call it on a checked spec: a name that is no definition is
    /// left as it is. Without definitions that is the spec itself, borrowed.
    pub fn inlined(&self) -> std::borrow::Cow<'_, PlantSpec> {
        if self.definitions.value.is_empty() {
            return std::borrow::Cow::Borrowed(self);
        }
        let mut values: std::collections::BTreeMap<String, Expr> = Default::default();
        for definition in &self.definitions.value {
            let expr = substitute(&definition.entry.expr, &values);
            values.insert(definition.name.to_string(), expr);
        }
        let entry = |e: &Entry| Entry {
            expr: substitute(&e.expr, &values),
            origin: e.origin.clone(),
        };
        let entries = |f: &Field<Vec<Entry>>| Field {
            value: f.value.iter().map(entry).collect(),
            origin: f.origin.clone(),
        };
        let dynamics = match &self.dynamics {
            Dynamics::Matrices { inertia, bias } => Dynamics::Matrices {
                inertia: Field {
                    value: inertia
                        .value
                        .iter()
                        .map(|row| row.iter().map(entry).collect())
                        .collect(),
                    origin: inertia.origin.clone(),
                },
                bias: entries(bias),
            },
            Dynamics::Energies {
                kinetic,
                potential,
                forces,
            } => Dynamics::Energies {
                kinetic: Field {
                    value: entry(&kinetic.value),
                    origin: kinetic.origin.clone(),
                },
                potential: Field {
                    value: entry(&potential.value),
                    origin: potential.origin.clone(),
                },
                forces: forces.as_ref().map(entries),
            },
            Dynamics::Robot {
                robot,
                gravity,
                forces,
            } => Dynamics::Robot {
                robot: robot.clone(),
                gravity: *gravity,
                forces: forces.as_ref().map(entries),
            },
        };
        std::borrow::Cow::Owned(PlantSpec {
            docs: self.docs.clone(),
            vis: self.vis.clone(),
            name: self.name.clone(),
            coordinates: self.coordinates.clone(),
            velocities: self.velocities.clone(),
            parameters: self.parameters.clone(),
            definitions: Field::synthetic(Vec::new()),
            dynamics,
            constraint: entries(&self.constraint),
            tangent: self.tangent.as_ref().map(entries),
            domain: self.domain.clone(),
        })
    }

    /// The interval the model checks sample each coordinate from, in order: the one
    /// `domain` gives, else [`DEFAULT_INTERVAL`].
    pub fn intervals(&self) -> Vec<[f64; 2]> {
        self.coordinates
            .value
            .iter()
            .map(|c| {
                self.domain
                    .value
                    .iter()
                    .find(|i| i.coordinate == *c)
                    .map_or(DEFAULT_INTERVAL, |i| i.bounds)
            })
            .collect()
    }

    /// Number of coordinates n.
    pub fn n(&self) -> usize {
        self.coordinates.value.len()
    }

    /// Number of constraints m.
    pub fn m(&self) -> usize {
        self.constraint.value.len()
    }

    /// Number of free coordinates n − m (zero without `tangent`).
    pub fn p(&self) -> usize {
        self.tangent.as_ref().map_or(0, |t| t.value.len())
    }

    /// The entries of the expression field `field`, row-major for `inertia`; empty for
    /// the name fields and an absent `tangent`.
    pub fn entries(&self, field: FieldName) -> Vec<&Entry> {
        match (field, &self.dynamics) {
            (FieldName::Inertia, Dynamics::Matrices { inertia, .. }) => {
                inertia.value.iter().flatten().collect()
            }
            (FieldName::Bias, Dynamics::Matrices { bias, .. }) => bias.value.iter().collect(),
            (FieldName::Kinetic, Dynamics::Energies { kinetic, .. }) => vec![&kinetic.value],
            (FieldName::Potential, Dynamics::Energies { potential, .. }) => vec![&potential.value],
            (
                FieldName::Forces,
                Dynamics::Energies { forces, .. } | Dynamics::Robot { forces, .. },
            ) => forces.iter().flat_map(|f| &f.value).collect(),
            (FieldName::Inertia | FieldName::Bias, _)
            | (FieldName::Kinetic | FieldName::Potential | FieldName::Forces, _)
            | (FieldName::Urdf | FieldName::Gravity, _) => Vec::new(),
            (FieldName::Constraint, _) => self.constraint.value.iter().collect(),
            (FieldName::Tangent, _) => self.tangent.iter().flat_map(|t| &t.value).collect(),
            (FieldName::Definitions, _) => {
                self.definitions.value.iter().map(|d| &d.entry).collect()
            }
            (
                FieldName::Coordinates
                | FieldName::Velocities
                | FieldName::Parameters
                | FieldName::Domain,
                _,
            ) => Vec::new(),
        }
    }

    /// The tokens of field `field`, for errors about the field as a whole.
    pub fn origin(&self, field: FieldName) -> TokenStream {
        match field {
            FieldName::Coordinates => self.coordinates.origin.clone(),
            FieldName::Velocities => self.velocities.origin.clone(),
            FieldName::Parameters => self.parameters.origin.clone(),
            FieldName::Definitions => self.definitions.origin.clone(),
            FieldName::Inertia
            | FieldName::Bias
            | FieldName::Kinetic
            | FieldName::Potential
            | FieldName::Forces
            | FieldName::Urdf
            | FieldName::Gravity => self.dynamics_origin(field),
            FieldName::Constraint => self.constraint.origin.clone(),
            FieldName::Tangent => self
                .tangent
                .as_ref()
                .map_or_else(TokenStream::new, |t| t.origin.clone()),
            FieldName::Domain => self.domain.origin.clone(),
        }
    }
}

impl PlantSpec {
    /// The tokens of a dynamics field, empty when the plant's dynamics are declared
    /// another way.
    fn dynamics_origin(&self, field: FieldName) -> TokenStream {
        match (field, &self.dynamics) {
            (FieldName::Inertia, Dynamics::Matrices { inertia, .. }) => inertia.origin.clone(),
            (FieldName::Bias, Dynamics::Matrices { bias, .. }) => bias.origin.clone(),
            (FieldName::Kinetic, Dynamics::Energies { kinetic, .. }) => kinetic.origin.clone(),
            (FieldName::Potential, Dynamics::Energies { potential, .. }) => {
                potential.origin.clone()
            }
            (
                FieldName::Forces,
                Dynamics::Energies { forces, .. } | Dynamics::Robot { forces, .. },
            ) => forces
                .as_ref()
                .map_or_else(TokenStream::new, |f| f.origin.clone()),
            (FieldName::Urdf | FieldName::Gravity, Dynamics::Robot { robot, .. }) => {
                robot.origin.clone()
            }
            _ => TokenStream::new(),
        }
    }
}

/// `expr` with every name in `values` replaced by its expression.
fn substitute(expr: &Expr, values: &std::collections::BTreeMap<String, Expr>) -> Expr {
    let go = |e: &Expr| Box::new(substitute(e, values));
    match expr {
        Expr::Literal(_) | Expr::Frame(..) => expr.clone(),
        Expr::Name(name) => values
            .get(&name.to_string())
            .cloned()
            .unwrap_or_else(|| expr.clone()),
        Expr::Neg(a) => Expr::Neg(go(a)),
        Expr::Binary(op, a, b) => Expr::Binary(*op, go(a), go(b)),
        Expr::Powi(a, n) => Expr::Powi(go(a), *n),
        Expr::Powf(a, b) => Expr::Powf(go(a), go(b)),
        Expr::Call(function, args) => Expr::Call(
            function,
            args.iter().map(|a| substitute(a, values)).collect(),
        ),
    }
}
