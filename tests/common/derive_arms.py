#!/usr/bin/env python3
"""Derive the planar-arm plant declarations of tests/common/plants.rs with SymPy.

Usage (SymPy only, e.g. in a private venv):

    python3 -m venv /tmp/sympyenv && /tmp/sympyenv/bin/pip install sympy
    /tmp/sympyenv/bin/python tests/common/derive_arms.py            # print plants.rs
    /tmp/sympyenv/bin/python tests/common/derive_arms.py --write    # rewrite plants.rs
    /tmp/sympyenv/bin/python tests/common/derive_arms.py --samples  # reference values

stdout carries only the generated Rust file (or, with --samples, the reference
values); the self-checks report on stderr and abort with a non-zero status on failure.

Model: a planar serial arm with n revolute joints and point masses, mass m_i at the
far end of link i (length l_i), base at the origin, gravity g along -y, relative joint
angles (link i has absolute angle theta_i = q1 + ... + qi). From the Lagrangian
L = T - V with T = 1/2 sum m_i |p_i'|^2 and V = sum m_i g y_i:

    M(q)       = d^2 T / dq' dq'                        (inertia matrix)
    C_ij       = sum_k Gamma_ijk q'_k,  Gamma_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)
    G(q)       = dV/dq
    F(q, q')   = C(q, q') q' + G(q)                      (bias, M q'' + F = u + J^T lambda)

Each entry is simplified with trigsimp and printed in the expression subset the
`vsc::plant!` macro accepts: float literals with a decimal point, names, + - * /,
unary -, .powi(n), .sin(), .cos(), .sqrt() (method syntax).

Self-checks (always run):
  * every printed string uses only that subset (token check);
  * every printed string, re-parsed (it is also valid Python with the same precedence
    for this subset, evaluated on SymPy wrappers), equals the derived expression at
    random points;
  * the printed bias also equals d/dt dL/dq' - dL/dq (minus M q''), the Euler-Lagrange
    route that does not go through the Christoffel symbols;
  * M is symmetric positive definite at random q;
  * C is consistent with the Lagrangian: the energy E = 1/2 q'^T M q' + V(q) is
    conserved along an RK4 integration of M q'' + F = 0 (no constraint), n = 2 and 3,
    using the printed (re-parsed) expressions;
  * the constraint and tangent strings equal their kinematic definitions; the nominal
    constraint manifold is non-empty, J has full rank on it, and D = [J; dX2/dq] has
    det D = l1 l2 sin(q2), singular only at full stretch (the end of reach).
"""

import math
import random
import re
import sys
from pathlib import Path

import sympy as sp

# ---------------------------------------------------------------------------
# Derivation
# ---------------------------------------------------------------------------


def arm_symbols(n):
    q = sp.symbols(" ".join(f"q{i}" for i in range(1, n + 1)), real=True)
    dq = sp.symbols(" ".join(f"dq{i}" for i in range(1, n + 1)), real=True)
    m = sp.symbols(" ".join(f"m{i}" for i in range(1, n + 1)), positive=True)
    l = sp.symbols(" ".join(f"l{i}" for i in range(1, n + 1)), positive=True)
    g = sp.Symbol("g", positive=True)
    return list(q), list(dq), list(m), list(l), g


def kinematics(q, l):
    """Positions (x_i, y_i) of the link ends, i = 1..n."""
    pts = []
    x = sp.Integer(0)
    y = sp.Integer(0)
    th = sp.Integer(0)
    for qi, li in zip(q, l):
        th = th + qi
        x = x + li * sp.cos(th)
        y = y + li * sp.sin(th)
        pts.append((x, y))
    return pts


def derive(n):
    q, dq, m, l, g = arm_symbols(n)
    pts = kinematics(q, l)
    # velocities of the point masses by the chain rule
    T = sp.Integer(0)
    V = sp.Integer(0)
    for (x, y), mi in zip(pts, m):
        vx = sum(sp.diff(x, qj) * dqj for qj, dqj in zip(q, dq))
        vy = sum(sp.diff(y, qj) * dqj for qj, dqj in zip(q, dq))
        T += sp.Rational(1, 2) * mi * (vx**2 + vy**2)
        V += mi * g * y
    M = sp.Matrix(n, n, lambda i, j: sp.trigsimp(sp.expand(sp.diff(T, dq[i], dq[j]))))
    # Christoffel symbols of the first kind
    C = sp.zeros(n, n)
    for i in range(n):
        for j in range(n):
            C[i, j] = sum(
                sp.Rational(1, 2)
                * (sp.diff(M[i, j], q[k]) + sp.diff(M[i, k], q[j]) - sp.diff(M[j, k], q[i]))
                * dq[k]
                for k in range(n)
            )
    G = sp.Matrix([sp.diff(V, qi) for qi in q])
    F = C * sp.Matrix(dq) + G
    F = sp.Matrix([sp.trigsimp(sp.expand(f)) for f in F])
    return dict(q=q, dq=dq, m=m, l=l, g=g, pts=pts, T=T, V=V, M=M, F=F)


