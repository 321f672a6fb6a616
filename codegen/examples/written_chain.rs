//! Prints the `plant!` declaration of the planar n-link chain of
//! `vsc_codegen::chain::planar_chain(n)` written out in full, as a user with a
//! computer-algebra system (or a script) would write it: every entry of M and F a flat
//! sum of products over the link pairs, with no shared subexpressions. It measures what codegen costs for such a declaration:
//!
//! ```text
//! cargo run -p vsc-codegen --example written_chain -- 16 > /tmp/chain16.rs
//! cargo run --release -p vsc-codegen --bin vsc-expand -- --stats /tmp/chain16.rs
//! ```
//!
//! The model is the one of `codegen/src/chain.rs` (relative angles q1 … qn, point
//! masses m_k at the link ends, the end-effector on the line y = h, free coordinates
//! q2 … qn), with `μ_c = m_c + … + m_n` the mass carried by link c:
//! `M_ij = Σ_{a ≥ i} Σ_{b ≥ j} μ_max(a,b) l_a l_b cos(θ_a − θ_b)` and
//! `F_i = Σ_{a ≥ i} [Σ_{b ≠ a} μ_max(a,b) l_a l_b sin(θ_a − θ_b) θ'_b² + g μ_a l_a cos θ_a]`.

use std::fmt::Write as _;

fn main() {
    let n = match std::env::args().nth(1).map(|arg| arg.parse::<usize>()) {
        Some(Ok(n)) if n >= 2 => n,
        _ => {
            eprintln!("usage: written_chain <n ≥ 2>");
            std::process::exit(2);
        }
    };
    print!("{}", declaration(n));
}

/// `θ_a − θ_b = q_{b+1} + … + q_a` (b < a; b = 0 gives θ_a) as Rust source.
fn angle(a: usize, b: usize) -> String {
    let sum: Vec<String> = (b + 1..=a).map(|k| format!("q{k}")).collect();
    if sum.len() == 1 {
        sum[0].clone()
    } else {
        format!("({})", sum.join(" + "))
    }
}

/// The mass carried by link c, `μ_c = m_c + … + m_n`, as Rust source.
fn carried(c: usize, n: usize) -> String {
    if c == n {
        format!("m{n}")
    } else {
        format!(
            "({})",
            (c..=n)
                .map(|k| format!("m{k}"))
                .collect::<Vec<_>>()
                .join(" + ")
        )
    }
}

/// The `plant!` declaration of the written-out n-link chain.
fn declaration(n: usize) -> String {
    let nominal = 1.0 / n as f64;
    let mut out = String::new();
    let list = |prefix: &str| -> String {
        (1..=n)
            .map(|k| format!("{prefix}{k}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    writeln!(out, "vsc::plant! {{").unwrap();
    writeln!(
        out,
        "    /// The planar {n}-link chain on the line y = h, written out in full."
    )
    .unwrap();
    writeln!(out, "    pub struct WrittenChain{n} {{").unwrap();
    writeln!(out, "        coordinates: [{}],", list("q")).unwrap();
    writeln!(out, "        velocities: [{}],", list("dq")).unwrap();
    let parameters: Vec<String> = (1..=n)
        .map(|k| format!("m{k}: {nominal:?}"))
        .chain((1..=n).map(|k| format!("l{k}: {nominal:?}")))
        .chain(["g: 9.81".to_string(), "h: 0.5".to_string()])
        .collect();
    writeln!(out, "        parameters: {{ {} }},", parameters.join(", ")).unwrap();
    // M_ij = Σ_{a ≥ i} Σ_{b ≥ j} μ_max(a,b) l_a l_b cos(θ_a − θ_b), the pairs (a, b) and
    // (b, a) collected into one term with the factor 2.
    writeln!(out, "        inertia: [").unwrap();
    for i in 1..=n {
        let row: Vec<String> = (1..=n)
            .map(|j| {
                let mut terms = Vec::new();
                for low in 1..=n {
                    for high in low..=n {
                        let count = usize::from(low >= i && high >= j)
                            + usize::from(low != high && high >= i && low >= j);
                        let factor = if count == 2 { "2.0 * " } else { "" };
                        if count == 0 {
                            continue;
                        }
                        terms.push(if low == high {
                            format!("{} * l{low}.powi(2)", carried(high, n))
                        } else {
                            format!(
                                "{factor}{} * l{low} * l{high} * {}.cos()",
                                carried(high, n),
                                angle(high, low)
                            )
                        });
                    }
                }
                terms.join(" + ")
            })
            .collect();
        writeln!(out, "            [{}],", row.join(", ")).unwrap();
    }
    writeln!(out, "        ],").unwrap();
    // F_i = Σ_{a ≥ i} [Σ_{b ≠ a} Σ_{k ≥ max(a, b)} ± m_k l_a l_b sin(θ_high − θ_low) θ'_b²
    //                  + Σ_{k ≥ a} g m_k l_a cos θ_a].
    writeln!(out, "        bias: [").unwrap();
    for i in 1..=n {
        let mut terms = Vec::new();
        for a in i..=n {
            for b in (1..=n).filter(|&b| b != a) {
                let (low, high) = (a.min(b), a.max(b));
                let sign = if a > b { "+" } else { "-" };
                let rate = if b == 1 {
                    "dq1".to_string()
                } else {
                    format!(
                        "({})",
                        (1..=b)
                            .map(|k| format!("dq{k}"))
                            .collect::<Vec<_>>()
                            .join(" + ")
                    )
                };
                terms.push(format!(
                    "{sign} {} * l{a} * l{b} * {}.sin() * {rate}.powi(2)",
                    carried(high, n),
                    angle(high, low)
                ));
            }
            terms.push(format!(
                "+ g * {} * l{a} * {}.cos()",
                carried(a, n),
                angle(a, 0)
            ));
        }
        let sum = terms.join(" ");
        writeln!(
            out,
            "            {},",
            sum.strip_prefix("+ ").unwrap_or(&sum)
        )
        .unwrap();
    }
    writeln!(out, "        ],").unwrap();
    let height: Vec<String> = (1..=n)
        .map(|a| format!("l{a} * {}.sin()", angle(a, 0)))
        .collect();
    writeln!(out, "        constraint: [{} - h],", height.join(" + ")).unwrap();
    writeln!(
        out,
        "        tangent: [{}],",
        (2..=n)
            .map(|k| format!("q{k}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
    .unwrap();
    writeln!(out, "    }}").unwrap();
    writeln!(out, "}}").unwrap();
    out
}
