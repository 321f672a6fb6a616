//! Parsing a `plant!` declaration into a [`PlantSpec`].
//!
//! Parsing checks syntax only (which fields exist, which expression forms are
//! allowed); sizes and names are checked afterwards by [`crate::check`](mod@crate::check).

use proc_macro2::{Ident, TokenStream};
use quote::ToTokens;
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{Error, Token, braced, bracketed};

use crate::errors::Errors;
use crate::functions;
use crate::spec::{
    BinaryOp, Definition, Dynamics, Entry, Expr, Field, FieldName, FrameComponent, Interval,
    Parameter, PlantSpec, Robot,
};
use crate::urdf;

impl Parse for PlantSpec {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(syn::Attribute::parse_outer)?;
        let docs = doc_lines(&attrs)?;
        let vis: syn::Visibility = input.parse()?;
        input.parse::<Token![struct]>()?;
        let name: Ident = input.parse()?;
        let body;
        braced!(body in input);
        let mut fields = RawFields::default();
        let mut errors = Errors::default();
        while !body.is_empty() {
            let key: Ident = body.parse()?;
            body.parse::<Token![:]>()?;
            let Some(field) = FieldName::from_name(&key.to_string()) else {
                // Skip the value so every unknown field is reported, not just the first.
                let _: TokenStream = parse_until_comma(&body)?;
                errors.push(Error::new(
                    key.span(),
                    format!(
                        "unknown field `{key}`; expected one of {}",
                        FieldName::ALL.map(FieldName::as_str).join(", ")
                    ),
                ));
                eat_comma(&body)?;
                continue;
            };
            if let Err(error) = fields.parse_value(field, &key, &body) {
                errors.push(error);
                let _: TokenStream = parse_until_comma(&body)?;
            }
            eat_comma(&body)?;
        }
        errors.finish()?;
        fields.finish(docs, vis, name)
    }
}

/// One field of the declaration as parsed: empty until given, and given once.
struct Slot<T>(Option<Field<T>>);

impl<T> Default for Slot<T> {
    fn default() -> Self {
        Slot(None)
    }
}

impl<T> Slot<T> {
    /// Parses the field's value with `parse` and keeps it, or reports at `key` that
    /// the field is given twice (the first value stands).
    fn fill(
        &mut self,
        key: &Ident,
        input: ParseStream,
        parse: impl FnOnce(ParseStream) -> syn::Result<T>,
    ) -> syn::Result<()> {
        let origin = input.fork().parse::<ValueTokens>()?.0;
        let value = parse(input)?;
        if self.0.is_some() {
            return Err(Error::new(
                key.span(),
                format!("field `{key}` is given twice; keep one"),
            ));
        }
        self.0 = Some(field_of(value, origin));
        Ok(())
    }
}

/// Field values as parsed, before the required ones are known to be present.
#[derive(Default)]
struct RawFields {
    coordinates: Slot<Vec<Ident>>,
    velocities: Slot<Vec<Ident>>,
    parameters: Slot<Vec<Parameter>>,
    definitions: Slot<Vec<Definition>>,
    inertia: Slot<Vec<Vec<Entry>>>,
    bias: Slot<Vec<Entry>>,
    kinetic: Slot<Entry>,
    potential: Slot<Entry>,
    forces: Slot<Vec<Entry>>,
    urdf: Slot<Robot>,
    gravity: Slot<[f64; 3]>,
    constraint: Slot<Vec<Entry>>,
    tangent: Slot<Vec<Entry>>,
    domain: Slot<Vec<Interval>>,
}

impl RawFields {
    fn parse_value(
        &mut self,
        field: FieldName,
        key: &Ident,
        input: ParseStream,
    ) -> syn::Result<()> {
        match field {
            FieldName::Coordinates => self.coordinates.fill(key, input, names),
            FieldName::Velocities => self.velocities.fill(key, input, names),
            FieldName::Parameters => self.parameters.fill(key, input, parameters),
            FieldName::Definitions => self.definitions.fill(key, input, definitions),
            FieldName::Inertia => self.inertia.fill(key, input, |i| matrix(i, field)),
            FieldName::Bias => self.bias.fill(key, input, |i| vector(i, field)),
            FieldName::Kinetic => self.kinetic.fill(key, input, |i| scalar(i, field)),
            FieldName::Potential => self.potential.fill(key, input, |i| scalar(i, field)),
            FieldName::Forces => self.forces.fill(key, input, |i| vector(i, field)),
            FieldName::Urdf => self.urdf.fill(key, input, |i| urdf::load(&i.parse()?)),
            FieldName::Gravity => self.gravity.fill(key, input, gravity),
            FieldName::Constraint => self.constraint.fill(key, input, |i| vector(i, field)),
            FieldName::Tangent => self.tangent.fill(key, input, |i| vector(i, field)),
            FieldName::Domain => self.domain.fill(key, input, domain),
        }
    }

