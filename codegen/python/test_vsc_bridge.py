"""Tests of vsc_bridge.py: the derived functions against closed forms and numpy.

Every numerical comparison runs the exported instruction tape (the response the Rust
side reads) through a small interpreter, so the tests cover the whole protocol.

Run with `/tmp/cv/bin/python -m unittest discover -s codegen/python` (CasADi 3.8.2).
"""

import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import vsc_bridge

SCRIPT = pathlib.Path(__file__).with_name("vsc_bridge.py")

ALL = {name: list(groups) for name, (groups, _, _) in vsc_bridge.FUNCTIONS.items()}
NO_TANGENT = {name: list(groups) for name, (groups, _, tangent) in vsc_bridge.FUNCTIONS.items() if not tangent}


class E:
    """A tiny builder of the request's EXPR JSON with Python operators."""

    def __init__(self, json_value):
        self.json = json_value

    @staticmethod
    def lift(value):
        return value if isinstance(value, E) else E({"lit": float(value)})

    def op(self, name, *others):
        return E({"op": name, "args": [self.json] + [E.lift(o).json for o in others]})

    def __add__(self, o):
        return self.op("add", o)

    def __radd__(self, o):
        return E.lift(o).op("add", self)

    def __sub__(self, o):
        return self.op("sub", o)

    def __rsub__(self, o):
        return E.lift(o).op("sub", self)

    def __mul__(self, o):
        return self.op("mul", o)

    def __rmul__(self, o):
        return E.lift(o).op("mul", self)

    def __truediv__(self, o):
        return self.op("div", o)

    def __neg__(self):
        return self.op("neg")

    def __pow__(self, n):
        if isinstance(n, int):
            return E({"op": "powi", "args": [self.json], "n": n})
        return self.op("powf", n)


def v(name):
    return E({"var": name})


def fn(name, x):
    return E.lift(x).op(name)


def j(tree):
    """The JSON of nested lists of E (or numbers)."""
    if isinstance(tree, list):
        return [j(t) for t in tree]
    return E.lift(tree).json


def request(coords, params, inertia, bias, constraint, tangent, functions=None):
    functions = ALL if functions is None else functions
    return {
        "protocol": 1,
        "name": "Test",
        "coordinates": coords,
        "velocities": ["d" + c for c in coords],
        "parameters": [{"name": k, "nominal": val} for k, val in params.items()],
        "inertia": j(inertia),
        "bias": j(bias),
        "constraint": j(constraint),
        "tangent": None if tangent is None else j(tangent),
        "functions": [{"name": k, "inputs": g} for k, g in functions.items()],
    }


def paper_request(functions=None):
    """The paper's plant of the Example (DESIGN.md, eq. 48-57)."""
    q1, q2, dq2 = v("q1"), v("q2"), v("dq2")
    alpha, beta, gamma = v("alpha"), v("beta"), v("gamma")
    return request(
        ["q1", "q2"], {"alpha": 1.0, "beta": 1.0, "gamma": 1.0},
        [[alpha, 0], [0, beta]], [10 * q1 * q2, -80 * gamma * q2 ** 2 * dq2],
        [q1 - q2 ** 2], [q2], functions)


ARM_P = {"m1": 1.0, "m2": 1.5, "l1": 1.0, "l2": 0.8, "d": 1.2}
G = 9.81