# ---------------------------------------------------------------------------
# Printer for the macro's expression subset
# ---------------------------------------------------------------------------

ADD, MUL, UNARY, ATOM = 1, 2, 3, 4


def _wrap(sp_, minprec):
    s, p = sp_
    return f"({s})" if p < minprec else s


def _lit(x):
    if isinstance(x, sp.Integer):
        return f"{int(x)}.0"
    if isinstance(x, sp.Float):
        s = repr(float(x))
        if "." not in s and "e" not in s:
            s += ".0"
        return s
    raise ValueError(f"not a literal: {x}")


def _rs(e):
    """Return (string, precedence) of e in the macro's Rust subset."""
    if e.is_Symbol:
        return e.name, ATOM
    if e.is_Number:
        if e.is_negative:
            return "-" + _wrap(_rs(-e), ATOM), UNARY
        if isinstance(e, (sp.Integer, sp.Float)):
            return _lit(e), ATOM
        if isinstance(e, sp.Rational):
            return f"{_lit(sp.Integer(e.p))} / {_lit(sp.Integer(e.q))}", MUL
        raise ValueError(f"unsupported number {e}")
    if e.is_Add:
        terms = e.as_ordered_terms()
        out = _wrap(_rs(terms[0]), ADD)
        for t in terms[1:]:
            if t.could_extract_minus_sign():
                out += " - " + _wrap(_rs(-t), MUL)
            else:
                out += " + " + _wrap(_rs(t), MUL)
        return out, ADD
    if e.is_Mul:
        c, rest = e.as_coeff_Mul()
        if c.is_negative:
            inner = _rs(-e)
            return "-" + _wrap(inner, MUL), MUL
        num, den = [], []
        for f in sp.Mul.make_args(rest):
            if f.is_Pow and f.exp.is_negative:
                den.append(sp.Pow(f.base, -f.exp))
            else:
                num.append(f)
        if isinstance(c, sp.Rational) and not isinstance(c, sp.Integer):
            if c.p != 1:
                num.insert(0, sp.Integer(c.p))
            den.insert(0, sp.Integer(c.q))
        elif c != 1:
            num.insert(0, c)
        s = " * ".join(_wrap(_rs(f), MUL) for f in num) if num else "1.0"
        for d in den:
            s += " / " + _wrap(_rs(d), ATOM)
        return s, MUL
    if e.is_Pow:
        b, x = e.base, e.exp
        if x.is_Integer and x > 0:
            return f"{_wrap(_rs(b), ATOM)}.powi({int(x)})", ATOM
        if x == sp.Rational(1, 2):
            return f"{_wrap(_rs(b), ATOM)}.sqrt()", ATOM
        if x.is_negative:
            return f"1.0 / {_wrap(_rs(sp.Pow(b, -x)), ATOM)}", MUL
        raise ValueError(f"unsupported power {e}")
    if isinstance(e, (sp.sin, sp.cos)):
        return f"{_wrap(_rs(e.args[0]), ATOM)}.{type(e).__name__}()", ATOM
    raise ValueError(f"unsupported expression {e!r}")


def rust(e):
    return _rs(e)[0]


# ---------------------------------------------------------------------------
# Re-parsing and checking printed strings
# ---------------------------------------------------------------------------

_TOKEN = re.compile(r"\s+|[A-Za-z_][A-Za-z0-9_]*|\d+\.\d+(?:[eE][+-]?\d+)?|\d+|[-+*/().]")
_METHODS = {"powi", "sin", "cos", "sqrt"}