    fn finish(
        self,
        docs: Vec<String>,
        vis: syn::Visibility,
        name: Ident,
    ) -> syn::Result<PlantSpec> {
        let mut errors = Errors::default();
        let missing = |field: &str, add: &str| {
            Error::new(
                name.span(),
                format!("missing field `{field}` in the declaration of `{name}`; add {add}"),
            )
        };
        let robot = self.urdf.0.as_ref();
        // A URDF names the coordinates after its movable joints, the velocities after
        // the coordinates, unless the declaration renames them.
        let coordinates = match (self.coordinates.0, robot) {
            (Some(coordinates), _) => Some(coordinates),
            (None, Some(robot)) => {
                let span = span_of(&robot.origin);
                let mut names = Vec::new();
                for (joint, line) in robot.value.joints.iter().zip(&robot.value.joint_lines) {
                    if urdf::is_identifier(joint) {
                        names.push(Ident::new(joint, span));
                    } else {
                        let message = urdf::not_identifier(
                            "joint",
                            joint,
                            "it names a coordinate",
                            ", or name the coordinates yourself with `coordinates: [...]`, one name per movable joint in order",
                        );
                        errors.push(Error::new(span, robot.value.problem(*line, &message)));
                    }
                }
                (names.len() == robot.value.joints.len()).then(|| Field::synthetic(names))
            }
            (None, None) => None,
        };
        let velocities = self.velocities.0.or_else(|| {
            let coordinates = coordinates.as_ref().filter(|_| robot.is_some())?;
            Some(Field::synthetic(
                coordinates
                    .value
                    .iter()
                    .map(|c| Ident::new(&format!("d{}", syn::ext::IdentExt::unraw(c)), c.span()))
                    .collect(),
            ))
        });
        if coordinates.is_none() && robot.is_none() {
            errors.push(missing(
                "coordinates",
                "`coordinates: [q1, q2]`, the names of the generalized coordinates q",
            ));
        }
        if velocities.is_none() && robot.is_none() {
            errors.push(missing(
                "velocities",
                "`velocities: [dq1, dq2]`, one velocity name per coordinate",
            ));
        }
        let mut parameters = self
            .parameters
            .0
            .unwrap_or_else(|| Field::synthetic(Vec::new()));
        if let Some(robot) = robot {
            let span = span_of(&robot.origin);
            for (index, body) in robot.value.bodies.iter().enumerate() {
                if let Some(inertial) = &body.inertial {
                    parameters.value.push(Parameter {
                        name: Ident::new(&robot.value.mass_parameter(index), span),
                        nominal: inertial.mass,
                    });
                }
            }
        }
        let dynamics = dynamics(
            DynamicsFields {
                inertia: self.inertia.0,
                bias: self.bias.0,
                kinetic: self.kinetic.0,
                potential: self.potential.0,
                forces: self.forces.0,
                urdf: self.urdf.0,
                gravity: self.gravity.0,
            },
            &name,
        );
        let dynamics = match dynamics {
            Ok(dynamics) => Some(dynamics),
            Err(error) => {
                errors.push(error);
                None
            }
        };
        if self.constraint.0.is_none() {
            errors.push(missing(
                "constraint",
                "`constraint: [...]`, the constraints φ(q) = 0",
            ));
        }
        errors.finish()?;
        let (Some(coordinates), Some(velocities), Some(dynamics), Some(constraint)) =
            (coordinates, velocities, dynamics, self.constraint.0)
        else {
            unreachable!("every missing field was reported above");
        };
        let mut spec = PlantSpec {
            docs,
            vis,
            name,
            coordinates,
            velocities,
            parameters,
            definitions: self
                .definitions
                .0
                .unwrap_or_else(|| Field::synthetic(Vec::new())),
            dynamics,
            constraint,
            tangent: self.tangent.0,
            domain: self
                .domain
                .0
                .unwrap_or_else(|| Field::synthetic(Vec::new())),
        };
        resolve_constants(&mut spec);
        Ok(spec)
    }
}