def arm_request(functions=None, params=ARM_P):
    """A 2-link arm whose end effector slides on the wall x = d."""
    q1, q2, dq1, dq2 = v("q1"), v("q2"), v("dq1"), v("dq2")
    m1, m2, l1, l2, d = (v(k) for k in ("m1", "m2", "l1", "l2", "d"))
    lc1, lc2 = l1 / 2, l2 ** 1.0 / 2  # powf on purpose
    i1, i2 = m1 * l1 ** 2 / 12, m2 * l2 ** 2 / 12
    c2, s2, c12 = fn("cos", q2), fn("sin", q2), fn("cos", q1 + q2)
    m11 = m1 * lc1 ** 2 + i1 + m2 * (l1 ** 2 + lc2 ** 2 + 2 * l1 * lc2 * c2) + i2
    m12 = m2 * (lc2 ** 2 + l1 * lc2 * c2) + i2
    m22 = m2 * lc2 ** 2 + i2
    h = m2 * l1 * lc2 * s2
    bias = [-h * dq2 ** 2 - 2 * h * dq1 * dq2 + (m1 * lc1 + m2 * l1) * G * fn("cos", q1) + m2 * lc2 * G * c12,
            h * dq1 ** 2 + m2 * lc2 * G * c12]
    constraint = [l1 * fn("cos", q1) + l2 * c12 - d]
    tangent = [l1 * fn("sin", q1) + l2 * fn("sin", q1 + q2)]
    return request(["q1", "q2"], params, [[m11, m12], [m12, m22]], bias, constraint, tangent, functions)


def arm_numpy(q, qd, p):
    """Reference quantities of the arm computed directly with numpy."""
    m1, m2, l1, l2, d = (p[k] for k in ("m1", "m2", "l1", "l2", "d"))
    lc1, lc2, i1, i2 = l1 / 2, l2 / 2, m1 * l1 ** 2 / 12, m2 * l2 ** 2 / 12
    c1, s1, c2, s2 = math.cos(q[0]), math.sin(q[0]), math.cos(q[1]), math.sin(q[1])
    c12, s12 = math.cos(q[0] + q[1]), math.sin(q[0] + q[1])
    m11 = m1 * lc1 ** 2 + i1 + m2 * (l1 ** 2 + lc2 ** 2 + 2 * l1 * lc2 * c2) + i2
    m12 = m2 * (lc2 ** 2 + l1 * lc2 * c2) + i2
    M = np.array([[m11, m12], [m12, m2 * lc2 ** 2 + i2]])
    h = m2 * l1 * lc2 * s2
    F = np.array([-h * qd[1] ** 2 - 2 * h * qd[0] * qd[1] + (m1 * lc1 + m2 * l1) * G * c1 + m2 * lc2 * G * c12,
                  h * qd[0] ** 2 + m2 * lc2 * G * c12])
    w = qd[0] + qd[1]
    D = np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
    Ddot_qd = np.array([-l1 * c1 * qd[0] ** 2 - l2 * c12 * w ** 2, -l1 * s1 * qd[0] ** 2 - l2 * s12 * w ** 2])
    return {
        "M": M, "F": F, "phi": np.array([l1 * c1 + l2 * c12 - d]), "D": D, "Ddot_qd": Ddot_qd,
        "x2": np.array([l1 * s1 + l2 * s12]),
    }


UNARY = {
    "OP_ASSIGN": lambda x: x, "OP_NEG": lambda x: -x, "OP_SQ": lambda x: x * x, "OP_TWICE": lambda x: 2 * x,
    "OP_INV": lambda x: 1 / x, "OP_SQRT": math.sqrt, "OP_SIN": math.sin, "OP_COS": math.cos,
    "OP_TAN": math.tan, "OP_EXP": math.exp, "OP_LOG": math.log, "OP_FABS": abs,
}
BINARY = {
    "OP_ADD": lambda x, y: x + y, "OP_SUB": lambda x, y: x - y, "OP_MUL": lambda x, y: x * y,
    "OP_DIV": lambda x, y: x / y, "OP_POW": lambda x, y: x ** y, "OP_CONSTPOW": lambda x, y: x ** y,
    "OP_COPYSIGN": math.copysign,
}


