//! One generated trait method: its arguments, the bindings of the inputs it reads, one
//! `let` per statement of CasADi's program, and the outputs assembled column by column.

use std::collections::BTreeSet;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use super::constants::Constants;
use super::{Dims, count, tuple, vsc_path};
use crate::items::{Argument, Input, Item, Shape, Size};
use crate::spec::PlantSpec;
use crate::tape::{Op, Operand, Program};

/// One trait method: bindings of the inputs it uses, one `let` per statement, and
/// the outputs assembled column by column.
pub(super) fn method(spec: &PlantSpec, item: &Item, program: &Program) -> TokenStream {
    let name = format_ident!("{}", item.name);
    let doc = format!(" {}", item.doc);
    let operations = format!(
        " Straight-line code derived by CasADi: {} operations.",
        program.statements.len()
    );
    let (arguments, returns) = signature(item, Dims::of(spec));
    let arguments = arguments.iter().map(|(name, ty)| quote!(#name: #ty));
    let bindings = bindings(spec, item, program);
    let constants = Constants::of(spec, program);
    let constant_bindings = constants.bindings();
    let statement = |k: usize| {
        let statement = &program.statements[k];
        let temp = temp(k);
        let args: Vec<TokenStream> = statement
            .args
            .iter()
            .map(|a| operand(spec, item, &constants, a))
            .collect();
        let value = op(statement.op, &args, &constants);
        quote!(let #temp = #value;)
    };
    let statements = statements(program.statements.len(), statement);
    let taint = taint(spec, item, program);
    let tainted = taint.is_some().then(|| quote!(+ taint));
    let results = program.outputs.iter().map(|output| {
        let (rows, cols) = (output.rows, output.cols);
        let columns = (0..cols).map(|c| {
            let column = (0..rows).map(|r| {
                let entry = match output.entries.get(c * rows + r).copied().flatten() {
                    Some(a) => operand(spec, item, &constants, &a),
                    None => constants.value(0.0),
                };
                quote!(#entry #tainted)
            });
            quote!([#(#column),*])
        });
        quote!(::vsc::__private::SMatrix::from_array_storage(::vsc::__private::ArrayStorage([#(#columns),*])))
    });
    let result = tuple(results.collect());
    quote! {
        #[doc = #doc]
        #[doc = ""]
        #[doc = #operations]
        #[inline]
        fn #name(&self, #(#arguments),*) -> #returns {
            #taint
            #bindings
            #constant_bindings
            #(#statements)*
            #result
        }
    }
}

/// For a control law, `let taint = (x₀ · 0 + x₁ · 0) + …;` (in a block that binds its
/// own `zero`) over every entry of every argument it reads (the parameters of `self`
/// and the surface weight aside), added to every entry of its result: `x · 0` is ±0
/// for a finite `x` and NaN for a NaN or infinite one, so a law given a non-finite
/// input returns a non-finite result instead of a finite lie (the boundary layer's
/// `max(ε1, ε2 |e|)` passes over a NaN ε1, and an infinite ε or integral saturates to a
/// finite input), and otherwise its result unchanged (`u + ±0 = u`), without a branch.
/// An entry that already makes every entry of the result non-finite
/// ([`Program::non_finite_everywhere`]: most of q, q' and the reference, which reach u
/// through sums and products) needs no term, and a law that needs none has no taint.
/// Bound before the inputs, which may shadow the arguments; `taint` is a reserved name
/// ([`crate::items::reserved`]).
fn taint(spec: &PlantSpec, item: &Item, program: &Program) -> Option<TokenStream> {
    item.gains?;
    let passed_on = program.non_finite_everywhere();
    let mut terms = Vec::new();
    for (position, &group) in item.inputs.iter().enumerate() {
        if matches!(group, Input::P | Input::Surface) {
            continue;
        }
        let (rows, cols) = group.dimensions(spec);
        let path = access(group);
        for index in 0..rows * cols {
            if passed_on.contains(&(position, index)) {
                continue;
            }
            let (row, col) = (
                Literal::usize_unsuffixed(index % rows),
                Literal::usize_unsuffixed(index / rows),
            );
            terms.push(match group.shape() {
                Shape::Scalar => quote!(#path * zero),
                _ => quote!(#path[#col][#row] * zero),
            });
        }
    }
    if terms.is_empty() {
        return None;
    }
    let sum = balanced_sum(&terms);
    Some(quote! {
        let taint = {
            let zero = R::from_f64(0.0);
            #sum
        };
    })
}

/// `terms` summed as a balanced tree, `a + b + (c + d)`: the sum's latency grows with
/// the logarithm of their number, not with it, since the compiler may not reassociate
/// floating-point additions itself. (A chain of 30 dependent additions is over 100
/// cycles, more than all of the paper plant's `t_vsc`.) `+` is left-associative, so
/// only a right operand of more than one term needs parentheses.
fn balanced_sum(terms: &[TokenStream]) -> TokenStream {
    match terms {
        [] => quote!(zero),
        [term] => term.clone(),
        _ => {
            let (left, right) = terms.split_at(terms.len() / 2);
            let left = balanced_sum(left);
            let right = match right {
                [term] => term.clone(),
                _ => {
                    let sum = balanced_sum(right);
                    quote!((#sum))
                }
            };
            quote!(#left + #right)
        }
    }
}

/// Up to this many statements a method is one `let` per statement.
///
/// Beyond, the statements are grouped (see [`statements`]): rustc's debug info nests
/// one lexical scope per `let`, and a debug build overflows rustc's stack at about
/// 2 500 nested scopes (docs/PERFORMANCE.md).
const FLAT_LIMIT: usize = 1000;

/// The method's statements in CasADi's order, `emit(k)` being statement `k`'s `let`.
///
/// Up to [`FLAT_LIMIT`] statements, one after the other. Beyond, in runs of
/// `g = max(64, ⌈√len⌉)`, each run a block of its own `let`s whose results one outer
/// `let` binds, so that lexical scopes nest at most `len / g + g ≤ 2 √len + 64` deep
/// instead of `len` deep (about 240 instead of 14 494 for the 6-joint arm's `ns_vsc`):
///
/// ```text
/// let (w1000, w1001, w1002) = {
///     let w1000 = w12 * w7;
///     let w1001 = w1000.sin();
///     let w1002 = w1001 + w998;
///     (w1000, w1001, w1002)
/// };
/// ```
fn statements(len: usize, emit: impl Fn(usize) -> TokenStream) -> Vec<TokenStream> {
    if len <= FLAT_LIMIT {
        return (0..len).map(emit).collect();
    }
    let run = len.isqrt().saturating_add(1).max(64);
    (0..len)
        .step_by(run)
        .map(|start| {
            let run = start..(start + run).min(len);
            if run.len() == 1 {
                // A last run of one statement stays a plain `let` (a block around it
                // would be `let (w) = { let w = ...; (w) };`).
                return emit(start);
            }
            let names: Vec<Ident> = run.clone().map(temp).collect();
            let lets = run.map(&emit);
            quote! {
                let (#(#names),*) = {
                    #(#lets)*
                    (#(#names),*)
                };
            }
        })
        .collect()
}

pub(super) fn temp(k: usize) -> Ident {
    format_ident!("w{}", k)
}

/// The local name of entry `index` (in CasADi's column-major nonzero order) of the
/// item's input number `input`.
pub(super) fn input_name(spec: &PlantSpec, item: &Item, input: usize, index: usize) -> Ident {
    let Some(&group) = item.inputs.get(input) else {
        unreachable!(
            "`programs` checked that the tape's inputs are the item's, and the tape decoder that every read is within them"
        );
    };
    match (group, group.local_prefix(), group.shape()) {
        (Input::Q, ..) => spec.coordinates.value[index].clone(),
        (Input::Qd, ..) => spec.velocities.value[index].clone(),
        (Input::P, ..) => spec.parameters.value[index].name.clone(),
        (_, Some(prefix), Shape::Scalar) => format_ident!("{}", prefix),
        (_, Some(prefix), Shape::Matrix(rows, _)) => {
            let rows = rows.of(spec).max(1);
            format_ident!("{}_{}_{}", prefix, index % rows + 1, index / rows + 1)
        }
        (_, Some(prefix), _) => format_ident!("{}_{}", prefix, index + 1),
        (group, None, _) => unreachable!("only q, q' and p have no local prefix, not {group:?}"),
    }
}

/// The method's arguments after `&self`, in [`Argument`] order, each as its name and
/// type, and its return type, for sizes `dims`.
pub(super) fn signature(item: &Item, dims: Dims) -> (Vec<(Ident, TokenStream)>, TokenStream) {
    let size = |s: Size| count(dims.get(s));
    let (n, m, p) = (size(Size::N), size(Size::M), size(Size::P));
    let mut needed: Vec<Argument> = item.inputs.iter().map(|i| i.argument()).collect();
    needed.sort();
    needed.dedup();
    let reference_size = if item.inputs.contains(&Input::QDesired) {
        n.clone()
    } else {
        p.clone()
    };
    let arguments = needed
        .into_iter()
        .filter_map(|argument| {
            let (name, ty) = match argument {
                Argument::Q => ("q", quote!(&::vsc::__private::SVector<R, #n>)),
                Argument::Qd => ("qd", quote!(&::vsc::__private::SVector<R, #n>)),
                Argument::U => ("u", quote!(&::vsc::__private::SVector<R, #n>)),
                Argument::Lambda => ("lambda", quote!(&::vsc::__private::SVector<R, #m>)),
                Argument::Reference => (
                    "reference",
                    quote!(&::vsc::ReferenceSample<R, #reference_size, #m>),
                ),
                Argument::Integral => ("integral", quote!(&::vsc::__private::SVector<R, #p>)),
                Argument::Gains => {
                    let path = vsc_path(dims, item.gains?.path());
                    ("gains", quote!(&#path))
                }
                Argument::SelfParameters => return None,
            };
            Some((format_ident!("{name}"), ty))
        })
        .collect();
    let returns = item.outputs.iter().map(|output| {
        let rows = size(output.rows);
        match output.cols {
            None => quote!(::vsc::__private::SVector<R, #rows>),
            Some(cols) => {
                let cols = size(cols);
                quote!(::vsc::__private::SMatrix<R, #rows, #cols>)
            }
        }
    });
    (arguments, tuple(returns.collect()))
}

/// Where the method reads input group `group` from.
fn access(group: Input) -> TokenStream {
    match group {
        Input::Q => quote!(q.data.0),
        Input::Qd => quote!(qd.data.0),
        Input::U => quote!(u.data.0),
        Input::P => quote!(*self),
        Input::Lambda => quote!(lambda.data.0),
        Input::QDesired | Input::X2Desired => quote!(reference.position.data.0),
        Input::DqDesired | Input::Dx2Desired => quote!(reference.velocity.data.0),
        Input::DdqDesired | Input::Ddx2Desired => quote!(reference.acceleration.data.0),
        Input::LambdaDesired => quote!(reference.force.data.0),
        Input::Integral => quote!(integral.data.0),
        Input::JointSlope | Input::Slope => quote!(gains.c.data.0),
        Input::Epsilon1 => quote!(gains.epsilon1),
        Input::Epsilon2 => quote!(gains.epsilon2),
        Input::MHat => quote!(gains.m_hat.data.0),
        Input::NHat => quote!(gains.n_hat.data.0),
        Input::HHat => quote!(gains.h_hat.data.0),
        Input::WHat => quote!(gains.w_hat.data.0),
        Input::Gf => quote!(gains.g_f.data.0),
        Input::Gv => quote!(gains.g_v.data.0),
        Input::Gd => quote!(gains.g_d.data.0),
        Input::Surface => quote!(gains.surface.weight::<R>()),
    }
}

fn operand(spec: &PlantSpec, item: &Item, constants: &Constants, operand: &Operand) -> TokenStream {
    match *operand {
        Operand::Input { input, index } => {
            let name = input_name(spec, item, input, index);
            quote!(#name)
        }
        Operand::Constant(value) => constants.value(value),
        Operand::Temp(k) => {
            let temp = temp(k);
            quote!(#temp)
        }
    }
}

fn op(op: Op, args: &[TokenStream], constants: &Constants) -> TokenStream {
    let a = &args[0];
    let b = args.get(1);
    match op {
        Op::Add => quote!(#a + #b),
        Op::Sub => quote!(#a - #b),
        Op::Mul => quote!(#a * #b),
        Op::Div => quote!(#a / #b),
        Op::Neg => quote!(-#a),
        Op::Square => quote!(#a.square()),
        Op::Twice => quote!(#a + #a),
        Op::Reciprocal => {
            let one = constants.value(1.0);
            quote!(#one / #a)
        }
        Op::Powi(n) => {
            let n = Literal::i32_unsuffixed(n);
            quote!(#a.powi(#n))
        }
        Op::Powf => quote!(#a.powf(#b)),
        Op::Call(function) => {
            let method = format_ident!("{}", function.name);
            let rest = &args[1..];
            quote!(#a.#method(#(#rest),*))
        }
        Op::Sign => quote!(#a.sign()),
        Op::Copysign => quote!(#a.copysign(#b)),
        Op::ReflectionSign => quote!(#a.reflection_sign()),
        Op::Min => quote!(#a.min(#b)),
        Op::Max => quote!(#a.max(#b)),
    }
}

/// Binds the inputs the program reads; unused entries are `_`. The law inputs, whose
/// local names are reserved (`lambda_1`, ...), get one `let` each; the declared names
/// (coordinates, velocities, parameters) come last in one `let`, so that a declared
/// name equal to an argument (`q`, `gains`, ...) cannot shadow it before it is read.
fn bindings(spec: &PlantSpec, item: &Item, program: &Program) -> TokenStream {
    let mut used = BTreeSet::new();
    let operands = program.statements.iter().flat_map(|s| s.args.iter()).chain(
        program
            .outputs
            .iter()
            .flat_map(|o| o.entries.iter().flatten()),
    );
    for operand in operands {
        if let Operand::Input { input, index } = operand {
            used.insert((*input, *index));
        }
    }
    let mut patterns = Vec::new();
    let mut values = Vec::new();
    let mut reserved = Vec::new();
    for (position, &group) in item.inputs.iter().enumerate() {
        let (rows, cols) = group.dimensions(spec);
        let names: Vec<Option<Ident>> = (0..rows * cols)
            .map(|index| {
                used.contains(&(position, index))
                    .then(|| input_name(spec, item, position, index))
            })
            .collect();
        if names.iter().all(Option::is_none) {
            continue;
        }
        let entry = |name: &Option<Ident>| match name {
            Some(name) => quote!(#name),
            None => quote!(_),
        };
        patterns.push(match group.shape() {
            Shape::Parameters => {
                let fields = names.iter().flatten();
                quote!(Self { #(#fields,)* .. })
            }
            Shape::Scalar => entry(&names[0]),
            Shape::Vector(_) | Shape::Matrix(..) => {
                let columns = names.chunks(rows.max(1)).map(|column| {
                    let entries = column.iter().map(entry);
                    quote!([#(#entries),*])
                });
                quote!([#(#columns),*])
            }
        });
        values.push(access(group));
        if group.local_prefix().is_some() {
            let (pattern, value) = (patterns.pop(), values.pop());
            reserved.push(quote!(let #pattern = #value;));
        }
    }
    let declared = (!patterns.is_empty()).then(|| {
        let (pattern, value) = (tuple(patterns), tuple(values));
        quote!(let #pattern = #value;)
    });
    quote! {
        #(#reserved)*
        #declared
    }
}

#[cfg(test)]
mod tests {
    use super::{statements, temp};
    use quote::quote;

    fn emitted(len: usize) -> Vec<String> {
        statements(len, |k| {
            let w = temp(k);
            quote!(let #w = 0.0;)
        })
        .iter()
        .map(ToString::to_string)
        .collect()
    }

    #[test]
    fn every_statement_is_emitted_once_in_order_and_a_lone_last_one_flat() {
        for len in [1000, 1001, 1025, 2049] {
            let text = emitted(len).join(" ");
            let mut at = 0;
            for k in 0..len {
                let definition = format!("let w{k} = 0.0 ;");
                let found = text[at..].find(&definition).map(|i| at + i);
                let found =
                    found.unwrap_or_else(|| panic!("w{k} of {len}: missing or out of order"));
                assert_eq!(text.matches(&definition).count(), 1, "w{k} of {len}");
                at = found;
            }
        }
        // 1025 = 16 runs of 64 and one statement: that one is not wrapped in a block.
        assert_eq!(emitted(1025).last().unwrap(), "let w1024 = 0.0 ;");
        assert_eq!(emitted(1000).len(), 1000);
    }
}
