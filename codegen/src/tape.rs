//! CasADi's answer: per function, its algorithm as an instruction tape, decoded here
//! into a straight-line [`Program`] of single assignments.

use crate::bridge::{Instruction, Tape};
use crate::functions::{self, Function};

/// A value a statement reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Operand {
    /// Entry `index` of input `input`.
    Input {
        /// Position of the input in the function's inputs.
        input: usize,
        /// Entry within it.
        index: usize,
    },
    /// A constant.
    Constant(f64),
    /// The result of statement `0`.
    Temp(usize),
}

/// An operation of the emitted code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// a + b
    Add,
    /// a − b
    Sub,
    /// a · b
    Mul,
    /// a / b
    Div,
    /// −a
    Neg,
    /// a · a
    Square,
    /// a + a
    Twice,
    /// 1 / a
    Reciprocal,
    /// a^n for an integer constant n
    Powi(i32),
    /// a^b
    Powf,
    /// A function of the declaration language ([`crate::functions`]):
    /// `sin a`, `atan2(a, b)`, ...
    Call(&'static Function),
    /// sign a (0 at 0)
    Sign,
    /// |a| with the sign of b
    Copysign,
    /// copysign(1, a): the sign of a Householder reflection. The declaration language
    /// has no `copysign`; the bridge writes `copysign(1, x₁)` only for the reflections
    /// of `D = Q R`, whose results are correct with either sign. So an interval
    /// evaluation may pick one sign where `a`'s interval holds zero
    /// (`vsc_runtime::Real::reflection_sign`).
    ReflectionSign,
    /// min(a, b)
    Min,
    /// max(a, b)
    Max,
}

/// One single assignment `temp = op(args)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Statement {
    /// The operation.
    pub op: Op,
    /// Its operands.
    pub args: Vec<Operand>,
}

/// A function as straight-line code: statements in order (statement `k` defines
/// `Temp(k)`), and its outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// The statements, each used at least once.
    pub statements: Vec<Statement>,
    /// The outputs, in the function's order.
    pub outputs: Vec<Output>,
}

impl Program {
    /// How many statements depend on nothing but the parameters and constants, the
    /// inputs at the positions where `is_parameter` holds: work redone on every call
    /// although it changes only with the parameters (`vsc-expand --stats`).
    pub fn parameter_only(&self, is_parameter: impl Fn(usize) -> bool) -> usize {
        let mut only = Vec::with_capacity(self.statements.len());
        for statement in &self.statements {
            only.push(statement.args.iter().all(|a| match *a {
                Operand::Input { input, .. } => is_parameter(input),
                Operand::Constant(_) => true,
                Operand::Temp(k) => only[k],
            }));
        }
        only.into_iter().filter(|&p| p).count()
    }
}

impl Op {
    /// Which operands, when non-finite (NaN or ±∞), make the result non-finite
    /// whatever the other operands are: `a + b` both (∞ − ∞ is NaN), `a · b` both
    /// (∞ · 0 is NaN), `a / b` only `a` (x / ∞ = 0), none of `min`, `max` (they pass
    /// over a NaN) or `a^b` (NaN⁰ = 1).
    fn keeps_non_finite(self, operand: usize) -> bool {
        match self {
            Op::Add | Op::Sub | Op::Mul | Op::Neg | Op::Square | Op::Twice => true,
            Op::Div | Op::Copysign => operand == 0,
            Op::Powi(n) => n > 0,
            Op::Call(function) => function.keeps_non_finite,
            Op::Reciprocal | Op::Powf | Op::Sign | Op::ReflectionSign | Op::Min | Op::Max => false,
        }
    }
}