def run_tape(entry, **groups):
    """Evaluate one exported function of the response; dense numpy outputs."""
    inputs = [np.asarray(groups[i["group"]], dtype=float) for i in entry["inputs"]]
    for i, x in zip(entry["inputs"], inputs):
        assert x.shape == (i["size"],), (i, x)
    outs = [np.zeros((o["rows"], o["cols"])) for o in entry["outputs"]]
    work = {}
    for op, ins, outs_k, const in entry["instructions"]:
        if op == "OP_INPUT":
            work[outs_k[0]] = inputs[ins[0]][ins[1]]
        elif op == "OP_OUTPUT":
            r, c = entry["outputs"][outs_k[0]]["nonzeros"][outs_k[1]]
            outs[outs_k[0]][r, c] = work[ins[0]]
        elif op == "OP_CONST":
            work[outs_k[0]] = np.frombuffer(const.to_bytes(8, "little"), dtype="<f8")[0]
        elif op in UNARY:
            work[outs_k[0]] = UNARY[op](work[ins[0]])
        else:
            work[outs_k[0]] = BINARY[op](work[ins[0]], work[ins[1]])
    return outs


class Evaluator:
    """Run the bridge in-process on a request and evaluate its functions by name."""

    def __init__(self, req):
        self.response = vsc_bridge.respond(req)
        self.by_name = {f["name"]: f for f in self.response["functions"]}

    def __call__(self, name, **groups):
        outs = run_tape(self.by_name[name], **groups)
        return [o[:, 0] if o.shape[1] == 1 else o for o in outs]


def kkt(M, F, J, gamma, u):
    """q'' and lambda of eq. (1) and (4) by one numpy solve."""
    n, m = M.shape[0], J.shape[0]
    lhs = np.block([[M, -J.T], [J, np.zeros((m, m))]])
    sol = np.linalg.solve(lhs, np.concatenate([u - F, -gamma]))
    return sol[:n], sol[n:]


class Checks(unittest.TestCase):
    """Assertions shared by the plant tests."""

    def close(self, a, b, tol=1e-9):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        self.assertEqual(a.shape, b.shape)
        self.assertTrue(np.allclose(a, b, rtol=tol, atol=tol * (1 + np.max(np.abs(b), initial=0))),
                        f"\n{a}\n!=\n{b}")

    def nonsingular_model(self, ev, q, qd, u, p, M, F, J, gamma):
        """eq. (5)-(7) and K^+ against numpy."""
        self.close(ev("jacobian", q=q, p=p)[0], J)
        self.close(ev("jacobian_dot_qdot", q=q, qd=qd, p=p)[0], gamma)
        qdd, lam = kkt(M, F, J, gamma, u)
        self.close(ev("contact_force", q=q, qd=qd, u=u, p=p)[0], lam)
        K = ev("projector", q=q, p=p)[0]
        n = len(q)
        self.close(K, np.eye(n) - J.T @ np.linalg.solve(J @ np.linalg.solve(M, J.T), J @ np.linalg.inv(M)))
        self.close(K @ K, K)
        self.close(K @ J.T, np.zeros(J.T.shape))
        H = ev("reduced_bias", q=q, qd=qd, p=p)[0]
        self.close(M @ qdd + H, K @ u)  # eq. (7)
        K_pinv = ev("projector_pinv", q=q, p=p)[0]
        self.close(K @ K_pinv @ K, K)
        self.close(K_pinv, np.linalg.pinv(K), 1e-8)

    def transformed_model(self, ev, q, qd, p, M, F, D, Ddot_qd):
        """eq. (8)-(12) against numpy: T = D^-1, M_bar = T^T M T, F_bar = T^T (F + M T'x')."""
        T = ev("transform", q=q, p=p)[0]
        self.close(T, np.linalg.inv(D))
        m = D.shape[0] - ev("chart", q=q, qd=qd, p=p)[0].shape[0]
        J = ev("jacobian", q=q, p=p)[0]
        self.close(J @ T, np.eye(D.shape[0])[:m])  # J T = E1
        self.close(ev("transformed_inertia", q=q, p=p)[0], T.T @ M @ T)
        self.close(ev("transformed_bias", q=q, qd=qd, p=p)[0], T.T @ (F + M @ (-T @ Ddot_qd)))


