// What a Pinocchio user computes for the outputs vsc generates, header-only Pinocchio
// templates compiled at -O3 -DNDEBUG (build.rs). Each timed entry point reads the state
// set by vscpin_set_state and writes into buffers allocated once by vscpin_new, so a
// timed call allocates nothing; the results are read back by vscpin_get.

#include <cstring>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "pinocchio/multibody.hpp"
#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/contact-dynamics.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/jacobian.hpp"
#include "pinocchio/algorithm/kinematics.hpp"
#include "pinocchio/algorithm/rnea.hpp"

#include "models.hpp"

namespace {

// A constraint row of φ, read off the frame `tool` (world frame).
enum RowKind : int {
  // Component `axis` of the frame's origin: J row = linear row of the frame Jacobian,
  // γ = classical acceleration at q'' = 0.
  POSITION = 0,
  // Rotation angle about the world axis `axis` (planar arms: the end orientation
  // q1 + q2 + q3): J row = angular row, γ = angular acceleration.
  ANGLE = 1,
  // Entry (axis, column) of the frame's rotation R: J column k = (ω_k × R e_column),
  // γ = (α × c + ω × (ω × c)) with c = R e_column.
  ROTATION = 2,
};

struct Row {
  int kind;
  int axis;
  int column;
};

struct Robot {
  pinocchio::Model model;
  pinocchio::Data data;
  pinocchio::FrameIndex tool;
  std::vector<Row> rows;
  int n;
  int m;
  // The state, in Pinocchio's configuration (a continuous joint as cos, sin).
  Eigen::VectorXd q, v, u, zero;
  // Constraint Jacobian and drift, and the frame Jacobian they come from.
  Eigen::MatrixXd frame_jacobian, jacobian;
  Eigen::VectorXd drift;
  // The Schur complement solve.
  Eigen::LLT<Eigen::MatrixXd, Eigen::Upper> llt_m;
  Eigen::LLT<Eigen::MatrixXd> llt_a;
  Eigen::MatrixXd minv_jt, a;
  Eigen::VectorXd rhs, lambda;
  // Results of the other entry points.
  Eigen::VectorXd lambda_fd, lambda_sparse, ddq;

  Robot(pinocchio::Model model_, std::vector<Row> rows_)
      : model(std::move(model_)), data(model), tool(model.getFrameId("tool")), rows(std::move(rows_)),
        n(model.nv), m(static_cast<int>(rows.size())), q(pinocchio::neutral(model)), v(Eigen::VectorXd::Zero(n)),
        u(Eigen::VectorXd::Zero(n)), zero(Eigen::VectorXd::Zero(n)), frame_jacobian(Eigen::MatrixXd::Zero(6, n)),
        jacobian(Eigen::MatrixXd::Zero(m, n)), drift(Eigen::VectorXd::Zero(m)), llt_m(n), llt_a(m),
        minv_jt(Eigen::MatrixXd::Zero(n, m)), a(Eigen::MatrixXd::Zero(m, m)), rhs(Eigen::VectorXd::Zero(n)),
        lambda(Eigen::VectorXd::Zero(m)), lambda_fd(Eigen::VectorXd::Zero(m)), lambda_sparse(Eigen::VectorXd::Zero(m)), ddq(Eigen::VectorXd::Zero(n)) {}

  // J and γ of the rows at (q, v), from the kinematics of the last forwardKinematics
  // with (q, v, 0) and the joint Jacobians in data.J.
  void constraint_rows() {
    pinocchio::updateFramePlacement(model, data, tool);
    pinocchio::getFrameJacobian(model, data, tool, pinocchio::LOCAL_WORLD_ALIGNED, frame_jacobian);
    const pinocchio::Motion velocity = pinocchio::getFrameVelocity(model, data, tool, pinocchio::LOCAL_WORLD_ALIGNED);
    const pinocchio::Motion acceleration =
        pinocchio::getFrameClassicalAcceleration(model, data, tool, pinocchio::LOCAL_WORLD_ALIGNED);
    for (int r = 0; r < m; ++r) {
      const Row &row = rows[r];
      switch (row.kind) {
        case POSITION:
          jacobian.row(r) = frame_jacobian.row(row.axis);
          drift[r] = acceleration.linear()[row.axis];
          break;
        case ANGLE:
          jacobian.row(r) = frame_jacobian.row(3 + row.axis);
          drift[r] = acceleration.angular()[row.axis];
          break;
        default: {
          const Eigen::Vector3d c = data.oMf[tool].rotation().col(row.column);
          const int i1 = (row.axis + 1) % 3, i2 = (row.axis + 2) % 3;
          // (ω × c)_i = ω_{i+1} c_{i+2} − ω_{i+2} c_{i+1}, for each column ω of the
          // angular Jacobian.
          jacobian.row(r) = c[i2] * frame_jacobian.row(3 + i1) - c[i1] * frame_jacobian.row(3 + i2);
          const Eigen::Vector3d w = velocity.angular();
          drift[r] = (acceleration.angular().cross(c) + w.cross(w.cross(c)))[row.axis];
        }
      }
    }
  }
};

}  // namespace