/// The fields that declare the dynamics, as given.
struct DynamicsFields {
    inertia: Option<Field<Vec<Vec<Entry>>>>,
    bias: Option<Field<Vec<Entry>>>,
    kinetic: Option<Field<Entry>>,
    potential: Option<Field<Entry>>,
    forces: Option<Field<Vec<Entry>>>,
    urdf: Option<Field<Robot>>,
    gravity: Option<Field<[f64; 3]>>,
}

/// The span of a field's first token, for names a URDF brings in.
fn span_of(origin: &TokenStream) -> proc_macro2::Span {
    origin
        .clone()
        .into_iter()
        .next()
        .map_or_else(proc_macro2::Span::call_site, |t| t.span())
}

/// The dynamics from the fields given: `inertia` and `bias`, or `kinetic` and
/// `potential`, or `urdf` (with `gravity`), the last two with optional `forces`; never
/// a mix.
fn dynamics(fields: DynamicsFields, name: &Ident) -> syn::Result<Dynamics> {
    let DynamicsFields {
        inertia,
        bias,
        kinetic,
        potential,
        forces,
        urdf,
        gravity,
    } = fields;
    if let Some(robot) = urdf {
        let mut errors = Errors::default();
        let written = [
            inertia.as_ref().map(|f| (&f.origin, "inertia")),
            bias.as_ref().map(|f| (&f.origin, "bias")),
            kinetic.as_ref().map(|f| (&f.origin, "kinetic")),
            potential.as_ref().map(|f| (&f.origin, "potential")),
        ];
        for (origin, field) in written.into_iter().flatten() {
            errors.at(
                origin,
                format!(
                    "`{field}` cannot be used with `urdf`: the URDF's links give the dynamics (M and F from their energies); add friction or springs with `forces`, or drop `urdf` and declare the dynamics yourself"
                ),
            );
        }
        errors.finish()?;
        return Ok(Dynamics::Robot {
            robot,
            gravity: gravity.map_or(DEFAULT_GRAVITY, |g| g.value),
            forces,
        });
    }
    if let Some(gravity) = gravity {
        return Err(Error::new_spanned(
            &gravity.origin,
            "`gravity` goes with `urdf`; with `inertia` and `bias`, or `kinetic` and `potential`, write gravity into the bias or the potential energy",
        ));
    }
    let matrices = inertia.is_some() || bias.is_some();
    let energies = kinetic.is_some() || potential.is_some() || forces.is_some();
    if matrices && energies {
        let mut errors = Errors::default();
        let energy_fields = [
            kinetic.as_ref().map(|f| (&f.origin, "kinetic")),
            potential.as_ref().map(|f| (&f.origin, "potential")),
            forces.as_ref().map(|f| (&f.origin, "forces")),
        ];
        for (origin, field) in energy_fields.into_iter().flatten() {
            errors.at(
                origin,
                format!(
                    "`{field}` cannot be used with `inertia` and `bias`: declare the dynamics one way, either M and F (`inertia` and `bias`) or the energies (`kinetic` and `potential`, with `forces` for non-conservative forces)"
                ),
            );
        }
        return Err(errors.finish().expect_err("an energy field is present"));
    }
    let missing = |field: &str, add: &str| {
        Error::new(
            name.span(),
            format!("missing field `{field}` in the declaration of `{name}`; add {add}"),
        )
    };
    if energies {
        return match (kinetic, potential) {
            (Some(kinetic), Some(potential)) => Ok(Dynamics::Energies {
                kinetic,
                potential,
                forces,
            }),
            (None, _) => Err(missing(
                "kinetic",
                "`kinetic: <T(q, q')>`, the kinetic energy, quadratic in the velocities",
            )),
            (Some(_), None) => Err(missing(
                "potential",
                "`potential: <V(q)>`, the potential energy (write `potential: 0.0` if there is none)",
            )),
        };
    }
    match (inertia, bias) {
        (Some(inertia), Some(bias)) => Ok(Dynamics::Matrices { inertia, bias }),
        (Some(_), None) => Err(missing(
            "bias",
            "`bias: [...]`, the bias F(q, q') with one entry per coordinate",
        )),
        (None, Some(_)) => Err(missing(
            "inertia",
            "`inertia: [[...], [...]]`, the inertia matrix M(q) row by row",
        )),
        (None, None) => Err(missing(
            "inertia",
            "`inertia: [[...], [...]]` and `bias: [...]` (M(q) and F(q, q')), or the energies `kinetic: <T(q, q')>` and `potential: <V(q)>`, or a robot `urdf: \"robot.urdf\"`",
        )),
    }
}

