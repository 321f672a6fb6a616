//! Plants declared by their energies (`kinetic`, `potential`) against the same plants
//! declared with M and F written out (derived by SymPy, tests/common/derive_arms.py):
//! every generated function agrees to 1e-12 on 256 random states each (relative, or
//! absolute where a sum of forces cancels below 1: `SUM_FLOOR`), and the
//! reference's own derivation of M and F from the energies (num-dual) agrees with the
//! hand-written ones.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::plants::{PlanarArm3, PlanarArm3Energies, WallArm, WallArmEnergies};
use common::states::{self, Sample};
use common::tolerance::assert_close;
use proptest::prelude::*;
use vsc::nalgebra::{SMatrix, SVector};
use vsc::reference::Reference;
use vsc::{
    Ctc, CtcGains, NsVsc, NsVscGains, Plant, ReferenceSample, Surface, TVsc, TVscGains,
    TransformedPlant,
};

/// The agreement asked of two derivations of the same function.
const REL: f64 = 1e-12;
/// Below this magnitude a quantity is compared absolutely.
const FLOOR: f64 = 1e-9;
/// Below this magnitude a force, an acceleration or a control input is compared
/// absolutely. F, γ, λ, H, F̄ and a law's `u` are sums of terms of the size of the
/// velocities squared, the inputs, the gravity forces and the gains (1 to 100 here),
/// and those terms can cancel to nearly zero: λ where `u` nearly balances F, NS-VSC's
/// `u = K(...)` inside the boundary layer. There the two derivations' rounding, ~1e-14
/// of the terms, is all that is left: in one draw λ = -2.6e-3 differed by 3.9e-15,
/// 1.5e-12 of itself; in another F̄ = 7.0e-3 by 9.6e-15.
const SUM_FLOOR: f64 = 1.0;

