//! Pinocchio 4.1.0 (C++, header-only templates, `-O3 -DNDEBUG`), compiled by the build
//! script from `src/pinocchio.cpp`, and a safe handle on it: [`Pinocchio`] holds one
//! robot's `pinocchio::Model`, `pinocchio::Data` and every buffer, allocated once, so
//! that timing [`Pinocchio::lambda`] and the others times Pinocchio alone.
//!
//! Benchmark only; see `benches/pinocchio.rs` and docs/PERFORMANCE.md.

use std::ffi::{c_int, c_void};

unsafe extern "C" {
    fn vscpin_new(
        which: c_int,
        parameters: *const f64,
        m: c_int,
        kinds: *const c_int,
        axes: *const c_int,
        columns: *const c_int,
    ) -> *mut c_void;
    fn vscpin_free(robot: *mut c_void);
    fn vscpin_set_state(robot: *mut c_void, q: *const f64, v: *const f64, u: *const f64);
    fn vscpin_crba(robot: *mut c_void);
    fn vscpin_nle(robot: *mut c_void);
    fn vscpin_lambda(robot: *mut c_void);
    fn vscpin_lambda_fd(robot: *mut c_void);
    fn vscpin_lambda_sparse(robot: *mut c_void);
    fn vscpin_aba(robot: *mut c_void);
    fn vscpin_get(robot: *mut c_void, what: c_int, out: *mut f64);
    fn vscpin_nv(robot: *const c_void) -> c_int;
}

/// The robots the C++ side builds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Robot {
    /// `PlanarArm3` of tests/common/plants.rs: revolute z joints, point masses at the
    /// link ends, gravity −g along y; `[m1, m2, m3, l1, l2, l3, g]`.
    PlanarArm3([f64; 7]),
    /// tests/urdf/planar3.urdf.
    Planar3,
    /// tests/urdf/spatial3.urdf.
    Spatial3,
    /// tests/urdf/arm6.urdf.
    Arm6,
}

/// One row of the constraint φ, read off the robot's frame `tool` in the world frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Row {
    /// Its origin's coordinate 0 (x), 1 (y) or 2 (z).
    Position(usize),
    /// Its rotation angle about world axis 0, 1 or 2 (a planar arm's end orientation).
    Angle(usize),
    /// Entry (i, j) of its rotation matrix, world from frame (`tool.rIJ`).
    Rotation(usize, usize),
}

/// Which result [`Pinocchio::get`] copies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// M of [`Pinocchio::crba`] (or of a λ route that ran crba), n x n column-major.
    Inertia,
    /// F of [`Pinocchio::nle`].
    Bias,
    /// λ of [`Pinocchio::lambda`].
    Lambda,
    /// λ of [`Pinocchio::lambda_forward_dynamics`].
    LambdaForwardDynamics,
    /// λ of [`Pinocchio::lambda_sparse`].
    LambdaSparse,
    /// q'' of [`Pinocchio::aba`].
    Acceleration,
    /// J of the last λ route, m x n column-major.
    Jacobian,
    /// γ = J'q' of the last λ route.
    Drift,
}

/// One robot in Pinocchio, with its constraint rows and a state.
pub struct Pinocchio {
    robot: *mut c_void,
    n: usize,
    m: usize,
}

