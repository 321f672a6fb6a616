//! The generated control laws (CasADi's derivation) against the reference laws
//! (written plainly with nalgebra from the numeric reference), on random states, gains,
//! parameters and reference samples of the three plants, with the sliding variable
//! placed at random, exactly on s = 0, on s = ±ε, and far outside the boundary layer.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::states::{self, Sample};
use common::tolerance::assert_close;
use proptest::prelude::*;
use vsc::nalgebra::{SMatrix, SVector};
use vsc::reference::Reference;
use vsc::{
    Ctc, CtcGains, NsVsc, NsVscGains, RawModel, RawTangent, ReferenceSample, Surface, TVsc,
    TVscGains, TransformedPlant,
};

const REL: f64 = 1e-9;

/// Where the sliding variable of each coordinate is put.
#[derive(Clone, Copy, Debug)]
enum Placement {
    /// Wherever the random reference puts it.
    Random,
    /// s = 0.
    OnSurface,
    /// s = +ε or s = −ε: the edge of the boundary layer.
    OnLayerEdge(f64),
    /// |s| = 50 ε: saturated.
    Outside(f64),
}

fn placement() -> impl Strategy<Value = Placement> {
    prop_oneof![
        Just(Placement::Random),
        Just(Placement::OnSurface),
        prop_oneof![Just(1.0), Just(-1.0)].prop_map(Placement::OnLayerEdge),
        prop_oneof![Just(1.0), Just(-1.0)].prop_map(Placement::Outside),
    ]
}

impl Placement {
    /// The sliding variable to aim at, given the coordinate's layer width ε and the
    /// value a random reference would give.
    fn target(self, epsilon: f64, random: f64) -> f64 {
        match self {
            Placement::Random => random,
            Placement::OnSurface => 0.0,
            Placement::OnLayerEdge(sign) => sign * epsilon,
            Placement::Outside(sign) => 50.0 * sign * epsilon,
        }
    }
}

/// Gains and a reference drawn at random, as numbers in [0, 1) to be scaled.
#[derive(Clone, Debug)]
struct Draw {
    unit: Vec<f64>,
    signed: Vec<f64>,
    placement: Placement,
    integral_surface: bool,
}

fn draw() -> impl Strategy<Value = Draw> {
    (
        prop::collection::vec(0.0..1.0, 64),
        prop::collection::vec(-1.0..1.0, 64),
        placement(),
        any::<bool>(),
    )
        .prop_map(|(unit, signed, placement, integral_surface)| Draw {
            unit,
            signed,
            placement,
            integral_surface,
        })
}

impl Draw {
    fn unit(&self, k: usize) -> f64 {
        self.unit[k % self.unit.len()]
    }
    fn signed(&self, k: usize) -> f64 {
        self.signed[k % self.signed.len()]
    }
}

/// The inputs of the transformed-model laws besides the state.
struct TransformedCase<const M: usize, const K: usize> {
    gains: TVscGains<f64, M, K>,
    ctc: CtcGains<f64, M, K>,
    reference: ReferenceSample<f64, K, M>,
    integral: SVector<f64, K>,
    lambda: SVector<f64, M>,
}

