//! The generated functions of the paper's plant, the two-link wall arm and the
//! three-link arm (`tests/common/plants.rs`), and of the planar 4-link chain
//! (`chain4.rs`), as `#[no_mangle] extern "C"` functions, in f64 and f32,
//! so that `check.sh` can disassemble a release build and find each by its symbol:
//! `<plant>_<scalar>_<function>`, e.g. `paper_f64_t_vsc`, `wall_f32_projector_pinv`.
//!
//! Each export takes the plant and the method's arguments by reference and writes the
//! result through `out`, so its body is exactly the generated method (inlined) and a
//! store. The functions are never called from C; `extern "C"` only fixes a symbol
//! and a calling convention.
#![allow(
    improper_ctypes_definitions,
    reason = "exported for disassembly only; the Rust types are passed by reference"
)]

#[allow(dead_code, reason = "the energy twins are not exported")]
#[path = "../../common/plants.rs"]
mod plants;

mod chain4;

/// Exports every generated function of `$plant<$r>` (sizes N, M, P), declared in
/// module `$source`, under `$prefix` + the method's name, in module `$module`.
macro_rules! export {
    ($module:ident, $prefix:literal, $source:ident::$plant:ident, $r:ty, $n:literal, $m:literal, $p:literal) => {
        pub mod $module {
            use super::$source::$plant;
            use vsc::nalgebra::{SMatrix, SVector};
            use vsc::{
                Ctc, CtcGains, NsVsc, NsVscGains, Plant, ReferenceSample, TVsc, TVscGains,
                TransformedPlant,
            };

            type Plnt = $plant<$r>;
            type Vn = SVector<$r, $n>;
            type Vm = SVector<$r, $m>;
            type Vp = SVector<$r, $p>;
            type Mnn = SMatrix<$r, $n, $n>;
            type Mnm = SMatrix<$r, $n, $m>;
            type Mmn = SMatrix<$r, $m, $n>;
            type JointRef = ReferenceSample<$r, $n, $m>;
            type FreeRef = ReferenceSample<$r, $p, $m>;

            #[unsafe(export_name = concat!($prefix, "_inertia"))]
            pub extern "C" fn inertia(plant: &Plnt, q: &Vn, out: &mut Mnn) {
                *out = plant.inertia(q);
            }
            #[unsafe(export_name = concat!($prefix, "_bias"))]
            pub extern "C" fn bias(plant: &Plnt, q: &Vn, qd: &Vn, out: &mut Vn) {
                *out = plant.bias(q, qd);
            }
            #[unsafe(export_name = concat!($prefix, "_constraint"))]
            pub extern "C" fn constraint(plant: &Plnt, q: &Vn, out: &mut Vm) {
                *out = plant.constraint(q);
            }
            #[unsafe(export_name = concat!($prefix, "_jacobian"))]
            pub extern "C" fn jacobian(plant: &Plnt, q: &Vn, out: &mut Mmn) {
                *out = plant.jacobian(q);
            }
            #[unsafe(export_name = concat!($prefix, "_jacobian_dot_qdot"))]
            pub extern "C" fn jacobian_dot_qdot(plant: &Plnt, q: &Vn, qd: &Vn, out: &mut Vm) {
                *out = plant.jacobian_dot_qdot(q, qd);
            }
            #[unsafe(export_name = concat!($prefix, "_contact_force"))]
            pub extern "C" fn contact_force(plant: &Plnt, q: &Vn, qd: &Vn, u: &Vn, out: &mut Vm) {
                *out = plant.contact_force(q, qd, u);
            }
            #[unsafe(export_name = concat!($prefix, "_projector"))]
            pub extern "C" fn projector(plant: &Plnt, q: &Vn, out: &mut Mnn) {
                *out = plant.projector(q);
            }
            #[unsafe(export_name = concat!($prefix, "_projector_pinv"))]
            pub extern "C" fn projector_pinv(plant: &Plnt, q: &Vn, out: &mut Mnn) {
                *out = plant.projector_pinv(q);
            }
            #[unsafe(export_name = concat!($prefix, "_reduced_bias"))]
            pub extern "C" fn reduced_bias(plant: &Plnt, q: &Vn, qd: &Vn, out: &mut Vn) {
                *out = plant.reduced_bias(q, qd);
            }
            #[unsafe(export_name = concat!($prefix, "_chart"))]
            pub extern "C" fn chart(plant: &Plnt, q: &Vn, qd: &Vn, x2: &mut Vp, dx2: &mut Vp) {
                (*x2, *dx2) = plant.chart(q, qd);
            }
            #[unsafe(export_name = concat!($prefix, "_transform"))]
            pub extern "C" fn transform(plant: &Plnt, q: &Vn, out: &mut Mnn) {
                *out = plant.transform(q);
            }
            #[unsafe(export_name = concat!($prefix, "_transformed_inertia"))]
            pub extern "C" fn transformed_inertia(plant: &Plnt, q: &Vn, out: &mut Mnn) {
                *out = plant.transformed_inertia(q);
            }
            #[unsafe(export_name = concat!($prefix, "_transformed_bias"))]
            pub extern "C" fn transformed_bias(plant: &Plnt, q: &Vn, qd: &Vn, out: &mut Vn) {
                *out = plant.transformed_bias(q, qd);
            }
            #[unsafe(export_name = concat!($prefix, "_ns_vsc"))]
            pub extern "C" fn ns_vsc(
                plant: &Plnt,
                q: &Vn,
                qd: &Vn,
                reference: &JointRef,
                gains: &NsVscGains<$r, $n>,
                out: &mut Vn,
            ) {
                *out = plant.ns_vsc(q, qd, reference, gains);
            }
            #[unsafe(export_name = concat!($prefix, "_t_vsc"))]
            pub extern "C" fn t_vsc(
                plant: &Plnt,
                q: &Vn,
                qd: &Vn,
                lambda: &Vm,
                reference: &FreeRef,
                integral: &Vp,
                gains: &TVscGains<$r, $m, $p>,
                out: &mut Vn,
            ) {
                *out = plant.t_vsc(q, qd, lambda, reference, integral, gains);
            }
            #[unsafe(export_name = concat!($prefix, "_t_vsc_force_sensitivity"))]
            pub extern "C" fn t_vsc_force_sensitivity(
                plant: &Plnt,
                q: &Vn,
                qd: &Vn,
                lambda: &Vm,
                reference: &FreeRef,
                integral: &Vp,
                gains: &TVscGains<$r, $m, $p>,
                out: &mut Mnm,
            ) {
                *out = plant.t_vsc_force_sensitivity(q, qd, lambda, reference, integral, gains);
            }
            #[unsafe(export_name = concat!($prefix, "_ctc"))]
            pub extern "C" fn ctc(
                plant: &Plnt,
                q: &Vn,
                qd: &Vn,
                lambda: &Vm,
                reference: &FreeRef,
                gains: &CtcGains<$r, $m, $p>,
                out: &mut Vn,
            ) {
                *out = plant.ctc(q, qd, lambda, reference, gains);
            }
            #[unsafe(export_name = concat!($prefix, "_ctc_force_sensitivity"))]
            pub extern "C" fn ctc_force_sensitivity(
                plant: &Plnt,
                q: &Vn,
                qd: &Vn,
                lambda: &Vm,
                reference: &FreeRef,
                gains: &CtcGains<$r, $m, $p>,
                out: &mut Mnm,
            ) {
                *out = plant.ctc_force_sensitivity(q, qd, lambda, reference, gains);
            }
        }
    };
}