/// Replaces the names of [`functions::CONSTANTS`] (`PI`, `E`) by their values wherever
/// no coordinate, velocity or parameter of the declaration has the name: a declared
/// name wins, so a parameter called `E` (a Young's modulus, say) keeps working.
fn resolve_constants(spec: &mut PlantSpec) {
    let declared = spec.declared_names();
    fn resolve(expr: &mut Expr, declared: &std::collections::BTreeSet<String>) {
        match expr {
            Expr::Literal(_) | Expr::Frame(..) => {}
            Expr::Name(name) => {
                let text = name.to_string();
                if let Some(value) =
                    functions::constant(&text).filter(|_| !declared.contains(&text))
                {
                    *expr = Expr::Literal(value);
                }
            }
            Expr::Neg(a) | Expr::Powi(a, _) => resolve(a, declared),
            Expr::Binary(_, a, b) | Expr::Powf(a, b) => {
                resolve(a, declared);
                resolve(b, declared);
            }
            Expr::Call(_, args) => args.iter_mut().for_each(|a| resolve(a, declared)),
        }
    }
    let dynamics: Vec<&mut Entry> = match &mut spec.dynamics {
        Dynamics::Matrices { inertia, bias } => inertia
            .value
            .iter_mut()
            .flatten()
            .chain(bias.value.iter_mut())
            .collect(),
        Dynamics::Energies {
            kinetic,
            potential,
            forces,
        } => [&mut kinetic.value, &mut potential.value]
            .into_iter()
            .chain(forces.iter_mut().flat_map(|f| f.value.iter_mut()))
            .collect(),
        Dynamics::Robot { forces, .. } => {
            forces.iter_mut().flat_map(|f| f.value.iter_mut()).collect()
        }
    };
    let entries = dynamics
        .into_iter()
        .chain(spec.constraint.value.iter_mut())
        .chain(spec.tangent.iter_mut().flat_map(|t| t.value.iter_mut()))
        .chain(spec.definitions.value.iter_mut().map(|d| &mut d.entry));
    for entry in entries {
        resolve(&mut entry.expr, &declared);
    }
}

fn field_of<T>(value: T, origin: TokenStream) -> Field<T> {
    Field { value, origin }
}

/// The tokens of one field value: everything up to the next top-level comma.
struct ValueTokens(TokenStream);

impl Parse for ValueTokens {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        parse_until_comma(input).map(ValueTokens)
    }
}

fn parse_until_comma(input: ParseStream) -> syn::Result<TokenStream> {
    let mut tokens = TokenStream::new();
    while !input.is_empty() && !input.peek(Token![,]) {
        let tt: proc_macro2::TokenTree = input.parse()?;
        tokens.extend([tt]);
    }
    Ok(tokens)
}

fn eat_comma(input: ParseStream) -> syn::Result<()> {
    if !input.is_empty() {
        input.parse::<Token![,]>()?;
    }
    Ok(())
}

fn doc_lines(attrs: &[syn::Attribute]) -> syn::Result<Vec<String>> {
    let mut lines = Vec::new();
    for attr in attrs {
        let syn::Meta::NameValue(meta) = &attr.meta else {
            return Err(not_doc(attr));
        };
        if !meta.path.is_ident("doc") {
            return Err(not_doc(attr));
        }
        match &meta.value {
            syn::Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Str(text),
                ..
            }) => lines.push(text.value()),
            _ => return Err(not_doc(attr)),
        }
    }
    Ok(lines)
}

fn not_doc(attr: &syn::Attribute) -> Error {
    Error::new_spanned(
        attr,
        "only doc comments are allowed on a plant declaration; the generated struct derives Clone, Copy, Debug and PartialEq itself",
    )
}

/// `[a, b, c]`
fn names(input: ParseStream) -> syn::Result<Vec<Ident>> {
    let content;
    bracketed!(content in input);
    let list = Punctuated::<Ident, Token![,]>::parse_terminated(&content)?;
    Ok(list.into_iter().collect())
}

/// `{ alpha: 1.0, beta: -2 }`
fn parameters(input: ParseStream) -> syn::Result<Vec<Parameter>> {
    let content;
    braced!(content in input);
    let list = Punctuated::<ParameterDecl, Token![,]>::parse_terminated(&content)?;
    Ok(list.into_iter().map(|p| p.0).collect())
}