class PaperPlant(Checks):
    """The paper's plant: M = diag(alpha, beta), phi = q1 - q2^2, x2 = q2."""

    @classmethod
    def setUpClass(cls):
        cls.ev = Evaluator(paper_request())
        cls.rng = np.random.default_rng(7)

    def points(self, count=10):
        """Points on the constraint manifold: q1 = q2^2, dq1 = 2 q2 dq2; random parameters."""
        for _ in range(count):
            x2, dx2 = self.rng.uniform(-1, 1, 2)
            p = self.rng.uniform(0.1, 2, 3)
            u = self.rng.uniform(-5, 5, 2)
            yield np.array([x2 ** 2, x2]), np.array([2 * x2 * dx2, dx2]), u, p, x2, dx2

    def test_response_shape(self):
        r = self.ev.response
        self.assertEqual(r["casadi"], "3.8.2")
        self.assertEqual(r["diagnostics"], [])
        self.assertEqual([f["name"] for f in r["functions"]], list(ALL))
        for f in r["functions"]:
            self.assertEqual([i["group"] for i in f["inputs"]], ALL[f["name"]])
            sizes = {"q": 2, "qd": 2, "u": 2, "p": 3}
            self.assertEqual([i["size"] for i in f["inputs"]], [sizes[i["group"]] for i in f["inputs"]])
        outs = {f["name"]: [(o["name"], o["rows"], o["cols"]) for o in f["outputs"]] for f in r["functions"]}
        self.assertEqual(outs["chart"], [("x2", 1, 1), ("dx2", 1, 1)])
        self.assertEqual(outs["contact_force"], [("lambda", 1, 1)])
        self.assertEqual(outs["transformed_bias"], [("F_bar", 2, 1)])
        transform = self.ev.by_name["transform"]["outputs"][0]
        self.assertEqual(transform["nonzeros"], [[0, 0], [0, 1], [1, 1]])  # T[1][0] is a structural zero

    def test_declared_quantities(self):
        for q, qd, _, p, x2, dx2 in self.points():
            alpha, beta, gamma = p
            self.close(self.ev("inertia", q=q, p=p)[0], np.diag([alpha, beta]))
            self.close(self.ev("bias", q=q, qd=qd, p=p)[0], [10 * q[0] * q[1], -80 * gamma * q[1] ** 2 * qd[1]])
            self.close(self.ev("constraint", q=q, p=p)[0], [0.0])
            x, dx = self.ev("chart", q=q, qd=qd, p=p)
            self.close(x, [x2])
            self.close(dx, [dx2])

    def test_transformed_model_closed_form(self):
        """eq. (56)-(57): M_bar and F_bar of the paper's plant on the manifold."""
        for q, qd, _, p, x2, dx2 in self.points():
            alpha, beta, gamma = p
            self.close(self.ev("transform", q=q, p=p)[0], [[1, 2 * x2], [0, 1]])
            self.close(self.ev("transformed_inertia", q=q, p=p)[0],
                       [[alpha, 2 * alpha * x2], [2 * alpha * x2, 4 * alpha * x2 ** 2 + beta]])
            self.close(self.ev("transformed_bias", q=q, qd=qd, p=p)[0],
                       [10 * x2 ** 3 + 2 * alpha * dx2 ** 2,
                        20 * x2 ** 4 - 80 * gamma * x2 ** 2 * dx2 + 4 * alpha * x2 * dx2 ** 2])

    def test_nonsingular_model(self):
        for q, qd, u, p, _, _ in self.points():
            alpha, beta, gamma = p
            M = np.diag([alpha, beta])
            F = np.array([10 * q[0] * q[1], -80 * gamma * q[1] ** 2 * qd[1]])
            J = np.array([[1.0, -2 * q[1]]])
            self.nonsingular_model(self.ev, q, qd, u, p, M, F, J, np.array([-2 * qd[1] ** 2]))

    def test_off_manifold(self):
        """Away from phi = 0 the transformed model still matches its definition."""
        for _ in range(5):
            q, qd = self.rng.uniform(-1, 1, 2), self.rng.uniform(-1, 1, 2)
            p = self.rng.uniform(0.1, 2, 3)
            M = np.diag(p[:2])
            F = np.array([10 * q[0] * q[1], -80 * p[2] * q[1] ** 2 * qd[1]])
            D = np.array([[1, -2 * q[1]], [0, 1]])
            self.transformed_model(self.ev, q, qd, p, M, F, D, np.array([-2 * qd[1] ** 2, 0]))


