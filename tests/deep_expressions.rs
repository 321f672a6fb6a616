//! Declarations far deeper than rustc itself can compile as written: a flat sum of
//! 16,384 terms and 16,384 nested negations (rustc 1.95 dies of SIGSEGV on a sum of
//! 10,000 terms or 10,000 negations in its own source). The macro expands them on a
//! stack sized for the declaration and emits the raw model in pieces of at most 128
//! levels, so this crate compiles, and the raw model computes what was declared.

use vsc::RawMatrices;

/// `deep!([x x ...] [tokens])` doubles `tokens` once per `x`, then declares the plant
/// with the sum `q1 * q2 + 0.0 + 0.0 + ...` and the negations `- - ... - q2`.
macro_rules! deep {
    ([x $($n:tt)*] [$($sum:tt)*] [$($neg:tt)*]) => {
        deep!([$($n)*] [$($sum)* $($sum)*] [$($neg)* $($neg)*]);
    };
    ([] [$($sum:tt)*] [$($neg:tt)*]) => {
        vsc::plant! {
            /// A point mass with a bias written out the long way.
            pub struct Deep {
                coordinates: [q1, q2],
                velocities: [dq1, dq2],
                parameters: { m: 1.0 },
                inertia: [[m, 0.0], [0.0, m]],
                bias: [q1 * q2 $($sum)*, $($neg)* q2],
                constraint: [q1 - q2],
            }
        }
    };
}

// 2^14 = 16,384 terms `+ 0.0` and 16,384 minus signs.
deep!([x x x x x x x x x x x x x x] [+ 0.0] [-]);

#[test]
fn the_raw_model_of_a_16384_term_sum_is_the_declared_value() {
    let plant = Deep::<f64>::default();
    let bias = plant.raw_bias([2.0, 3.0], [0.0, 0.0]);
    assert_eq!(bias, [6.0, 3.0]);
}