/// `{ q1: [0.1, 2.0], ... }`: each interval two number literals, the lower bound
/// first (which coordinates it names is checked by `check`).
fn domain(input: ParseStream) -> syn::Result<Vec<Interval>> {
    let content;
    braced!(content in input);
    let mut intervals = Vec::new();
    let mut errors = Errors::default();
    while !content.is_empty() {
        let coordinate: Ident = content.parse()?;
        content.parse::<Token![:]>()?;
        let origin = content.fork().parse::<ValueTokens>()?.0;
        match interval(&content, &coordinate) {
            Ok(bounds) => intervals.push(Interval {
                coordinate,
                bounds,
                origin,
            }),
            Err(error) => {
                errors.push(error);
                let _: TokenStream = parse_until_comma(&content)?;
            }
        }
        eat_comma(&content)?;
    }
    errors.finish().map(|()| intervals)
}

/// `[lo, hi]` with finite number literals, `lo < hi`.
fn interval(input: ParseStream, coordinate: &Ident) -> syn::Result<[f64; 2]> {
    let example = format!("like `{coordinate}: [-1.0, 1.0]`");
    if !input.peek(syn::token::Bracket) {
        let stray = parse_until_comma(input)?;
        return Err(Error::new_spanned(
            stray,
            format!(
                "the domain of `{coordinate}` must be an interval `[lo, hi]` of two numbers, {example}"
            ),
        ));
    }
    let content;
    let brackets = bracketed!(content in input);
    let list = Punctuated::<syn::Expr, Token![,]>::parse_terminated(&content)?;
    let mut bounds = Vec::new();
    for bound in &list {
        match number(bound) {
            Some(value) if value.is_finite() => bounds.push(value),
            _ => {
                return Err(Error::new_spanned(
                    bound,
                    format!(
                        "a bound of the domain of `{coordinate}` must be a finite number literal, {example}"
                    ),
                ));
            }
        }
    }
    let span = brackets.span.join();
    match bounds[..] {
        [lo, hi] if lo < hi => Ok([lo, hi]),
        [lo, hi] => Err(Error::new(
            span,
            format!(
                "the domain of `{coordinate}` is empty: its lower bound {lo} is not below its upper bound {hi}; write the lower bound first, {example}"
            ),
        )),
        _ => Err(Error::new(
            span,
            format!(
                "the domain of `{coordinate}` must be an interval `[lo, hi]` of two numbers, found {} entries; {example}",
                bounds.len()
            ),
        )),
    }
}

/// `{ name: expr, ... }`
fn definitions(input: ParseStream) -> syn::Result<Vec<Definition>> {
    let content;
    braced!(content in input);
    let list = Punctuated::<DefinitionDecl, Token![,]>::parse_terminated(&content)?;
    let mut definitions = Vec::new();
    let mut errors = Errors::default();
    for decl in list {
        match lower(&decl.value, FieldName::Definitions) {
            Ok(expr) => definitions.push(Definition {
                name: decl.name,
                entry: Entry {
                    expr,
                    origin: decl.value.to_token_stream(),
                },
            }),
            Err(error) => errors.push(error),
        }
    }
    errors.finish().map(|()| definitions)
}

struct DefinitionDecl {
    name: Ident,
    value: syn::Expr,
}

impl Parse for DefinitionDecl {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let name: Ident = input.parse()?;
        input.parse::<Token![:]>()?;
        Ok(DefinitionDecl {
            name,
            value: input.parse()?,
        })
    }
}

struct ParameterDecl(Parameter);

impl Parse for ParameterDecl {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let name: Ident = input.parse()?;
        input.parse::<Token![:]>()?;
        let value: syn::Expr = input.parse()?;
        let nominal = match number(&value) {
            Some(v) if v.is_finite() => v,
            _ if literal_of(&value).and_then(suffix).is_some() => {
                let lit = literal_of(&value).expect("a suffixed literal");
                return Err(suffixed(lit, &format!("as the nominal value of `{name}`")));
            }
            _ => {
                return Err(Error::new_spanned(
                    &value,
                    format!(
                        "the nominal value of parameter `{name}` must be a number literal, like `{name}: 1.0`"
                    ),
                ));
            }
        };
        Ok(ParameterDecl(Parameter { name, nominal }))
    }
}