class Arm(Checks):
    """A 2-link arm on a wall: cos(q2) inertia, sin(q2) Coriolis terms, gravity."""

    @classmethod
    def setUpClass(cls):
        cls.ev = Evaluator(arm_request())
        cls.rng = np.random.default_rng(11)

    def test_against_numpy(self):
        p = np.array(list(ARM_P.values()))
        for _ in range(10):
            q = np.array([self.rng.uniform(-1.5, 1.5), self.rng.choice([-1, 1]) * self.rng.uniform(0.3, 2.5)])
            qd, u = self.rng.uniform(-2, 2, 2), self.rng.uniform(-5, 5, 2)
            ref = arm_numpy(q, qd, ARM_P)
            self.close(self.ev("inertia", q=q, p=p)[0], ref["M"])
            self.close(self.ev("bias", q=q, qd=qd, p=p)[0], ref["F"])
            self.close(self.ev("constraint", q=q, p=p)[0], ref["phi"])
            x2, dx2 = self.ev("chart", q=q, qd=qd, p=p)
            self.close(x2, ref["x2"])
            self.close(dx2, ref["D"][1:] @ qd)
            J = ref["D"][:1]
            self.nonsingular_model(self.ev, q, qd, u, p, ref["M"], ref["F"], J, ref["Ddot_qd"][:1])
            self.transformed_model(self.ev, q, qd, p, ref["M"], ref["F"], ref["D"], ref["Ddot_qd"])

    def test_householder_with_zero_pivot(self):
        """Where D[0][0] = dphi/dq1 = 0 the branch-free Householder step still inverts D."""
        p = np.array(list(ARM_P.values()))
        for q2 in (0.5, 0.7, -0.6):
            q = np.array([0.0, q2])
            q[0] = math.atan2(-ARM_P["l2"] * math.sin(q[1]), ARM_P["l1"] + ARM_P["l2"] * math.cos(q[1]))
            ref = arm_numpy(q, np.zeros(2), ARM_P)
            self.assertAlmostEqual(ref["D"][0, 0], 0.0, places=12)
            self.close(self.ev("transform", q=q, p=p)[0], np.linalg.inv(ref["D"]))

    def test_no_parameters(self):
        """A plant without parameters still takes a `p` input, of size 0."""
        q1, q2 = v("q1"), v("q2")
        req = request(["q1", "q2"], {}, [[2.0, 0], [0, 1.0 + fn("cos", q2) ** 2]], [q1, q2],
                      [q1 + q2], [q2], {"inertia": ["q", "p"], "contact_force": ["q", "qd", "u", "p"]})
        ev = Evaluator(req)
        self.assertEqual(ev.by_name["inertia"]["inputs"][1], {"group": "p", "size": 0})
        q, qd, u = np.array([0.3, -0.2]), np.array([0.5, 1.0]), np.array([1.0, -2.0])
        M = np.diag([2.0, 1 + math.cos(q[1]) ** 2])
        _, lam = kkt(M, q, np.array([[1.0, 1.0]]), np.zeros(1), u)
        self.close(ev("contact_force", q=q, qd=qd, u=u, p=[])[0], lam)

    def test_three_coordinates_two_constraints(self):
        """n = 3, m = 2: the LDL^T of a 2 x 2 A and a two-step Householder QR."""
        q1, q2, q3 = v("q1"), v("q2"), v("q3")
        k = v("k")
        inertia = [[2 + fn("cos", q2), 0.3, 0.1 * q3], [0.3, 1.5, 0], [0.1 * q3, 0, 1 + q1 ** 2]]
        bias = [k * q1 * q2, fn("sin", q3) * v("dq1"), v("dq2") * v("dq3")]
        constraint = [q1 + q2 ** 2 - q3, fn("sin", q1) + q3]
        req = request(["q1", "q2", "q3"], {"k": 2.0}, inertia, bias, constraint, [q2], None)
        ev = Evaluator(req)
        self.assertEqual(ev.response["diagnostics"], [])
        for _ in range(5):
            q, qd, u = self.rng.uniform(-1, 1, 3), self.rng.uniform(-1, 1, 3), self.rng.uniform(-1, 1, 3)
            p = np.array([2.0])
            M = np.array([[2 + math.cos(q[1]), 0.3, 0.1 * q[2]], [0.3, 1.5, 0], [0.1 * q[2], 0, 1 + q[0] ** 2]])
            F = np.array([2 * q[0] * q[1], math.sin(q[2]) * qd[0], qd[1] * qd[2]])
            J = np.array([[1, 2 * q[1], -1], [math.cos(q[0]), 0, 1]])
            gamma = np.array([2 * qd[1] ** 2, -math.sin(q[0]) * qd[0] ** 2])
            self.nonsingular_model(ev, q, qd, u, p, M, F, J, gamma)
            D = np.vstack([J, [0, 1, 0]])
            self.transformed_model(ev, q, qd, p, M, F, D, np.concatenate([gamma, [0]]))


