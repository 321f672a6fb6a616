//! The generated functions and the controllers' `step` allocate nothing: a counting
//! global allocator sees no allocation made by the test's thread while they run.
//!
//! The count is per thread: libtest's main thread, the only other thread of the test
//! binary, sometimes allocates while the test runs, and a global count saw that in 9 of
//! 200 runs.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;

use common::plants::{PaperPlant, PlanarArm3};
use vsc::nalgebra::{SVector, Vector2, Vector3};
use vsc::{
    Ctc, CtcController, CtcGains, NsVsc, NsVscController, NsVscGains, PaperTrajectory, Plant,
    ReferenceSample, TVsc, TVscController, TVscGains, Trajectory, TransformedPlant,
};

/// Counts every allocation made through it, per thread.
struct Counting;

thread_local! {
    /// Allocations made by this thread. A `const`-initialised `Cell` needs no
    /// allocation and no destructor, so the allocator can use it.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: delegates to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|count| count.set(count.get() + 1));
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f`, which runs on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn generated_functions_and_controller_steps_do_not_allocate() {
    let plant = PaperPlant::default();
    let q = Vector2::new(0.25, -0.5);
    let qd = Vector2::new(-0.5, 0.5);
    let u = Vector2::new(1.0, 2.0);
    let lambda = SVector::<f64, 1>::new(3.0);
    let x2_reference: ReferenceSample<f64, 1, 1> = PaperTrajectory.sample(0.5);
    let joint_reference: ReferenceSample<f64, 2, 1> = PaperTrajectory.sample(0.5);
    let ns_gains = NsVscGains {
        c: Vector2::new(5.0, 5.0),
        epsilon1: 0.01,
        epsilon2: 1.0,
        m_hat: Default::default(),
        n_hat: Default::default(),
        h_hat: Vector2::new(1.0, 1.0),
    };
    let mut t_vsc = TVscController::new(plant, TVscGains::paper_example(), 1e-3).unwrap();
    let mut ctc = CtcController::new(plant, CtcGains::paper_example(), 1e-3).unwrap();
    let mut ns_vsc = NsVscController::new(plant, ns_gains).unwrap();

    let count = allocations(|| {
        black_box(plant.inertia(&q));
        black_box(plant.bias(&q, &qd));
        black_box(plant.constraint(&q));
        black_box(plant.jacobian(&q));
        black_box(plant.jacobian_dot_qdot(&q, &qd));
        black_box(plant.contact_force(&q, &qd, &u));
        black_box(plant.projector(&q));
        black_box(plant.projector_pinv(&q));
        black_box(plant.reduced_bias(&q, &qd));
        black_box(plant.chart(&q, &qd));
        black_box(plant.transform(&q));
        black_box(plant.transformed_inertia(&q));
        black_box(plant.transformed_bias(&q, &qd));
        black_box(plant.ns_vsc(&q, &qd, &joint_reference, &ns_gains));
        let integral = SVector::<f64, 1>::zeros();
        let gains = TVscGains::paper_example();
        black_box(plant.t_vsc(&q, &qd, &lambda, &x2_reference, &integral, &gains));
        black_box(plant.t_vsc_force_sensitivity(
            &q,
            &qd,
            &lambda,
            &x2_reference,
            &integral,
            &gains,
        ));
        let ctc_gains = CtcGains::paper_example();
        black_box(plant.ctc(&q, &qd, &lambda, &x2_reference, &ctc_gains));
        black_box(plant.ctc_force_sensitivity(&q, &qd, &lambda, &x2_reference, &ctc_gains));
        for _ in 0..100 {
            black_box(t_vsc.step(&q, &qd, &lambda, &x2_reference));
            black_box(ctc.step(&q, &qd, &lambda, &x2_reference));
            black_box(ns_vsc.step(&q, &qd, &joint_reference));
        }
    });
    assert_eq!(count, 0, "the generated code and the controllers allocated");

    // f32 and a larger plant, too.
    let arm = PlanarArm3::<f32>::default();
    let q3 = Vector3::new(0.4_f32, 2.0, -2.4);
    let qd3 = Vector3::new(-0.2_f32, -0.1, 0.3);
    let count = allocations(|| {
        black_box(arm.contact_force(&q3, &qd3, &qd3));
        black_box(arm.projector_pinv(&q3));
        black_box(arm.transformed_bias(&q3, &qd3));
    });
    assert_eq!(count, 0, "the f32 arm allocated");

    // The counter does count: a Vec allocates.
    assert!(allocations(|| drop(black_box(vec![1u8; 16]))) > 0);
}
