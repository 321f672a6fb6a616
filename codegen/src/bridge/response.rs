//! The bridge script's response, as docs/BRIDGE.md specifies it; `crate::tape`
//! decodes its tapes.

use serde::Deserialize;

/// The bridge script's response (docs/BRIDGE.md). Fields this side does not read
/// (`casadi`, an output's `name`) are ignored.
#[derive(Clone, Debug, Deserialize)]
pub struct Response {
    /// Problems the model checks found.
    pub diagnostics: Vec<Diagnostic>,
    /// One tape per requested function, in request order.
    pub functions: Vec<Tape>,
}

/// A model check that failed at the sample points.
#[derive(Clone, Debug, Deserialize)]
pub struct Diagnostic {
    /// `inertia`, `constraint` or `tangent`.
    pub field: String,
    /// The entry at fault (`[i]` or `[i, j]`), if one is.
    pub entry: Option<Vec<usize>>,
    /// What is wrong and how to fix it.
    pub message: String,
}

/// A CasADi function's algorithm, as `instruction_id/input/output/constant` give it.
#[derive(Clone, Debug, Deserialize)]
pub struct Tape {
    /// The function's name.
    pub name: String,
    /// Its inputs.
    pub inputs: Vec<TapeInput>,
    /// Its outputs with their sparsity.
    pub outputs: Vec<TapeOutput>,
    /// The instructions, `[op, input, output, constant bits]`.
    pub instructions: Vec<Instruction>,
}

/// One instruction, sent as the array `[op, input, output, constant]`.
#[derive(Clone, Debug, Deserialize)]
pub struct Instruction {
    /// CasADi's name of the operation (`OP_SIN`, ...).
    pub op: String,
    /// `instruction_input`.
    pub input: Vec<usize>,
    /// `instruction_output`.
    pub output: Vec<usize>,
    /// For `OP_CONST`, the constant's IEEE-754 bits.
    pub constant: Option<u64>,
}

/// An input of a tape.
#[derive(Clone, Debug, Deserialize)]
pub struct TapeInput {
    /// The input group (`q`, `qd`, `u`, `p`).
    pub group: String,
    /// Its number of entries.
    pub size: usize,
}

/// An output of a tape.
#[derive(Clone, Debug, Deserialize)]
pub struct TapeOutput {
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Structural nonzeros `[row, col]`, in nonzero order.
    pub nonzeros: Vec<(usize, usize)>,
}