class Generic(Checks):
    """n = 6, m = 2 with a dense inertia: the unrolled LDL^T and QR at a larger size.

    The declared quantities come from the bridge's own `inertia`, `bias`, `jacobian` and
    `chart` tapes; gamma and d(D q')/dq q' are checked by central differences.
    """

    def test_against_numpy(self):
        n, m = 6, 2
        qs = [v(f"q{i + 1}") for i in range(n)]
        b = [[fn("cos", qs[i] + (k + 1) * qs[k]) / (1 + i + k) for k in range(n)] for i in range(n)]
        inertia = [[sum((b[i][k] * b[r][k] for k in range(n)), E.lift(1.0 if i == r else 0.0)) for r in range(n)]
                   for i in range(n)]
        bias = [qs[i] * v(f"dq{i + 1}") ** 2 + fn("sin", qs[(i + 2) % n]) for i in range(n)]
        constraint = [qs[0] + 0.3 * fn("sin", qs[1]) * qs[3], qs[1] - qs[2] ** 2 + 0.2 * qs[5]]
        tangent = [qs[2] + 0.1 * qs[0], qs[3], qs[4] + qs[1] * qs[2], qs[5]]
        ev = Evaluator(request([f"q{i + 1}" for i in range(n)], {}, inertia, bias, constraint, tangent))
        self.assertEqual(ev.response["diagnostics"], [])
        rng, p, h = np.random.default_rng(3), np.zeros(0), 1e-5
        for _ in range(3):
            q, qd, u = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
            M, F = ev("inertia", q=q, p=p)[0], ev("bias", q=q, qd=qd, p=p)[0]
            J = ev("jacobian", q=q, p=p)[0]

            def d_of(x):
                """D = dX/dq at x: J stacked on the chart's dX2/dq (dx2 = dX2/dq q')."""
                rows = [ev("chart", q=x, qd=e, p=p)[1] for e in np.eye(n)]
                return np.vstack([ev("jacobian", q=x, p=p)[0], np.array(rows).T])

            D = d_of(q)
            Ddot_qd = (d_of(q + h * qd) - d_of(q - h * qd)) @ qd / (2 * h)
            gamma = ev("jacobian_dot_qdot", q=q, qd=qd, p=p)[0]
            self.close(gamma, Ddot_qd[:m], 1e-6)
            self.nonsingular_model(ev, q, qd, u, p, M, F, J, gamma)
            self.transformed_model(ev, q, qd, p, M, F, D, np.concatenate([gamma, Ddot_qd[m:]]))
            self.close(ev("transformed_bias", q=q, qd=qd, p=p)[0],
                       np.linalg.inv(D).T @ (F - M @ np.linalg.inv(D) @ Ddot_qd), 1e-6)