impl Program {
    /// The input entries `(input, index)` a non-finite value of which makes every entry
    /// of every output non-finite, whatever the other inputs are: those that reach
    /// each entry through operations that keep a non-finite operand non-finite (the
    /// rule of each operation is `Op::keeps_non_finite`). A control law needs its NaN
    /// taint only for the others.
    ///
    /// By induction over the statements: the set of a statement is the union of the
    /// sets of its operands that its operation keeps non-finite (an input is its own
    /// set, a constant has none), and an entry's set is its operand's (a structural
    /// zero has none); the result is the intersection over the entries.
    pub fn non_finite_everywhere(&self) -> Vec<(usize, usize)> {
        // Sets as bit sets over the input entries the program reads (a law of the
        // 16-link chain has 30 000 statements and a few hundred input entries).
        let mut entries: Vec<(usize, usize)> = Vec::new();
        let mut bit = std::collections::HashMap::new();
        let operands = self.statements.iter().flat_map(|s| &s.args);
        for operand in operands.chain(self.outputs.iter().flat_map(|o| o.entries.iter().flatten()))
        {
            if let Operand::Input { input, index } = *operand {
                bit.entry((input, index)).or_insert_with(|| {
                    entries.push((input, index));
                    entries.len() - 1
                });
            }
        }
        let words = entries.len().div_ceil(64);
        let mut sets: Vec<Vec<u64>> = Vec::with_capacity(self.statements.len());
        let add = |set: &mut Vec<u64>, operand: &Operand, sets: &[Vec<u64>]| match *operand {
            Operand::Input { input, index } => {
                let b = bit[&(input, index)];
                set[b / 64] |= 1 << (b % 64);
            }
            Operand::Constant(_) => {}
            Operand::Temp(k) => set.iter_mut().zip(&sets[k]).for_each(|(w, v)| *w |= v),
        };
        for statement in &self.statements {
            let mut set = vec![0; words];
            for (position, operand) in statement.args.iter().enumerate() {
                if statement.op.keeps_non_finite(position) {
                    add(&mut set, operand, &sets);
                }
            }
            sets.push(set);
        }
        let mut everywhere = vec![u64::MAX; words];
        for entry in self.outputs.iter().flat_map(|output| &output.entries) {
            let mut set = vec![0; words];
            if let Some(operand) = entry {
                add(&mut set, operand, &sets);
            }
            everywhere.iter_mut().zip(&set).for_each(|(w, v)| *w &= v);
        }
        entries
            .into_iter()
            .enumerate()
            .filter(|(b, _)| everywhere[b / 64] >> (b % 64) & 1 == 1)
            .map(|(_, entry)| entry)
            .collect()
    }
}

/// One output of a [`Program`]: its shape and its entries, dense and column-major
/// (`None` is a structural zero).
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// The entries, column by column.
    pub entries: Vec<Option<Operand>>,
}

/// Why a tape could not be turned into a program.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TapeError {
    /// CasADi used an operation the emitter has no Rust for.
    UnknownOp {
        /// The function.
        function: String,
        /// CasADi's name of the operation.
        op: String,
    },
    /// The tape is not what the protocol promises.
    Malformed {
        /// The function.
        function: String,
        /// What was wrong.
        detail: String,
    },
}

impl std::fmt::Display for TapeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TapeError::UnknownOp { function, op } => write!(
                f,
                "CasADi's algorithm for `{function}` uses the operation {op}, which vsc cannot translate to Rust yet; please report it with the declaration"
            ),
            TapeError::Malformed { function, detail } => write!(
                f,
                "the CasADi bridge returned a malformed tape for `{function}`: {detail}"
            ),
        }
    }
}

