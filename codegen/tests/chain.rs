//! The planar chain's M and F (`vsc_codegen::chain::planar_chain`) against the
//! Lagrangian of its forward kinematics, evaluated numerically: M as the Hessian of the
//! kinetic energy in the velocities (exact for a quadratic form) and
//! `F = Ṁ q' − ∂T/∂q + ∂V/∂q` by central differences, for n = 2..8 at seeded random
//! states and parameters.

use std::collections::BTreeMap;

use vsc_codegen::chain::planar_chain;
use vsc_codegen::spec::{BinaryOp, Dynamics, Expr, PlantSpec};

/// The value of `e` with the names bound by `env`.
fn eval(e: &Expr, env: &BTreeMap<String, f64>) -> f64 {
    match e {
        Expr::Literal(v) => *v,
        Expr::Name(name) => env[&name.to_string()],
        Expr::Frame(..) => panic!("the chain builder reads no URDF frames"),
        Expr::Neg(a) => -eval(a, env),
        Expr::Binary(op, a, b) => {
            let (a, b) = (eval(a, env), eval(b, env));
            match op {
                BinaryOp::Add => a + b,
                BinaryOp::Sub => a - b,
                BinaryOp::Mul => a * b,
                BinaryOp::Div => a / b,
            }
        }
        Expr::Powi(a, n) => eval(a, env).powi(*n),
        Expr::Powf(a, b) => eval(a, env).powf(eval(b, env)),
        Expr::Call(function, args) => {
            let a = eval(&args[0], env);
            match function.name {
                "sin" => a.sin(),
                "cos" => a.cos(),
                other => unreachable!("the chain builder only calls sin and cos, not {other}"),
            }
        }
    }
}

/// A chain's parameters and state.
struct State {
    m: Vec<f64>,
    l: Vec<f64>,
    g: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
}

impl State {
    fn env(&self) -> BTreeMap<String, f64> {
        let mut env = BTreeMap::new();
        for (group, values) in [
            ("m", &self.m),
            ("l", &self.l),
            ("q", &self.q),
            ("dq", &self.qd),
        ] {
            for (k, value) in values.iter().enumerate() {
                env.insert(format!("{group}{}", k + 1), *value);
            }
        }
        env.insert("g".into(), self.g);
        env.insert("h".into(), 0.5);
        env
    }

    /// Kinetic energy ½ Σ m_k |v_k|² of the point masses, from the forward kinematics.
    fn kinetic(&self, q: &[f64], qd: &[f64]) -> f64 {
        let (mut theta, mut omega) = (0.0, 0.0);
        let (mut vx, mut vy, mut energy) = (0.0, 0.0, 0.0);
        for (((q, qd), l), m) in q.iter().zip(qd).zip(&self.l).zip(&self.m) {
            theta += q;
            omega += qd;
            vx -= l * theta.sin() * omega;
            vy += l * theta.cos() * omega;
            energy += 0.5 * m * (vx * vx + vy * vy);
        }
        energy
    }

    /// Potential energy g Σ m_k y_k.
    fn potential(&self, q: &[f64]) -> f64 {
        let (mut theta, mut y, mut energy) = (0.0, 0.0, 0.0);
        for ((q, l), m) in q.iter().zip(&self.l).zip(&self.m) {
            theta += q;
            y += l * theta.sin();
            energy += self.g * m * y;
        }
        energy
    }