impl Pinocchio {
    /// `robot` with the constraint `rows`.
    ///
    /// # Panics
    ///
    /// If the C++ side returns no robot.
    pub fn new(robot: Robot, rows: &[Row]) -> Pinocchio {
        let (which, parameters) = match robot {
            Robot::PlanarArm3(p) => (0, p.to_vec()),
            Robot::Planar3 => (1, Vec::new()),
            Robot::Spatial3 => (2, Vec::new()),
            Robot::Arm6 => (3, Vec::new()),
        };
        let code = |row: &Row| match *row {
            Row::Position(axis) => (0, axis, 0),
            Row::Angle(axis) => (1, axis, 0),
            Row::Rotation(i, j) => (2, i, j),
        };
        let kinds: Vec<c_int> = rows.iter().map(|r| code(r).0).collect();
        let axes: Vec<c_int> = rows.iter().map(|r| code(r).1 as c_int).collect();
        let columns: Vec<c_int> = rows.iter().map(|r| code(r).2 as c_int).collect();
        // SAFETY: the arrays have rows.len() entries and parameters what `which` reads.
        let robot = unsafe {
            vscpin_new(
                which,
                parameters.as_ptr(),
                rows.len() as c_int,
                kinds.as_ptr(),
                axes.as_ptr(),
                columns.as_ptr(),
            )
        };
        assert!(!robot.is_null(), "the C++ side built no robot");
        // SAFETY: a live robot.
        let n = unsafe { vscpin_nv(robot) } as usize;
        Pinocchio {
            robot,
            n,
            m: rows.len(),
        }
    }

    /// Sets the state every later call reads: coordinates (one angle or length per
    /// joint, vsc's order), velocities and input.
    ///
    /// # Panics
    ///
    /// If a slice does not have n entries.
    pub fn set_state(&mut self, q: &[f64], qd: &[f64], u: &[f64]) {
        assert!(q.len() == self.n && qd.len() == self.n && u.len() == self.n);
        // SAFETY: three arrays of n entries; the C++ side copies them.
        unsafe { vscpin_set_state(self.robot, q.as_ptr(), qd.as_ptr(), u.as_ptr()) }
    }

    /// `crba`: M (its upper triangle).
    #[inline]
    pub fn crba(&mut self) {
        // SAFETY: a live robot; the C++ side writes its own buffers.
        unsafe { vscpin_crba(self.robot) }
    }

    /// `nonLinearEffects`: F.
    #[inline]
    pub fn nle(&mut self) {
        // SAFETY: as for crba.
        unsafe { vscpin_nle(self.robot) }
    }

    /// λ from crba, nonLinearEffects, forwardKinematics, the frame Jacobian and drift,
    /// and a Schur complement solve with Eigen's LLT.
    #[inline]
    pub fn lambda(&mut self) {
        // SAFETY: as for crba.
        unsafe { vscpin_lambda(self.robot) }
    }

    /// λ from forwardKinematics, computeJointJacobians, the frame Jacobian and drift,
    /// and `forwardDynamics(q, v, u, J, γ)` (computeAllTerms inside).
    #[inline]
    pub fn lambda_forward_dynamics(&mut self) {
        // SAFETY: as for crba.
        unsafe { vscpin_lambda_fd(self.robot) }
    }

    /// λ from crba, nonLinearEffects, forwardKinematics, the frame Jacobian and drift,
    /// and `forwardDynamics(u, J, γ)` (Pinocchio's sparse U D Uᵀ of M).
    #[inline]
    pub fn lambda_sparse(&mut self) {
        // SAFETY: as for crba.
        unsafe { vscpin_lambda_sparse(self.robot) }
    }

    /// `aba`: the unconstrained q'' = M⁻¹ (u − F).
    #[inline]
    pub fn aba(&mut self) {
        // SAFETY: as for crba.
        unsafe { vscpin_aba(self.robot) }
    }

    /// A copy of a result of the last matching call.
    pub fn get(&self, what: Output) -> Vec<f64> {
        let (n, m) = (self.n, self.m);
        let (code, len) = match what {
            Output::Inertia => (0, n * n),
            Output::Bias => (1, n),
            Output::Lambda => (2, m),
            Output::LambdaForwardDynamics => (3, m),
            Output::Acceleration => (4, n),
            Output::Jacobian => (5, m * n),
            Output::Drift => (6, m),
            Output::LambdaSparse => (7, m),
        };
        let mut out = vec![0.0; len];
        // SAFETY: `out` has the length the C++ side writes for `code`.
        unsafe { vscpin_get(self.robot, code, out.as_mut_ptr()) };
        out
    }
}

impl Drop for Pinocchio {
    fn drop(&mut self) {
        // SAFETY: made by vscpin_new, freed once.
        unsafe { vscpin_free(self.robot) }
    }
}