impl Tape {
    /// Decodes the tape into a program, dropping statements no output needs.
    pub fn program(&self) -> Result<Program, TapeError> {
        let malformed = |detail: String| TapeError::Malformed {
            function: self.name.clone(),
            detail,
        };
        let mut slots: Vec<Option<Operand>> = Vec::new();
        let mut statements = Vec::new();
        let mut outputs: Vec<Output> = self
            .outputs
            .iter()
            .map(|o| Output {
                rows: o.rows,
                cols: o.cols,
                entries: vec![None; o.rows * o.cols],
            })
            .collect();
        for (k, instruction) in self.instructions.iter().enumerate() {
            let Instruction {
                op: name,
                input,
                output,
                constant,
            } = instruction;
            let read = |slots: &[Option<Operand>], i: usize| -> Result<Operand, TapeError> {
                slots.get(i).copied().flatten().ok_or_else(|| {
                    malformed(format!("instruction {k} reads the unset work slot {i}"))
                })
            };
            let target = |output: &[usize]| -> Result<usize, TapeError> {
                output
                    .first()
                    .copied()
                    .ok_or_else(|| malformed(format!("instruction {k} ({name}) has no output")))
            };
            let value = match name.as_str() {
                "OP_INPUT" => {
                    let (&[input, index], &[_]) = (input.as_slice(), output.as_slice()) else {
                        return Err(malformed(format!("OP_INPUT {k} has a bad shape")));
                    };
                    if self.inputs.get(input).is_none_or(|i| index >= i.size) {
                        return Err(malformed(format!("OP_INPUT {k} reads outside the inputs")));
                    }
                    Operand::Input { input, index }
                }
                "OP_CONST" => {
                    let bits =
                        constant.ok_or_else(|| malformed(format!("OP_CONST {k} has no value")))?;
                    Operand::Constant(f64::from_bits(bits))
                }
                "OP_OUTPUT" => {
                    let (&[slot], &[o, nz]) = (input.as_slice(), output.as_slice()) else {
                        return Err(malformed(format!("OP_OUTPUT {k} has a bad shape")));
                    };
                    let operand = read(&slots, slot)?;
                    let (Some(spec), Some(Output { entries, .. })) =
                        (self.outputs.get(o), outputs.get_mut(o))
                    else {
                        return Err(malformed(format!(
                            "OP_OUTPUT {k} writes output {o}, which does not exist"
                        )));
                    };
                    let Some(&(row, col)) = spec.nonzeros.get(nz) else {
                        return Err(malformed(format!(
                            "OP_OUTPUT {k} writes nonzero {nz} outside the sparsity"
                        )));
                    };
                    let Some(entry) = entries.get_mut(col * spec.rows + row) else {
                        return Err(malformed(format!(
                            "OP_OUTPUT {k} writes outside output {o}"
                        )));
                    };
                    *entry = Some(operand);
                    continue;
                }
                "OP_ASSIGN" => {
                    let &[source] = input.as_slice() else {
                        return Err(malformed(format!("OP_ASSIGN {k} has a bad shape")));
                    };
                    read(&slots, source)?
                }
                op_name => {
                    let args = input
                        .iter()
                        .map(|&i| read(&slots, i))
                        .collect::<Result<Vec<_>, _>>()?;
                    let statement =
                        statement(op_name, args).ok_or_else(|| TapeError::UnknownOp {
                            function: self.name.clone(),
                            op: op_name.to_string(),
                        })?;
                    statements.push(statement);
                    Operand::Temp(statements.len() - 1)
                }
            };
            let slot = target(output)?;
            if slots.len() <= slot {
                slots.resize(slot + 1, None);
            }
            slots[slot] = Some(value);
        }
        Ok(eliminate_dead(Program {
            statements,
            outputs,
        }))
    }
}

/// The statement for CasADi operation `name` on `args`, or `None` if unknown or of
/// the wrong arity. Powers with a constant integer exponent become [`Op::Powi`].
fn statement(name: &str, args: Vec<Operand>) -> Option<Statement> {
    let (op, arity) = match name {
        "OP_ADD" => (Op::Add, 2),
        "OP_SUB" => (Op::Sub, 2),
        "OP_MUL" => (Op::Mul, 2),
        "OP_DIV" => (Op::Div, 2),
        "OP_NEG" => (Op::Neg, 1),
        "OP_SQ" => (Op::Square, 1),
        "OP_TWICE" => (Op::Twice, 1),
        "OP_INV" => (Op::Reciprocal, 1),
        "OP_SIGN" => (Op::Sign, 1),
        "OP_COPYSIGN" => (Op::Copysign, 2),
        "OP_FMIN" => (Op::Min, 2),
        "OP_FMAX" => (Op::Max, 2),
        "OP_POW" | "OP_CONSTPOW" => (Op::Powf, 2),
        _ => {
            let function = functions::by_op(name)?;
            (Op::Call(function), function.arity)
        }
    };
    if args.len() != arity {
        return None;
    }
    if let (Op::Copysign, [Operand::Constant(one), x]) = (op, args.as_slice())
        && *one == 1.0
    {
        return Some(Statement {
            op: Op::ReflectionSign,
            args: vec![*x],
        });
    }
    if let (Op::Powf, [base, Operand::Constant(e)]) = (op, args.as_slice())
        && e.fract() == 0.0
        && e.abs() <= 64.0
    {
        return Some(Statement {
            op: Op::Powi(*e as i32),
            args: vec![*base],
        });
    }
    Some(Statement { op, args })
}