extern "C" {

/// The robot `which` (0 a planar chain of point masses built from `parameters` = n,
/// m1 … mn, l1 … ln, g; 1 planar3.urdf, 2 spatial3.urdf, 3 arm6.urdf) with its constraint rows
/// (`kinds`, `axes`, `columns`, `m` of them); null for an unknown robot.
void *vscpin_new(int which, const double *parameters, int m, const int *kinds, const int *axes, const int *columns) {
  pinocchio::Model model;
  switch (which) {
    case 0: {
      // A planar chain of n links: revolute z joints, links along x of lengths l_a, a
      // point mass m_a at the end of each (zero rotational inertia), gravity −g along
      // y; `tool` at the end of the last link. PlanarArm3 of tests/common/plants.rs is
      // n = 3, the chains of vsc_codegen::chain::planar_chain any n.
      const int links = static_cast<int>(parameters[0]);
      const double *mass = parameters + 1, *length = parameters + 1 + links, g = parameters[1 + 2 * links];
      pinocchio::JointIndex parent = 0;
      for (int i = 0; i < links; ++i) {
        const Eigen::Vector3d offset(i == 0 ? 0.0 : length[i - 1], 0.0, 0.0);
        parent = model.addJoint(parent, pinocchio::JointModelRZ(),
                                pinocchio::SE3(Eigen::Matrix3d::Identity(), offset), "q" + std::to_string(i + 1));
        model.appendBodyToJoint(
            parent, pinocchio::Inertia(mass[i], Eigen::Vector3d(length[i], 0.0, 0.0), Eigen::Matrix3d::Zero()),
            pinocchio::SE3::Identity());
      }
      model.addFrame(pinocchio::Frame(
          "tool", parent, 0,
          pinocchio::SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(length[links - 1], 0.0, 0.0)),
          pinocchio::OP_FRAME));
      model.gravity.linear(Eigen::Vector3d(0.0, -g, 0.0));
      break;
    }
    case 1:
      build_planar3(model);
      break;
    case 2:
      build_spatial3(model);
      break;
    case 3:
      build_arm6(model);
      break;
    default:
      return nullptr;
  }
  std::vector<Row> rows;
  for (int r = 0; r < m; ++r) rows.push_back(Row{kinds[r], axes[r], columns[r]});
  return new Robot(std::move(model), std::move(rows));
}

void vscpin_free(void *robot) { delete static_cast<Robot *>(robot); }

/// Sets the state: one angle (or length) per joint, as vsc's coordinates, the
/// velocities and the input.
void vscpin_set_state(void *robot_, const double *q, const double *v, const double *u) {
  Robot &robot = *static_cast<Robot *>(robot_);
  for (pinocchio::JointIndex j = 1; j < robot.model.joints.size(); ++j) {
    const auto &joint = robot.model.joints[j];
    const double x = q[joint.idx_v()];
    if (joint.nq() == 2) {
      robot.q[joint.idx_q()] = std::cos(x);
      robot.q[joint.idx_q() + 1] = std::sin(x);
    } else {
      robot.q[joint.idx_q()] = x;
    }
  }
  robot.v = Eigen::Map<const Eigen::VectorXd>(v, robot.n);
  robot.u = Eigen::Map<const Eigen::VectorXd>(u, robot.n);
}

/// M by the composite rigid body algorithm (upper triangle of data.M).
void vscpin_crba(void *robot_) {
  Robot &robot = *static_cast<Robot *>(robot_);
  pinocchio::crba(robot.model, robot.data, robot.q);
}

/// F = nonLinearEffects (RNEA at q'' = 0): Coriolis, centrifugal and gravity terms.
void vscpin_nle(void *robot_) {
  Robot &robot = *static_cast<Robot *>(robot_);
  pinocchio::nonLinearEffects(robot.model, robot.data, robot.q, robot.v);
}