/// Every generated function of `energies` against the same function of `matrices`,
/// at the state of `s`; and the reference's M and F of `energies` against the
/// hand-written ones.
fn same_functions<A, B, const N: usize, const M: usize, const P: usize>(
    matrices: &A,
    energies: &B,
    s: &Sample<impl Sized, N>,
    draw: &[f64; 8],
) where
    A: Plant<f64, N, M> + TransformedPlant<f64, N, M, P> + TVsc<f64, N, M, P> + Ctc<f64, N, M, P>,
    A: NsVsc<f64, N, M>,
    B: Plant<f64, N, M> + TransformedPlant<f64, N, M, P> + TVsc<f64, N, M, P> + Ctc<f64, N, M, P>,
    B: NsVsc<f64, N, M> + vsc::RawModel<N, M>,
{
    let (a, b) = (matrices, energies);
    let (q, qd, u) = (&s.q, &s.qd, &s.u);
    assert_close(&b.inertia(q), &a.inertia(q), REL, FLOOR, "M");
    assert_close(&b.bias(q, qd), &a.bias(q, qd), REL, SUM_FLOOR, "F");
    let reference = Reference(b);
    assert_close(
        &reference.inertia(q),
        &a.inertia(q),
        REL,
        FLOOR,
        "reference M",
    );
    assert_close(
        &reference.bias(q, qd),
        &a.bias(q, qd),
        REL,
        SUM_FLOOR,
        "reference F",
    );
    assert_close(&b.jacobian(q), &a.jacobian(q), REL, FLOOR, "J");
    assert_close(
        &b.jacobian_dot_qdot(q, qd),
        &a.jacobian_dot_qdot(q, qd),
        REL,
        SUM_FLOOR,
        "γ",
    );
    assert_close(
        &b.contact_force(q, qd, u),
        &a.contact_force(q, qd, u),
        REL,
        SUM_FLOOR,
        "λ",
    );
    assert_close(&b.projector(q), &a.projector(q), REL, FLOOR, "K");
    assert_close(&b.projector_pinv(q), &a.projector_pinv(q), REL, FLOOR, "K⁺");
    assert_close(
        &b.reduced_bias(q, qd),
        &a.reduced_bias(q, qd),
        REL,
        SUM_FLOOR,
        "H",
    );
    assert_close(&b.transform(q), &a.transform(q), REL, FLOOR, "T");
    assert_close(
        &b.transformed_inertia(q),
        &a.transformed_inertia(q),
        REL,
        FLOOR,
        "M̄",
    );
    assert_close(
        &b.transformed_bias(q, qd),
        &a.transformed_bias(q, qd),
        REL,
        SUM_FLOOR,
        "F̄",
    );

    // The laws, at a reference near the state (inside and outside the boundary layer
    // as the draw falls) with gains from the draw.
    let (x2, dx2) = a.chart(q, qd);
    let reference = ReferenceSample {
        position: x2.map(|x| x + 0.2 * draw[0]),
        velocity: dx2.map(|x| x - 0.5 * draw[1]),
        acceleration: SVector::<f64, P>::repeat(draw[2]),
        force: SVector::<f64, M>::repeat(5.0 + draw[3]),
    };
    let lambda = SVector::<f64, M>::repeat(4.0 + draw[4]);
    let integral = SVector::<f64, P>::repeat(0.1 * draw[5]);
    let g_f = SMatrix::<f64, M, M>::from_fn(|i, j| if i == j { 50.0 } else { 1.0 });
    let t_vsc = TVscGains {
        c: SVector::repeat(3.0),
        epsilon1: 0.01,
        epsilon2: 0.2 + 0.1 * draw[6],
        w_hat: SVector::repeat(8.0),
        g_f,
        surface: Surface::Integral,
    };
    assert_close(
        &b.t_vsc(q, qd, &lambda, &reference, &integral, &t_vsc),
        &a.t_vsc(q, qd, &lambda, &reference, &integral, &t_vsc),
        REL,
        SUM_FLOOR,
        "T-VSC u",
    );
    let ctc = CtcGains {
        g_v: SVector::repeat(10.0),
        g_d: SVector::repeat(25.0),
        g_f,
    };
    assert_close(
        &b.ctc(q, qd, &lambda, &reference, &ctc),
        &a.ctc(q, qd, &lambda, &reference, &ctc),
        REL,
        SUM_FLOOR,
        "CTC u",
    );
    let joint = ReferenceSample {
        position: q.map(|x| x + 0.1 * draw[7]),
        velocity: qd.map(|x| x - 0.3 * draw[0]),
        acceleration: SVector::<f64, N>::repeat(draw[1]),
        force: SVector::<f64, M>::repeat(5.0),
    };
    let ns_vsc = NsVscGains {
        c: SVector::repeat(4.0),
        epsilon1: 0.01,
        epsilon2: 0.1,
        m_hat: SMatrix::from_fn(|i, j| if i == j { 2.0 } else { 0.1 }),
        n_hat: SMatrix::from_fn(|i, j| if i == j { 1.0 } else { 0.05 }),
        h_hat: SVector::repeat(20.0),
    };
    assert_close(
        &b.ns_vsc(q, qd, &joint, &ns_vsc),
        &a.ns_vsc(q, qd, &joint, &ns_vsc),
        REL,
        SUM_FLOOR,
        "NS-VSC u",
    );
}

fn draw() -> impl Strategy<Value = [f64; 8]> {
    prop::array::uniform::<_, 8>(-1.0..1.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn wall_arm(s in states::wall_arm(), draw in draw()) {
        let WallArm { m1, m2, l1, l2, g, d } = s.plant;
        same_functions(&s.plant, &WallArmEnergies { m1, m2, l1, l2, g, d }, &s, &draw);
    }

    #[test]
    fn planar_arm3(s in states::planar_arm3(), draw in draw()) {
        let PlanarArm3 { m1, m2, m3, l1, l2, l3, g, h, theta } = s.plant;
        let energies = PlanarArm3Energies { m1, m2, m3, l1, l2, l3, g, h, theta };
        same_functions(&s.plant, &energies, &s, &draw);
    }
}
