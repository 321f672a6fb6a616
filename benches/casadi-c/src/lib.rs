//! CasADi's own C code of the plants of `tests/common/plants.rs`, compiled by the
//! build script, and a safe way to call it: [`Call`] holds one C function with its
//! inputs, outputs and work vectors, allocated once, so that timing [`Call::call`]
//! times the C function alone.
//!
//! Benchmark only; see `benches/casadi_c.rs` and docs/PERFORMANCE.md.

use std::ffi::c_int;

/// `int f(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem)`.
pub type Eval =
    unsafe extern "C" fn(*mut *const f64, *mut *mut f64, *mut i64, *mut f64, c_int) -> c_int;
/// `int f_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw, casadi_int* sz_w)`.
pub type Work = unsafe extern "C" fn(*mut i64, *mut i64, *mut i64, *mut i64) -> c_int;
/// `const casadi_int* f_sparsity_out(casadi_int i)`.
pub type SparsityOut = unsafe extern "C" fn(i64) -> *const i64;
/// `casadi_int f_n_out(void)`.
pub type NOut = unsafe extern "C" fn() -> i64;

/// The entry points of one CasADi C function.
#[derive(Clone, Copy, Debug)]
pub struct CFunction {
    /// Evaluates it.
    pub eval: Eval,
    /// Its work vector sizes.
    pub work: Work,
    /// The sparsity of output `i`.
    pub sparsity_out: SparsityOut,
    /// Its number of outputs.
    pub n_out: NOut,
}

include!(concat!(env!("OUT_DIR"), "/ffi.rs"));

/// The C function `function` of plant `plant`.
///
/// # Panics
///
/// If there is none.
pub fn function(plant: &str, function: &str) -> CFunction {
    FUNCTIONS
        .iter()
        .find(|(p, f, _)| *p == plant && *f == function)
        .map(|(_, _, c)| *c)
        .unwrap_or_else(|| panic!("no CasADi C function {plant}_{function}"))
}

/// An output's shape and structural nonzeros (row, column) in nonzero order.
struct Sparsity {
    rows: usize,
    cols: usize,
    nonzeros: Vec<(usize, usize)>,
}

impl Sparsity {
    /// Decodes CasADi's compressed column storage `[rows, cols, colind.., row..]`, or
    /// the dense shorthand `[rows, cols, 1]`.
    ///
    /// # Safety
    ///
    /// `sp` must point to a sparsity pattern CasADi's code generated.
    unsafe fn read(sp: *const i64) -> Self {
        // SAFETY: a CasADi pattern starts with rows, cols and then colind or the dense flag.
        let (rows, cols, flag) = unsafe { (*sp as usize, *sp.add(1) as usize, *sp.add(2)) };
        // colind[0] is always 0, so a third entry of 1 marks the dense shorthand.
        let nonzeros = if flag == 1 {
            (0..cols)
                .flat_map(|c| (0..rows).map(move |r| (r, c)))
                .collect()
        } else {
            // SAFETY: colind has cols + 1 entries, then row has colind[cols] entries.
            let colind = unsafe { std::slice::from_raw_parts(sp.add(2), cols + 1) };
            let row =
                unsafe { std::slice::from_raw_parts(sp.add(3 + cols), colind[cols] as usize) };
            (0..cols)
                .flat_map(|c| {
                    (colind[c]..colind[c + 1]).map(move |k| (row[k as usize] as usize, c))
                })
                .collect()
        };
        Sparsity {
            rows,
            cols,
            nonzeros,
        }
    }
}

/// One CasADi C function ready to call: its input arrays, output arrays, argument
/// pointer arrays and work vectors, all allocated once by [`Call::new`].
pub struct Call {
    eval: Eval,
    arg: Vec<*const f64>,
    res: Vec<*mut f64>,
    iw: Vec<i64>,
    w: Vec<f64>,
    // The buffers `arg` and `res` point into; never resized after `new`.
    _inputs: Vec<Vec<f64>>,
    outputs: Vec<Vec<f64>>,
    sparsity: Vec<Sparsity>,
}

impl Call {
    /// `function` with these inputs (dense, in the function's input order; matrices
    /// column-major).
    ///
    /// # Panics
    ///
    /// If CasADi wants fewer argument slots than `inputs`.
    pub fn new(function: CFunction, inputs: Vec<Vec<f64>>) -> Call {
        let (mut sz_arg, mut sz_res, mut sz_iw, mut sz_w) = (0, 0, 0, 0);
        // SAFETY: the work query writes four integers.
        let status = unsafe { (function.work)(&mut sz_arg, &mut sz_res, &mut sz_iw, &mut sz_w) };
        assert_eq!(status, 0, "work query failed");
        // SAFETY: n_out takes nothing and returns a count.
        let n_out = unsafe { (function.n_out)() } as usize;
        assert!(inputs.len() <= sz_arg as usize && n_out <= sz_res as usize);
        let sparsity: Vec<Sparsity> = (0..n_out)
            // SAFETY: i < n_out, so CasADi returns its pattern.
            .map(|i| unsafe { Sparsity::read((function.sparsity_out)(i as i64)) })
            .collect();
        let mut outputs: Vec<Vec<f64>> = sparsity
            .iter()
            .map(|s| vec![0.0; s.nonzeros.len()])
            .collect();
        let mut arg = vec![std::ptr::null(); sz_arg as usize];
        for (slot, input) in arg.iter_mut().zip(&inputs) {
            *slot = input.as_ptr();
        }
        let mut res = vec![std::ptr::null_mut(); sz_res as usize];
        for (slot, output) in res.iter_mut().zip(&mut outputs) {
            *slot = output.as_mut_ptr();
        }
        Call {
            eval: function.eval,
            arg,
            res,
            iw: vec![0; sz_iw as usize],
            w: vec![0.0; sz_w as usize],
            _inputs: inputs,
            outputs,
            sparsity,
        }
    }

    /// Evaluates the function once, writing the outputs; returns CasADi's status (0).
    #[inline]
    pub fn call(&mut self) -> c_int {
        // SAFETY: `arg` and `res` hold CasADi's requested number of slots, pointing at
        // buffers of the inputs' and outputs' sizes that live as long as `self`; `iw`
        // and `w` have the requested sizes.
        unsafe {
            (self.eval)(
                self.arg.as_mut_ptr(),
                self.res.as_mut_ptr(),
                self.iw.as_mut_ptr(),
                self.w.as_mut_ptr(),
                0,
            )
        }
    }

    /// Output `i` of the last call, dense and column-major (structural zeros as 0).
    pub fn output(&self, i: usize) -> Vec<f64> {
        let s = &self.sparsity[i];
        let mut dense = vec![0.0; s.rows * s.cols];
        for (&(r, c), &value) in s.nonzeros.iter().zip(&self.outputs[i]) {
            dense[c * s.rows + r] = value;
        }
        dense
    }
}