/// λ as a user writes it: M (crba, WORLD convention, which also leaves the joint
/// Jacobians in data.J), F (nonLinearEffects), the kinematics at q'' = 0
/// (forwardKinematics), the frame Jacobian and drift, and the Schur complement
/// A λ = J M⁻¹ (F − u) − γ, A = J M⁻¹ Jᵀ, with Cholesky factorizations of M and A.
void vscpin_lambda(void *robot_) {
  Robot &r = *static_cast<Robot *>(robot_);
  pinocchio::crba(r.model, r.data, r.q, pinocchio::Convention::WORLD);
  pinocchio::nonLinearEffects(r.model, r.data, r.q, r.v);
  pinocchio::forwardKinematics(r.model, r.data, r.q, r.v, r.zero);
  r.constraint_rows();
  r.llt_m.compute(r.data.M);
  r.minv_jt = r.jacobian.transpose();
  r.llt_m.solveInPlace(r.minv_jt);
  r.a.noalias() = r.jacobian * r.minv_jt;
  r.rhs = r.data.nle - r.u;
  r.llt_m.solveInPlace(r.rhs);
  r.lambda.noalias() = r.jacobian * r.rhs;
  r.lambda -= r.drift;
  r.llt_a.compute(r.a);
  r.llt_a.solveInPlace(r.lambda);
}

/// λ through Pinocchio's constrained forward dynamics: the kinematics at q'' = 0, the
/// joint Jacobians, the frame Jacobian and drift, then forwardDynamics(q, v, u, J, γ)
/// (crba, nonLinearEffects and the KKT solve inside); λ is data.lambda_c.
void vscpin_lambda_fd(void *robot_) {
  Robot &r = *static_cast<Robot *>(robot_);
  pinocchio::forwardKinematics(r.model, r.data, r.q, r.v, r.zero);
  pinocchio::computeJointJacobians(r.model, r.data);
  r.constraint_rows();
  pinocchio::forwardDynamics(r.model, r.data, r.q, r.v, r.u, r.jacobian, r.drift);
  r.lambda_fd = r.data.lambda_c;
}

/// λ through Pinocchio's sparse route without computeAllTerms: M (crba, WORLD), F
/// (nonLinearEffects), the kinematics at q'' = 0, the frame Jacobian and drift, then
/// forwardDynamics(u, J, γ), which factors M by Pinocchio's tree-sparse U D Uᵀ
/// (cholesky::decompose) and solves the KKT system; λ is data.lambda_c.
void vscpin_lambda_sparse(void *robot_) {
  Robot &r = *static_cast<Robot *>(robot_);
  pinocchio::crba(r.model, r.data, r.q, pinocchio::Convention::WORLD);
  pinocchio::nonLinearEffects(r.model, r.data, r.q, r.v);
  pinocchio::forwardKinematics(r.model, r.data, r.q, r.v, r.zero);
  r.constraint_rows();
  pinocchio::forwardDynamics(r.model, r.data, r.u, r.jacobian, r.drift);
  r.lambda_sparse = r.data.lambda_c;
}

/// Unconstrained forward dynamics q'' = M⁻¹ (u − F) by the articulated body algorithm.
void vscpin_aba(void *robot_) {
  Robot &r = *static_cast<Robot *>(robot_);
  pinocchio::aba(r.model, r.data, r.q, r.v, r.u);
  r.ddq = r.data.ddq;
}

/// Copies a result into `out`: 0 M (n x n, column-major, both triangles), 1 F (n), 2 λ
/// of vscpin_lambda (m), 3 λ of vscpin_lambda_fd (m), 4 q'' of vscpin_aba (n), 5 J of
/// the last λ (m x n, column-major), 6 γ of the last λ (m), 7 λ of
/// vscpin_lambda_sparse (m). Reads what the last call
/// of the matching entry point left.
void vscpin_get(void *robot_, int what, double *out) {
  Robot &r = *static_cast<Robot *>(robot_);
  switch (what) {
    case 0: {
      Eigen::MatrixXd full = r.data.M;
      full.triangularView<Eigen::StrictlyLower>() = full.transpose().triangularView<Eigen::StrictlyLower>();
      Eigen::Map<Eigen::MatrixXd>(out, r.n, r.n) = full;
      break;
    }
    case 1:
      Eigen::Map<Eigen::VectorXd>(out, r.n) = r.data.nle;
      break;
    case 2:
      Eigen::Map<Eigen::VectorXd>(out, r.m) = r.lambda;
      break;
    case 3:
      Eigen::Map<Eigen::VectorXd>(out, r.m) = r.lambda_fd;
      break;
    case 4:
      Eigen::Map<Eigen::VectorXd>(out, r.n) = r.ddq;
      break;
    case 5:
      Eigen::Map<Eigen::MatrixXd>(out, r.m, r.n) = r.jacobian;
      break;
    case 6:
      Eigen::Map<Eigen::VectorXd>(out, r.m) = r.drift;
      break;
    case 7:
      Eigen::Map<Eigen::VectorXd>(out, r.m) = r.lambda_sparse;
      break;
    default:
      break;
  }
}

/// The number of velocities n.
int vscpin_nv(const void *robot) { return static_cast<const Robot *>(robot)->n; }

}  // extern "C"