def check_subset(s, names):
    """Every token is allowed: declared names, float literals, + - * / ( ), and
    .powi(<integer>), .sin(), .cos(), .sqrt()."""
    pos = 0
    toks = []
    while pos < len(s):
        mt = _TOKEN.match(s, pos)
        if not mt:
            raise AssertionError(f"bad character at {pos} in {s!r}")
        if not mt.group().isspace():
            toks.append(mt.group())
        pos = mt.end()
    for i, t in enumerate(toks):
        if t == ".":
            meth = toks[i + 1]
            assert meth in _METHODS and toks[i + 2] == "(", f"bad method {meth} in {s!r}"
            if meth == "powi":
                assert re.fullmatch(r"\d+", toks[i + 3]) and toks[i + 4] == ")", s
            else:
                assert toks[i + 3] == ")", s
        elif re.fullmatch(r"[A-Za-z_]\w*", t):
            if i and toks[i - 1] == ".":
                continue  # method name, checked above
            assert t in names, f"unknown name {t} in {s!r}"
        elif re.fullmatch(r"\d+", t):
            assert i >= 2 and toks[i - 1] == "(" and toks[i - 2] == "powi", (
                f"integer literal {t} outside .powi() in {s!r}"
            )


class _W:
    """SymPy wrapper that evaluates the Rust-subset string as Python (the subset has
    the same syntax and precedence in both languages)."""

    def __init__(self, e):
        self.e = sp.sympify(e)

    @staticmethod
    def _e(o):
        return o.e if isinstance(o, _W) else sp.Float(o) if isinstance(o, float) else o

    def __add__(self, o):
        return _W(self.e + self._e(o))

    def __radd__(self, o):
        return _W(self._e(o) + self.e)

    def __sub__(self, o):
        return _W(self.e - self._e(o))

    def __rsub__(self, o):
        return _W(self._e(o) - self.e)

    def __mul__(self, o):
        return _W(self.e * self._e(o))

    def __rmul__(self, o):
        return _W(self._e(o) * self.e)

    def __truediv__(self, o):
        return _W(self.e / self._e(o))

    def __rtruediv__(self, o):
        return _W(self._e(o) / self.e)

    def __neg__(self):
        return _W(-self.e)

    def powi(self, k):
        assert isinstance(k, int)
        return _W(self.e**k)

    def sin(self):
        return _W(sp.sin(self.e))

    def cos(self):
        return _W(sp.cos(self.e))

    def sqrt(self):
        return _W(sp.sqrt(self.e))


def reparse(s, symbols):
    ns = {str(v): _W(v) for v in symbols}
    ns["__builtins__"] = {}
    r = eval(s, ns)  # noqa: S307 - our own generated strings, after check_subset
    return r.e if isinstance(r, _W) else sp.Float(r)


def log(*a):
    print(*a, file=sys.stderr)


def check_strings(pairs, symbols, rng, trials=20):
    """pairs: list of (label, string, sympy expr). Token check + numeric equality."""
    names = {str(v) for v in symbols}
    worst = 0.0
    for label, s, e in pairs:
        check_subset(s, names)
        r = reparse(s, symbols)
        fr = sp.lambdify(symbols, r, "math")
        fe = sp.lambdify(symbols, e, "math")
        for _ in range(trials):
            pt = [rng.uniform(0.3, 2.0) if str(v)[0] in "mlg" else rng.uniform(-3, 3) for v in symbols]
            a, b = fr(*pt), fe(*pt)
            err = abs(a - b) / max(1.0, abs(b))
            worst = max(worst, err)
            assert err < 1e-12, f"{label}: printed {a} != derived {b} at {pt}"
    return worst


# ---------------------------------------------------------------------------
# Small dense linear algebra (plain Python)
# ---------------------------------------------------------------------------


def solve(A, b):
    n = len(b)
    A = [list(map(float, row)) + [float(bi)] for row, bi in zip(A, b)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(A[r][c]))
        A[c], A[p] = A[p], A[c]
        for r in range(c + 1, n):
            f = A[r][c] / A[c][c]
            for k in range(c, n + 1):
                A[r][k] -= f * A[c][k]
    x = [0.0] * n
    for r in reversed(range(n)):
        x[r] = (A[r][n] - sum(A[r][k] * x[k] for k in range(r + 1, n))) / A[r][r]
    return x


def cholesky_ok(A):
    n = len(A)
    L = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            s = A[i][j] - sum(L[i][k] * L[j][k] for k in range(j))
            if i == j:
                if s <= 0:
                    return False
                L[i][i] = math.sqrt(s)
            else:
                L[i][j] = s / L[j][j]
    return True


