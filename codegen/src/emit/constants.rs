//! Constants in the emitted code: float literals that read back exactly, the named
//! constants of `core::f64::consts`, and the constants a method binds once.

use std::collections::BTreeMap;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::spec::PlantSpec;
use crate::tape::{Op, Operand, Program};

/// The constants a method uses more than once, each bound once at its top
/// (`let one = R::from_f64(1.0);`), under a name that says its value where one reads
/// well (`zero`, `half`, `one`, `two`, ...) and `c<k>` in order of first use otherwise;
/// a name the declaration already uses gets a trailing `_`.
pub(super) struct Constants {
    bound: BTreeMap<u64, Ident>,
    order: Vec<(Ident, f64)>,
}

impl Constants {
    pub(super) fn of(spec: &PlantSpec, program: &Program) -> Constants {
        let mut uses: Vec<f64> = Vec::new();
        for statement in &program.statements {
            if statement.op == Op::Reciprocal {
                uses.push(1.0);
            }
            for arg in &statement.args {
                if let Operand::Constant(v) = arg {
                    uses.push(*v);
                }
            }
        }
        for output in &program.outputs {
            for k in 0..output.rows * output.cols {
                match output.entries.get(k).copied().flatten() {
                    Some(Operand::Constant(v)) => uses.push(v),
                    None => uses.push(0.0),
                    Some(_) => {}
                }
            }
        }
        let mut count: BTreeMap<u64, usize> = BTreeMap::new();
        for v in &uses {
            *count.entry(v.to_bits()).or_default() += 1;
        }
        let declared = spec.declared_names();
        let (mut bound, mut order) = (BTreeMap::new(), Vec::new());
        for v in uses {
            if count[&v.to_bits()] < 2 || bound.contains_key(&v.to_bits()) {
                continue;
            }
            let mut name = match v {
                0.0 if v.is_sign_positive() => "zero".to_owned(),
                0.5 => "half".to_owned(),
                1.0 => "one".to_owned(),
                2.0 => "two".to_owned(),
                3.0 => "three".to_owned(),
                4.0 => "four".to_owned(),
                _ => format!("c{}", order.len()),
            };
            while declared.contains(&name) {
                name.push('_');
            }
            let ident = format_ident!("{name}");
            bound.insert(v.to_bits(), ident.clone());
            order.push((ident, v));
        }
        Constants { bound, order }
    }

    /// `let one = R::from_f64(1.0);` for each bound constant.
    pub(super) fn bindings(&self) -> TokenStream {
        let lets = self.order.iter().map(|(name, v)| {
            let value = literal(*v);
            quote!(let #name = R::from_f64(#value);)
        });
        quote!(#(#lets)*)
    }

    /// The constant `v`: its binding, or `R::from_f64(v)` if it is used once.
    pub(super) fn value(&self, v: f64) -> TokenStream {
        match self.bound.get(&v.to_bits()) {
            Some(name) => quote!(#name),
            None => {
                let value = literal(v);
                quote!(R::from_f64(#value))
            }
        }
    }
}

/// The constants of `core::f64::consts` that clippy's `approx_constant` knows.
const NAMED_CONSTANTS: [(&str, f64); 19] = {
    use std::f64::consts::*;
    [
        ("PI", PI),
        ("TAU", TAU),
        ("E", E),
        ("FRAC_PI_2", FRAC_PI_2),
        ("FRAC_PI_3", FRAC_PI_3),
        ("FRAC_PI_4", FRAC_PI_4),
        ("FRAC_PI_6", FRAC_PI_6),
        ("FRAC_PI_8", FRAC_PI_8),
        ("FRAC_1_PI", FRAC_1_PI),
        ("FRAC_2_PI", FRAC_2_PI),
        ("FRAC_2_SQRT_PI", FRAC_2_SQRT_PI),
        ("FRAC_1_SQRT_2", FRAC_1_SQRT_2),
        ("SQRT_2", SQRT_2),
        ("LN_2", LN_2),
        ("LN_10", LN_10),
        ("LOG2_E", LOG2_E),
        ("LOG2_10", LOG2_10),
        ("LOG10_E", LOG10_E),
        ("LOG10_2", LOG10_2),
    ]
};

/// A float literal that reads back as exactly `value`.
pub(super) fn literal(value: f64) -> TokenStream {
    if value.is_nan() {
        return quote!(::core::f64::NAN);
    }
    if value.is_infinite() {
        return if value > 0.0 {
            quote!(::core::f64::INFINITY)
        } else {
            quote!(::core::f64::NEG_INFINITY)
        };
    }
    // The constants of `core::f64::consts` by name (`PI`, and what CasADi folds `PI`
    // into, such as `FRAC_PI_2`): clearer to read, and clippy's `approx_constant` would
    // flag their digits in the user's crate.
    let named = NAMED_CONSTANTS
        .iter()
        .find(|(_, constant)| *constant == value.abs())
        .map(|(name, _)| {
            let name = format_ident!("{name}");
            quote!(::core::f64::consts::#name)
        });
    // `{:?}` prints the shortest decimal that reads back as the same f64, always with a
    // `.` or an exponent, so it is a float literal.
    let literal = named.unwrap_or_else(|| {
        let text = format!("{:?}", value.abs());
        let literal = text
            .parse::<Literal>()
            .unwrap_or_else(|_| Literal::f64_unsuffixed(value.abs()));
        quote!(#literal)
    });
    if value.is_sign_negative() {
        quote!(-#literal)
    } else {
        quote!(#literal)
    }
}