/// A number literal, possibly negated.
fn number(expr: &syn::Expr) -> Option<f64> {
    match expr {
        syn::Expr::Lit(syn::ExprLit { lit, .. }) => literal_value(lit),
        syn::Expr::Unary(syn::ExprUnary {
            op: syn::UnOp::Neg(_),
            expr,
            ..
        }) => number(expr).map(|v| -v),
        _ => None,
    }
}

/// The literal of a number literal, possibly negated.
fn literal_of(expr: &syn::Expr) -> Option<&syn::Lit> {
    match expr {
        syn::Expr::Lit(syn::ExprLit { lit, .. }) => Some(lit),
        syn::Expr::Unary(syn::ExprUnary {
            op: syn::UnOp::Neg(_),
            expr,
            ..
        }) => literal_of(expr),
        _ => None,
    }
}

/// The suffix of a number literal that is not an f64 (`1.0f32`, `2u8`), if it has one.
fn suffix(lit: &syn::Lit) -> Option<&str> {
    let suffix = match lit {
        syn::Lit::Float(f) => f.suffix(),
        syn::Lit::Int(i) => i.suffix(),
        _ => return None,
    };
    (!matches!(suffix, "" | "f64")).then_some(suffix)
}

/// The error for a number literal with a suffix other than `f64`, used `place`.
fn suffixed(lit: &syn::Lit, place: &str) -> Error {
    let written = lit.to_token_stream().to_string();
    let suffix = suffix(lit).unwrap_or_default();
    let bare = written.strip_suffix(suffix).unwrap_or(&written);
    let bare = if matches!(lit, syn::Lit::Int(_)) {
        format!("{bare}.0")
    } else {
        bare.to_string()
    };
    Error::new_spanned(
        lit,
        format!(
            "the literal `{written}` {place} has the suffix `{suffix}`: literals of a declaration are f64 (or unsuffixed) and the generated code converts them to its scalar; write `{bare}`"
        ),
    )
}

fn literal_value(lit: &syn::Lit) -> Option<f64> {
    match lit {
        syn::Lit::Float(f) if matches!(f.suffix(), "" | "f64") => f.base10_parse().ok(),
        syn::Lit::Int(i) if matches!(i.suffix(), "" | "f64") => i.base10_parse::<f64>().ok(),
        _ => None,
    }
}

/// `[[a, b], [c, d]]`
fn matrix(input: ParseStream, field: FieldName) -> syn::Result<Vec<Vec<Entry>>> {
    let content;
    bracketed!(content in input);
    let mut rows = Vec::new();
    let mut errors = Errors::default();
    while !content.is_empty() {
        if !content.peek(syn::token::Bracket) {
            let stray: TokenStream = parse_until_comma(&content)?;
            errors.at(
                &stray,
                format!(
                    "`{}` must be a matrix written row by row, like `[[a, b], [c, d]]`",
                    field.as_str()
                ),
            );
        } else {
            match vector(&content, field) {
                Ok(row) => rows.push(row),
                Err(error) => errors.push(error),
            }
        }
        eat_comma(&content)?;
    }
    errors.finish().map(|()| rows)
}

/// Gravity in the world frame when `gravity` is not given: 9.81 m/s² along −z.
const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// `[gx, gy, gz]`, three number literals.
fn gravity(input: ParseStream) -> syn::Result<[f64; 3]> {
    let content;
    let brackets = bracketed!(content in input);
    let list = Punctuated::<syn::Expr, Token![,]>::parse_terminated(&content)?;
    let values: Vec<f64> = list
        .iter()
        .map(|e| {
            number(e).filter(|v| v.is_finite()).ok_or_else(|| {
                Error::new_spanned(
                    e,
                    "a gravity component must be a number literal, like `-9.81`",
                )
            })
        })
        .collect::<syn::Result<_>>()?;
    values.try_into().map_err(|values: Vec<f64>| {
        Error::new(
            brackets.span.join(),
            format!(
                "`gravity` is the vector [gx, gy, gz] in the world frame, found {} entries",
                values.len()
            ),
        )
    })
}

/// One expression.
fn scalar(input: ParseStream, field: FieldName) -> syn::Result<Entry> {
    let expr: syn::Expr = input.parse()?;
    Ok(Entry {
        expr: lower(&expr, field)?,
        origin: expr.to_token_stream(),
    })
}

