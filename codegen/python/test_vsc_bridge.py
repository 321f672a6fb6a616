"""Tests of vsc_bridge.py: the derived functions against closed forms and numpy.

Every numerical comparison runs the exported instruction tape (the response the Rust
side reads) through a small interpreter, so the tests cover the whole protocol.

Run with `/tmp/cv/bin/python -m unittest discover -s codegen/python` (CasADi 3.8.2).
"""

import copy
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

# What the Rust catalogue (codegen/src/items.rs) sends: each function's input groups and
# outputs, with their shapes in terms of n coordinates, m constraints, P = n - m free
# coordinates and the number of parameters. The bridge keeps no copy of it; this is the
# tests' own, to make the requests.
SHAPES = {
    "q": lambda n, m, free, p: (n, 1), "qd": lambda n, m, free, p: (n, 1),
    "u": lambda n, m, free, p: (n, 1), "p": lambda n, m, free, p: (p, 1),
    "lambda": lambda n, m, free, p: (m, 1), "q_d": lambda n, m, free, p: (n, 1),
    "dq_d": lambda n, m, free, p: (n, 1), "ddq_d": lambda n, m, free, p: (n, 1),
    "x2_d": lambda n, m, free, p: (free, 1), "dx2_d": lambda n, m, free, p: (free, 1),
    "ddx2_d": lambda n, m, free, p: (free, 1), "lambda_d": lambda n, m, free, p: (m, 1),
    "integral": lambda n, m, free, p: (free, 1), "c_q": lambda n, m, free, p: (n, 1),
    "c_x2": lambda n, m, free, p: (free, 1), "epsilon1": lambda n, m, free, p: (1, 1),
    "epsilon2": lambda n, m, free, p: (1, 1), "m_hat": lambda n, m, free, p: (n, n),
    "n_hat": lambda n, m, free, p: (n, n), "h_hat": lambda n, m, free, p: (n, 1),
    "w_hat": lambda n, m, free, p: (free, 1), "g_f": lambda n, m, free, p: (m, m),
    "g_v": lambda n, m, free, p: (free, 1), "g_d": lambda n, m, free, p: (free, 1),
    "surface": lambda n, m, free, p: (1, 1),
    "N": lambda n, m, free, p: n, "M": lambda n, m, free, p: m, "P": lambda n, m, free, p: free,
}
T_VSC_INPUTS = ["q", "qd", "lambda", "x2_d", "dx2_d", "ddx2_d", "lambda_d", "integral", "c_x2", "epsilon1",
                "epsilon2", "w_hat", "g_f", "surface", "p"]
CTC_INPUTS = ["q", "qd", "lambda", "x2_d", "dx2_d", "ddx2_d", "lambda_d", "g_v", "g_d", "g_f", "p"]
CATALOGUE = {
    "inertia": (["q", "p"], [("M", "N", "N")], False),
    "bias": (["q", "qd", "p"], [("F", "N", 1)], False),
    "constraint": (["q", "p"], [("phi", "M", 1)], False),
    "jacobian": (["q", "p"], [("J", "M", "N")], False),
    "jacobian_dot_qdot": (["q", "qd", "p"], [("gamma", "M", 1)], False),
    "contact_force": (["q", "qd", "u", "p"], [("lambda", "M", 1)], False),
    "projector": (["q", "p"], [("K", "N", "N")], False),
    "projector_pinv": (["q", "p"], [("K_pinv", "N", "N")], False),
    "reduced_bias": (["q", "qd", "p"], [("H", "N", 1)], False),
    "chart": (["q", "qd", "p"], [("x2", "P", 1), ("dx2", "P", 1)], True),
    "transform": (["q", "p"], [("T", "N", "N")], True),
    "transformed_inertia": (["q", "p"], [("M_bar", "N", "N")], True),
    "transformed_bias": (["q", "qd", "p"], [("F_bar", "N", 1)], True),
    "ns_vsc": (["q", "qd", "q_d", "dq_d", "ddq_d", "c_q", "epsilon1", "epsilon2", "m_hat", "n_hat", "h_hat", "p"],
               [("u", "N", 1)], False),
    "t_vsc": (T_VSC_INPUTS, [("u", "N", 1)], True),
    "t_vsc_force_sensitivity": (T_VSC_INPUTS, [("B", "N", "M")], True),
    "ctc": (CTC_INPUTS, [("u", "N", 1)], True),
    "ctc_force_sensitivity": (CTC_INPUTS, [("B", "N", "M")], True),
}
ALL = {name: list(inputs) for name, (inputs, _, _) in CATALOGUE.items()}
NO_TANGENT = {name: list(inputs) for name, (inputs, _, tangent) in CATALOGUE.items() if not tangent}


def function_entries(functions, n, m, p):
    """The request's `functions`: each name with its inputs (a subset of the catalogue's,
    or all of them) and the catalogue's outputs, with shapes."""
    free = max(n - m, 0)
    dim = (lambda d: d if isinstance(d, int) else SHAPES[d](n, m, free, p))
    entries = []
    for name, inputs in functions.items():
        outputs = CATALOGUE[name][1] if name in CATALOGUE else []
        entries.append({
            "name": name,
            "inputs": [dict(zip(("group", "rows", "cols"), (g, *SHAPES[g](n, m, free, p)))) for g in inputs],
            "outputs": [{"name": o, "rows": dim(r), "cols": dim(c)} for o, r, c in outputs],
        })
    return entries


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


# The CasADi function of each name of the language, as codegen/src/functions.rs has it.
CASADI = {"ln": "log", "abs": "fabs"}


def fn(name, x, *others):
    return E({"op": "call", "casadi": CASADI.get(name, name),
              "args": [E.lift(x).json] + [E.lift(o).json for o in others]})


def j(tree):
    """The JSON of nested lists of E (or numbers)."""
    if isinstance(tree, list):
        return [j(t) for t in tree]
    return E.lift(tree).json


def request(coords, params, inertia, bias, constraint, tangent, functions=None):
    functions = ALL if functions is None else functions
    return {
        "protocol": 3,
        "name": "Test",
        "coordinates": coords,
        "velocities": ["d" + c for c in coords],
        "parameters": [{"name": k, "nominal": val} for k, val in params.items()],
        "dynamics": {"inertia": j(inertia), "bias": j(bias)},
        "constraint": j(constraint),
        "tangent": None if tangent is None else j(tangent),
        "functions": function_entries(functions, len(coords), len(constraint), len(params)),
    }


def as_nodes(req):
    """The request with its nested EXPR trees replaced by the node table of protocol 4
    (docs/BRIDGE.md), as the Rust side sends it: each distinct node once, after its
    arguments. Anything that is not an expression object is passed on as a node, so
    that malformed input still reaches the bridge's checks."""
    req = copy.deepcopy(req)
    nodes, index = [], {}

    def intern(expr):
        if isinstance(expr, dict) and isinstance(expr.get("args"), list):
            expr = dict(expr, args=[intern(a) for a in expr["args"]])
        key = json.dumps(expr, sort_keys=True)
        if key not in index:
            index[key] = len(nodes)
            nodes.append(expr)
        return index[key]

    def entries(value):
        return [entries(e) for e in value] if isinstance(value, list) else intern(value)

    dynamics = req.get("dynamics")
    if isinstance(dynamics, dict):
        for key in ("inertia", "bias", "forces", "kinetic", "potential"):
            if dynamics.get(key) is not None:
                dynamics[key] = entries(dynamics[key])
    for key in ("constraint", "tangent"):
        if isinstance(req.get(key), list):
            req[key] = entries(req[key])
    req["nodes"] = nodes
    if req.get("protocol") == 3:
        req["protocol"] = 4
    return req


