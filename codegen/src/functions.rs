//! The functions and constants of the declaration language: one row each.
//!
//! A row drives everything downstream: the parser accepts the name (as a method,
//! `y.atan2(x)`, or a free function, `atan2(y, x)`) with its arity and lists it in
//! its messages; the request asks the bridge for `casadi.<casadi>`; the tape decoder
//! maps CasADi's instruction `op` back to the row; the emitter writes
//! `a.<name>(b, ...)`, which `vsc_runtime::Real` (the generated code's scalar) and
//! `vsc_runtime::ModelScalar` (the declared expressions, on `f32`, `f64` and the
//! reference's dual numbers) both implement under the same name. Adding a function is
//! one row here and its method in `Real` and `ModelScalar`.

use std::fmt;

/// A function of the declaration language.
#[derive(PartialEq, Eq)]
pub struct Function {
    /// The name as written, which is also the method of `Real` and `ModelScalar`.
    pub name: &'static str,
    /// How many arguments it takes, counting the receiver of the method form.
    pub arity: usize,
    /// The CasADi function the bridge applies (`casadi.<casadi>(...)`).
    pub casadi: &'static str,
    /// The instruction CasADi's tapes name it by.
    pub op: &'static str,
    /// Whether a non-finite argument always gives a non-finite result (`sin ∞` is NaN,
    /// `ln ∞` is ∞), so that a law needs no taint for what reaches its result through
    /// it; `exp(−∞) = 0`, `atan ∞ = π/2` and `tanh ∞ = 1` do not.
    pub keeps_non_finite: bool,
}

impl fmt::Debug for Function {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name)
    }
}

macro_rules! functions {
    ($($(#[$doc:meta])* $id:ident: $name:literal, $arity:literal, $casadi:literal, $op:literal, $keeps:literal;)*) => {
        $(
            $(#[$doc])*
            pub static $id: Function = Function {
                name: $name,
                arity: $arity,
                casadi: $casadi,
                op: $op,
                keeps_non_finite: $keeps,
            };
        )*
        /// Every function, in the order messages list them.
        pub static FUNCTIONS: &[&Function] = &[$(&$id),*];
    };
}

functions! {
    /// `a.sqrt()`
    SQRT: "sqrt", 1, "sqrt", "OP_SQRT", true;
    /// `a.sin()`
    SIN: "sin", 1, "sin", "OP_SIN", true;
    /// `a.cos()`
    COS: "cos", 1, "cos", "OP_COS", true;
    /// `a.tan()`
    TAN: "tan", 1, "tan", "OP_TAN", true;
    /// `a.asin()`
    ASIN: "asin", 1, "asin", "OP_ASIN", true;
    /// `a.acos()`
    ACOS: "acos", 1, "acos", "OP_ACOS", true;
    /// `a.atan()`
    ATAN: "atan", 1, "atan", "OP_ATAN", false;
    /// `y.atan2(x)`: the angle of (x, y), in (−π, π].
    ATAN2: "atan2", 2, "atan2", "OP_ATAN2", false;
    /// `a.sinh()`
    SINH: "sinh", 1, "sinh", "OP_SINH", true;
    /// `a.cosh()`
    COSH: "cosh", 1, "cosh", "OP_COSH", true;
    /// `a.tanh()`
    TANH: "tanh", 1, "tanh", "OP_TANH", false;
    /// `a.exp()`
    EXP: "exp", 1, "exp", "OP_EXP", false;
    /// `a.ln()`
    LN: "ln", 1, "log", "OP_LOG", true;
    /// `a.abs()`
    ABS: "abs", 1, "fabs", "OP_FABS", true;
}

/// The named constants a declaration may use where no coordinate, velocity or
/// parameter has the name.
pub static CONSTANTS: [(&str, f64); 2] = [("PI", std::f64::consts::PI), ("E", std::f64::consts::E)];

/// The function called `name`.
pub fn by_name(name: &str) -> Option<&'static Function> {
    FUNCTIONS.iter().copied().find(|f| f.name == name)
}

/// The function CasADi's instruction `op` computes.
pub fn by_op(op: &str) -> Option<&'static Function> {
    FUNCTIONS.iter().copied().find(|f| f.op == op)
}

/// The value of the constant `name`.
pub fn constant(name: &str) -> Option<f64> {
    CONSTANTS.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}

/// The methods a declaration may call, as messages list them:
/// `.powi(n), .powf(e), .sqrt(), ..., .atan2(x), ...`.
pub fn methods() -> String {
    let mut list = vec![".powi(n)".to_owned(), ".powf(e)".to_owned()];
    list.extend(FUNCTIONS.iter().map(|f| {
        let args = ["x", "y", "z"][..f.arity - 1].join(", ");
        format!(".{}({args})", f.name)
    }));
    list.join(", ")
}

/// Everything a declaration's expressions may contain, for messages.
pub fn supported() -> String {
    let constants: Vec<&str> = CONSTANTS.iter().map(|(n, _)| *n).collect();
    format!(
        "+ - * /, unary -, {} (also as free functions, `sin(a)`, `atan2(y, x)`), and the constants {}",
        methods(),
        constants.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_ops_are_unique_and_found() {
        for f in FUNCTIONS {
            assert_eq!(by_name(f.name), Some(*f));
            assert_eq!(by_op(f.op), Some(*f));
            assert!(f.arity >= 1);
        }
        assert_eq!(by_name("atan2").map(|f| f.arity), Some(2));
        assert_eq!(by_name("log"), None);
        assert_eq!(constant("PI"), Some(std::f64::consts::PI));
    }

    /// The function of the row on `f64`, as `vsc_runtime::Real` computes it with `std`.
    fn evaluate(f: &Function, a: f64, b: f64) -> f64 {
        match f.name {
            "sqrt" => a.sqrt(),
            "sin" => a.sin(),
            "cos" => a.cos(),
            "tan" => a.tan(),
            "asin" => a.asin(),
            "acos" => a.acos(),
            "atan" => a.atan(),
            "atan2" => a.atan2(b),
            "sinh" => a.sinh(),
            "cosh" => a.cosh(),
            "tanh" => a.tanh(),
            "exp" => a.exp(),
            "ln" => a.ln(),
            "abs" => a.abs(),
            other => panic!("no f64 evaluation of `{other}`: add it here"),
        }
    }

    #[test]
    fn keeps_non_finite_holds_for_every_non_finite_argument_and_only_then() {
        let non_finite = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        for f in FUNCTIONS {
            // The flag is one for all arguments: only one-argument functions may set it.
            assert!(!f.keeps_non_finite || f.arity == 1, "{}", f.name);
            let results: Vec<f64> = non_finite.iter().map(|&a| evaluate(f, a, 1.0)).collect();
            let kept = results.iter().all(|r| !r.is_finite());
            assert_eq!(kept, f.keeps_non_finite, "{}: {results:?}", f.name);
        }
    }

    #[test]
    fn messages_list_every_function_and_constant() {
        let supported = supported();
        for f in FUNCTIONS {
            assert!(supported.contains(&format!(".{}(", f.name)), "{supported}");
        }
        assert!(supported.contains(".atan2(x)"), "{supported}");
        assert!(supported.contains("PI, E"), "{supported}");
    }
}
