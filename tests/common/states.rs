//! Random parameters and states for the three plants, in ranges where each is well
//! conditioned (M positive definite, J of full rank, ∂X/∂q invertible), so that a
//! relative tolerance of 1e-9 is meaningful.

use proptest::prelude::*;
use vsc::nalgebra::SVector;

use super::plants::{PaperPlant, PlanarArm3, WallArm};

/// A plant with parameters, and a state and input to evaluate it at.
#[derive(Clone, Debug)]
pub struct Sample<P, const N: usize> {
    pub plant: P,
    pub q: SVector<f64, N>,
    pub qd: SVector<f64, N>,
    pub u: SVector<f64, N>,
}

fn vector<const N: usize>(range: std::ops::Range<f64>) -> impl Strategy<Value = SVector<f64, N>> {
    prop::array::uniform::<_, N>(range).prop_map(SVector::from)
}

prop_compose! {
    /// The paper's plant over its parameter ranges 0.1 ≤ α, β, γ ≤ 2 (Example).
    pub fn paper()(
        alpha in 0.1..2.0,
        beta in 0.1..2.0,
        gamma in 0.1..2.0,
        q in vector::<2>(-1.5..1.5),
        qd in vector::<2>(-2.0..2.0),
        u in vector::<2>(-20.0..20.0),
    ) -> Sample<PaperPlant, 2> {
        Sample { plant: PaperPlant { alpha, beta, gamma }, q, qd, u }
    }
}

prop_compose! {
    /// The two-link wall arm, elbow bent (0.3 ≤ q2 ≤ 2.8, so det ∂X/∂q = l1 l2 sin q2
    /// stays away from zero).
    pub fn wall_arm()(
        m1 in 0.5..2.0,
        m2 in 0.5..2.0,
        l1 in 0.5..1.5,
        l2 in 0.5..1.5,
        g in 0.0..10.0,
        d in 0.5..1.5,
        q1 in -1.2..1.2,
        q2 in 0.3..2.8,
        qd in vector::<2>(-2.0..2.0),
        u in vector::<2>(-20.0..20.0),
    ) -> Sample<WallArm, 2> {
        Sample { plant: WallArm { m1, m2, l1, l2, g, d }, q: SVector::from([q1, q2]), qd, u }
    }
}

prop_compose! {
    /// The three-link arm on a line, elbow bent and the first two links away from
    /// vertical (where J loses rank).
    pub fn planar_arm3()(
        m1 in 0.5..2.0,
        m2 in 0.5..2.0,
        m3 in 0.2..1.0,
        l1 in 0.6..1.2,
        l2 in 0.5..1.0,
        l3 in 0.2..0.5,
        g in 0.0..10.0,
        h in 0.5..1.2,
        theta in -0.5..0.5,
        q1 in 0.2..1.2,
        q2 in 0.3..2.5,
        q3 in -2.5..2.5,
        qd in vector::<3>(-2.0..2.0),
        u in vector::<3>(-20.0..20.0),
    ) -> Sample<PlanarArm3, 3> {
        Sample {
            plant: PlanarArm3 { m1, m2, m3, l1, l2, l3, g, h, theta },
            q: SVector::from([q1, q2, q3]),
            qd,
            u,
        }
    }
}

/// The same plant in `f32`, and in `f64` with its parameters rounded to `f32`, so that
/// an `f32` result can be held against the `f64` reference at the same inputs.
pub trait Single {
    /// The plant with `f32` parameters.
    type F32;
    /// Parameters rounded to the nearest `f32`.
    fn to_f32(&self) -> Self::F32;
    /// The `f64` plant with exactly those parameters.
    fn rounded(&self) -> Self;
}

macro_rules! single {
    ($plant:ident { $($field:ident),* }) => {
        impl Single for $plant {
            type F32 = $plant<f32>;
            fn to_f32(&self) -> $plant<f32> {
                $plant { $($field: self.$field as f32),* }
            }
            fn rounded(&self) -> $plant {
                $plant { $($field: f64::from(self.$field as f32)),* }
            }
        }
    };
}

single!(PaperPlant { alpha, beta, gamma });
single!(WallArm {
    m1,
    m2,
    l1,
    l2,
    g,
    d
});
single!(PlanarArm3 {
    m1,
    m2,
    m3,
    l1,
    l2,
    l3,
    g,
    h,
    theta
});

/// `v` rounded to `f32`.
pub fn to_f32<const N: usize>(v: &SVector<f64, N>) -> SVector<f32, N> {
    v.map(|x| x as f32)
}