/// `[a, b]`
fn vector(input: ParseStream, field: FieldName) -> syn::Result<Vec<Entry>> {
    let content;
    bracketed!(content in input);
    let list = Punctuated::<syn::Expr, Token![,]>::parse_terminated(&content)?;
    let mut entries = Vec::new();
    let mut errors = Errors::default();
    for expr in list {
        match lower(&expr, field) {
            Ok(lowered) => entries.push(Entry {
                expr: lowered,
                origin: expr.to_token_stream(),
            }),
            Err(error) => errors.push(error),
        }
    }
    errors.finish().map(|()| entries)
}

/// Turns a Rust expression into the declaration language, rejecting everything else
/// at its span.
fn lower(expr: &syn::Expr, field: FieldName) -> syn::Result<Expr> {
    let label = field.as_str();
    match expr {
        syn::Expr::Lit(syn::ExprLit { lit, .. }) => match literal_value(lit) {
            Some(v) if v.is_finite() => Ok(Expr::Literal(v)),
            _ if suffix(lit).is_some() => Err(suffixed(lit, &format!("in `{label}`"))),
            _ => Err(Error::new_spanned(
                lit,
                format!(
                    "unsupported literal in `{label}`: only finite number literals (like `2.0`) are allowed"
                ),
            )),
        },
        syn::Expr::Path(path) if path.qself.is_none() => match path.path.get_ident() {
            Some(name) => Ok(Expr::Name(name.clone())),
            None => Err(Error::new_spanned(
                path,
                format!(
                    "unsupported path in `{label}`: use a declared coordinate, velocity or parameter name"
                ),
            )),
        },
        syn::Expr::Field(access) => {
            let link = match &*access.base {
                syn::Expr::Path(path) if path.qself.is_none() => path.path.get_ident(),
                _ => None,
            };
            let component = match &access.member {
                syn::Member::Named(member) => FrameComponent::from_name(&member.to_string()),
                syn::Member::Unnamed(_) => None,
            };
            match (link, component) {
                (Some(link), Some(component)) => Ok(Expr::Frame(link.clone(), component)),
                _ => Err(Error::new_spanned(
                    access,
                    format!(
                        "unsupported field access in `{label}`: a URDF link's frame is read as `link.x`, `link.y`, `link.z` (its origin in the world frame) or `link.r00` ... `link.r22` (its rotation to the world frame)"
                    ),
                )),
            }
        }
        syn::Expr::Paren(paren) => lower(&paren.expr, field),
        syn::Expr::Group(group) => lower(&group.expr, field),
        syn::Expr::Unary(syn::ExprUnary {
            op: syn::UnOp::Neg(_),
            expr: inner,
            ..
        }) => Ok(Expr::Neg(Box::new(lower(inner, field)?))),
        syn::Expr::Binary(binary) => {
            let op = match binary.op {
                syn::BinOp::Add(_) => BinaryOp::Add,
                syn::BinOp::Sub(_) => BinaryOp::Sub,
                syn::BinOp::Mul(_) => BinaryOp::Mul,
                syn::BinOp::Div(_) => BinaryOp::Div,
                _ => {
                    return Err(Error::new_spanned(
                        binary.op,
                        format!(
                            "unsupported operator in `{label}`; allowed: {}",
                            functions::supported()
                        ),
                    ));
                }
            };
            let left = lower(&binary.left, field)?;
            let right = lower(&binary.right, field)?;
            Ok(Expr::Binary(op, Box::new(left), Box::new(right)))
        }
        syn::Expr::MethodCall(call) => {
            let receiver = lower(&call.receiver, field)?;
            let args: Vec<&syn::Expr> = call.args.iter().collect();
            apply(&call.method, receiver, &args, field, expr)
        }
        syn::Expr::Call(call) => {
            let syn::Expr::Path(path) = &*call.func else {
                return Err(unsupported(expr, label, "this call"));
            };
            let Some(function) = path.path.get_ident() else {
                return Err(function_path(path, label));
            };
            let Some((first, rest)) = call
                .args
                .iter()
                .collect::<Vec<_>>()
                .split_first()
                .map(|(f, r)| (*f, r.to_vec()))
            else {
                return Err(Error::new_spanned(
                    expr,
                    format!("`{function}` needs an argument in `{label}`"),
                ));
            };
            let receiver = lower(first, field)?;
            apply(function, receiver, &rest, field, expr)
        }
        syn::Expr::If(_) => Err(unsupported(expr, label, "`if` expressions")),
        syn::Expr::Match(_) => Err(unsupported(expr, label, "`match` expressions")),
        syn::Expr::Closure(_) => Err(unsupported(expr, label, "closures")),
        syn::Expr::Block(_) | syn::Expr::Unsafe(_) => Err(unsupported(expr, label, "blocks")),
        syn::Expr::Index(_) => Err(unsupported(expr, label, "indexing")),
        syn::Expr::Macro(_) => Err(unsupported(expr, label, "macro calls")),
        _ => Err(unsupported(expr, label, "this syntax")),
    }
}

