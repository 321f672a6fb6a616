//! Room on the stack for declarations of any size.
//!
//! syn's parser, the lowering into [`Expr`] and every pass over an expression tree
//! (name checks, inlining, the request's node table, the raw model's emitter, and the
//! drop of syn's tree) recurse once per level of the tree, and a chain `a + b + c + ...`
//! is a left-nested tree as deep as it has terms. rustc runs a proc macro on its own
//! thread's stack (8 MiB), which a sum of 20,000 terms or parentheses nested a few
//! thousand deep overflow: rustc then dies of SIGSEGV without a message.
//!
//! A proc macro cannot move its work to a thread with a larger stack: the compiler's
//! tokens and spans are handles that work only on the thread that called the macro.
//! So the pipeline runs, on the same thread, on a stack segment of its own (the
//! `stacker` crate, which rustc uses for its own recursion), sized for the declaration:
//! every tree is at most as deep as it has nodes, a syntax tree has at most one node per
//! token it was parsed from, and a tree with definitions inlined at most as many nodes as
//! the declaration's trees together. The segment is virtual memory: only the part a
//! declaration really uses is ever touched.
//!
//! [`Expr`]'s own drop is iterative (`spec.rs`), so a spec may be dropped anywhere.

use proc_macro2::{Delimiter, TokenStream, TokenTree};

use crate::spec::{Expr, FieldName, PlantSpec};

/// Stack for the pipeline's fixed part (the bridge, the emitter's statements, serde).
const BASE: usize = 4 << 20;

/// Stack per token or expression node: the deepest recursion measured per level of
/// nesting (syn parsing nested calls, `f(f(f(x)))`, in a debug build) times a margin.
pub(crate) const PER_LEVEL: usize = 8 << 10;

/// The most tokens a `plant!` declaration may have, 2^20: the stack segment for that is
/// 8 GiB of address space (of which a flat declaration touches little). Far beyond
/// anything the operation budget lets through (`VSC_MAX_OPERATIONS`): a sum of 20,000
/// terms `c * q1` is 80,000 tokens.
pub const MAX_TOKENS: usize = 1 << 20;

/// Runs `f` with room on the stack for trees of up to `size` nodes.
pub(crate) fn with_room<T>(size: usize, f: impl FnOnce() -> T) -> T {
    let bytes = BASE.saturating_add(size.min(MAX_TOKENS).saturating_mul(PER_LEVEL));
    // Runs in place when the current segment (the caller's, or one an outer call made)
    // still has that much left.
    stacker::maybe_grow(bytes, bytes, f)
}

/// What one walk over a declaration's tokens finds.
pub(crate) struct TokenSurvey {
    /// The number of tokens, counting every group and everything inside it.
    pub count: usize,
    /// Whether a group has invisible delimiters (a `macro_rules!` fragment).
    pub invisible_group: bool,
}

/// Counts the tokens of `tokens` and looks for invisible groups, without recursion.
pub(crate) fn survey(tokens: &TokenStream) -> TokenSurvey {
    let mut survey = TokenSurvey {
        count: 0,
        invisible_group: false,
    };
    let mut pending = vec![tokens.clone()];
    while let Some(stream) = pending.pop() {
        for tree in stream {
            survey.count += 1;
            if let TokenTree::Group(group) = tree {
                survey.invisible_group |= group.delimiter() == Delimiter::None;
                pending.push(group.stream());
            }
        }
    }
    survey
}

/// The number of expression nodes of `spec`, definitions included, without recursion.
pub(crate) fn node_count(spec: &PlantSpec) -> usize {
    let mut pending: Vec<&Expr> = FieldName::ALL
        .into_iter()
        .flat_map(|field| spec.entries(field))
        .map(|entry| &entry.expr)
        .collect();
    let mut count = 0;
    while let Some(expr) = pending.pop() {
        count += 1;
        expr.for_each_child(|child| pending.push(child));
    }
    count
}