/// Transformed-model gains and a reference sample whose sliding variable sits where
/// `draw.placement` says, for the state of `s` (computed with the reference chart).
fn transformed_case<P, const N: usize, const M: usize, const K: usize>(
    s: &Sample<P, N>,
    draw: &Draw,
) -> TransformedCase<M, K>
where
    P: RawTangent<N, M, K>,
{
    let (x2, dx2) = Reference(&s.plant).chart(&s.q, &s.qd);
    let surface = if draw.integral_surface {
        Surface::Integral
    } else {
        Surface::Proportional
    };
    let iota = if draw.integral_surface { 1.0 } else { 0.0 };
    let c = SVector::<f64, K>::from_fn(|i, _| 0.5 + 5.0 * draw.unit(i));
    let gains = TVscGains {
        c,
        epsilon1: 0.005 + 0.05 * draw.unit(10),
        epsilon2: draw.unit(11),
        w_hat: SVector::from_fn(|i, _| 20.0 * draw.unit(12 + i)),
        g_f: SMatrix::from_fn(|i, j| {
            if i == j {
                100.0 * draw.unit(16 + i)
            } else {
                draw.signed(20 + i + j)
            }
        }),
        surface,
    };
    let integral = SVector::from_fn(|i, _| draw.signed(24 + i));
    let e = SVector::<f64, K>::from_fn(|i, _| 0.3 * draw.signed(28 + i));
    let mut dx2_d = SVector::<f64, K>::zeros();
    for i in 0..K {
        let epsilon = gains.epsilon1.max(gains.epsilon2 * e[i].abs());
        let random = draw.signed(32 + i);
        let target = draw.placement.target(epsilon, random);
        // S = de + (1 + ι) c e + ι c² ∫e = target.
        let de = target - (1.0 + iota) * c[i] * e[i] - iota * c[i] * c[i] * integral[i];
        dx2_d[i] = dx2[i] - de;
    }
    let reference = ReferenceSample {
        position: x2 - e,
        velocity: dx2_d,
        acceleration: SVector::from_fn(|i, _| 2.0 * draw.signed(36 + i)),
        force: SVector::from_fn(|i, _| 3.0 + draw.signed(40 + i)),
    };
    let ctc = CtcGains {
        g_v: SVector::from_fn(|i, _| 10.0 * draw.unit(44 + i)),
        g_d: SVector::from_fn(|i, _| 40.0 * draw.unit(48 + i)),
        g_f: gains.g_f,
    };
    let lambda = SVector::from_fn(|i, _| 3.0 + 2.0 * draw.signed(52 + i));
    TransformedCase {
        gains,
        ctc,
        reference,
        integral,
        lambda,
    }
}

/// Nonsingular-model gains and a joint reference placing each s_i as drawn.
fn nonsingular_case<P, const N: usize>(
    s: &Sample<P, N>,
    draw: &Draw,
) -> (NsVscGains<f64, N>, ReferenceSample<f64, N, 1>) {
    let c = SVector::<f64, N>::from_fn(|i, _| 0.5 + 5.0 * draw.unit(i));
    let gains = NsVscGains {
        c,
        epsilon1: 0.005 + 0.05 * draw.unit(10),
        epsilon2: draw.unit(11),
        m_hat: SMatrix::from_fn(|i, j| draw.unit(12 + 3 * i + j)),
        n_hat: SMatrix::from_fn(|i, j| 2.0 * draw.unit(24 + 3 * i + j)),
        h_hat: SVector::from_fn(|i, _| 10.0 * draw.unit(36 + i)),
    };
    let e = SVector::<f64, N>::from_fn(|i, _| 0.3 * draw.signed(40 + i));
    let mut dq_d = SVector::<f64, N>::zeros();
    for i in 0..N {
        let epsilon = gains.epsilon1.max(gains.epsilon2 * e[i].abs());
        let target = draw.placement.target(epsilon, draw.signed(44 + i));
        // S = C e + e' = target.
        dq_d[i] = s.qd[i] - (target - c[i] * e[i]);
    }
    let reference = ReferenceSample {
        position: s.q - e,
        velocity: dq_d,
        acceleration: SVector::from_fn(|i, _| 2.0 * draw.signed(48 + i)),
        force: SVector::from([3.0]),
    };
    (gains, reference)
}