    /// M = ∂²T/∂q'², exact by polarization since T is quadratic in q'.
    fn inertia(&self, q: &[f64]) -> Vec<Vec<f64>> {
        let n = q.len();
        let unit = |i: usize, j: usize| {
            let mut v = vec![0.0; n];
            v[i] += 1.0;
            v[j] += 1.0;
            v
        };
        let t = |v: Vec<f64>| self.kinetic(q, &v);
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        if i == j {
                            2.0 * t(unit(i, i)) / 4.0
                        } else {
                            t(unit(i, j)) - t(unit(i, i)) / 4.0 - t(unit(j, j)) / 4.0
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// F = Ṁ q' − ∂T/∂q + ∂V/∂q, the derivatives by central differences.
    fn bias(&self) -> Vec<f64> {
        let n = self.q.len();
        let h = 1e-5;
        let shifted = |direction: &[f64], s: f64| -> Vec<f64> {
            self.q
                .iter()
                .zip(direction)
                .map(|(q, d)| q + s * d)
                .collect()
        };
        let (ahead, behind) = (
            self.inertia(&shifted(&self.qd, h)),
            self.inertia(&shifted(&self.qd, -h)),
        );
        (0..n)
            .map(|i| {
                let m_dot_qd: f64 = (0..n)
                    .map(|j| (ahead[i][j] - behind[i][j]) / (2.0 * h) * self.qd[j])
                    .sum();
                let mut e = vec![0.0; n];
                e[i] = 1.0;
                let (plus, minus) = (shifted(&e, h), shifted(&e, -h));
                let dt =
                    (self.kinetic(&plus, &self.qd) - self.kinetic(&minus, &self.qd)) / (2.0 * h);
                let dv = (self.potential(&plus) - self.potential(&minus)) / (2.0 * h);
                m_dot_qd - dt + dv
            })
            .collect()
    }
}

/// A small deterministic generator (xorshift), so the test needs no dependency.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        low + (high - low) * (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn assert_near(actual: f64, expected: f64, scale: f64, rel: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= rel * scale,
        "{what}: {actual} vs {expected} (scale {scale})"
    );
}

#[test]
fn chain_inertia_and_bias_are_the_lagrangian_of_the_forward_kinematics() {
    let mut rng = Rng(0x5eed_cafe_f00d_1234);
    for n in 2..=8 {
        let spec: PlantSpec = planar_chain(n);
        for _ in 0..20 {
            let mut draw = |low, high| (0..n).map(|_| rng.uniform(low, high)).collect::<Vec<_>>();
            let state = State {
                m: draw(0.2, 2.0),
                l: draw(0.2, 1.5),
                g: 9.81,
                q: draw(-3.0, 3.0),
                qd: draw(-2.0, 2.0),
            };
            let env = state.env();
            let expected = state.inertia(&state.q);
            let scale = expected
                .iter()
                .flatten()
                .fold(1.0_f64, |s, v| s.max(v.abs()));
            let Dynamics::Matrices { inertia, bias } = &spec.dynamics else {
                panic!("the chain builder writes M and F out");
            };
            for (i, row) in inertia.value.iter().enumerate() {
                for (j, entry) in row.iter().enumerate() {
                    let what = format!("n = {n}: M[{i}][{j}]");
                    assert_near(eval(&entry.expr, &env), expected[i][j], scale, 1e-12, &what);
                }
            }
            let expected = state.bias();
            let scale = expected.iter().fold(1.0_f64, |s, v| s.max(v.abs()));
            for (i, entry) in bias.value.iter().enumerate() {
                let what = format!("n = {n}: F[{i}]");
                assert_near(eval(&entry.expr, &env), expected[i], scale, 1e-7, &what);
            }
        }
    }
}

#[test]
fn chain_constraint_is_the_end_effector_height_and_the_tangent_the_other_joints() {
    let spec = planar_chain(4);
    let state = State {
        m: vec![1.0; 4],
        l: vec![0.4, 0.3, 0.2, 0.1],
        g: 9.81,
        q: vec![0.3, -0.2, 0.5, 0.1],
        qd: vec![0.0; 4],
    };
    let mut theta = 0.0;
    let height: f64 = (0..4)
        .map(|k| {
            theta += state.q[k];
            state.l[k] * f64::sin(theta)
        })
        .sum();
    let phi = eval(&spec.constraint.value[0].expr, &state.env());
    assert_near(phi, height - 0.5, 1.0, 1e-15, "φ");
    let tangent: Vec<String> = spec
        .tangent
        .as_ref()
        .unwrap()
        .value
        .iter()
        .map(|e| match &e.expr {
            Expr::Name(name) => name.to_string(),
            other => panic!("tangent entry {other:?}"),
        })
        .collect();
    assert_eq!(tangent, ["q2", "q3", "q4"]);
    assert_eq!((spec.n(), spec.m(), spec.p()), (4, 1, 3));
}

#[test]
fn chain_specs_pass_the_checks_of_the_macro() {
    for n in 2..=8 {
        vsc_codegen::check(&planar_chain(n)).expect("the chain spec is valid");
    }
}