def respond(req):
    """The bridge's response to a request written with nested EXPR trees."""
    return vsc_bridge.respond(as_nodes(req))


def plant_of(req):
    """The bridge's Plant of a request written with nested EXPR trees."""
    return vsc_bridge.Plant(as_nodes(req))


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


def arm_energy_request(functions=None, params=ARM_P, forces=None):
    """The arm of `arm_request` declared by its energies: rods of mass m, length l."""
    q1, q2, dq1, dq2 = v("q1"), v("q2"), v("dq1"), v("dq2")
    m1, m2, l1, l2, d = (v(k) for k in ("m1", "m2", "l1", "l2", "d"))
    lc1, lc2 = l1 / 2, l2 / 2
    i1, i2 = m1 * l1 ** 2 / 12, m2 * l2 ** 2 / 12
    # Centre of mass velocities of the two links.
    vx2 = -l1 * fn("sin", q1) * dq1 - lc2 * fn("sin", q1 + q2) * (dq1 + dq2)
    vy2 = l1 * fn("cos", q1) * dq1 + lc2 * fn("cos", q1 + q2) * (dq1 + dq2)
    kinetic = (0.5 * (m1 * lc1 ** 2 + i1) * dq1 ** 2 + 0.5 * m2 * (vx2 ** 2 + vy2 ** 2)
               + 0.5 * i2 * (dq1 + dq2) ** 2)
    potential = G * (m1 * lc1 * fn("sin", q1) + m2 * (l1 * fn("sin", q1) + lc2 * fn("sin", q1 + q2)))
    req = arm_request(functions, params)
    req["dynamics"] = {"kinetic": j(kinetic), "potential": j(potential),
                       "forces": None if forces is None else j(forces)}
    return req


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
    "OP_ASIN": math.asin, "OP_ACOS": math.acos, "OP_ATAN": math.atan, "OP_SINH": math.sinh,
    "OP_COSH": math.cosh, "OP_TANH": math.tanh,
}
BINARY = {
    "OP_ADD": lambda x, y: x + y, "OP_SUB": lambda x, y: x - y, "OP_MUL": lambda x, y: x * y,
    "OP_DIV": lambda x, y: x / y, "OP_POW": lambda x, y: x ** y, "OP_CONSTPOW": lambda x, y: x ** y,
    "OP_COPYSIGN": math.copysign, "OP_FMIN": lambda x, y: float(np.fmin(x, y)),
    "OP_FMAX": lambda x, y: float(np.fmax(x, y)), "OP_ATAN2": math.atan2,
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
        self.response = respond(req)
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


PAPER_SIZES = {
    "q": 2, "qd": 2, "u": 2, "lambda": 1, "q_d": 2, "dq_d": 2, "ddq_d": 2, "x2_d": 1, "dx2_d": 1, "ddx2_d": 1,
    "lambda_d": 1, "integral": 1, "c_q": 2, "c_x2": 1, "epsilon1": 1, "epsilon2": 1, "m_hat": 4, "n_hat": 4,
    "h_hat": 2, "w_hat": 1, "g_f": 1, "g_v": 1, "g_d": 1, "surface": 1,
}
"""Input group sizes (nonzeros) for n = 2, m = 1, P = 1, except `p`."""

LAWS = ("ns_vsc", "t_vsc", "t_vsc_force_sensitivity", "ctc", "ctc_force_sensitivity")


def tape_groups(groups):
    """Law inputs as the flat arrays of the tape: scalars as 1-vectors, matrices
    column-major (OP_INPUT nonzero k of a rows x cols group is entry (k % rows, k // rows))."""
    out = {}
    for name, value in groups.items():
        value = np.asarray(value, dtype=float)
        out[name] = value.ravel(order="F") if value.ndim == 2 else np.atleast_1d(value)
    return out


def law_inputs(rng, n, m, scale=1.0):
    """Random inputs of every law group for n coordinates and m constraints; the matrix
    bounds and G_f are deliberately not symmetric (to check the column-major order)."""
    free = n - m
    return {
        "lambda": rng.uniform(-5, 5, m), "q_d": rng.uniform(-1, 1, n), "dq_d": rng.uniform(-1, 1, n),
        "ddq_d": rng.uniform(-2, 2, n), "x2_d": rng.uniform(-1, 1, free), "dx2_d": rng.uniform(-1, 1, free),
        "ddx2_d": rng.uniform(-2, 2, free), "lambda_d": rng.uniform(-5, 5, m),
        "integral": rng.uniform(-1, 1, free), "c_q": rng.uniform(0.5, 6, n), "c_x2": rng.uniform(0.5, 6, free),
        "epsilon1": rng.uniform(0.01, 1) * scale, "epsilon2": rng.uniform(0, 2) * scale,
        "m_hat": rng.uniform(0, 3, (n, n)), "n_hat": rng.uniform(0, 3, (n, n)), "h_hat": rng.uniform(0, 5, n),
        "w_hat": rng.uniform(0, 20, free), "g_f": rng.uniform(-2, 5, (m, m)), "g_v": rng.uniform(1, 10, free),
        "g_d": rng.uniform(1, 40, free), "surface": 0.0,
    }


def sat_numpy(s, e, eps1, eps2):
    """sat(S / eps) of eq. (29)-(30), eps = max(eps1, eps2 |e|); sgn(S) where eps = 0."""
    eps = np.maximum(eps1, eps2 * np.abs(e))
    return np.where(eps > 0, np.clip(s / np.where(eps > 0, eps, 1.0), -1, 1), np.sign(s))


def nonsingular_numpy(M, F, J, gamma):
    """K and H of eq. (6)."""
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = J @ Minv @ J.T
    K = np.eye(n) - J.T @ np.linalg.solve(A, J @ Minv)
    return K, K @ F + J.T @ np.linalg.solve(A, gamma)


def ns_vsc_numpy(M, F, J, gamma, q, qd, g):
    """u = K^+ R of Theorem 1 (eq. 14-32) with numpy.linalg.pinv for K^+."""
    K, H = nonsingular_numpy(M, F, J, gamma)
    c = g["c_q"]
    e, de = q - g["q_d"], qd - g["dq_d"]
    S = c * e + de
    b = c * de - g["ddq_d"]
    sat = sat_numpy(S, e, g["epsilon1"], g["epsilon2"])
    R = np.array([-M[i] @ b + H[i] - S[i] * np.sum(g["n_hat"][i]) / 2
                  - sat[i] * (np.sum(g["m_hat"][i] * np.abs(b)) + g["h_hat"][i]) for i in range(len(q))])
    return np.linalg.pinv(K) @ R


def transformed_numpy(M, F, D, Ddot_qd):
    """T, M_bar and F_bar of eq. (8)-(12)."""
    T = np.linalg.inv(D)
    return T, T.T @ M @ T, T.T @ (F - M @ T @ Ddot_qd)


def transformed_law_numpy(M, F, D, Ddot_qd, u_n, g):
    """u of eq. (35): T^T u = E1^T G_f (lambda - lambda_d) - E1^T lambda_d + F_bar0 + M_bar0 E2^T u_N."""
    n, m = D.shape[0], len(g["lambda"])
    _, M_bar, F_bar = transformed_numpy(M, F, D, Ddot_qd)
    E1T, E2T = np.eye(n)[:, :m], np.eye(n)[:, m:]
    t_t_u = E1T @ (g["g_f"] @ (g["lambda"] - g["lambda_d"])) - E1T @ g["lambda_d"] + F_bar + M_bar @ E2T @ u_n
    return D.T @ t_t_u  # T^-T = D^T


def t_vsc_numpy(M, F, D, Ddot_qd, x2, dx2, g):
    """u of Theorem 2: the proportional surface of eq. (64)-(66) or, for `surface` = 1,
    the integral surface of eq. (43)-(47), written out separately."""
    c, e, de = g["c_x2"], x2 - g["x2_d"], dx2 - g["dx2_d"]
    if g["surface"] == 1:
        S = de + 2 * c * e + c ** 2 * g["integral"]  # eq. (43)
        sat = sat_numpy(S, e, g["epsilon1"], g["epsilon2"])
        u_n = g["ddx2_d"] - 2 * c * de - c ** 2 * e - g["w_hat"] * sat  # eq. (47)
    else:
        S = de + c * e  # eq. (64)
        sat = sat_numpy(S, e, g["epsilon1"], g["epsilon2"])
        u_n = g["ddx2_d"] - c * de - g["w_hat"] * sat
    return transformed_law_numpy(M, F, D, Ddot_qd, u_n, g)


def ctc_numpy(M, F, D, Ddot_qd, x2, dx2, g):
    """u of the computed torque controller, eq. (59) with the force term of eq. (35)."""
    v_ = g["ddx2_d"] + g["g_v"] * (g["dx2_d"] - dx2) + g["g_d"] * (g["x2_d"] - x2)
    return transformed_law_numpy(M, F, D, Ddot_qd, v_, g)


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

    def matrix_out(self, ev, name, **groups):
        """The first output of `name` as a 2-D array (also when it has one column)."""
        return run_tape(ev.by_name[name], **groups)[0]

    def laws_against_numpy(self, ev, q, qd, p, g, M, F, J, gamma, D=None, Ddot_qd=None, x2=None, dx2=None,
                           tol=1e-9):
        """ns_vsc (Theorem 1) and, with D, t_vsc on both surfaces (Theorem 2), ctc (eq. 59)
        and both force sensitivities against the numpy implementations."""
        tg = tape_groups(g)
        self.close(ev("ns_vsc", q=q, qd=qd, p=p, **tg)[0], ns_vsc_numpy(M, F, J, gamma, q, qd, g), max(tol, 1e-8))
        if D is None:
            return
        for surface in (0.0, 1.0):
            gs = dict(g, surface=surface)
            self.close(ev("t_vsc", q=q, qd=qd, p=p, **tape_groups(gs))[0],
                       t_vsc_numpy(M, F, D, Ddot_qd, x2, dx2, gs), tol)
        self.close(ev("ctc", q=q, qd=qd, p=p, **tg)[0], ctc_numpy(M, F, D, Ddot_qd, x2, dx2, g), tol)
        self.force_sensitivity(ev, q, qd, p, g, D)

    def force_sensitivity(self, ev, q, qd, p, g, D, h=1e-3):
        """B = du/dlambda = D^T E1^T G_f, and equal to central differences of u in lambda."""
        n, m = D.shape[0], len(g["lambda"])
        want = D.T @ np.eye(n)[:, :m] @ g["g_f"]
        for law in ("t_vsc", "ctc"):
            for surface in (0.0, 1.0):
                gs = dict(g, surface=surface)
                B = self.matrix_out(ev, law + "_force_sensitivity", q=q, qd=qd, p=p, **tape_groups(gs))
                self.close(B, want)
                fd = np.zeros((n, m))
                for k in range(m):
                    step = h * np.eye(m)[k]
                    up = ev(law, q=q, qd=qd, p=p, **tape_groups(dict(gs, **{"lambda": gs["lambda"] + step})))[0]
                    down = ev(law, q=q, qd=qd, p=p, **tape_groups(dict(gs, **{"lambda": gs["lambda"] - step})))[0]
                    fd[:, k] = (up - down) / (2 * h)
                self.close(B, fd, 1e-7)

    def perfect_tracking(self, ev, q, qd, qdd, ddx2, p, g, tangent=True):
        """A perfect model (the law's parameters are the plant's), a desired trajectory on
        the manifold and zero tracking error: K u = M q_d'' + H for ns_vsc, and
        T^T u = F_bar + M_bar E2^T x2_d'' - E1^T lambda_d for t_vsc and ctc at lambda = lambda_d."""
        g = dict(g, q_d=q, dq_d=qd, ddq_d=qdd)
        u = ev("ns_vsc", q=q, qd=qd, p=p, **tape_groups(g))[0]
        K, M = ev("projector", q=q, p=p)[0], ev("inertia", q=q, p=p)[0]
        self.close(K @ u, M @ qdd + ev("reduced_bias", q=q, qd=qd, p=p)[0])
        if not tangent:
            return
        x2, dx2 = ev("chart", q=q, qd=qd, p=p)
        m = len(q) - len(x2)
        g = dict(g, x2_d=x2, dx2_d=dx2, ddx2_d=ddx2, integral=np.zeros(len(x2)), **{"lambda": g["lambda_d"]})
        T = ev("transform", q=q, p=p)[0]
        M_bar, F_bar = ev("transformed_inertia", q=q, p=p)[0], ev("transformed_bias", q=q, qd=qd, p=p)[0]
        want = F_bar + M_bar[:, m:] @ ddx2 - np.eye(len(q))[:, :m] @ g["lambda_d"]
        for law, surface in (("t_vsc", 0.0), ("t_vsc", 1.0), ("ctc", 0.0)):
            u = ev(law, q=q, qd=qd, p=p, **tape_groups(dict(g, surface=surface)))[0]
            self.close(T.T @ u, want)


def paper_model(q, qd, p):
    """M, F, J, gamma, D and d(D q')/dq q' of the paper's plant (eq. 52-54) with numpy."""
    alpha, beta, gamma = p
    M = np.diag([alpha, beta])
    F = np.array([10 * q[0] * q[1], -80 * gamma * q[1] ** 2 * qd[1]])
    D = np.array([[1.0, -2 * q[1]], [0.0, 1.0]])
    Ddot_qd = np.array([-2 * qd[1] ** 2, 0.0])
    return M, F, D[:1], Ddot_qd[:1], D, Ddot_qd


def paper_ctc(x2, dx2, g):
    """The paper's computed torque controller at alpha = beta = gamma = 1, eq. (60)-(61)."""
    lam, lam_d, g_f = g["lambda"][0], g["lambda_d"][0], g["g_f"][0, 0]
    v_ = g["ddx2_d"][0] + g["g_v"][0] * (g["dx2_d"][0] - dx2) + g["g_d"][0] * (g["x2_d"][0] - x2)
    force = g_f * (lam - lam_d) - lam_d
    return np.array([2 * x2 * v_ + force + (10 * x2 ** 3 + 2 * dx2 ** 2),
                     v_ - 2 * x2 * force - 80 * x2 ** 2 * dx2])


def paper_vsc(x2, dx2, g):
    """The paper's variable structure controller, eq. (64)-(66) with the typo of eq. (65)
    fixed (`2 x2^2` is `2 x2'^2`), eps = max(eps1, eps2 |x2 - x2d|) of eq. (29) and sgn
    when eps = 0. Returns u and S / eps (sign(S) when eps = 0)."""
    lam, lam_d, g_f, c, w = g["lambda"][0], g["lambda_d"][0], g["g_f"][0, 0], g["c_x2"][0], g["w_hat"][0]
    S = (dx2 - g["dx2_d"][0]) + c * (x2 - g["x2_d"][0])
    eps = max(g["epsilon1"], g["epsilon2"] * abs(x2 - g["x2_d"][0]))
    z = S / eps if eps > 0 else float(np.sign(S))
    sat = min(1.0, max(-1.0, z))
    v_ = g["ddx2_d"][0] - c * (dx2 - g["dx2_d"][0]) - w * sat
    force = g_f * (lam - lam_d) - lam_d
    return np.array([2 * x2 * v_ + force + (10 * x2 ** 3 + 2 * dx2 ** 2),
                     v_ - 2 * x2 * force - 80 * x2 ** 2 * dx2]), z


class PaperLaws(Checks):
    """The control laws on the paper's plant against the paper's closed forms."""

    NOMINAL = np.array([1.0, 1.0, 1.0])

    @classmethod
    def setUpClass(cls):
        cls.ev = Evaluator(paper_request())
        cls.rng = np.random.default_rng(23)

    def manifold(self, x2, dx2):
        """q and q' on the constraint q1 = q2^2 for x2 = q2."""
        return np.array([x2 ** 2, x2]), np.array([2 * x2 * dx2, dx2])

    def test_ctc_closed_form(self):
        """eq. (60)-(61) at nominal parameters, random states and gains."""
        for _ in range(30):
            x2, dx2 = self.rng.uniform(-1, 1, 2)
            q, qd = self.manifold(x2, dx2)
            g = law_inputs(self.rng, 2, 1)
            self.close(self.ev("ctc", q=q, qd=qd, p=self.NOMINAL, **tape_groups(g))[0], paper_ctc(x2, dx2, g))

    def test_vsc_closed_form(self):
        """eq. (65)-(66) inside and outside the boundary layer, eps from epsilon1 and from epsilon2."""
        regimes = set()
        for k in range(60):
            x2, dx2 = self.rng.uniform(-1, 1, 2)
            q, qd = self.manifold(x2, dx2)
            g = law_inputs(self.rng, 2, 1)
            if k % 2:  # near the surface: small errors
                g.update(x2_d=x2 + self.rng.uniform(-0.05, 0.05, 1), dx2_d=dx2 + self.rng.uniform(-0.05, 0.05, 1))
            g["integral"] = self.rng.uniform(-1e3, 1e3, 1)  # no effect on the proportional surface
            want, z = paper_vsc(x2, dx2, g)
            e = abs(x2 - g["x2_d"][0])
            regimes.add(("inside" if abs(z) < 1 else "outside",
                         "epsilon1" if g["epsilon1"] >= g["epsilon2"] * e else "epsilon2"))
            self.close(self.ev("t_vsc", q=q, qd=qd, p=self.NOMINAL, **tape_groups(g))[0], want)
        self.assertEqual(len(regimes), 4, regimes)

    def test_vsc_on_the_layer_edges(self):
        """S = 0, S = eps and S = -eps exactly (dyadic numbers: no rounding anywhere)."""
        # x2 - x2d = 0.25, c = 4: c e = 1; eps = 0.5 either from epsilon1 or from epsilon2 |e|.
        for eps1, eps2 in ((0.5, 1.0), (0.125, 2.0)):
            for dx2, want_z in ((0.25, 1.0), (-0.75, -1.0), (-0.25, 0.0)):
                g = law_inputs(self.rng, 2, 1)
                g.update(x2_d=np.array([0.25]), dx2_d=np.array([0.75]), c_x2=np.array([4.0]), epsilon1=eps1,
                         epsilon2=eps2)
                q, qd = self.manifold(0.5, dx2)
                want, z = paper_vsc(0.5, dx2, g)
                self.assertEqual(z, want_z)
                self.close(self.ev("t_vsc", q=q, qd=qd, p=self.NOMINAL, **tape_groups(g))[0], want, 1e-12)

    def test_sgn_limit(self):
        """epsilon1 = epsilon2 = 0 is the pure sgn law: sat(S / eps) = sign(S), 0 on S = 0."""
        for k in range(20):
            x2, dx2 = self.rng.uniform(-1, 1, 2)
            g = dict(law_inputs(self.rng, 2, 1), epsilon1=0.0, epsilon2=0.0)
            if k % 2:
                g["x2_d"] = x2 + self.rng.uniform(-1e-6, 1e-6, 1)  # |S| small but far above 1e-30
            q, qd = self.manifold(x2, dx2)
            want, z = paper_vsc(x2, dx2, g)
            self.assertIn(z, (-1.0, 1.0))
            self.close(self.ev("t_vsc", q=q, qd=qd, p=self.NOMINAL, **tape_groups(g))[0], want)
        for eps2 in (0.0, 1.0):  # S = 0 exactly, with e != 0 and with e = 0
            g = dict(law_inputs(self.rng, 2, 1), epsilon1=0.0, epsilon2=eps2)
            g.update(x2_d=np.array([0.25]), dx2_d=np.array([0.75]), c_x2=np.array([4.0]))
            q, qd = self.manifold(0.5, -0.25)
            want, z = paper_vsc(0.5, -0.25, g)
            self.assertEqual(z, 0.0)
            self.close(self.ev("t_vsc", q=q, qd=qd, p=self.NOMINAL, **tape_groups(g))[0], want, 1e-12)
            g.update(x2_d=np.array([0.5]), dx2_d=np.array([-0.25]))  # e = 0, e' = 0: eps would be 0 / 0
            want, z = paper_vsc(0.5, -0.25, g)
            self.assertEqual(z, 0.0)
            u = self.ev("t_vsc", q=q, qd=qd, p=self.NOMINAL, **tape_groups(g))[0]
            self.assertTrue(np.all(np.isfinite(u)))
            self.close(u, want, 1e-12)

    def test_ns_vsc_sgn_limit(self):
        """ns_vsc with epsilon1 = epsilon2 = 0: sign(S_i), and 0 where S_i = 0 exactly."""
        q, q_d, c = np.array([0.5, 0.25]), np.array([0.25, 0.5]), np.array([4.0, 2.0])
        qd, dq_d = np.array([-1.0, 0.75]), np.array([0.0, 0.0])  # S = [0, 0.25]
        for p in (self.NOMINAL, np.array([0.5, 2.0, 1.5])):
            g = dict(law_inputs(self.rng, 2, 1), q_d=q_d, dq_d=dq_d, c_q=c, epsilon1=0.0, epsilon2=0.0)
            model = paper_model(q, qd, p)[:4]
            self.close(self.ev("ns_vsc", q=q, qd=qd, p=p, **tape_groups(g))[0],
                       ns_vsc_numpy(*model, q, qd, g), 1e-8)
            for _ in range(5):
                qr, qdr = self.rng.uniform(-1, 1, 2), self.rng.uniform(-1, 1, 2)
                g = dict(law_inputs(self.rng, 2, 1), epsilon1=0.0, epsilon2=0.0)
                self.close(self.ev("ns_vsc", q=qr, qd=qdr, p=p, **tape_groups(g))[0],
                           ns_vsc_numpy(*paper_model(qr, qdr, p)[:4], qr, qdr, g), 1e-8)

    def test_against_numpy(self):
        """ns_vsc, t_vsc on the integral surface (eq. 43-47) and the proportional one, ctc and
        B against numpy, at random parameters and off the manifold too."""
        for k in range(20):
            p = self.rng.uniform(0.1, 2, 3)
            if k % 2:
                q, qd = self.rng.uniform(-1, 1, 2), self.rng.uniform(-1, 1, 2)
            else:
                q, qd = self.manifold(*self.rng.uniform(-1, 1, 2))
            g = law_inputs(self.rng, 2, 1, scale=[1e-3, 1.0][k % 3 == 0])
            self.laws_against_numpy(self.ev, q, qd, p, g, *paper_model(q, qd, p), q[1], qd[1])

    def test_force_sensitivity_closed_form(self):
        """For the paper's plant B = D^T E1^T G_f = G_f [1, -2 x2]^T: eq. (60)-(61) in lambda."""
        for _ in range(5):
            q, qd = self.manifold(*self.rng.uniform(-1, 1, 2))
            g = law_inputs(self.rng, 2, 1)
            for law in ("t_vsc", "ctc"):
                B = self.matrix_out(self.ev, law + "_force_sensitivity", q=q, qd=qd, p=self.NOMINAL,
                                    **tape_groups(g))
                self.close(B, g["g_f"][0, 0] * np.array([[1.0], [-2 * q[1]]]))

    def test_perfect_tracking(self):
        for _ in range(10):
            x2, dx2, ddx2 = self.rng.uniform(-1, 1, 3)
            q, qd = self.manifold(x2, dx2)
            qdd = np.array([2 * dx2 ** 2 + 2 * x2 * ddx2, ddx2])
            p = self.rng.uniform(0.1, 2, 3)
            self.perfect_tracking(self.ev, q, qd, qdd, np.array([ddx2]), p, law_inputs(self.rng, 2, 1))

    def test_tangent_required(self):
        """ns_vsc works without a tangent; the transformed-model laws are invalid requests."""
        req = paper_request({"ns_vsc": ALL["ns_vsc"]})
        req["tangent"] = None
        ev = Evaluator(req)
        q, qd, g = self.rng.uniform(-1, 1, 2), self.rng.uniform(-1, 1, 2), law_inputs(self.rng, 2, 1)
        self.close(ev("ns_vsc", q=q, qd=qd, p=self.NOMINAL, **tape_groups(g))[0],
                   ns_vsc_numpy(*paper_model(q, qd, self.NOMINAL)[:4], q, qd, g), 1e-8)
        for law in LAWS[1:]:
            req = paper_request({law: ALL[law]})
            req["tangent"] = None
            with self.assertRaisesRegex(vsc_bridge.BridgeError, f"function `{law}` needs a `tangent`"):
                respond(req)
            req = paper_request({law: [grp for grp in ALL[law] if grp != "lambda"]})
            with self.assertRaisesRegex(vsc_bridge.BridgeError, "needs the input group `lambda`"):
                respond(req)

    def test_inputs_column_major(self):
        """m_hat and n_hat enter by rows (M_hat |b|, N_hat 1): entry (i, j) is nonzero i + n j."""
        entry = self.ev.by_name["ns_vsc"]
        self.assertEqual([(i["group"], i["size"]) for i in entry["inputs"]],
                         [(grp, PAPER_SIZES.get(grp, 3)) for grp in ALL["ns_vsc"]])
        q, qd = np.array([0.3, -0.4]), np.array([0.2, 0.1])
        base = dict(law_inputs(self.rng, 2, 1), m_hat=np.zeros((2, 2)), n_hat=np.zeros((2, 2)))
        u0 = self.ev("ns_vsc", q=q, qd=qd, p=self.NOMINAL, **tape_groups(base))[0]
        for name in ("m_hat", "n_hat"):
            mat = np.zeros((2, 2))
            mat[0, 1] = 1.0  # row 0 only: changes R_0 alone, whatever the order of the tape
            g = dict(base, **{name: mat})
            u = self.ev("ns_vsc", q=q, qd=qd, p=self.NOMINAL, **tape_groups(g))[0]
            self.assertEqual(tape_groups(g)[name].tolist(), [0.0, 0.0, 1.0, 0.0])
            self.close(u, ns_vsc_numpy(*paper_model(q, qd, self.NOMINAL)[:4], q, qd, g), 1e-8)
            self.assertFalse(np.allclose(u, u0))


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
            sizes = dict(PAPER_SIZES, p=3)
            self.assertEqual([i["size"] for i in f["inputs"]], [sizes[i["group"]] for i in f["inputs"]])
        outs = {f["name"]: [(o["name"], o["rows"], o["cols"]) for o in f["outputs"]] for f in r["functions"]}
        self.assertEqual(outs["chart"], [("x2", 1, 1), ("dx2", 1, 1)])
        self.assertEqual(outs["contact_force"], [("lambda", 1, 1)])
        self.assertEqual(outs["transformed_bias"], [("F_bar", 2, 1)])
        for law in ("ns_vsc", "t_vsc", "ctc"):
            self.assertEqual(outs[law], [("u", 2, 1)])
            self.assertEqual(r["functions"][list(ALL).index(law)]["inputs"][0]["group"], "q")
        for law in ("t_vsc_force_sensitivity", "ctc_force_sensitivity"):
            self.assertEqual(outs[law], [("B", 2, 1)])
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


def arm_manifold_point(rng, params=ARM_P):
    """q, q', q'' of the arm with the end effector on the wall: phi = 0, J q' = 0, J q'' = -gamma."""
    l1, l2, d = params["l1"], params["l2"], params["d"]
    q2 = rng.choice([-1, 1]) * rng.uniform(0.3, 1.4)  # keeps the reach r >= d
    r = math.hypot(l1 + l2 * math.cos(q2), l2 * math.sin(q2))
    delta = math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    q = np.array([math.acos(d / r) - delta, q2])  # l1 cos q1 + l2 cos(q1 + q2) = r cos(q1 + delta) = d
    J = arm_numpy(q, np.zeros(2), params)["D"][:1]
    null = np.array([J[0, 1], -J[0, 0]]) / np.linalg.norm(J)
    qd = rng.uniform(-2, 2) * null
    gamma = arm_numpy(q, qd, params)["Ddot_qd"][:1]
    qdd = -np.linalg.pinv(J) @ gamma + rng.uniform(-2, 2) * null
    return q, qd, qdd


def three_request(functions=None):
    """n = 3, m = 2: two constraints, one free coordinate x2 = q2."""
    q1, q2, q3 = v("q1"), v("q2"), v("q3")
    k = v("k")
    inertia = [[2 + fn("cos", q2), 0.3, 0.1 * q3], [0.3, 1.5, 0], [0.1 * q3, 0, 1 + q1 ** 2]]
    bias = [k * q1 * q2, fn("sin", q3) * v("dq1"), v("dq2") * v("dq3")]
    constraint = [q1 + q2 ** 2 - q3, fn("sin", q1) + q3]
    return request(["q1", "q2", "q3"], {"k": 2.0}, inertia, bias, constraint, [q2], functions)


def three_numpy(q, qd):
    """M, F, J, gamma, D and d(D q')/dq q' of three_request at k = 2 with numpy."""
    M = np.array([[2 + math.cos(q[1]), 0.3, 0.1 * q[2]], [0.3, 1.5, 0], [0.1 * q[2], 0, 1 + q[0] ** 2]])
    F = np.array([2 * q[0] * q[1], math.sin(q[2]) * qd[0], qd[1] * qd[2]])
    J = np.array([[1, 2 * q[1], -1], [math.cos(q[0]), 0, 1]])
    gamma = np.array([2 * qd[1] ** 2, -math.sin(q[0]) * qd[0] ** 2])
    return M, F, J, gamma, np.vstack([J, [0, 1, 0]]), np.concatenate([gamma, [0]])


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

    def test_energies(self):
        """The same arm from T and V: Lagrange's equations give the same M and F, and
        declared forces Q enter F with a minus sign."""
        p = np.array(list(ARM_P.values()))
        damping = [-0.3 * v("dq1"), -0.2 * v("dq2") + fn("sin", v("q1"))]
        energies = Evaluator(arm_energy_request())
        damped = Evaluator(arm_energy_request(forces=damping))
        for _ in range(10):
            q, qd = self.rng.uniform(-2, 2, 2), self.rng.uniform(-2, 2, 2)
            ref = arm_numpy(q, qd, ARM_P)
            self.close(energies("inertia", q=q, p=p)[0], ref["M"])
            self.close(energies("bias", q=q, qd=qd, p=p)[0], ref["F"])
            q_forces = np.array([-0.3 * qd[0], -0.2 * qd[1] + math.sin(q[0])])
            self.close(damped("bias", q=q, qd=qd, p=p)[0], ref["F"] - q_forces)
            self.close(energies("transformed_inertia", q=q, p=p)[0], self.ev("transformed_inertia", q=q, p=p)[0])

    def test_one_sin_cos_pair_per_coordinate(self):
        """sin and cos of q1 + q2 are expanded by the angle-addition formulas: every
        function evaluates sin and cos of the coordinates alone (at most 2 n calls)."""
        for function in self.ev.response["functions"]:
            trig = [i for i in function["instructions"] if i[0] in ("OP_SIN", "OP_COS")]
            self.assertLessEqual(len(trig), 4, function["name"])

    def test_angle_sums(self):
        """The expansion covers differences, negations, constants and longer sums, and
        leaves anything else (a product, a parameter) alone."""
        ca = vsc_bridge.ca
        q1, q2, q3, k = ca.SX.sym("q1"), ca.SX.sym("q2"), ca.SX.sym("q3"), ca.SX.sym("k")
        symbols = {"q1": q1, "q2": q2, "q3": q3, "k": k}
        angles = frozenset(["q1", "q2", "q3"])
        point = {q1: 0.3, q2: -1.1, q3: 2.0, k: 0.7}
        cases = [
            (v("q1") + v("q2"), 0.3 - 1.1, True),
            (v("q1") - v("q2") + v("q3"), 0.3 + 1.1 + 2.0, True),
            (-(v("q1") + v("q3")) + 0.5, -(0.3 + 2.0) + 0.5, True),
            (v("q1") + 0.25, 0.3 + 0.25, True),
            (v("q1"), 0.3, False),
            (2 * v("q1"), 0.6, False),
            (v("q1") + v("k"), 0.3 + 0.7, False),
        ]
        for arg, value, expanded in cases:
            for name, exact in (("sin", math.sin), ("cos", math.cos)):
                req = as_nodes({"constraint": [fn(name, arg).json]})
                sx = vsc_bridge.Converter(req["nodes"], symbols, angles)(req["constraint"][0], "test")
                f = ca.Function("f", [q1, q2, q3, k], [sx])
                got = float(f(*(point[s] for s in (q1, q2, q3, k))))
                self.assertAlmostEqual(got, exact(value), places=14)
                calls = [f.instruction_id(i) for i in range(f.n_instructions())]
                direct = calls.count(ca.OP_SIN) + calls.count(ca.OP_COS) == 1
                self.assertEqual(not direct, expanded, (name, arg.json))

    def test_a_sum_of_30000_angles_converts_without_recursion(self):
        """A chain `q1 + q2 + q1 + ...` is a node table 30,000 deep: sin of it converts
        (left as it is, too long to expand) and is exact; a short one is expanded."""
        ca = vsc_bridge.ca
        q1, q2 = ca.SX.sym("q1"), ca.SX.sym("q2")
        for terms, expanded in ((30000, False), (128, True)):
            nodes = [{"var": "q1"}, {"var": "q2"}]
            for k in range(1, terms):
                nodes.append({"op": "add", "args": [len(nodes) - 1 if k > 1 else 0, k % 2]})
            nodes.append({"op": "call", "casadi": "sin", "args": [len(nodes) - 1]})
            converter = vsc_bridge.Converter(nodes, {"q1": q1, "q2": q2}, frozenset(["q1", "q2"]))
            f = ca.Function("f", [q1, q2], [converter(len(nodes) - 1, "test")])
            ones, twos = (terms + 1) // 2, terms // 2
            self.assertAlmostEqual(float(f(1e-3, 2e-3)), math.sin(ones * 1e-3 + twos * 2e-3), places=9)
            calls = [f.instruction_id(i) for i in range(f.n_instructions())]
            self.assertEqual(calls.count(ca.OP_SIN) + calls.count(ca.OP_COS) > 1, expanded, terms)

    def test_malformed_node_tables_are_refused(self):
        """A node may use only earlier nodes, by index; anything else is an error that
        names the field, never a crash or a cycle."""
        req = as_nodes(paper_request())
        bad = [
            ("forward", lambda r: r["nodes"].append({"op": "neg", "args": [len(r["nodes"]) + 1]})),
            ("itself", lambda r: r["nodes"].append({"op": "neg", "args": [len(r["nodes"])]})),
            ("out of range", lambda r: r["nodes"].append({"op": "neg", "args": [10 ** 9]})),
            ("not an index", lambda r: r["nodes"].append({"op": "neg", "args": ["q1"]})),
            ("not an object", lambda r: r["nodes"].append("q1")),
        ]
        for name, spoil in bad:
            broken = copy.deepcopy(req)
            spoil(broken)
            broken["constraint"] = [len(broken["nodes"]) - 1]
            with self.assertRaises(vsc_bridge.BridgeError, msg=name) as caught:
                vsc_bridge.respond(broken)
            self.assertIn("constraint[0]", str(caught.exception), name)
        broken = copy.deepcopy(req)
        broken["constraint"] = [len(broken["nodes"])]
        with self.assertRaisesRegex(vsc_bridge.BridgeError, "not the index of an expression node"):
            vsc_bridge.respond(broken)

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
        """n = 3, m = 2: the LDL^T of a 2 x 2 A and a two-step Householder QR; the laws with
        a 2 x 2 G_f that is not symmetric (its column-major input order matters)."""
        ev = Evaluator(three_request())
        self.assertEqual(ev.response["diagnostics"], [])
        for k in range(5):
            q, qd, u = self.rng.uniform(-1, 1, 3), self.rng.uniform(-1, 1, 3), self.rng.uniform(-1, 1, 3)
            p = np.array([2.0])
            M, F, J, gamma, D, Ddot_qd = three_numpy(q, qd)
            self.nonsingular_model(ev, q, qd, u, p, M, F, J, gamma)
            self.transformed_model(ev, q, qd, p, M, F, D, Ddot_qd)
            g = law_inputs(self.rng, 3, 2, scale=[1e-3, 1.0][k % 2])
            self.assertFalse(np.allclose(g["g_f"], g["g_f"].T))
            self.laws_against_numpy(ev, q, qd, p, g, M, F, J, gamma, D, Ddot_qd, q[1:2], qd[1:2])

    def test_arm_laws(self):
        """ns_vsc, t_vsc (both surfaces), ctc and B of the arm against numpy, on and off the wall."""
        p = np.array(list(ARM_P.values()))
        for k in range(10):
            if k % 2:
                q, qd, _ = arm_manifold_point(self.rng)
            else:
                q = np.array([self.rng.uniform(-1.5, 1.5), self.rng.choice([-1, 1]) * self.rng.uniform(0.3, 2.5)])
                qd = self.rng.uniform(-2, 2, 2)
            ref = arm_numpy(q, qd, ARM_P)
            g = law_inputs(self.rng, 2, 1, scale=[1e-3, 1.0][k % 3 == 0])
            self.laws_against_numpy(self.ev, q, qd, p, g, ref["M"], ref["F"], ref["D"][:1], ref["Ddot_qd"][:1],
                                    ref["D"], ref["Ddot_qd"], ref["x2"], ref["D"][1:] @ qd)

    def test_arm_perfect_tracking(self):
        p = np.array(list(ARM_P.values()))
        for _ in range(10):
            q, qd, qdd = arm_manifold_point(self.rng)
            ref = arm_numpy(q, qd, ARM_P)
            self.close(ref["phi"], [0.0], 1e-12)
            self.close(ref["D"][:1] @ qd, [0.0], 1e-12)
            self.close(ref["D"][:1] @ qdd + ref["Ddot_qd"][:1], [0.0], 1e-12)  # J q'' + gamma = 0
            ddx2 = ref["D"][1:] @ qdd + ref["Ddot_qd"][1:]
            self.perfect_tracking(self.ev, q, qd, qdd, ddx2, p, law_inputs(self.rng, 2, 1))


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
            g = law_inputs(rng, n, m)
            x2, dx2 = ev("chart", q=q, qd=qd, p=p)
            self.laws_against_numpy(ev, q, qd, p, g, M, F, J, gamma, D, np.concatenate([gamma, Ddot_qd[m:]]),
                                    x2, dx2, tol=1e-6)  # Ddot_qd by central differences


class Expressions(Checks):
    """Every EXPR op converts to the right CasADi operation."""

    def test_all_ops(self):
        x, y = v("q1"), v("q2")
        exprs = [x + y, x - y, x * y, x / y, -x, (x * x + 1) ** 0.5, fn("sqrt", x * x + 2), fn("sin", x),
                 fn("cos", x), fn("tan", x), fn("exp", x), fn("ln", x * x + 1), fn("abs", x), x ** 3, x ** -2,
                 x ** 0, fn("asin", x * 0.5), fn("acos", x * 0.5), fn("atan", x), fn("atan2", y, x),
                 fn("sinh", x), fn("cosh", x), fn("tanh", x)]
        req = request(["q1", "q2"], {}, [[1.0, 0], [0, 1.0]], [0, 0], [x], [y], {})
        req["constraint"] = j(exprs)
        plant = plant_of(req)
        f = vsc_bridge.ca.Function("f", [plant.q], [plant.phi])
        a, b = -0.7, 1.3
        want = [a + b, a - b, a * b, a / b, -a, (a * a + 1) ** 0.5, math.sqrt(a * a + 2), math.sin(a),
                math.cos(a), math.tan(a), math.exp(a), math.log(a * a + 1), abs(a), a ** 3, a ** -2, 1.0,
                math.asin(a * 0.5), math.acos(a * 0.5), math.atan(a), math.atan2(b, a), math.sinh(a),
                math.cosh(a), math.tanh(a)]
        self.close(np.array(f([a, b]).full())[:, 0], want, 1e-14)

    def test_symbol_names(self):
        plant = plant_of(paper_request())
        self.assertEqual(str(plant.q), "[q1, q2]")
        self.assertEqual(str(plant.groups["u"]), "[u1, u2]")
        self.assertEqual(str(plant.groups["p"]), "[alpha, beta, gamma]")


class Diagnostics(unittest.TestCase):
    """Model checks: each problem gives its diagnostic and no functions."""

    def diagnose(self, req):
        r = respond(req)
        self.assertEqual(r["functions"], [])
        for d in r["diagnostics"]:
            self.assertTrue(d["message"][0] == "`" or d["message"][0].islower(), d["message"])
        return [(d["field"], d["entry"]) for d in r["diagnostics"]], r["diagnostics"]

    def paper_with(self, **fields):
        req = paper_request()
        for k, val in fields.items():
            target = req["dynamics"] if k in ("inertia", "bias") else req
            target[k] = j(val) if val is not None else None
        return req

    def test_kinetic_not_quadratic(self):
        req = arm_energy_request()
        req["dynamics"]["kinetic"] = j(v("dq1") ** 4 + v("dq2") ** 2)
        found, diags = self.diagnose(req)
        self.assertEqual(found, [("kinetic", None)])
        self.assertRegex(diags[0]["message"], r"^`kinetic` is not quadratic in the velocities: entry \[0\]\[0\] ")

    def test_kinetic_not_positive_definite(self):
        req = arm_energy_request()
        req["dynamics"]["kinetic"] = j(0.5 * (v("dq1") + v("dq2")) ** 2)
        found, diags = self.diagnose(req)
        self.assertEqual(found, [("kinetic", None)])
        self.assertRegex(diags[0]["message"], r"^the inertia .* of `kinetic` is not positive definite: ")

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
        found, diags = self.diagnose(self.paper_with(inertia=[[v("alpha") / v("beta") * fn("ln", v("q1") - 5), 0],
                                                              [0, v("beta")]]))
        self.assertEqual(found, [("inertia", [0, 0])])
        self.assertRegex(diags[0]["message"], r"^`inertia` entry \[0\]\[0\] is nan at every sample point, e\.g\. "
                                              r"q1 = -?\d\.\d+, q2 = -?\d\.\d+; the model must be finite where "
                                              r"it is checked \(q1 in \[-1, 1\], q2 in \[-1, 1\], ")

    def test_every_declared_field_is_checked_finite(self):
        q1, q2, dq2 = v("q1"), v("q2"), v("dq2")
        req = self.paper_with(bias=[q1 / (q2 - q2), dq2 / v("gamma")], constraint=[q1 - fn("sqrt", q2)],
                              tangent=[fn("ln", q2)])
        req["parameters"][2]["nominal"] = 0.0
        found, diags = self.diagnose(req)
        self.assertEqual(found, [("bias", [0]), ("bias", [1]), ("constraint", [0]), ("tangent", [0])])
        self.assertIn("at every sample point, e.g. q1 = ", diags[0]["message"])
        self.assertRegex(diags[1]["message"], r"^`bias` entry 1 is -?inf at every sample point, e\.g\. q1 = .*, "
                                              r"dq1 = -?\d\.\d+, dq2 = ")
        self.assertRegex(diags[2]["message"], r"^`constraint` entry 0 is nan at q1 = -?\d\.\d+, q2 = -\d\.\d+; ")

    def test_the_domain_sets_the_sample_box(self):
        q1, q2 = v("q1"), v("q2")
        req = self.paper_with(constraint=[q1 - fn("sqrt", q2)], tangent=[fn("ln", q2)])
        req["domain"] = [[-1.0, 1.0], [0.25, 2.0]]
        r = respond(req)
        self.assertEqual(r["diagnostics"], [])
        plant = plant_of(req)
        samples = vsc_bridge.Diagnostics(plant).samples
        self.assertTrue(all(0.25 <= q[1] <= 2.0 and -1.0 <= q[0] <= 1.0 for q in samples), samples)
        # The default box draws the same random numbers: plants without `domain` are
        # checked exactly as before it existed.
        req["domain"] = [[-1.0, 1.0], [-1.0, 1.0]]
        with_box = vsc_bridge.Diagnostics(plant_of(req)).samples
        del req["domain"]
        self.assertEqual(vsc_bridge.Diagnostics(plant_of(req)).samples, with_box)

    def test_an_invalid_domain_is_an_invalid_request(self):
        for domain in ([[0.0, 1.0]], [[1.0, 0.0], [0.0, 1.0]], [[0.0, "one"], [0.0, 1.0]], "wide"):
            req = dict(self.paper_with(), domain=domain)
            with self.assertRaisesRegex(vsc_bridge.BridgeError, r"^`domain` must be one interval \[lo, hi\]"):
                respond(req)


class CSource(unittest.TestCase):
    """`"c_source": true` adds CasADi's own C code of the same Functions; without it the
    response is unchanged."""

    @classmethod
    def setUpClass(cls):
        cls.plain = respond(arm_request())
        cls.req = dict(arm_request(), c_source=True)
        cls.with_c = respond(cls.req)

    def test_only_when_asked(self):
        self.assertNotIn("c_source", self.plain)
        self.assertEqual(respond(dict(arm_request(), c_source=False)), self.plain)
        self.assertEqual({k: v for k, v in self.with_c.items() if k != "c_source"}, self.plain)

    def test_exports_every_function(self):
        source = self.with_c["c_source"]
        for name in ALL:
            self.assertIn(f"CASADI_SYMBOL_EXPORT int {name}(const casadi_real** arg, casadi_real** res, ", source)
            self.assertIn(f"CASADI_SYMBOL_EXPORT int {name}_work(", source)

    def test_c_computes_what_the_tape_does(self):
        """Compiled and called through ctypes, the C gives the tape's numbers."""
        compiler = shutil.which("cc") or shutil.which("gcc")
        if compiler is None:
            self.skipTest("no C compiler")
        import ctypes
        with tempfile.TemporaryDirectory() as tmp:
            c_file, so_file = pathlib.Path(tmp, "arm.c"), pathlib.Path(tmp, "arm.so")
            c_file.write_text(self.with_c["c_source"])
            subprocess.run([compiler, "-O1", "-shared", "-fPIC", "-o", str(so_file), str(c_file), "-lm"],
                           check=True, capture_output=True)
            lib = ctypes.CDLL(str(so_file))
            rng = np.random.default_rng(3)
            groups = tape_groups(dict(law_inputs(rng, 2, 1), q=[0.3, 1.1], qd=[0.4, -0.2], u=[1.0, 2.0],
                                      p=list(ARM_P.values())))
            real_p, int_p = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_longlong)
            for entry in self.with_c["functions"]:
                name = entry["name"]
                sizes = [ctypes.c_longlong() for _ in range(4)]
                getattr(lib, f"{name}_work")(*(ctypes.byref(s) for s in sizes))
                inputs = [np.ascontiguousarray(groups[i["group"]], dtype=float) for i in entry["inputs"]]
                outs = [np.zeros(o["rows"] * o["cols"]) for o in entry["outputs"]]
                arg = (real_p * max(sizes[0].value, 1))(*(x.ctypes.data_as(real_p) for x in inputs))
                res = (real_p * max(sizes[1].value, 1))(*(o.ctypes.data_as(real_p) for o in outs))
                iw = (ctypes.c_longlong * max(sizes[2].value, 1))()
                w = (ctypes.c_double * max(sizes[3].value, 1))()
                self.assertEqual(getattr(lib, name)(arg, res, ctypes.cast(iw, int_p), ctypes.cast(w, real_p), 0), 0)
                for o, spec, want in zip(outs, entry["outputs"], run_tape(entry, **groups)):
                    # CasADi's C writes the nonzeros, in nonzero order.
                    got = np.zeros((spec["rows"], spec["cols"]))
                    for k, (r, c) in enumerate(spec["nonzeros"]):
                        got[r, c] = o[k]
                    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12, err_msg=name)

    def test_not_a_bool(self):
        res = run_script(dict(arm_request(), c_source="yes"))
        self.assertEqual(res.returncode, 1)
        self.assertIn("`c_source` must be true or false", res.stderr.decode())


