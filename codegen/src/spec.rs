//! The plant specification: what a `plant!` declaration says, with the spans of the
//! source it came from.
//!
//! The same type is produced by the macro's parser ([`crate::parse`](fn@crate::parse)) and by
//! programmatic builders, and drives the whole pipeline.

use proc_macro2::{Ident, Span, TokenStream};

pub use crate::functions::Function;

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
    /// Inertia M(q), row by row.
    pub inertia: Field<Vec<Vec<Entry>>>,
    /// Bias F(q, q').
    pub bias: Field<Vec<Entry>>,
    /// Constraint φ(q).
    pub constraint: Field<Vec<Entry>>,
    /// Free coordinates X2(q) of the transformed model, if declared.
    pub tangent: Option<Field<Vec<Entry>>>,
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
            Expr::Literal(_) => {}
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
    /// `constraint`
    Constraint,
    /// `tangent`
    Tangent,
}

impl FieldName {
    /// Every field, in declaration order.
    pub const ALL: [FieldName; 8] = [
        FieldName::Coordinates,
        FieldName::Velocities,
        FieldName::Parameters,
        FieldName::Definitions,
        FieldName::Inertia,
        FieldName::Bias,
        FieldName::Constraint,
        FieldName::Tangent,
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
            FieldName::Constraint => "constraint",
            FieldName::Tangent => "tangent",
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
    /// left as it is.
    pub fn inlined(&self) -> PlantSpec {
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
        PlantSpec {
            inertia: Field {
                value: self
                    .inertia
                    .value
                    .iter()
                    .map(|row| row.iter().map(entry).collect())
                    .collect(),
                origin: self.inertia.origin.clone(),
            },
            bias: entries(&self.bias),
            constraint: entries(&self.constraint),
            tangent: self.tangent.as_ref().map(entries),
            definitions: Field::synthetic(Vec::new()),
            ..self.clone()
        }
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
        match field {
            FieldName::Inertia => self.inertia.value.iter().flatten().collect(),
            FieldName::Bias => self.bias.value.iter().collect(),
            FieldName::Constraint => self.constraint.value.iter().collect(),
            FieldName::Tangent => self.tangent.iter().flat_map(|t| &t.value).collect(),
            FieldName::Definitions => self.definitions.value.iter().map(|d| &d.entry).collect(),
            FieldName::Coordinates | FieldName::Velocities | FieldName::Parameters => Vec::new(),
        }
    }

    /// The tokens of field `field`, for errors about the field as a whole.
    pub fn origin(&self, field: FieldName) -> TokenStream {
        match field {
            FieldName::Coordinates => self.coordinates.origin.clone(),
            FieldName::Velocities => self.velocities.origin.clone(),
            FieldName::Parameters => self.parameters.origin.clone(),
            FieldName::Definitions => self.definitions.origin.clone(),
            FieldName::Inertia => self.inertia.origin.clone(),
            FieldName::Bias => self.bias.origin.clone(),
            FieldName::Constraint => self.constraint.origin.clone(),
            FieldName::Tangent => self
                .tangent
                .as_ref()
                .map_or_else(TokenStream::new, |t| t.origin.clone()),
        }
    }
}

/// `expr` with every name in `values` replaced by its expression.
fn substitute(expr: &Expr, values: &std::collections::BTreeMap<String, Expr>) -> Expr {
    let go = |e: &Expr| Box::new(substitute(e, values));
    match expr {
        Expr::Literal(_) => expr.clone(),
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