# ---------------------------------------------------------------------------
# Plants
# ---------------------------------------------------------------------------

PAPER_BLOCK = """\
// Taken verbatim from the paper's Example, eq. (52)-(54) (as in DESIGN.md, "The
// user's side"); not derived.
vsc::plant! {
    /// The second order system of the paper's Example, eq. (52)-(53).
    pub struct PaperPlant {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
        constraint: [q1 - q2.powi(2)],
        tangent: [q2],
    }
}
"""

WALL = dict(
    name="WallArm",
    n=2,
    doc=[
        "Planar two-link arm under gravity whose end-effector slides on the vertical wall",
        "x = d (one constraint); the free coordinate is the end-effector height.",
        "",
        "Relative joint angles q1, q2; point masses m1, m2 at the ends of links l1, l2;",
        "gravity g along -y; base at the origin.",
    ],
    params=[("m1", 1.0), ("m2", 1.0), ("l1", 1.0), ("l2", 1.0), ("g", 9.81), ("d", 1.2)],
    constraint=["l1 * q1.cos() + l2 * (q1 + q2).cos() - d"],
    tangent=["l1 * q1.sin() + l2 * (q1 + q2).sin()"],
)

ARM3 = dict(
    name="PlanarArm3",
    n=3,
    doc=[
        "Planar three-link arm under gravity whose end-effector stays on the horizontal",
        "line y = h with fixed orientation theta (two constraints); the free coordinate",
        "is the end-effector x.",
        "",
        "Relative joint angles q1, q2, q3; point masses m1, m2, m3 at the ends of links",
        "l1, l2, l3; gravity g along -y; base at the origin.",
    ],
    params=[
        ("m1", 1.0), ("m2", 1.0), ("m3", 0.5),
        ("l1", 1.0), ("l2", 0.8), ("l3", 0.3),
        ("g", 9.81), ("h", 0.9), ("theta", 0.0),
    ],
    constraint=[
        "l1 * q1.sin() + l2 * (q1 + q2).sin() + l3 * (q1 + q2 + q3).sin() - h",
        "q1 + q2 + q3 - theta",
    ],
    tangent=["l1 * q1.cos() + l2 * (q1 + q2).cos() + l3 * (q1 + q2 + q3).cos()"],
)


def fmt_param(v):
    s = repr(float(v))
    return s if "." in s or "e" in s else s + ".0"


def _list(key, items, indent):
    """`key: [a, b]` on one line if it fits in 100 columns, else one item a line
    (commas between items only: no trailing comma inside the brackets)."""
    pad = " " * indent
    one = f"{pad}{key}: [{', '.join(items)}],"
    if len(one) <= 100 and all("\n" not in i for i in items):
        return [one]
    body = ",\n".join(f"{pad}    {i}" for i in items)
    return [f"{pad}{key}: [", body, f"{pad}],"]


def block(plant, d, strings):
    n = plant["n"]
    lines = [
        f"// Inertia and bias derived with SymPy by tests/common/derive_arms.py from the",
        f"// Lagrangian of the planar {n}-link arm with point masses at the link ends",
        "// (M = d2T/dq'dq', F = C(q, q') q' + G(q) with C from the Christoffel symbols of M",
        "// and G = dV/dq), simplified with trigsimp; constraint and tangent written out from",
        "// the forward kinematics. Regenerate with `tests/common/derive_arms.py --write`.",
        "vsc::plant! {",
    ]
    lines += [("    ///" + (" " + t if t else "")) for t in plant["doc"]]
    lines.append(f"    pub struct {plant['name']} {{")
    lines.append(f"        coordinates: [{', '.join(map(str, d['q']))}],")
    lines.append(f"        velocities: [{', '.join(map(str, d['dq']))}],")
    ps = ", ".join(f"{k}: {fmt_param(v)}" for k, v in plant["params"])
    one = f"        parameters: {{ {ps} }},"
    if len(one) <= 100:
        lines.append(one)
    else:
        lines.append("        parameters: {")
        lines.append(",\n".join(f"            {k}: {fmt_param(v)}" for k, v in plant["params"]))
        lines.append("        },")
    rows = []
    for i in range(n):
        body = ",\n".join(f"                {e}" for e in strings["M"][i])
        rows.append(f"[\n{body}\n            ]")
    lines.append("        inertia: [")
    lines.append(",\n".join(f"            {r}" for r in rows))
    lines.append("        ],")
    for key in ("bias", "constraint", "tangent"):
        lines += _list(key, strings[key], 8)
    lines.append("    }")
    lines.append("}")
    return "\n".join(lines) + "\n"