fn unsupported(expr: &syn::Expr, field: &str, what: &str) -> Error {
    Error::new_spanned(
        expr,
        format!(
            "unsupported syntax in `{field}`: {what} cannot be used (the model must be one smooth expression, emitted as branch-free code); allowed: {}",
            functions::supported()
        ),
    )
}

/// The error for a call of a path, `f64::sin(q1)` or `foo::bar(q1)`: the functions are
/// called by their name alone.
fn function_path(path: &syn::ExprPath, field: &str) -> Error {
    let segments: Vec<String> = path
        .path
        .segments
        .iter()
        .map(|s| s.ident.to_string())
        .collect();
    let written = segments.join("::");
    let last = segments.last().map_or("", String::as_str);
    let known = matches!(last, "powi" | "powf") || functions::by_name(last).is_some();
    if known {
        let example = functions::by_name(last).map_or_else(
            || format!("`a.{last}(2)`"),
            |f| {
                let names = ["a", "b", "c"];
                let rest = names[1..f.arity].join(", ");
                let free = names[..f.arity].join(", ");
                format!("`a.{last}({rest})` or `{last}({free})`")
            },
        );
        return Error::new_spanned(
            path,
            format!(
                "`{written}` in `{field}` names `{last}` through a path; write {example} (expressions are generic over the generated code's scalar, so no type is named)"
            ),
        );
    }
    Error::new_spanned(
        path,
        format!(
            "unknown function `{written}` in `{field}`; supported: {}",
            functions::supported()
        ),
    )
}

fn unknown_function(name: &impl ToTokens, field: &str) -> Error {
    Error::new_spanned(
        name,
        format!(
            "unknown method `{}` in `{field}`; supported: {}",
            name.to_token_stream(),
            functions::methods()
        ),
    )
}

/// `receiver.method(args)` or `method(receiver, args)`.
fn apply(
    method: &Ident,
    receiver: Expr,
    args: &[&syn::Expr],
    field: FieldName,
    whole: &syn::Expr,
) -> syn::Result<Expr> {
    let label = field.as_str();
    let name = method.to_string();
    // `expected` arguments besides the receiver; a free call `f(a, b)` counts its
    // first argument too, and the message counts as the user wrote it.
    let free = matches!(whole, syn::Expr::Call(_));
    let arity = |expected: usize| {
        if args.len() == expected {
            return Ok(());
        }
        let plural = |n: usize| if n == 1 { "" } else { "s" };
        let message = if free {
            let (expected, found) = (expected + 1, args.len() + 1);
            format!(
                "`{name}` takes {expected} argument{} in `{label}`, found {found}",
                plural(expected)
            )
        } else {
            format!(
                "`{name}` takes {expected} argument{} besides its receiver in `{label}`, found {}",
                plural(expected),
                args.len()
            )
        };
        Err(Error::new_spanned(whole, message))
    };
    match name.as_str() {
        "powi" => {
            arity(1)?;
            let exponent = number(args[0])
                .filter(|v| v.fract() == 0.0 && v.abs() <= f64::from(i32::MAX))
                .ok_or_else(|| {
                    Error::new_spanned(
                        args[0],
                        format!("the exponent of `powi` in `{label}` must be an integer literal, like `.powi(2)`; use `.powf(e)` for other exponents"),
                    )
                })?;
            Ok(Expr::Powi(Box::new(receiver), exponent as i32))
        }
        "powf" => {
            arity(1)?;
            let exponent = lower(args[0], field)?;
            Ok(Expr::Powf(Box::new(receiver), Box::new(exponent)))
        }
        _ => match functions::by_name(&name) {
            Some(function) => {
                arity(function.arity - 1)?;
                let mut arguments = vec![receiver];
                for arg in args {
                    arguments.push(lower(arg, field)?);
                }
                Ok(Expr::Call(function, arguments))
            }
            None => Err(unknown_function(method, label)),
        },
    }
}
