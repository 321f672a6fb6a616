#!/usr/bin/env python3
"""Pinocchio witness: rigid-body quantities of a fixed-base URDF robot.

Reads one JSON object on stdin, writes one JSON object on stdout.

Input:
    {"urdf": "/abs/path/robot.urdf",
     "gravity": [gx, gy, gz],
     "rows": [{"link": "tool", "component": "x"}, ...],
     "states": [{"q": [...], "qd": [...], "u": [...]}, ...]}

    q, qd, u: one number per movable joint (revolute, continuous, prismatic),
    in Pinocchio's joint order (reported as "coordinates"). A continuous joint
    takes its angle; it is converted to Pinocchio's (cos, sin) here.
    component: "x" | "y" | "z" (world position of the link frame origin) or
    "rIJ", I, J in 0..2 (entry of the link frame's rotation R = world_from_link).

Output:
    {"pinocchio": version, "coordinates": [joint names],
     "states": [{"M", "F", "phi", "J", "gamma", "lambda", "qdd"}, ...]}

    M q'' + F = u + J^T lambda,   J q'' + gamma = 0,
    F = nonLinearEffects(q, qd) (Coriolis + centrifugal + gravity),
    phi = row values, J = dphi/dq, gamma = d^2 phi/dt^2 at q'' = 0,
    lambda = A^-1 (J M^-1 (F - u) - gamma), A = J M^-1 J^T (numpy), checked
    against pinocchio.forwardDynamics(model, data, q, v, tau, J, gamma, 0),
    qdd = the constrained acceleration.

Exit status: 0 ok, 1 bad input / error, 2 the two lambda computations disagree
(or a self-test check failed).

    witness.py --self-test    finite-difference self-test on ../urdf/*.urdf
"""

import json
import math
import os
import sys

import numpy as np
import pinocchio as pin

LAMBDA_RTOL = 1e-9
COMPONENTS = ["x", "y", "z"] + ["r%d%d" % (i, j) for i in range(3) for j in range(3)]


class InputError(Exception):
    pass


class WitnessMismatch(Exception):
    pass