/// Drops statements whose results no output needs, renumbering the rest in order.
fn eliminate_dead(program: Program) -> Program {
    let mut live = vec![false; program.statements.len()];
    let mark = |live: &mut Vec<bool>, operand: &Operand| {
        if let Operand::Temp(t) = operand {
            live[*t] = true;
        }
    };
    for operand in program
        .outputs
        .iter()
        .flat_map(|o| o.entries.iter().flatten())
    {
        mark(&mut live, operand);
    }
    for k in (0..program.statements.len()).rev() {
        if live[k] {
            for operand in &program.statements[k].args {
                mark(&mut live, operand);
            }
        }
    }
    let mut renumber = vec![usize::MAX; live.len()];
    let mut statements = Vec::new();
    let rename = |renumber: &[usize], operand: &Operand| match operand {
        Operand::Temp(t) => Operand::Temp(renumber[*t]),
        other => *other,
    };
    for (k, statement) in program.statements.iter().enumerate() {
        if live[k] {
            renumber[k] = statements.len();
            statements.push(Statement {
                op: statement.op,
                args: statement
                    .args
                    .iter()
                    .map(|a| rename(&renumber, a))
                    .collect(),
            });
        }
    }
    let outputs = program
        .outputs
        .iter()
        .map(|output| Output {
            entries: output
                .entries
                .iter()
                .map(|e| e.map(|o| rename(&renumber, &o)))
                .collect(),
            ..*output
        })
        .collect();
    Program {
        statements,
        outputs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bridge::response::{TapeInput, TapeOutput};

    /// `op` on `f64`, as the emitted Rust computes it (`Real::min` is `a < b ? a : b`).
    fn evaluate(op: Op, a: f64, b: f64) -> f64 {
        match op {
            Op::Add => a + b,
            Op::Sub => a - b,
            Op::Mul => a * b,
            Op::Div => a / b,
            Op::Neg => -a,
            Op::Square => a * a,
            Op::Twice => a + a,
            Op::Reciprocal => 1.0 / a,
            Op::Powi(n) => a.powi(n),
            Op::Powf => a.powf(b),
            Op::Call(f) => match f.name {
                "exp" => a.exp(),
                "sin" => a.sin(),
                _ => unreachable!("only these two calls are tried"),
            },
            Op::Sign => {
                if a > 0.0 {
                    1.0
                } else if a < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Op::Copysign => a.abs().copysign(b),
            Op::ReflectionSign => 1f64.copysign(a),
            Op::Min => {
                if a < b {
                    a
                } else {
                    b
                }
            }
            Op::Max => {
                if a > b {
                    a
                } else {
                    b
                }
            }
        }
    }

    #[test]
    fn an_operand_kept_non_finite_gives_a_non_finite_result_whatever_the_other() {
        let ops = [
            Op::Add,
            Op::Sub,
            Op::Mul,
            Op::Div,
            Op::Neg,
            Op::Square,
            Op::Twice,
            Op::Reciprocal,
            Op::Powi(2),
            Op::Powi(0),
            Op::Powi(-1),
            Op::Powf,
            Op::Call(&crate::functions::SIN),
            Op::Call(&crate::functions::EXP),
            Op::Sign,
            Op::Copysign,
            Op::ReflectionSign,
            Op::Min,
            Op::Max,
        ];
        let non_finite = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        let any = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            1e-300,
            1e308,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for op in ops {
            for operand in 0..2 {
                // Whether some non-finite value there, with some other operand, gives a
                // finite result.
                let lost = non_finite.iter().any(|&bad| {
                    any.iter().any(|&other| {
                        let (a, b) = if operand == 0 {
                            (bad, other)
                        } else {
                            (other, bad)
                        };
                        evaluate(op, a, b).is_finite()
                    })
                });
                let unary = !matches!(
                    op,
                    Op::Add
                        | Op::Sub
                        | Op::Mul
                        | Op::Div
                        | Op::Powf
                        | Op::Copysign
                        | Op::Min
                        | Op::Max
                );
                if operand == 1 && unary {
                    continue;
                }
                assert_eq!(
                    op.keeps_non_finite(operand),
                    !lost,
                    "{op:?}, operand {operand}"
                );
            }
        }
    }

    #[test]
    fn only_inputs_that_reach_every_output_through_kept_operations_pass_non_finite_on() {
        let input = |index| Operand::Input { input: 0, index };
        let statement = |op, args| Statement { op, args };
        // t0 = x0 * x1; t1 = t0 / x2; t2 = max(t1, x3); u = [t1 + x4, t2 - x4].
        let program = Program {
            statements: vec![
                statement(Op::Mul, vec![input(0), input(1)]),
                statement(Op::Div, vec![Operand::Temp(0), input(2)]),
                statement(Op::Max, vec![Operand::Temp(1), input(3)]),
                statement(Op::Add, vec![Operand::Temp(1), input(4)]),
                statement(Op::Sub, vec![Operand::Temp(2), input(4)]),
            ],
            outputs: vec![Output {
                rows: 2,
                cols: 1,
                entries: vec![Some(Operand::Temp(3)), Some(Operand::Temp(4))],
            }],
        };
        // x0 and x1 reach u[1] only through the max, x2 is a divisor, x3 is in max:
        // only x4 reaches both entries through kept operations.
        assert_eq!(program.non_finite_everywhere(), vec![(0, 4)]);
        // A structural zero among the entries: nothing passes on.
        let mut zero = program.clone();
        zero.outputs[0].entries.push(None);
        zero.outputs[0].rows = 3;
        assert!(zero.non_finite_everywhere().is_empty());
    }

    type Row<'a> = (&'a str, Vec<usize>, Vec<usize>, Option<u64>);

    fn tape(instructions: Vec<Row>) -> Tape {
        Tape {
            name: "f".into(),
            inputs: vec![TapeInput {
                group: "q".into(),
                size: 2,
            }],
            outputs: vec![TapeOutput {
                rows: 2,
                cols: 1,
                nonzeros: vec![(1, 0)],
            }],
            instructions: instructions
                .into_iter()
                .map(|(op, input, output, constant)| Instruction {
                    op: op.to_string(),
                    input,
                    output,
                    constant,
                })
                .collect(),
        }
    }

    #[test]
    fn decodes_inputs_constants_outputs_and_drops_dead_statements() {
        let program = tape(vec![
            ("OP_INPUT", vec![0, 0], vec![0], None),
            ("OP_INPUT", vec![0, 1], vec![1], None),
            ("OP_CONST", vec![], vec![2], Some(3.0f64.to_bits())),
            ("OP_SIN", vec![1], vec![3], None),
            ("OP_MUL", vec![0, 2], vec![1], None),
            ("OP_OUTPUT", vec![1], vec![0, 0], None),
        ])
        .program()
        .unwrap();
        assert_eq!(
            program.statements,
            vec![Statement {
                op: Op::Mul,
                args: vec![
                    Operand::Input { input: 0, index: 0 },
                    Operand::Constant(3.0)
                ],
            }]
        );
        assert_eq!(
            program.outputs,
            vec![Output {
                rows: 2,
                cols: 1,
                entries: vec![None, Some(Operand::Temp(0))]
            }]
        );
    }

    #[test]
    fn integer_constant_powers_become_powi() {
        let program = tape(vec![
            ("OP_INPUT", vec![0, 0], vec![0], None),
            ("OP_CONST", vec![], vec![1], Some(3.0f64.to_bits())),
            ("OP_CONSTPOW", vec![0, 1], vec![0], None),
            ("OP_OUTPUT", vec![0], vec![0, 0], None),
        ])
        .program()
        .unwrap();
        assert_eq!(program.statements[0].op, Op::Powi(3));
    }

    #[test]
    fn only_copysign_of_one_is_a_reflection_sign() {
        let program = |magnitude: f64| {
            tape(vec![
                ("OP_INPUT", vec![0, 0], vec![0], None),
                ("OP_CONST", vec![], vec![1], Some(magnitude.to_bits())),
                ("OP_COPYSIGN", vec![1, 0], vec![0], None),
                ("OP_OUTPUT", vec![0], vec![0, 0], None),
            ])
            .program()
            .unwrap()
        };
        let sign = program(1.0);
        assert_eq!(sign.statements[0].op, Op::ReflectionSign);
        assert_eq!(
            sign.statements[0].args,
            [Operand::Input { input: 0, index: 0 }]
        );
        assert_eq!(program(2.0).statements[0].op, Op::Copysign);
    }

    #[test]
    fn an_unknown_operation_is_named_in_the_error() {
        let error = tape(vec![
            ("OP_INPUT", vec![0, 0], vec![0], None),
            ("OP_ERFINV", vec![0], vec![0], None),
            ("OP_OUTPUT", vec![0], vec![0, 0], None),
        ])
        .program()
        .unwrap_err();
        assert_eq!(
            error,
            TapeError::UnknownOp {
                function: "f".into(),
                op: "OP_ERFINV".into()
            }
        );
        assert!(error.to_string().contains("OP_ERFINV"));
    }

    #[test]
    fn reading_an_unset_slot_is_malformed() {
        let error = tape(vec![("OP_SIN", vec![4], vec![0], None)])
            .program()
            .unwrap_err();
        assert!(matches!(error, TapeError::Malformed { .. }));
    }
}