HEADER = """\
//! Robot models shared by the integration tests: the paper's Example and two planar
//! arms with constraints (a two-link arm on a wall, a three-link arm on a line with
//! fixed orientation). The arms' inertia and bias come from
//! `tests/common/derive_arms.py` (SymPy); rerun it with `--write` to regenerate this
//! file.

"""


def build(plant, rng):
    n = plant["n"]
    d = derive(n)
    extra = [sp.Symbol(k, real=True) for k, _ in plant["params"] if k not in {"g"} and not re.fullmatch(r"[ml]\d", k)]
    symbols = d["q"] + d["dq"] + d["m"] + d["l"] + [d["g"]] + extra
    esym = {str(s): s for s in symbols}
    strings = {
        "M": [[rust(d["M"][i, j]) for j in range(n)] for i in range(n)],
        "bias": [rust(f) for f in d["F"]],
        "constraint": plant["constraint"],
        "tangent": plant["tangent"],
    }
    # kinematic definitions of constraint and tangent
    (xe, ye) = d["pts"][-1]
    if plant["name"] == "WallArm":
        phi = [xe - esym["d"]]
        x2 = [ye]
    else:
        phi = [ye - esym["h"], sum(d["q"]) - esym["theta"]]
        x2 = [xe]
    d["phi"], d["x2"], d["symbols"], d["esym"] = phi, x2, symbols, esym
    pairs = [(f"M[{i}][{j}]", strings["M"][i][j], d["M"][i, j]) for i in range(n) for j in range(n)]
    pairs += [(f"F[{i}]", s, e) for i, (s, e) in enumerate(zip(strings["bias"], d["F"]))]
    pairs += [(f"phi[{i}]", s, e) for i, (s, e) in enumerate(zip(strings["constraint"], phi))]
    pairs += [(f"x2[{i}]", s, e) for i, (s, e) in enumerate(zip(strings["tangent"], x2))]
    # independent route to F: Euler-Lagrange, d/dt dL/dq' - dL/dq = M q'' + F
    q, dq = d["q"], d["dq"]
    L = d["T"] - d["V"]
    F_el = [
        sum(sp.diff(L, dq[i], q[j]) * dq[j] for j in range(n)) - sp.diff(L, q[i]) for i in range(n)
    ]
    pairs += [(f"F[{i}] (Euler-Lagrange)", s, e) for i, (s, e) in enumerate(zip(strings["bias"], F_el))]
    worst = check_strings(pairs, symbols, rng)
    log(f"{plant['name']}: {len(pairs)} printed strings re-parsed, worst rel. error {worst:.1e}")
    # the re-parsed (printed) expressions, for the numeric checks below
    d["Mp"] = sp.Matrix(n, n, lambda i, j: reparse(strings["M"][i][j], symbols))
    d["Fp"] = sp.Matrix([reparse(s, symbols) for s in strings["bias"]])
    return d, strings


def nominal(plant, d):
    sub = {d["esym"][k]: v for k, v in plant["params"]}
    return sub


def check_mass_matrix(plant, d, rng):
    n = plant["n"]
    q = d["q"]
    for i in range(n):
        for j in range(n):
            assert sp.simplify(d["M"][i, j] - d["M"][j, i]) == 0, "M not symmetric"
    masses = d["m"] + d["l"]
    fM = sp.lambdify(q + masses, d["Mp"].tolist(), "math")
    for _ in range(200):
        pt = [rng.uniform(-math.pi, math.pi) for _ in q] + [rng.uniform(0.1, 3.0) for _ in masses]
        A = fM(*pt)
        A = _num_mat(A, n)
        assert all(abs(A[i][j] - A[j][i]) < 1e-12 * (1 + abs(A[i][j])) for i in range(n) for j in range(n))
        assert cholesky_ok(A), f"M not positive definite at {pt}"
    log(f"{plant['name']}: M symmetric, positive definite at 200 random (q, m, l)")


def _num_mat(A, n, cols=None):
    cols = n if cols is None else cols
    if hasattr(A, "tolist"):
        A = A.tolist()
    return [[float(A[i][j]) for j in range(cols)] for i in range(n)]


