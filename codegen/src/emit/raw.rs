//! The raw model: the declared expressions exactly as written, generic over
//! `ModelScalar`, for the numeric reference.

use std::collections::BTreeSet;

use proc_macro2::{Delimiter, Group, Ident, Literal, TokenStream, TokenTree};
use quote::{format_ident, quote};

use super::constants::literal;
use super::method::temp;
use super::{count, tuple};
use crate::spec::{
    BinaryOp, Dynamics, Entry, Expr, Field, FrameComponent, Joint, PlantSpec, Robot,
};

/// The `RawModel` impl and the impl of the dynamics' form (`RawMatrices` or
/// `RawEnergies`): the declared expressions, generic over the scalar.
pub(super) fn raw_model(spec: &PlantSpec) -> TokenStream {
    let name = &spec.name;
    let (n, m) = (count(spec.n()), count(spec.m()));
    let constraint = raw_vector(spec, &spec.constraint.value, false);
    let (form, reader) = match &spec.dynamics {
        Dynamics::Matrices { inertia, bias } => {
            (raw_matrices(spec, inertia, bias), quote!(matrices))
        }
        Dynamics::Energies {
            kinetic,
            potential,
            forces,
        } => (
            raw_energies(spec, &kinetic.value, &potential.value, forces.as_ref()),
            quote!(energies),
        ),
        Dynamics::Robot {
            robot,
            gravity,
            forces,
        } => (
            raw_robot(spec, &robot.value, *gravity, forces.as_ref()),
            quote!(energies),
        ),
    };
    quote! {
        #[automatically_derived]
        impl<R: ::vsc::Real> ::vsc::RawModel<#n, #m> for #name<R> {
            #[inline]
            fn raw_constraint<S: ::vsc::ModelScalar>(&self, q: [S; #n]) -> [S; #m] {
                #constraint
            }

            #[inline]
            fn read_dynamics<D: ::vsc::DynamicsReader<#n>>(&self, reader: D) -> D::Output {
                reader.#reader(self)
            }
        }

        #form
    }
}