fn transformed_laws_agree<P, const N: usize, const M: usize, const K: usize>(
    s: &Sample<P, N>,
    draw: &Draw,
) where
    P: TVsc<f64, N, M, K> + Ctc<f64, N, M, K> + RawTangent<N, M, K>,
{
    let TransformedCase {
        gains,
        ctc,
        reference,
        integral,
        lambda,
    } = transformed_case(s, draw);
    let (g, r) = (&s.plant, Reference(&s.plant));
    let (q, qd) = (&s.q, &s.qd);
    assert_close(
        &g.t_vsc(q, qd, &lambda, &reference, &integral, &gains),
        &r.t_vsc(q, qd, &lambda, &reference, &integral, &gains),
        REL,
        1.0,
        "t_vsc",
    );
    assert_close(
        &g.t_vsc_force_sensitivity(q, qd, &lambda, &reference, &integral, &gains),
        &r.t_vsc_force_sensitivity(q, qd, &lambda, &reference, &integral, &gains),
        REL,
        1.0,
        "B of t_vsc",
    );
    assert_close(
        &g.ctc(q, qd, &lambda, &reference, &ctc),
        &r.ctc(q, qd, &lambda, &reference, &ctc),
        REL,
        1.0,
        "ctc",
    );
    assert_close(
        &g.ctc_force_sensitivity(q, qd, &lambda, &reference, &ctc),
        &r.ctc_force_sensitivity(q, qd, &lambda, &reference, &ctc),
        REL,
        1.0,
        "B of ctc",
    );
    // B is the Jacobian of the generated u in λ: u is affine in λ, so a central
    // difference is exact up to rounding.
    let h = 1e-3;
    let difference = |law: &dyn Fn(&SVector<f64, M>) -> SVector<f64, N>| {
        SMatrix::<f64, N, M>::from_fn(|i, j| {
            let mut up = lambda;
            let mut down = lambda;
            up[j] += h;
            down[j] -= h;
            (law(&up)[i] - law(&down)[i]) / (2.0 * h)
        })
    };
    let t_vsc = |l: &SVector<f64, M>| g.t_vsc(q, qd, l, &reference, &integral, &gains);
    let b = g.t_vsc_force_sensitivity(q, qd, &lambda, &reference, &integral, &gains);
    assert_close(
        &difference(&t_vsc),
        &b,
        1e-7,
        1.0,
        "B of t_vsc by differences",
    );
    let ctc_law = |l: &SVector<f64, M>| g.ctc(q, qd, l, &reference, &ctc);
    let b = g.ctc_force_sensitivity(q, qd, &lambda, &reference, &ctc);
    assert_close(
        &difference(&ctc_law),
        &b,
        1e-7,
        1.0,
        "B of ctc by differences",
    );
}

fn nonsingular_law_agrees<P, const N: usize, const M: usize>(s: &Sample<P, N>, draw: &Draw)
where
    P: NsVsc<f64, N, M> + RawModel<N, M>,
{
    let (gains, joint) = nonsingular_case(s, draw);
    let reference = joint_as::<N, M>(&joint);
    let (g, r) = (&s.plant, Reference(&s.plant));
    assert_close(
        &g.ns_vsc(&s.q, &s.qd, &reference, &gains),
        &r.ns_vsc(&s.q, &s.qd, &reference, &gains),
        REL,
        1.0,
        "ns_vsc",
    );
}

/// The joint part of a sample, for a plant with any number of constraints.
fn joint_as<const N: usize, const M: usize>(
    joint: &ReferenceSample<f64, N, 1>,
) -> ReferenceSample<f64, N, M> {
    ReferenceSample {
        position: joint.position,
        velocity: joint.velocity,
        acceleration: joint.acceleration,
        force: SVector::from_element(joint.force[0]),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn paper_plant(s in states::paper(), draw in draw()) {
        nonsingular_law_agrees(&s, &draw);
        transformed_laws_agree(&s, &draw);
    }

    #[test]
    fn wall_arm(s in states::wall_arm(), draw in draw()) {
        nonsingular_law_agrees(&s, &draw);
        transformed_laws_agree(&s, &draw);
    }

    #[test]
    fn planar_arm3(s in states::planar_arm3(), draw in draw()) {
        nonsingular_law_agrees(&s, &draw);
        transformed_laws_agree(&s, &draw);
    }
}