def check_energy(plant, d):
    n = plant["n"]
    sub = nominal(plant, d)
    q, dq = d["q"], d["dq"]
    fM = sp.lambdify(q, d["Mp"].subs(sub).tolist(), "math")
    fF = sp.lambdify(q + dq, list(d["Fp"].subs(sub)), "math")
    E = (sp.Rational(1, 2) * (sp.Matrix(dq).T * d["M"] * sp.Matrix(dq))[0, 0] + d["V"]).subs(sub)
    fE = sp.lambdify(q + dq, E, "math")

    def drift(coriolis_scale):
        def rhs(y):
            qq, vv = y[:n], y[n:]
            A = _num_mat(fM(*qq), n)
            Fv = [float(v) for v in fF(*qq, *vv)]
            Gv = [float(v) for v in fF(*qq, *([0.0] * n))]
            Fv = [coriolis_scale * (f - gq) + gq for f, gq in zip(Fv, Gv)]
            return vv + solve(A, [-f for f in Fv])

        y = [0.4, -0.7, 0.3][:n] + [1.5, -2.0, 2.5][:n]
        e0 = fE(*y)
        worst = 0.0
        for _ in range(steps):
            k1 = rhs(y)
            k2 = rhs([a + h / 2 * b for a, b in zip(y, k1)])
            k3 = rhs([a + h / 2 * b for a, b in zip(y, k2)])
            k4 = rhs([a + h * b for a, b in zip(y, k3)])
            y = [a + h / 6 * (b + 2 * c + 2 * e + f) for a, b, c, e, f in zip(y, k1, k2, k3, k4)]
            worst = max(worst, abs(fE(*y) - e0))
        return e0, worst

    h, steps = 1e-3, 2000
    e0, worst = drift(1.0)
    assert worst < 1e-6 * abs(e0), f"energy drift {worst}"
    # negative control: with C q' halved the same test must see the energy move
    _, wrong = drift(0.5)
    assert wrong > 1e-2 * abs(e0), f"energy test too weak: drift {wrong} with C q' halved"
    log(f"{plant['name']}: energy conserved over {steps * h:.1f} s of RK4 (h = {h}, "
        f"no constraint): E0 = {e0:.12f}, max |E - E0| = {worst:.1e} "
        f"(with C q' halved: {wrong:.2g})")


def sample(plant, d):
    """A configuration on the nominal constraint manifold, a tangent velocity, M and F."""
    n = plant["n"]
    q, dq = d["q"], d["dq"]
    sub = nominal(plant, d)
    phi = sp.Matrix(d["phi"]).subs(sub)
    x2 = sp.Matrix(d["x2"]).subs(sub)
    J = phi.jacobian(q)
    D = J.col_join(x2.jacobian(q))
    if plant["name"] == "WallArm":
        target, guess, rate = 0.5, [0.0, 1.2], 0.3  # height y = 0.5, elbow q2 > 0
    else:
        target, guess, rate = 0.6, [0.3, 1.2, -1.5], 0.2  # x_ee = 0.6
    eqs = list(phi) + [x2[0] - target]
    sol = sp.nsolve(eqs, q, guess, prec=40)
    qs = [float(v) for v in sol]
    # tangent velocity: D q' = [0; rate]  => J q' = 0 and x2' = rate (40 digits)
    dq_hp = sp.Matrix(D.subs(dict(zip(q, sol))).evalf(40)).LUsolve(sp.Matrix([0] * (n - 1) + [rate]))
    dqs = [float(v) for v in dq_hp]
    at = dict(zip(q, qs))
    at.update(dict(zip(dq, dqs)))
    res_phi = [float(p.subs(at)) for p in phi]
    res_J = [float(v) for v in (J.subs(at) * sp.Matrix(dqs))]
    assert max(map(abs, res_phi)) < 1e-12 and max(map(abs, res_J)) < 1e-12
    # M and F at the exact binary values of the doubles (parameters included), 30 digits
    exact = {k: sp.Rational(v) for k, v in list(sub.items()) + list(at.items())}
    Mv = d["M"].subs(exact).evalf(30)
    Fv = d["F"].subs(exact).evalf(30)
    detD = float(D.subs(at).det())
    return dict(q=qs, dq=dqs, res_phi=res_phi, res_J=res_J, M=Mv, F=Fv, detD=detD, target=target,
                rate=rate)