def _skew(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _vector(obj, key, n, where):
    if key not in obj:
        raise InputError("%s: missing key %r" % (where, key))
    v = obj[key]
    if not isinstance(v, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        raise InputError("%s: %r must be a list of numbers" % (where, key))
    if len(v) != n:
        raise InputError("%s: %r has length %d, expected %d" % (where, key, len(v), n))
    a = np.array(v, dtype=float)
    if not np.all(np.isfinite(a)):
        raise InputError("%s: %r has non-finite entries" % (where, key))
    return a


class Robot:
    """A Pinocchio model plus the angle <-> Pinocchio configuration mapping."""

    def __init__(self, urdf, gravity=(0.0, 0.0, -9.81)):
        if not isinstance(urdf, str) or not os.path.isfile(urdf):
            raise InputError("urdf: no such file: %r" % (urdf,))
        # Keep anything the URDF parser prints off our stdout (which carries JSON).
        sys.stdout.flush()
        saved = os.dup(1)
        try:
            os.dup2(2, 1)
            try:
                self.model = pin.buildModelFromUrdf(urdf)
            except Exception as e:  # parser errors come as RuntimeError/ValueError
                raise InputError("urdf: cannot build model from %s: %s" % (urdf, e))
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
        m = self.model
        m.gravity = pin.Motion(np.array([gravity[0], gravity[1], gravity[2], 0.0, 0.0, 0.0]))
        self.n = m.nv
        self.coordinates = []
        self.unbounded = []  # per joint: True if nq = 2 (cos, sin)
        for jid in range(1, m.njoints):
            jm = m.joints[jid]
            if jm.nv != 1 or jm.nq not in (1, 2):
                raise InputError("urdf: joint %r (%s) is not a 1-dof joint" % (m.names[jid], jm.shortname()))
            if jm.idx_v != len(self.coordinates):
                raise InputError("urdf: unexpected velocity index for joint %r" % m.names[jid])
            self.coordinates.append(m.names[jid])
            self.unbounded.append(jm.nq == 2)
        self.data = m.createData()
        self.fd_data = m.createData()

    def config(self, angles):
        m = self.model
        q = np.zeros(m.nq)
        for k, jid in enumerate(range(1, m.njoints)):
            iq = m.joints[jid].idx_q
            if self.unbounded[k]:
                q[iq] = math.cos(angles[k])
                q[iq + 1] = math.sin(angles[k])
            else:
                q[iq] = angles[k]
        return q

    def frame_id(self, link):
        m = self.model
        if not isinstance(link, str) or not m.existFrame(link, pin.FrameType.BODY):
            links = [f.name for f in m.frames if f.type == pin.FrameType.BODY]
            raise InputError("rows: unknown link %r (links: %s)" % (link, ", ".join(links)))
        return m.getFrameId(link, pin.FrameType.BODY)

    def parse_rows(self, rows):
        if not isinstance(rows, list):
            raise InputError("rows: must be a list")
        out = []
        for i, r in enumerate(rows):
            if not isinstance(r, dict) or "link" not in r or "component" not in r:
                raise InputError("rows[%d]: need {\"link\": ..., \"component\": ...}" % i)
            c = r["component"]
            if c not in COMPONENTS:
                raise InputError("rows[%d]: component %r not one of %s" % (i, c, " ".join(COMPONENTS)))
            out.append((self.frame_id(r["link"]), c))
        return out

    def kinematics(self, angles, qd, rows):
        """phi, J, gamma for the parsed rows at (angles, qd), q'' = 0."""
        m, d = self.model, self.data
        q = self.config(angles)
        pin.forwardKinematics(m, d, q, qd, np.zeros(self.n))
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        cache = {}
        phi, J, gamma = [], [], []
        for fid, c in rows:
            if fid not in cache:
                oMf = d.oMf[fid]
                Jf = pin.getFrameJacobian(m, d, fid, LWA)
                w = pin.getFrameVelocity(m, d, fid, LWA).angular
                alpha = pin.getFrameAcceleration(m, d, fid, LWA).angular
                acc = pin.getFrameClassicalAcceleration(m, d, fid, LWA).linear
                cache[fid] = (oMf.translation.copy(), oMf.rotation.copy(), Jf.copy(), w.copy(), alpha.copy(), acc.copy())
            p, R, Jf, w, alpha, acc = cache[fid]
            if c in ("x", "y", "z"):
                a = "xyz".index(c)
                phi.append(p[a])
                J.append(Jf[a, :])
                gamma.append(acc[a])
            else:
                i, j = int(c[1]), int(c[2])
                phi.append(R[i, j])
                # dR/dq_k = [w_k]x R, w_k = world angular Jacobian column k
                J.append(np.array([(_skew(Jf[3:, k]) @ R)[i, j] for k in range(self.n)]))
                # d2R/dt2 at q''=0 = ([alpha]x + [w]x [w]x) R
                Sw = _skew(w)
                gamma.append(((_skew(alpha) + Sw @ Sw) @ R)[i, j])
        J = np.array(J).reshape(len(rows), self.n)
        return np.array(phi), J, np.array(gamma)

    def phi(self, angles, rows):
        m, d = self.model, self.fd_data
        pin.framesForwardKinematics(m, d, self.config(angles))
        out = []
        for fid, c in rows:
            oMf = d.oMf[fid]
            if c in ("x", "y", "z"):
                out.append(oMf.translation["xyz".index(c)])
            else:
                out.append(oMf.rotation[int(c[1]), int(c[2])])
        return np.array(out)

    def dynamics(self, angles, qd):
        m, d = self.model, self.data
        q = self.config(angles)
        M = pin.crba(m, d, q).copy()
        M = np.triu(M) + np.triu(M, 1).T  # crba may fill the upper triangle only
        F = pin.nonLinearEffects(m, d, q, qd).copy()
        return M, F

    def state(self, angles, qd, u, rows):
        M, F = self.dynamics(angles, qd)
        phi, J, gamma = self.kinematics(angles, qd, rows)
        nr = len(rows)
        if nr == 0:
            qdd = np.linalg.solve(M, u - F)
            lam = np.zeros(0)
        else:
            MinvJt = np.linalg.solve(M, J.T)
            A = J @ MinvJt
            A = 0.5 * (A + A.T)
            cond = np.linalg.cond(A)
            if not np.isfinite(cond) or cond > 1e12:
                raise InputError("rows: constraint Jacobian is rank deficient at q=%s (cond(J M^-1 J^T) = %.3g); "
                                 "lambda is not unique" % (angles.tolist(), cond))
            b = MinvJt.T @ (F - u)  # J M^-1 (F - u)
            lam = np.linalg.solve(A, b - gamma)
            qdd = np.linalg.solve(M, u - F + J.T @ lam)
            # Pinocchio's own constrained forward dynamics (KKT). Pinocchio's
            # convention (checked): M a + F = tau + J^T lambda_c, J a + gamma = 0.
            dd = self.fd_data
            qdd_pin = pin.forwardDynamics(self.model, dd, self.config(angles), qd, u, J, gamma, 0.0).copy()
            lam_pin = dd.lambda_c.copy()
            scale = max(np.linalg.norm(lam), np.linalg.norm(np.linalg.solve(A, b)),
                        np.linalg.norm(np.linalg.solve(A, gamma)), 1e-300)
            err = np.linalg.norm(lam - lam_pin)
            if not err <= LAMBDA_RTOL * scale:
                raise WitnessMismatch("lambda: numpy %s vs pinocchio.forwardDynamics %s differ by %.3e (relative %.3e > %g) "
                                      "at q=%s" % (lam.tolist(), lam_pin.tolist(), err, err / scale, LAMBDA_RTOL,
                                                   angles.tolist()))
            qscale = max(np.linalg.norm(qdd), np.linalg.norm(np.linalg.solve(M, u - F)), 1e-300)
            if not np.linalg.norm(qdd - qdd_pin) <= 1e-8 * qscale:
                raise WitnessMismatch("qdd: numpy %s vs pinocchio.forwardDynamics %s differ at q=%s"
                                      % (qdd.tolist(), qdd_pin.tolist(), angles.tolist()))
        return {"M": M.tolist(), "F": F.tolist(), "phi": phi.tolist(), "J": J.tolist(),
                "gamma": gamma.tolist(), "lambda": lam.tolist(), "qdd": qdd.tolist()}


def run(req):
    if not isinstance(req, dict):
        raise InputError("input must be a JSON object")
    unknown = set(req) - {"urdf", "gravity", "rows", "states"}
    if unknown:
        raise InputError("unknown keys: %s" % ", ".join(sorted(unknown)))
    if "urdf" not in req:
        raise InputError("missing key 'urdf'")
    g = _vector(req, "gravity", 3, "input") if "gravity" in req else np.array([0.0, 0.0, -9.81])
    robot = Robot(req["urdf"], g)
    rows = robot.parse_rows(req.get("rows", []))
    states = req.get("states", [])
    if not isinstance(states, list):
        raise InputError("states: must be a list")
    out = []
    for i, s in enumerate(states):
        where = "states[%d]" % i
        if not isinstance(s, dict):
            raise InputError("%s: must be an object" % where)
        extra = set(s) - {"q", "qd", "u"}
        if extra:
            raise InputError("%s: unknown keys %s" % (where, ", ".join(sorted(extra))))
        q = _vector(s, "q", robot.n, where)
        qd = _vector(s, "qd", robot.n, where)
        u = _vector(s, "u", robot.n, where)
        out.append(robot.state(q, qd, u, rows))
    return {"pinocchio": pin.__version__, "coordinates": robot.coordinates, "states": out}


# ----------------------------------------------------------------------------- self-test

SELF_TEST_ROBOTS = {
    # name: (links for the finite-difference checks, independent rows for lambda)
    "planar3.urdf": (["upper_arm", "forearm", "hand", "tool"],
                     [[("tool", "x"), ("tool", "z")], [("tool", "x"), ("tool", "z"), ("tool", "r02")]]),
    "spatial3.urdf": (["column", "camera", "boom", "carriage", "tool"],
                      [[("tool", "x"), ("tool", "y")], [("tool", "z")], [("camera", "r21"), ("tool", "x"), ("tool", "z")]]),
    "arm6.urdf": (["turntable", "upper_arm", "forearm", "wrist_a", "wrist_b", "flange", "tool"],
                  [[("tool", "z"), ("tool", "r02"), ("tool", "r12")],
                   [("tool", "x"), ("tool", "y"), ("tool", "z"), ("tool", "r02"), ("tool", "r12"), ("tool", "r01")]]),
}


def self_test(urdf_dir, n_states=50, seed=12345):
    rng = np.random.default_rng(seed)
    h1, h2 = 1e-6, 1e-4
    tol = 1e-6
    ok = True
    print("pinocchio %s, numpy %s, seed %d, %d states per robot" % (pin.__version__, np.__version__, seed, n_states))
    for fname, (links, lam_sets) in SELF_TEST_ROBOTS.items():
        path = os.path.join(urdf_dir, fname)
        g = [0.0, 0.0, -9.81]
        robot = Robot(path, g)
        n = robot.n
        rows = robot.parse_rows([{"link": l, "component": c} for l in links for c in COMPONENTS])
        ej = eg = elam = eres = 0.0
        nlam = 0
        for _ in range(n_states):
            q = rng.uniform(-1.5, 1.5, n)
            qd = rng.uniform(-2.0, 2.0, n)
            u = rng.uniform(-5.0, 5.0, n)
            phi0, J, gamma = robot.kinematics(q, qd, rows)
            # J: central first difference in each coordinate
            Jfd = np.zeros_like(J)
            for k in range(n):
                e = np.zeros(n)
                e[k] = h1
                Jfd[:, k] = (robot.phi(q + e, rows) - robot.phi(q - e, rows)) / (2 * h1)
            # gamma: central second difference of phi(q + t qd) in t
            gfd = (robot.phi(q + h2 * qd, rows) - 2 * robot.phi(q, rows) + robot.phi(q - h2 * qd, rows)) / h2 ** 2
            assert np.allclose(phi0, robot.phi(q, rows), atol=1e-14, rtol=0)
            ej = max(ej, np.max(np.abs(J - Jfd) / np.maximum(1.0, np.abs(J))))
            eg = max(eg, np.max(np.abs(gamma - gfd) / np.maximum(1.0, np.abs(gamma))))
            # lambda: numpy vs pinocchio.forwardDynamics (raises on mismatch), and residuals
            for ls in lam_sets:
                lrows = robot.parse_rows([{"link": l, "component": c} for l, c in ls])
                st = robot.state(q, qd, u, lrows)
                M, F = np.array(st["M"]), np.array(st["F"])
                Jl, gl, lam, qdd = (np.array(st[k]) for k in ("J", "gamma", "lambda", "qdd"))
                dd = robot.fd_data
                pin.forwardDynamics(robot.model, dd, robot.config(q), qd, u, Jl, gl, 0.0)
                elam = max(elam, np.linalg.norm(lam - dd.lambda_c) / max(1.0, np.linalg.norm(lam)))
                r1 = np.linalg.norm(M @ qdd + F - u - Jl.T @ lam) / max(1.0, np.linalg.norm(F))
                r2 = np.linalg.norm(Jl @ qdd + gl) / max(1.0, np.linalg.norm(gl))
                eres = max(eres, r1, r2)
                nlam += 1
        passed = ej < tol and eg < tol and elam < LAMBDA_RTOL and eres < 1e-10
        ok &= passed
        print("%-14s %s  n=%d coords=[%s]  rows=%d  max rel err: J %.2e  gamma %.2e  lambda(np vs pin) %.2e  "
              "residual %.2e  (%d lambda cases)" % (fname, "PASS" if passed else "FAIL", n, ", ".join(robot.coordinates),
                                                     len(rows), ej, eg, elam, eres, nlam))
    # protocol round trip through run()
    req = {"urdf": os.path.join(urdf_dir, "arm6.urdf"), "gravity": [0, 0, -9.81],
           "rows": [{"link": "tool", "component": "z"}],
           "states": [{"q": [0.0, 0.7, 0.3, 0.0, 0.5, 0.0], "qd": [0.1] * 6, "u": [0.0] * 6}]}
    res = json.loads(json.dumps(run(req)))
    passed = res["coordinates"][0] == "shoulder_pan" and len(res["states"][0]["M"]) == 6
    ok &= passed
    print("protocol       %s" % ("PASS" if passed else "FAIL"))
    print("self-test %s" % ("PASSED" if ok else "FAILED"))
    return ok


def main(argv):
    if len(argv) > 1:
        if argv[1] == "--self-test":
            urdf_dir = argv[2] if len(argv) > 2 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "urdf")
            try:
                return 0 if self_test(os.path.normpath(urdf_dir)) else 2
            except WitnessMismatch as e:
                print("witness.py self-test: MISMATCH: %s" % e, file=sys.stderr)
                return 2
        print("usage: witness.py < request.json  |  witness.py --self-test [URDF_DIR]", file=sys.stderr)
        return 1
    try:
        try:
            req = json.loads(sys.stdin.read(), parse_constant=lambda c: (_ for _ in ()).throw(InputError("non-finite number %s" % c)))
        except json.JSONDecodeError as e:
            raise InputError("stdin is not valid JSON: %s" % e)
        out = run(req)
    except InputError as e:
        print("witness.py: error: %s" % e, file=sys.stderr)
        return 1
    except WitnessMismatch as e:
        print("witness.py: MISMATCH: %s" % e, file=sys.stderr)
        return 2
    except Exception as e:
        print("witness.py: error: %s: %s" % (type(e).__name__, e), file=sys.stderr)
        return 1
    sys.stdout.write(json.dumps(out) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