def run_script(req, python=None, env=None):
    return subprocess.run([python or sys.executable, str(SCRIPT)], input=json.dumps(as_nodes(req)).encode(),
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
        self.assertEqual(json.loads(outs[0]), respond(req))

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
        req["dynamics"]["bias"][0] = {"op": "cosh", "args": [{"var": "q1"}]}
        res = run_script(req)
        self.assertEqual(res.returncode, 1)
        err = res.stderr.decode().strip()
        self.assertEqual(len(err.splitlines()), 1, err)
        self.assertIn("unknown op `cosh`", err)
        self.assertIn("bias[0]", err)

    def test_shapes_come_from_the_request_and_are_checked(self):
        # An output shape other than the one the function has.
        req = paper_request({"inertia": ALL["inertia"]})
        req["functions"][0]["outputs"][0]["rows"] = 3
        with self.assertRaisesRegex(vsc_bridge.BridgeError, "output `M` is 2 x 2, 3 x 2 requested"):
            respond(req)
        # A group declared with two shapes.
        req = paper_request({"t_vsc": ALL["t_vsc"], "ctc": ALL["ctc"]})
        g_f = next(i for i in req["functions"][1]["inputs"] if i["group"] == "g_f")
        g_f["rows"] = 2
        with self.assertRaisesRegex(vsc_bridge.BridgeError, "input `g_f` is 2 x 1, but 1 x 1 elsewhere"):
            respond(req)
        # A law group's symbol has the shape the request gives it.
        req = paper_request({"ns_vsc": ALL["ns_vsc"]})
        plant = plant_of(req)
        vsc_bridge.resolve(req, plant)
        self.assertEqual(plant.groups["m_hat"].shape, (2, 2))

    def test_unknown_casadi_function(self):
        req = paper_request()
        req["dynamics"]["bias"][0] = {"op": "call", "casadi": "frobnicate", "args": [{"var": "q1"}]}
        res = run_script(req)
        self.assertEqual(res.returncode, 1)
        err = res.stderr.decode().strip()
        self.assertIn("unknown CasADi function `frobnicate`", err)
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

    def test_a_shell_run_on_the_script_exits_at_once(self):
        # VSC_PYTHON=/bin/sh: the shell must not execute the docstring's backquotes.
        res = subprocess.run(["/bin/sh", str(SCRIPT)], input=b"x" * 200_000, capture_output=True, timeout=30)
        self.assertEqual(res.returncode, 2)
        self.assertEqual(res.stderr.decode().strip(), "vsc_bridge.py is a Python 3 script, not a shell script: "
                         "set VSC_PYTHON to a Python 3 interpreter")
        self.assertEqual(res.stdout, b"")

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