class Expressions(Checks):
    """Every EXPR op converts to the right CasADi operation."""

    def test_all_ops(self):
        x, y = v("q1"), v("q2")
        exprs = [x + y, x - y, x * y, x / y, -x, (x * x + 1) ** 0.5, fn("sqrt", x * x + 2), fn("sin", x),
                 fn("cos", x), fn("tan", x), fn("exp", x), fn("ln", x * x + 1), fn("abs", x), x ** 3, x ** -2,
                 x ** 0]
        req = request(["q1", "q2"], {}, [[1.0, 0], [0, 1.0]], [0, 0], [x], [y], {})
        req["constraint"] = j(exprs)
        plant = vsc_bridge.Plant(req)
        f = vsc_bridge.ca.Function("f", [plant.q], [plant.phi])
        a, b = -0.7, 1.3
        want = [a + b, a - b, a * b, a / b, -a, (a * a + 1) ** 0.5, math.sqrt(a * a + 2), math.sin(a),
                math.cos(a), math.tan(a), math.exp(a), math.log(a * a + 1), abs(a), a ** 3, a ** -2, 1.0]
        self.close(np.array(f([a, b]).full())[:, 0], want, 1e-14)

    def test_symbol_names(self):
        plant = vsc_bridge.Plant(paper_request())
        self.assertEqual(str(plant.q), "[q1, q2]")
        self.assertEqual(str(plant.groups["u"]), "[u1, u2]")
        self.assertEqual(str(plant.groups["p"]), "[alpha, beta, gamma]")


class Diagnostics(unittest.TestCase):
    """Model checks: each problem gives its diagnostic and no functions."""

    def diagnose(self, req):
        r = vsc_bridge.respond(req)
        self.assertEqual(r["functions"], [])
        for d in r["diagnostics"]:
            self.assertTrue(d["message"][0] == "`" or d["message"][0].islower(), d["message"])
        return [(d["field"], d["entry"]) for d in r["diagnostics"]], r["diagnostics"]

    def paper_with(self, **fields):
        req = paper_request()
        req.update({k: j(val) if val is not None else None for k, val in fields.items()})
        return req

    def test_non_symmetric_inertia(self):
        found, diags = self.diagnose(self.paper_with(inertia=[[v("alpha"), 1.5], [0.5, v("beta")]]))
        self.assertEqual(found, [("inertia", [0, 1])])
        self.assertRegex(diags[0]["message"], r"^`inertia` is not symmetric: entry \[0\]\[1\] is 1.5 but entry "
                                              r"\[1\]\[0\] is 0.5 at q1 = -?\d\.\d+, q2 = -?\d\.\d+; ")

    def test_not_positive_definite(self):
        found, diags = self.diagnose(self.paper_with(inertia=[[v("alpha"), 0], [0, -v("beta")]]))
        self.assertEqual(found, [("inertia", None)])
        self.assertIn("smallest eigenvalue is -1", diags[0]["message"])

    def test_constant_constraint(self):
        found, diags = self.diagnose(self.paper_with(constraint=[3.0]))
        self.assertEqual(found, [("constraint", [0])])
        self.assertIn("does not depend on the coordinates", diags[0]["message"])

    def test_dependent_constraints(self):
        q1, q2 = v("q1"), v("q2")
        req = request(["q1", "q2", "q3"], {}, [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]], [0, 0, 0],
                      [q1 - q2 ** 2, 2 * (q1 - q2 ** 2)], None, NO_TANGENT)
        found, _ = self.diagnose(req)
        self.assertEqual(found, [("constraint", None)])

    def test_tangent_equal_to_constraint(self):
        q1, q2 = v("q1"), v("q2")
        found, diags = self.diagnose(self.paper_with(tangent=[q1 - q2 ** 2]))
        self.assertEqual(found, [("tangent", None)])
        self.assertIn("is singular at q1 = ", diags[0]["message"])
        self.assertIn("`tangent: [q2]`", diags[0]["message"])

    def test_tangent_wrong_length(self):
        found, _ = self.diagnose(self.paper_with(tangent=[v("q2"), v("q1")]))
        self.assertEqual(found, [("tangent", None)])

    def test_independent_problems_all_reported(self):
        found, _ = self.diagnose(self.paper_with(inertia=[[v("alpha"), 1.0], [0.0, v("beta")]], constraint=[3.0],
                                                 tangent=[v("q1"), v("q2")]))
        self.assertEqual(found, [("inertia", [0, 1]), ("constraint", [0]), ("tangent", None)])

    def test_not_finite(self):
        found, _ = self.diagnose(self.paper_with(inertia=[[v("alpha") / v("beta") * fn("ln", v("q1") - 5), 0],
                                                          [0, v("beta")]]))
        self.assertEqual(found, [("inertia", None)])


