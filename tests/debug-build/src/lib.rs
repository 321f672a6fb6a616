//! The planar 10-link chain, built in the debug profile with debug info. [`exercise`]
//! calls every generated function on `f64`, so that each is compiled to machine code
//! (a generic method nobody calls would never reach LLVM).

use vsc::nalgebra::{SMatrix, SVector};
use vsc::{
    Ctc, CtcGains, NsVsc, NsVscGains, Plant, ReferenceSample, Surface, TVsc, TVscGains,
    TransformedPlant,
};

include!(concat!(env!("OUT_DIR"), "/chain.rs"));

/// Coordinates, constraints and free coordinates of the chain.
const N: usize = 10;
const P: usize = 9;

/// The sum of every entry of every generated function's result at one state.
pub fn exercise() -> f64 {
    let plant = PlanarChain10::<f64>::default();
    let q = SVector::<f64, N>::from_fn(|i, _| 0.1 + 0.05 * i as f64);
    let qd = SVector::<f64, N>::repeat(0.2);
    let u = SVector::<f64, N>::repeat(1.0);
    let lambda = SVector::<f64, 1>::repeat(2.0);
    let (x2, dx2) = plant.chart(&q, &qd);
    let free = ReferenceSample {
        position: x2,
        velocity: dx2,
        acceleration: SVector::<f64, P>::zeros(),
        force: lambda,
    };
    let joint = ReferenceSample {
        position: q,
        velocity: qd,
        acceleration: SVector::<f64, N>::zeros(),
        force: lambda,
    };
    let g_f = SMatrix::<f64, 1, 1>::repeat(10.0);
    let t_vsc = TVscGains {
        c: SVector::repeat(5.0),
        epsilon1: 0.01,
        epsilon2: 0.1,
        w_hat: SVector::repeat(1.0),
        g_f,
        surface: Surface::Integral,
    };
    let ctc = CtcGains {
        g_v: SVector::repeat(10.0),
        g_d: SVector::repeat(25.0),
        g_f,
    };
    let ns_vsc = NsVscGains {
        c: SVector::repeat(5.0),
        epsilon1: 0.01,
        epsilon2: 0.1,
        m_hat: SMatrix::identity(),
        n_hat: SMatrix::identity(),
        h_hat: SVector::repeat(1.0),
    };
    let integral = SVector::<f64, P>::zeros();
    plant.inertia(&q).sum()
        + plant.bias(&q, &qd).sum()
        + plant.constraint(&q).sum()
        + plant.jacobian(&q).sum()
        + plant.jacobian_dot_qdot(&q, &qd).sum()
        + plant.contact_force(&q, &qd, &u).sum()
        + plant.projector(&q).sum()
        + plant.projector_pinv(&q).sum()
        + plant.reduced_bias(&q, &qd).sum()
        + plant.transform(&q).sum()
        + plant.transformed_inertia(&q).sum()
        + plant.transformed_bias(&q, &qd).sum()
        + plant
            .t_vsc(&q, &qd, &lambda, &free, &integral, &t_vsc)
            .sum()
        + plant
            .t_vsc_force_sensitivity(&q, &qd, &lambda, &free, &integral, &t_vsc)
            .sum()
        + plant.ctc(&q, &qd, &lambda, &free, &ctc).sum()
        + plant
            .ctc_force_sensitivity(&q, &qd, &lambda, &free, &ctc)
            .sum()
        + plant.ns_vsc(&q, &qd, &joint, &ns_vsc).sum()
}