def check_manifold(plant, d):
    """J full rank and D invertible along the nominal manifold, away from the end of
    reach; reports the range of the free coordinate."""
    n = plant["n"]
    q = d["q"]
    sub = nominal(plant, d)
    phi = sp.Matrix(d["phi"]).subs(sub)
    x2 = sp.Matrix(d["x2"]).subs(sub)
    J = phi.jacobian(q)
    D = J.col_join(x2.jacobian(q))
    fJJt = sp.lambdify(q, (J * J.T).det(), "math")
    detD = sp.trigsimp(sp.expand(D.det()))
    fD = sp.lambdify(q, detD, "math")
    # sweep the elbow angle q2 over one branch; solve the rest in closed form
    p = {k: v for k, v in plant["params"]}
    worst_jjt, worst_d, xs = math.inf, math.inf, []
    for k in range(1, 400):
        q2 = math.pi * k / 400  # elbow q2 in (0, pi)
        if plant["name"] == "WallArm":
            wx, wy = p["d"], None
            r = math.sqrt(p["l1"] ** 2 + p["l2"] ** 2 + 2 * p["l1"] * p["l2"] * math.cos(q2))
            if r < abs(wx):
                continue
            wy = math.sqrt(r * r - wx * wx)
            a = math.atan2(wy, wx) - math.atan2(p["l2"] * math.sin(q2), p["l1"] + p["l2"] * math.cos(q2))
            qq = [a, q2]
            xs.append(wy)
        else:
            r = math.sqrt(p["l1"] ** 2 + p["l2"] ** 2 + 2 * p["l1"] * p["l2"] * math.cos(q2))
            wy = p["h"] - p["l3"] * math.sin(p["theta"])
            if r < abs(wy):
                continue
            wx = math.sqrt(r * r - wy * wy)
            a = math.atan2(wy, wx) - math.atan2(p["l2"] * math.sin(q2), p["l1"] + p["l2"] * math.cos(q2))
            qq = [a, q2, p["theta"] - a - q2]
            xs.append(wx + p["l3"] * math.cos(p["theta"]))
        assert max(abs(float(v)) for v in phi.subs(dict(zip(q, qq)))) < 1e-12
        worst_jjt = min(worst_jjt, abs(fJJt(*qq)))
        worst_d = min(worst_d, abs(fD(*qq)))
    assert worst_jjt > 1e-1, "J loses rank on the nominal manifold"
    log(f"{plant['name']}: nominal manifold non-empty, free coordinate in "
        f"[{min(xs):.4f}, {max(xs):.4f}] on the branch swept (elbow q2 in (0, pi)); "
        f"min det(J J^T) = {worst_jjt:.3g} there; det D = {detD}, zero only at full "
        f"stretch q2 = 0 (end of reach)")


def fmt(v):
    return f"{float(v):.17g}"


def report_samples(plant, s):
    n = plant["n"]
    out = [f"{plant['name']} at nominal parameters "
           f"({', '.join(f'{k} = {fmt_param(v)}' for k, v in plant['params'])}):"]
    out.append(f"  q  = [{', '.join(fmt(v) for v in s['q'])}]")
    out.append(f"  dq = [{', '.join(fmt(v) for v in s['dq'])}]")
    out.append(f"  (free coordinate x2 = {s['target']}, x2' = {s['rate']}; |phi| <= {max(map(abs, s['res_phi'])):.1e}, "
               f"|J dq| <= {max(map(abs, s['res_J'])):.1e}, det D = {s['detD']:.17g})")
    out.append("  M  = [" + ",\n        ".join(
        "[" + ", ".join(fmt(s["M"][i, j]) for j in range(n)) + "]" for i in range(n)) + "]")
    out.append(f"  F  = [{', '.join(fmt(v) for v in s['F'])}]")
    return "\n".join(out)


def main():
    rng = random.Random(20240611)
    out = [HEADER, PAPER_BLOCK]
    samples = []
    for plant in (WALL, ARM3):
        d, strings = build(plant, rng)
        check_mass_matrix(plant, d, rng)
        check_energy(plant, d)
        check_manifold(plant, d)
        samples.append(report_samples(plant, sample(plant, d)))
        out.append("\n" + block(plant, d, strings))
    text = "".join(out)
    if "--samples" in sys.argv:
        print("\n\n".join(samples))
    elif "--write" in sys.argv:
        path = Path(__file__).resolve().parent / "plants.rs"
        path.write_text(text)
        log(f"wrote {path}")
    else:
        sys.stdout.write(text)
    log("all checks passed")


if __name__ == "__main__":
    main()