def run_script(req, python=None, env=None):
    return subprocess.run([python or sys.executable, str(SCRIPT)], input=json.dumps(req).encode(),
                          capture_output=True, env=env, timeout=120)


class Process(unittest.TestCase):
    """The script as a process: determinism, exit codes and error messages."""

    def test_deterministic(self):
        req = paper_request()
        env = dict(os.environ)
        outs = []
        for seed in ("0", "12345"):
            env["PYTHONHASHSEED"] = seed
            res = run_script(req, env=env)
            self.assertEqual(res.returncode, 0, res.stderr.decode())
            outs.append(res.stdout)
        self.assertEqual(outs[0], outs[1])
        self.assertEqual(json.loads(outs[0]), vsc_bridge.respond(req))

    def test_function_order_follows_request(self):
        wanted = {k: ALL[k] for k in ("transform", "inertia", "contact_force")}
        res = run_script(paper_request(wanted))
        self.assertEqual([f["name"] for f in json.loads(res.stdout)["functions"]], list(wanted))

    def test_unknown_function(self):
        req = paper_request({"inertia": ["q", "p"], "frobnicate": ["q", "p"]})
        res = run_script(req)
        self.assertEqual(res.returncode, 1)
        err = res.stderr.decode().strip()
        self.assertEqual(len(err.splitlines()), 1, err)
        self.assertIn("unknown function `frobnicate`", err)

    def test_unknown_op(self):
        req = paper_request()
        req["bias"][0] = {"op": "cosh", "args": [{"var": "q1"}]}
        res = run_script(req)
        self.assertEqual(res.returncode, 1)
        err = res.stderr.decode().strip()
        self.assertEqual(len(err.splitlines()), 1, err)
        self.assertIn("unknown op `cosh`", err)
        self.assertIn("bias[0]", err)

    def test_missing_casadi_exit_3(self):
        candidates = ["/usr/bin/python3", shutil.which("python3")]
        plain = next((c for c in candidates if c and subprocess.run([c, "-c", "import casadi"],
                                                                     capture_output=True).returncode != 0), None)
        if plain is None:
            self.skipTest("no python3 without casadi")
        res = run_script(paper_request(), python=plain)
        self.assertEqual(res.returncode, 3)
        self.assertIn("casadi", res.stderr.decode())

    def test_wrong_version_exit_4(self):
        with tempfile.TemporaryDirectory() as fake:
            pathlib.Path(fake, "casadi.py").write_text('__version__ = "3.6.0"\n')
            env = dict(os.environ, PYTHONPATH=fake)
            res = run_script(paper_request(), env=env)
        self.assertEqual(res.returncode, 4)
        self.assertEqual(res.stderr.decode().strip(), "casadi 3.6.0")
        self.assertEqual(res.stdout, b"")


if __name__ == "__main__":
    unittest.main()