export!(paper_f64, "paper_f64", plants::PaperPlant, f64, 2, 1, 1);
export!(paper_f32, "paper_f32", plants::PaperPlant, f32, 2, 1, 1);
export!(wall_f64, "wall_f64", plants::WallArm, f64, 2, 1, 1);
export!(wall_f32, "wall_f32", plants::WallArm, f32, 2, 1, 1);
export!(arm3_f64, "arm3_f64", plants::PlanarArm3, f64, 3, 2, 1);
export!(arm3_f32, "arm3_f32", plants::PlanarArm3, f32, 3, 2, 1);
export!(chain4_f64, "chain4_f64", chain4::WrittenChain4, f64, 4, 1, 3);
export!(chain4_f32, "chain4_f32", chain4::WrittenChain4, f32, 4, 1, 3);

/// A function that certainly branches (a loop), exported so that `check.sh` can prove
/// it detects a conditional jump in this toolchain's disassembly: if it finds none
/// here, the check itself is broken.
#[unsafe(no_mangle)]
pub extern "C" fn vsc_no_branch_canary(n: u32) -> u32 {
    let mut hash = 0u32;
    for i in 0..n {
        hash = (hash ^ i).wrapping_mul(0x9e37_79b9).rotate_left(5);
    }
    hash
}