/// The `RawMatrices` impl: `inertia` and `bias` as declared.
fn raw_matrices(
    spec: &PlantSpec,
    inertia: &Field<Vec<Vec<Entry>>>,
    bias: &Field<Vec<Entry>>,
) -> TokenStream {
    let name = &spec.name;
    let n = count(spec.n());
    let inertia_entries: Vec<&Entry> = inertia.value.iter().flatten().collect();
    let inertia_bindings = raw_bindings(spec, &inertia_entries, false);
    let (inertia_values, inertia_names) = raw_entries(spec, &inertia_entries);
    let rows = inertia_names
        .chunks(spec.n().max(1))
        .map(|row| quote!([#(#row),*]));
    let bias = raw_vector(spec, &bias.value, true);
    quote! {
        #[automatically_derived]
        impl<R: ::vsc::Real> ::vsc::RawMatrices<#n> for #name<R> {
            #[inline]
            fn raw_inertia<S: ::vsc::ModelScalar>(&self, q: [S; #n]) -> [[S; #n]; #n] {
                #inertia_bindings
                #inertia_values
                [#(#rows),*]
            }

            #[inline]
            fn raw_bias<S: ::vsc::ModelScalar>(&self, q: [S; #n], qd: [S; #n]) -> [S; #n] {
                #bias
            }
        }
    }
}

/// The `RawEnergies` impl: `kinetic`, `potential` and `forces` as declared.
fn raw_energies(
    spec: &PlantSpec,
    kinetic: &Entry,
    potential: &Entry,
    forces: Option<&Field<Vec<Entry>>>,
) -> TokenStream {
    let name = &spec.name;
    let n = count(spec.n());
    let kinetic = raw_scalar(spec, kinetic, true);
    let potential = raw_scalar(spec, potential, false);
    let forces = raw_forces(spec, forces);
    quote! {
        #[automatically_derived]
        impl<R: ::vsc::Real> ::vsc::RawEnergies<#n> for #name<R> {
            #[inline]
            fn raw_kinetic<S: ::vsc::ModelScalar>(&self, q: [S; #n], qd: [S; #n]) -> S {
                #kinetic
            }

            #[inline]
            fn raw_potential<S: ::vsc::ModelScalar>(&self, q: [S; #n]) -> S {
                #potential
            }

            #[inline]
            fn raw_forces<S: ::vsc::ModelScalar>(&self, q: [S; #n], qd: [S; #n]) -> [S; #n] {
                #forces
            }
        }
    }
}

/// The body of `raw_forces`: the declared `forces`, or zero.
fn raw_forces(spec: &PlantSpec, forces: Option<&Field<Vec<Entry>>>) -> TokenStream {
    let n = count(spec.n());
    match forces {
        Some(forces) => raw_vector(spec, &forces.value, true),
        None => quote!([S::from_f64(0.0); #n]),
    }
}

/// The `RawEnergies` impl of a URDF plant: the energies of its kinematic tree
/// (`vsc::robot`), which the plant carries as the table `URDF_BODIES`, and the
/// declared `forces`.
fn raw_robot(
    spec: &PlantSpec,
    robot: &Robot,
    gravity: [f64; 3],
    forces: Option<&Field<Vec<Entry>>>,
) -> TokenStream {
    let name = &spec.name;
    let n = count(spec.n());
    let b = count(robot.bodies.len());
    let vector = |v: &[f64; 3]| {
        let v = v.map(literal);
        quote!([#(#v),*])
    };
    let matrix = |m: &[[f64; 3]; 3]| {
        let rows = m.iter().map(vector);
        quote!([#(#rows),*])
    };
    let bodies = robot.bodies.iter().map(|body| {
        let parent = match body.parent {
            Some(p) => {
                let p = count(p);
                quote!(Some(#p))
            }
            None => quote!(None),
        };
        let joint = match body.joint {
            Joint::Fixed => quote!(::vsc::robot::Joint::Fixed),
            Joint::Revolute(k) => {
                let k = count(k);
                quote!(::vsc::robot::Joint::Revolute(#k))
            }
            Joint::Prismatic(k) => {
                let k = count(k);
                quote!(::vsc::robot::Joint::Prismatic(#k))
            }
        };
        let (rotation, translation, axis) = (
            matrix(&body.origin.rotation),
            vector(&body.origin.translation),
            vector(&body.axis),
        );
        let (com, inertia) = match &body.inertial {
            Some(i) => (vector(&i.com), matrix(&i.inertia)),
            None => (vector(&[0.0; 3]), matrix(&[[0.0; 3]; 3])),
        };
        let doc = format!(" `{}`", body.name);
        quote! {
            #[doc = #doc]
            ::vsc::robot::Body {
                parent: #parent,
                joint: #joint,
                origin_rotation: #rotation,
                origin_translation: #translation,
                axis: #axis,
                com: #com,
                inertia: #inertia,
            }
        }
    });
    let masses = robot.bodies.iter().enumerate().map(|(index, body)| {
        if body.inertial.is_some() {
            let mass = format_ident!("{}", robot.mass_parameter(index));
            quote!(S::from_f64(::vsc::Real::to_f64(self.#mass)))
        } else {
            quote!(S::from_f64(0.0))
        }
    });
    let masses = quote!(let masses = [#(#masses),*];);
    let gravity = vector(&gravity);
    let forces = raw_forces(spec, forces);
    let path = robot.path.display().to_string();
    let doc = format!(
        " The links of `{}`, root first, each after its parent: the kinematic tree of the raw model.",
        robot
            .path
            .file_name()
            .map_or_else(|| path.clone(), |f| f.to_string_lossy().into_owned())
    );
    quote! {
        // Cargo rebuilds the declaring crate, and so re-runs the derivation, when the
        // URDF changes.
        const _: &[u8] = include_bytes!(#path);

        impl<R: ::vsc::Real> #name<R> {
            #[doc = #doc]
            const URDF_BODIES: [::vsc::robot::Body; #b] = [#(#bodies),*];
        }

        #[automatically_derived]
        impl<R: ::vsc::Real> ::vsc::RawEnergies<#n> for #name<R> {
            #[inline]
            fn raw_kinetic<S: ::vsc::ModelScalar>(&self, q: [S; #n], qd: [S; #n]) -> S {
                #masses
                ::vsc::robot::kinetic_energy(&Self::URDF_BODIES, &masses, &q, &qd)
            }

            #[inline]
            fn raw_potential<S: ::vsc::ModelScalar>(&self, q: [S; #n]) -> S {
                #masses
                ::vsc::robot::potential_energy(&Self::URDF_BODIES, &masses, #gravity, &q)
            }

            #[inline]
            fn raw_forces<S: ::vsc::ModelScalar>(&self, q: [S; #n], qd: [S; #n]) -> [S; #n] {
                #forces
            }
        }
    }
}

/// The body of a raw function returning the one expression `entry`.
fn raw_scalar(spec: &PlantSpec, entry: &Entry, with_velocities: bool) -> TokenStream {
    let bindings = raw_bindings(spec, &[entry], with_velocities);
    let mut writer = Writer::new(spec.dynamics.robot(), 0);
    let value = writer.expr(&entry.expr);
    let lets = writer.lets;
    quote! {
        #bindings
        #lets
        #value
    }
}

/// The body of a raw function returning the vector `entries`.
pub(super) fn raw_vector(
    spec: &PlantSpec,
    entries: &[Entry],
    with_velocities: bool,
) -> TokenStream {
    let refs: Vec<&Entry> = entries.iter().collect();
    let bindings = raw_bindings(spec, &refs, with_velocities);
    let (values, names) = raw_entries(spec, &refs);
    quote! {
        #bindings
        #values
        [#(#names),*]
    }
}

/// One `let w<k> = ...;` per entry and the names, so that the returned array holds
/// names only: an operator inside an array literal whose tokens span several lines
/// (as the macro call site does) trips clippy's `possible_missing_comma`.
fn raw_entries(spec: &PlantSpec, entries: &[&Entry]) -> (TokenStream, Vec<Ident>) {
    let names: Vec<Ident> = (0..entries.len()).map(temp).collect();
    // The entries' temporaries come first, those of deep subexpressions after them.
    let mut writer = Writer::new(spec.dynamics.robot(), entries.len());
    let mut values = TokenStream::new();
    for (entry, name) in entries.iter().zip(&names) {
        let value = writer.expr(&entry.expr);
        values.extend(std::mem::take(&mut writer.lets));
        values.extend(quote!(let #name = #value;));
    }
    (values, names)
}

/// Binds the names `entries` use: coordinates (and velocities) destructured from the
/// arguments in one `let`, parameters converted to the scalar `S`, and the URDF's
/// `frames` if any entry reads one.
fn raw_bindings(spec: &PlantSpec, entries: &[&Entry], with_velocities: bool) -> TokenStream {
    let mut reads_frames = false;
    for entry in entries {
        entry.expr.for_each_frame(&mut |_, _| reads_frames = true);
    }
    let frames = if reads_frames {
        quote!(let frames = ::vsc::robot::frames(&Self::URDF_BODIES, &q);)
    } else {
        TokenStream::new()
    };
    let mut used = BTreeSet::new();
    for entry in entries {
        entry.expr.for_each_name(&mut |name| {
            used.insert(name.to_string());
        });
    }
    let pattern = |names: &[Ident]| {
        let entries = names.iter().map(|name| {
            if used.contains(&name.to_string()) {
                quote!(#name)
            } else {
                quote!(_)
            }
        });
        quote!([#(#entries),*])
    };
    let any_used = |names: &[Ident]| names.iter().any(|n| used.contains(&n.to_string()));
    let mut patterns = Vec::new();
    let mut values = Vec::new();
    if any_used(&spec.coordinates.value) {
        patterns.push(pattern(&spec.coordinates.value));
        values.push(quote!(q));
    }
    if with_velocities && any_used(&spec.velocities.value) {
        patterns.push(pattern(&spec.velocities.value));
        values.push(quote!(qd));
    }
    let destructure = if patterns.is_empty() {
        TokenStream::new()
    } else {
        let (pattern, value) = (tuple(patterns), tuple(values));
        quote!(let #pattern = #value;)
    };
    let parameters = spec
        .parameters
        .value
        .iter()
        .filter(|p| used.contains(&p.name.to_string()))
        .map(|p| {
            let name = &p.name;
            quote!(let #name = S::from_f64(::vsc::Real::to_f64(self.#name));)
        });
    quote! {
        #frames
        #destructure
        #(#parameters)*
    }
}

/// Binding strength, for parentheses: the emitted expression evaluates in exactly
/// the order the declaration wrote.
const SUM: u8 = 1;
const PRODUCT: u8 = 2;
const UNARY: u8 = 3;
const POSTFIX: u8 = 4;

/// How strongly `e`'s emitted form binds (its outermost operator).
fn strength(e: &Expr) -> u8 {
    match e {
        Expr::Neg(_) => UNARY,
        Expr::Binary(BinaryOp::Add | BinaryOp::Sub, ..) => SUM,
        Expr::Binary(BinaryOp::Mul | BinaryOp::Div, ..) => PRODUCT,
        _ => POSTFIX,
    }
}

/// The most levels an emitted expression has. rustc's own recursion overflows its stack
/// on expressions a few thousand levels deep (a sum of 10,000 terms, or 3,000 nested
/// parentheses, kill rustc 1.95 with SIGSEGV), so a deeper subexpression is bound to a
/// `let` of its own first, which keeps the arithmetic exactly as written.
const MAX_DEPTH: usize = 128;

/// Writes expressions as Rust over `S: ModelScalar`, binding each subexpression that
/// would be deeper than [`MAX_DEPTH`] to a temporary `w<k>` first.
struct Writer<'a> {
    robot: Option<&'a Robot>,
    /// The `let`s of the temporaries bound so far, in order.
    lets: TokenStream,
    /// The number of the next temporary.
    next: usize,
}

impl<'a> Writer<'a> {
    /// A writer whose temporaries start at `w<next>`.
    fn new(robot: Option<&'a Robot>, next: usize) -> Self {
        Writer {
            robot,
            lets: TokenStream::new(),
            next,
        }
    }

    /// `e`; the `let`s it needs join [`Writer::lets`].
    fn expr(&mut self, e: &Expr) -> TokenStream {
        let mut out = TokenStream::new();
        self.operand(e, 0, &mut out);
        out
    }

    /// Appends `e` to `out`, in parentheses if it binds less strongly than `at_least`,
    /// or as a temporary if it is too deep; returns the depth of what was appended.
    fn operand(&mut self, e: &Expr, at_least: u8, out: &mut TokenStream) -> usize {
        let mut tokens = TokenStream::new();
        let depth = self.write(e, &mut tokens);
        if depth >= MAX_DEPTH {
            let name = temp(self.next);
            self.next += 1;
            self.lets.extend(quote!(let #name = #tokens;));
            out.extend(quote!(#name));
            return 1;
        }
        if strength(e) >= at_least {
            out.extend(tokens);
        } else {
            out.extend([TokenTree::Group(Group::new(Delimiter::Parenthesis, tokens))]);
        }
        depth
    }

    /// Appends `e` to `out`; returns its depth. Each node's tokens are written once
    /// per level at most [`MAX_DEPTH`] deep: building `quote!(#a + #b)` over a whole
    /// tree would copy a long sum's tokens once per term.
    fn write(&mut self, e: &Expr, out: &mut TokenStream) -> usize {
        match e {
            Expr::Literal(value) => {
                let value = literal(*value);
                out.extend(quote!(S::from_f64(#value)));
                1
            }
            Expr::Name(name) => {
                out.extend(quote!(#name));
                1
            }
            Expr::Frame(link, component) => {
                let body = count(
                    self.robot
                        .and_then(|r| r.body(&link.to_string()))
                        .expect("check() resolved every frame to a link of the URDF"),
                );
                let entry = match component {
                    FrameComponent::Position(k) => {
                        let k = count(*k);
                        quote!(translation[#k])
                    }
                    FrameComponent::Rotation(i, j) => {
                        let (i, j) = (count(*i), count(*j));
                        quote!(rotation[#i][#j])
                    }
                };
                out.extend(quote!(frames[#body].#entry));
                1
            }
            Expr::Neg(a) => {
                out.extend(quote!(-));
                1 + self.operand(a, UNARY, out)
            }
            Expr::Binary(op, a, b) => {
                let strength = strength(e);
                let symbol = match op {
                    BinaryOp::Add => quote!(+),
                    BinaryOp::Sub => quote!(-),
                    BinaryOp::Mul => quote!(*),
                    BinaryOp::Div => quote!(/),
                };
                let left = self.operand(a, strength, out);
                out.extend(symbol);
                let right = self.operand(b, strength + 1, out);
                1 + left.max(right)
            }
            Expr::Powi(a, n) => {
                let depth = self.operand(a, POSTFIX, out);
                let n = Literal::i32_unsuffixed(*n);
                out.extend(quote!(.powi(#n)));
                1 + depth
            }
            Expr::Powf(a, b) => {
                let depth = self.operand(a, POSTFIX, out);
                let mut exponent = TokenStream::new();
                let exponent_depth = self.operand(b, 0, &mut exponent);
                out.extend(quote!(.powf(#exponent)));
                1 + depth.max(exponent_depth)
            }
            Expr::Call(function, args) => {
                let mut depth = self.operand(&args[0], POSTFIX, out);
                let mut rest = Vec::new();
                for arg in &args[1..] {
                    let mut tokens = TokenStream::new();
                    depth = depth.max(self.operand(arg, 0, &mut tokens));
                    rest.push(tokens);
                }
                let method = format_ident!("{}", function.name);
                out.extend(quote!(.#method(#(#rest),*)));
                1 + depth
            }
        }
    }
}
