''':'
echo 'vsc_bridge.py is a Python 3 script, not a shell script: set VSC_PYTHON to a Python 3 interpreter' >&2; exit 2
'''
# The lines above are a string to Python and, to a shell run on this file by mistake
# (VSC_PYTHON=/bin/sh), the no-op `:` and an exit, before it executes the backquoted
# words below as commands.
"""CasADi bridge of vsc-codegen: derive a constrained plant's functions symbolically.

vsc-codegen runs this script at build time with one JSON request on stdin and reads
one JSON response from stdout; the protocol is specified in docs/BRIDGE.md. The
request declares a plant of "Variable structure control of constrained dynamic
systems", eq. (1)-(2),

    M(q) q'' + F(q, q') = u + J(q)^T lambda,    phi(q) = 0,    J = dphi/dq,

and optionally the free coordinates x2 = X2(q) of the transformation X = [phi; X2]
of eq. (8)-(12). The script builds CasADi SX expressions for every requested
function of the table in docs/BRIDGE.md (the model quantities and the control laws:
the variable structure controllers of Theorem 1 and Theorem 2 and the computed torque
controller of eq. 59), compiles each into a `casadi.Function` with common
subexpression elimination and writes out its instruction tape. The laws are
branch-free: the boundary layer saturation is fmin/fmax, never if_else. Derivatives
are taken only by `jacobian` and `jtimes`; the linear algebra is unrolled by hand
(LDL^T for symmetric positive definite matrices, Householder QR for dX/dq) so the
tape is straight-line code without `inv`, `solve` or `pinv`.

Before deriving anything the script checks the model numerically at seeded sample
points (inertia symmetric positive definite, constraints independent, dX/dq
invertible); problems are reported as `diagnostics` and then no functions are
returned.

Exit codes: 0 response written, 3 `import casadi` failed, 4 wrong CasADi version,
1 invalid request (one-line message on stderr), other failures raise.
"""

import sys

CASADI_VERSION = "3.8.2"

try:
    import casadi as ca
except Exception as exc:  # any failure to load CasADi means "not usable"
    sys.stderr.write(f"vsc_bridge: cannot import casadi: {exc!r}\n")
    sys.exit(3)
if ca.__version__ != CASADI_VERSION:
    sys.stderr.write(f"casadi {ca.__version__}\n")
    sys.exit(4)

import gc  # noqa: E402  (imported after the CasADi checks on purpose)
import json  # noqa: E402
import math  # noqa: E402
import operator  # noqa: E402
import random  # noqa: E402
import struct  # noqa: E402
from functools import cached_property  # noqa: E402

import numpy as np  # noqa: E402

PROTOCOL = 4

SAMPLE_SEED = 20240601
"""Seed of the sample points of the model checks."""

SAMPLE_COUNT = 8
"""Number of sample points of the model checks."""

DEFAULT_INTERVAL = (-1.0, 1.0)
"""Where the model checks sample a coordinate that `domain` does not name, and every
velocity."""

RECURSION_LIMIT = 20000
"""Room for deeply nested EXPR trees (long sums) in json.load."""

UNARY = {
    "neg": operator.neg,
}
# The language's functions (sin, atan2, ...) arrive as {"op": "call", "casadi": name},
# naming the CasADi function: the Rust side's table of functions is the only list.
BINARY = {
    "add": operator.add,
    "sub": operator.sub,
    "mul": operator.mul,
    "div": operator.truediv,
    "powf": ca.power,
}

class Groups(dict):
    """Input group name -> its SX symbol. q, qd, u and p are the plant's own; every other
    group is made from the shape the request gives it (docs/BRIDGE.md): the Rust
    catalogue is the one table of shapes. Matrix groups are `SX.sym(name, rows, cols)`:
    their nonzeros, and so the `nonzero` of OP_INPUT, are column-major, nonzero k being
    entry (k % rows, k // rows)."""

    def __missing__(self, name):
        raise BridgeError(f"a requested function needs the input group `{name}`, which no requested function "
                          f"declares")

ANGLE_SUM_NODES = 255
"""The most nodes of a sum whose sin and cos are expanded by the angle-addition formulas
(a sum of 128 terms); a larger one is left as it is, which is as exact."""

EPSILON_FLOOR = 1e-30
"""Lower bound of the boundary layer width epsilon_i (normal in f32 as well)."""

OP_NAMES = {}
for _name in sorted(n for n in dir(ca) if n.startswith("OP_")):
    OP_NAMES.setdefault(getattr(ca, _name), _name)
del _name


class BridgeError(Exception):
    """An invalid request; reported as one line on stderr with exit code 1."""


def is_number(value):
    """Whether a JSON value is a finite number (not a bool)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


class Converter:
    """Converts the request's expression nodes (docs/BRIDGE.md, `nodes`) into CasADi SX
    scalars, as one graph per plant.

    The Rust side sends each distinct subexpression once, so a subexpression written
    many times (a user's `(q2 + q3).cos()` in every entry of M) becomes one SX node,
    built once, and CasADi works on a shared graph instead of trees: that is what keeps
    the derivation of large plants near linear in the declaration's size. Nodes are
    converted on demand, each once, by an iterative walk (nesting depth is limited only
    by memory).

    `symbols` maps declared names to SX expressions (it may grow, e.g. by the frames of
    a robot, between calls). `sin` and `cos` of a sum of two or more of the `angles`
    (the coordinates), or of one and a constant, are expanded by the angle-addition
    formulas from sin and cos of each coordinate alone (`sin_cos_of_sum`): every law
    then evaluates one sin/cos pair (one sincos) per coordinate instead of one per
    distinct sum.
    """

    def __init__(self, nodes, symbols, angles=frozenset()):
        if not isinstance(nodes, list):
            raise BridgeError("`nodes` must be a list of expression nodes")
        self.nodes = nodes
        self.symbols = symbols
        self.angles = angles
        self.values = {}
        """Node index -> its SX."""
        self.sums = {}
        """Node index -> its angle sum ([(sign, name), ...], constant), or None."""
        self.trig = {}
        """Coordinate name, or the terms and constant of an angle sum -> (sin, cos)."""

    def __call__(self, index, where):
        """The SX scalar of node `index`; `where` names the field for errors."""
        self.node(index, where)
        stack = [index]
        while stack:
            k = stack[-1]
            if k in self.values:
                stack.pop()
                continue
            node = self.nodes[k]
            pending = [a for a in self.arguments(k, where) if a not in self.values]
            if pending:
                stack.extend(pending)
                continue
            stack.pop()
            self.values[k] = self.convert_node(k, node, where)
        return self.values[index]

    def node(self, index, where):
        """Node `index`, checked to be an expression object."""
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(self.nodes):
            raise BridgeError(f"{where}: {index!r} is not the index of an expression node")
        node = self.nodes[index]
        if not isinstance(node, dict):
            raise BridgeError(f"{where}: node {index} is not an expression object: {node!r}")
        return node

    def arguments(self, index, where):
        """The argument indices of node `index` that its SX is built from: none for a
        literal, a variable or an expanded sin/cos of an angle sum."""
        node = self.node(index, where)
        if "lit" in node or "var" in node or self.expanded_trig(index) is not None:
            return []
        args = node.get("args")
        if not isinstance(args, list):
            raise BridgeError(f"{where}: node {index} has no `lit`, `var` or `op` with `args`")
        for a in args:
            self.node(a, where)
            if a >= index:
                raise BridgeError(f"{where}: node {index} uses node {a}, which is not an earlier one")
        return args

    def convert_node(self, index, node, where):
        """The SX of node `index`, its arguments converted."""
        if "lit" in node:
            value = node["lit"]
            if not is_number(value):
                raise BridgeError(f"{where}: literal {value!r} is not a finite number")
            return ca.SX(float(value))
        if "var" in node:
            name = node["var"]
            if name not in self.symbols:
                raise BridgeError(f"{where}: unknown variable `{name}`")
            return self.symbols[name]
        expanded = self.expanded_trig(index)
        if expanded is not None:
            terms, constant = expanded
            key = (tuple(terms), constant)
            if key not in self.trig:
                self.trig[key] = self.sin_cos_of_sum(terms, constant)
            return self.trig[key][0 if node["casadi"] == "sin" else 1]
        op = node.get("op")
        args = [self.values[a] for a in node["args"]]
        if op == "call":
            name = node.get("casadi")
            fun = getattr(ca, name, None) if isinstance(name, str) and not name.startswith("_") else None
            if not callable(fun):
                raise BridgeError(f"{where}: unknown CasADi function `{name}`")
            try:
                return fun(*args)
            except (TypeError, NotImplementedError, RuntimeError) as error:
                raise BridgeError(f"{where}: `casadi.{name}` on {len(args)} argument(s) failed: {error}") from None
        if op == "powi":
            n = node.get("n")
            if len(args) != 1 or isinstance(n, bool) or not isinstance(n, int):
                raise BridgeError(f"{where}: `powi` takes one argument and an integer `n`")
            return args[0] ** n
        if op in UNARY:
            arity, fun = 1, UNARY[op]
        elif op in BINARY:
            arity, fun = 2, BINARY[op]
        else:
            raise BridgeError(f"{where}: unknown op `{op}`")
        if len(args) != arity:
            raise BridgeError(f"{where}: op `{op}` takes {arity} argument(s), got {len(args)}")
        return fun(*args)

    def expanded_trig(self, index):
        """The angle sum of a `sin` or `cos` node to expand: its argument's terms and
        constant when that is a sum of two or more coordinates, or of one and a
        nonzero constant; None otherwise."""
        node = self.nodes[index]
        args = node.get("args")
        if node.get("op") != "call" or node.get("casadi") not in ("sin", "cos") or not isinstance(args, list) \
                or len(args) != 1:
            return None
        found = self.angle_sum(args[0])
        if found is not None and (len(found[0]) > 1 or (found[0] and found[1] != 0.0)):
            return found
        return None

    def angle_sum(self, index):
        """The terms of node `index` if it is a sum and difference of the coordinates,
        each possibly negated, and number literals: ([(sign, name), ...], constant) in
        the order written; None otherwise, or when it has more than ANGLE_SUM_NODES
        nodes. An iterative walk: a sum of 20,000 terms is a tree 20,000 deep."""
        if index in self.sums:
            return self.sums[index]
        terms, constant, found = [], 0.0, True
        pending = [(index, 1)]
        visited = 0
        while pending and found:
            k, sign = pending.pop()
            visited += 1
            node = self.nodes[k] if isinstance(k, int) and 0 <= k < len(self.nodes) else None
            if visited > ANGLE_SUM_NODES or not isinstance(node, dict):
                found = False
            elif "var" in node:
                found = node["var"] in self.angles
                terms.append((sign, node["var"]))
            elif "lit" in node:
                found = is_number(node["lit"])
                constant += sign * float(node["lit"]) if found else 0.0
            else:
                op, args = node.get("op"), node.get("args")
                found = isinstance(args, list) and all(isinstance(a, int) and a < k for a in args) and (
                    (op == "neg" and len(args) == 1) or (op in ("add", "sub") and len(args) == 2))
                if found and op == "neg":
                    pending.append((args[0], -sign))
                elif found:
                    # The right operand below the left one: terms come out in order.
                    pending.append((args[1], sign if op == "add" else -sign))
                    pending.append((args[0], sign))
        self.sums[index] = (terms, constant) if found else None
        return self.sums[index]

    def sin_cos_of_sum(self, terms, constant):
        """(sin, cos) of sum(sign * symbols[name]) + constant by the angle-addition
        formulas, from sin and cos of each coordinate alone."""
        pairs = []
        for sign, name in terms:
            if name not in self.trig:
                self.trig[name] = (ca.sin(self.symbols[name]), ca.cos(self.symbols[name]))
            sin, cos = self.trig[name]
            pairs.append((sin if sign > 0 else -sin, cos))
        if constant != 0.0:
            pairs.append((ca.SX(math.sin(constant)), ca.SX(math.cos(constant))))
        sin, cos = pairs[0]
        for s, c in pairs[1:]:
            sin, cos = sin * c + cos * s, cos * c - sin * s
        return sin, cos


def column(items):
    """An SX column vector of the given SX scalars (0 x 1 when empty)."""
    return ca.vertcat(*items) if items else ca.SX(0, 1)


def matrix(rows):
    """An SX matrix of a list of rows of SX scalars, entries that are exactly zero
    made structural zeros."""
    return ca.sparsify(ca.vertcat(*(ca.horzcat(*row) for row in rows)))


def entries(mat):
    """The entries of an SX matrix as a list of rows of SX scalars (zeros explicit)."""
    dense = ca.densify(mat)
    return [[dense[i, j] for j in range(dense.size2())] for i in range(dense.size1())]


def ldl_solve(a, b):
    """Solve a x = b for a symmetric positive definite SX matrix a, unrolled.

    Factor a = L D L^T (unit lower triangular L, diagonal D; only the lower triangle
    of a is read), then forward substitution L y = b, scaling z = D^-1 y and back
    substitution L^T x = z, column by column of b. Used for M (eq. 5-6) and for
    A = J M^-1 J^T (eq. 5).
    """
    a, b = entries(a), entries(b)
    k = len(a)
    low = [[None] * k for _ in range(k)]
    diag, inv_diag = [None] * k, [None] * k
    for j in range(k):
        diag[j] = a[j][j] - sum(low[j][l] ** 2 * diag[l] for l in range(j))
        inv_diag[j] = 1 / diag[j]
        for i in range(j + 1, k):
            low[i][j] = (a[i][j] - sum(low[i][l] * low[j][l] * diag[l] for l in range(j))) * inv_diag[j]
    x = [[None] * len(b[0]) for _ in range(k)]
    for c in range(len(b[0])):
        y = [None] * k
        for i in range(k):
            y[i] = b[i][c] - sum(low[i][l] * y[l] for l in range(i))
        for i in reversed(range(k)):
            x[i][c] = y[i] * inv_diag[i] - sum(low[l][i] * x[l][c] for l in range(i + 1, k))
    return matrix(x)


def householder(a):
    """Triangularise the columns of an SX matrix by unrolled Householder reflections.

    Returns (R, Q^T) with a = Q R, Q orthogonal (n x n) and R upper triangular in its
    first columns (n x k). Reflection j is H_j = I - v v^T / (v^T v) with
    v = x + s |x| e1, x the j-th column of R from the diagonal down and
    s = copysign(1, x_1): no branch, and x_1 = 0 works; v^T v = 2 |x| (|x| + s x_1).
    Every formula is written to be correct for either sign (s x_1 rather than |x_1|,
    the same number in floating point), so an interval evaluation of the generated
    code may choose s where x_1's interval holds zero (Real::reflection_sign).
    """
    r = entries(a)
    n, k = len(r), len(r[0])
    qt = [[ca.SX(1.0 if i == j else 0.0) for j in range(n)] for i in range(n)]
    for j in range(min(k, n - 1)):
        x = [r[i][j] for i in range(j, n)]
        norm = ca.sqrt(sum(xi ** 2 for xi in x))
        sign = ca.copysign(1, x[0])
        v = [x[0] + sign * norm] + x[1:]
        beta = 1 / (norm * (norm + sign * x[0]))
        for mat, first, width in ((r, j + 1, k), (qt, 0, n)):
            for c in range(first, width):
                w = beta * sum(v[i - j] * mat[i][c] for i in range(j, n))
                for i in range(j, n):
                    mat[i][c] = mat[i][c] - w * v[i - j]
        r[j][j] = -sign * norm
        for i in range(j + 1, n):
            r[i][j] = ca.SX(0.0)
    return r, qt


def householder_inverse(d):
    """The inverse T = D^-1 of a square SX matrix: D = Q R by Householder
    reflections, then T = R^-1 Q^T by back substitution. Used for T = (dX/dq)^-1 of
    eq. (8)-(12).
    """
    r, qt = householder(d)
    n = len(r)
    inv_diag = [1 / r[i][i] for i in range(n)]
    t = [[None] * n for _ in range(n)]
    for c in range(n):
        for i in reversed(range(n)):
            t[i][c] = (qt[i][c] - sum(r[i][l] * t[l][c] for l in range(i + 1, n))) * inv_diag[i]
    return matrix(t)


def complement_projector(b):
    """The orthogonal projector I - Q1 Q1^T onto range(b)^perp, for an n x m SX
    matrix b of full column rank, with Q1 the first m columns of b's Householder Q.

    Unlike I - b (b^T b)^-1 b^T this never forms b^T b, so its rounding error grows
    with the condition number of b, not its square (which matters in f32).
    """
    _, qt = householder(b)
    n, m = len(qt), b.size2()
    return matrix([
        [(1.0 if i == j else 0.0) - sum(qt[l][i] * qt[l][j] for l in range(m)) for j in range(n)]
        for i in range(n)
    ])


def is_zero(value):
    """Whether `value` is the number 0 or a constant SX zero."""
    return value.is_zero() if isinstance(value, ca.SX) else value == 0


def mul(a, b):
    """a b of scalars (numbers or SX), without an operation when a factor is 0, 1 or -1."""
    if is_zero(a) or is_zero(b):
        return 0
    for c, x in ((a, b), (b, a)):
        if not isinstance(c, ca.SX) and c == 1:
            return x
        if not isinstance(c, ca.SX) and c == -1:
            return -x
    return a * b


def linear(terms):
    """The sum of a * b over the pairs (a, b) of `terms`, without the terms with a zero
    factor, so that a constant axis, origin or inertia costs only what its nonzero
    entries need (a product by -1 becomes a subtraction)."""
    total = 0
    for a, b in terms:
        if is_zero(a) or is_zero(b):
            continue
        negated = next((x for c, x in ((a, b), (b, a)) if not isinstance(c, ca.SX) and c == -1), None)
        if is_zero(total):
            total = mul(a, b)
        elif negated is not None:
            total = total - negated
        else:
            total = total + mul(a, b)
    return total


def vadd(*vectors):
    """The sum of 3-vectors (lists of numbers or SX)."""
    return [linear([(1, v[k]) for v in vectors]) for k in range(3)]


def vscale(a, v):
    """a v of a scalar and a 3-vector."""
    return [mul(a, x) for x in v]


def vdot(u, v):
    """u . v of 3-vectors."""
    return linear(zip(u, v))


def vcross(u, v):
    """u x v of 3-vectors."""
    return [linear([(u[i], v[j]), (-1, mul(u[j], v[i]))]) for i, j in ((1, 2), (2, 0), (0, 1))]


def matvec(a, v):
    """a v of a 3 x 3 matrix (list of rows) and a 3-vector."""
    return [linear(zip(row, v)) for row in a]


def transpose(a):
    """The transpose of a 3 x 3 matrix (list of rows)."""
    return [list(col) for col in zip(*a)]


def rodrigues(axis, angle):
    """Rot(a, angle) = a a^T + cos (I - a a^T) + sin [a]x for a constant unit axis a, as
    a list of rows whose entries fold: about a coordinate axis the rotation is the
    plane rotation in cos and sin, with exact zeros and ones elsewhere."""
    x, y, z = (float(a) for a in axis)
    cos, sin = ca.cos(angle), ca.sin(angle)
    outer = [[x * x, x * y, x * z], [y * x, y * y, y * z], [z * x, z * y, z * z]]
    skew = [[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]]
    return [[linear([(outer[i][j], 1), ((1.0 if i == j else 0.0) - outer[i][j], cos), (skew[i][j], sin)])
             for j in range(3)] for i in range(3)]


class Joint:
    """The motion of one body of a URDF tree relative to its parent's frame:
    child axes to parent axes E = R_o Rot(a, q_k) and the origin r = t_o (+ R_o a q_k
    for a prismatic joint) in the parent's axes, with the joint's motion subspace S
    (Featherstone's notation): S = (a, 0) for a revolute joint, (0, a) for a prismatic
    one, in the child's axes (a is the same there: Rot(a, q) a = a).

    E is applied as the two factors R_o and Rot (folded constants: R_o is mostly the
    identity, Rot a plane rotation), never multiplied out.
    """

    def __init__(self, body, q, qd):
        joint = body["joint"]
        self.origin = [[float(e) for e in row] for row in body["rotation"]]
        self.axis = [float(a) for a in body["axis"]]
        self.r = [float(t) for t in body["translation"]]
        self.rotation = None
        self.kind = joint["type"]
        self.coordinate = joint.get("coordinate")
        if self.kind == "revolute":
            self.rotation = rodrigues(self.axis, q[self.coordinate])
        elif self.kind == "prismatic":
            self.r = vadd(self.r, vscale(q[self.coordinate], matvec(self.origin, self.axis)))
        self.rate = None if self.coordinate is None else qd[self.coordinate]

    def to_child(self, v):
        """E^T v: a vector in the parent's axes in the child's."""
        v = matvec(transpose(self.origin), v)
        return v if self.rotation is None else matvec(transpose(self.rotation), v)

    def to_parent(self, v):
        """E v: a vector in the child's axes in the parent's."""
        if self.rotation is not None:
            v = matvec(self.rotation, v)
        return matvec(self.origin, v)

    def motion(self, angular, linear_part):
        """^iX_p m: a motion vector (angular, linear about the parent's origin) in the
        child's frame, (E^T w, E^T (v + w x r))."""
        return self.to_child(angular), self.to_child(vadd(linear_part, vcross(angular, self.r)))

    def force(self, moment, force):
        """^iX_p^T f: a force (moment about the child's origin, force) in the parent's
        frame, (E n + r x E f, E f)."""
        force = self.to_parent(force)
        return vadd(self.to_parent(moment), vcross(self.r, force)), force

    def project(self, moment, force):
        """S^T f, the joint's share of a spatial force in the child's frame."""
        return vdot(self.axis, moment if self.kind == "revolute" else force)

    def rotate_inertia(self, inertia):
        """E I E^T of a symmetric 3 x 3 matrix (list of rows), upper triangle computed
        and mirrored."""
        for factor in ([self.rotation] if self.rotation is not None else []) + [self.origin]:
            half = transpose([matvec(factor, col) for col in transpose(inertia)])  # factor I, by rows
            inertia = [[None] * 3 for _ in range(3)]
            for i in range(3):
                for j in range(i, 3):
                    inertia[i][j] = inertia[j][i] = vdot(half[i], factor[j])
        return inertia


def names(request, key):
    """The list of names under `key`, checked to be a list of strings."""
    value = request.get(key)
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise BridgeError(f"`{key}` must be a list of names")
    return value


def expr_list(request, key, length):
    """The list of EXPR under `key`, checked to have `length` entries (None: any)."""
    value = request.get(key)
    if not isinstance(value, list) or (length is not None and len(value) != length):
        want = "a list" if length is None else f"a list of {length} expressions"
        raise BridgeError(f"`{key}` must be {want}")
    return value


def about_axis(axis, angle):
    """The rotation by `angle` about the unit `axis` (rodrigues) as an SX matrix."""
    return ca.vertcat(*(ca.horzcat(*row) for row in rodrigues(axis, angle)))


def domain(request, coordinates):
    """The request's `domain`, one [lo, hi] per coordinate, or [-1, 1] for each."""
    intervals = request.get("domain")
    if intervals is None:
        return [DEFAULT_INTERVAL] * len(coordinates)
    if not (isinstance(intervals, list) and len(intervals) == len(coordinates)
            and all(isinstance(i, list) and len(i) == 2 and all(is_number(b) for b in i) and i[0] < i[1]
                    for i in intervals)):
        raise BridgeError(f"`domain` must be one interval [lo, hi] of finite numbers with lo < hi per "
                          f"coordinate, got {intervals!r}")
    return [(float(lo), float(hi)) for lo, hi in intervals]


class Plant:
    """The declared plant as CasADi SX expressions, and every derived quantity.

    The derived quantities are cached properties, so only what the requested
    functions need is built, each once.
    """

    def __init__(self, request):
        if request.get("protocol") != PROTOCOL:
            raise BridgeError(f"unsupported protocol {request.get('protocol')!r}; "
                              f"this bridge speaks protocol {PROTOCOL}")
        coords = names(request, "coordinates")
        vels = names(request, "velocities")
        params = request.get("parameters")
        if not isinstance(params, list) or not all(isinstance(p, dict) and isinstance(p.get("name"), str)
                                                   for p in params):
            raise BridgeError("`parameters` must be a list of {\"name\", \"nominal\"} objects")
        par_names = [p["name"] for p in params]
        self.n = n = len(coords)
        if n == 0 or len(vels) != n:
            raise BridgeError(f"need at least one coordinate and as many velocities "
                              f"({len(coords)} coordinates, {len(vels)} velocities)")
        declared = coords + vels + par_names
        for name in declared:
            if declared.count(name) > 1:
                raise BridgeError(f"name `{name}` is declared twice")
        self.coordinates = coords
        self.velocity_names = vels
        self.domain = domain(request, coords)
        self.declared = []
        """(field, [(entry, SX)]) of every declared expression, for the model checks."""
        self.angles = frozenset(coords)
        self.nominal = []
        for p in params:
            value = p.get("nominal")
            if not is_number(value):
                raise BridgeError(f"parameter `{p['name']}`: nominal {value!r} is not a finite number")
            self.nominal.append(float(value))

        q_syms = [ca.SX.sym(name) for name in coords]
        qd_syms = [ca.SX.sym(name) for name in vels]
        p_syms = [ca.SX.sym(name) for name in par_names]
        symbols = dict(zip(declared, q_syms + qd_syms + p_syms))
        self.q, self.qd = column(q_syms), column(qd_syms)
        self.convert = Converter(request.get("nodes"), symbols, self.angles)
        self.groups = Groups({
            "q": self.q,
            "qd": self.qd,
            "u": column([ca.SX.sym(f"u{i + 1}") for i in range(n)]),
            "p": column(p_syms) if p_syms else ca.SX.sym("p", 0),
        })

        dynamics = request.get("dynamics")
        if not isinstance(dynamics, dict):
            raise BridgeError("`dynamics` must be an object")
        if "inertia" in dynamics:
            self.inertia_field = "inertia"
            inertia = expr_list(dynamics, "inertia", n)
            if not all(isinstance(row, list) and len(row) == n for row in inertia):
                raise BridgeError(f"`inertia` must be {n} rows of {n} expressions")
            self.M = matrix([[self.convert(e, f"inertia[{i}][{j}]") for j, e in enumerate(row)]
                             for i, row in enumerate(inertia)])
            self.M_of_velocity = None
            bias = expr_list(dynamics, "bias", n)
            self.F = column([self.convert(e, f"bias[{i}]") for i, e in enumerate(bias)])
            self.declared.append(("inertia", [([i, j], self.M[i, j]) for i in range(n) for j in range(n)]))
            self.declared.append(("bias", [([i], self.F[i]) for i in range(n)]))
        elif "robot" in dynamics:
            self.inertia_field = "urdf"
            self.frames(dynamics["robot"], symbols)
            self.robot(dynamics, symbols)
        elif "kinetic" in dynamics:
            self.inertia_field = "kinetic"
            kinetic = self.convert(dynamics["kinetic"], "kinetic")
            potential = self.convert(dynamics["potential"], "potential")
            self.declared.append(("kinetic", [([0], kinetic)]))
            self.declared.append(("potential", [([0], potential)]))
            self.lagrange(kinetic, potential, self.forces(dynamics, symbols))
        else:
            raise BridgeError("`dynamics` must have `inertia` and `bias`, or `kinetic` and `potential`")
        constraint = expr_list(request, "constraint", None)
        if not constraint:
            raise BridgeError("`constraint` must have at least one row")
        self.m = len(constraint)
        self.phi = column([self.convert(e, f"constraint[{i}]") for i, e in enumerate(constraint)])
        self.declared.append(("constraint", [([i], self.phi[i]) for i in range(self.m)]))
        tangent = request.get("tangent")
        if tangent is None:
            self.X2 = None
        else:
            tangent = expr_list(request, "tangent", None)
            self.X2 = column([self.convert(e, f"tangent[{i}]") for i, e in enumerate(tangent)])
            self.declared.append(("tangent", [([i], self.X2[i]) for i in range(self.X2.size1())]))

    def frames(self, bodies, symbols):
        """Bind each URDF link's world frame (R, t) in `symbols`, as `link.x`, `link.y`,
        `link.z` (origin) and `link.rIJ` (rotation entries), for the constraint, the
        tangent and the forces.

        Each body's frame is its parent's composed with the joint origin and the
        joint's motion (Rodrigues' formula for a revolute joint, a shift along the axis
        for a prismatic one).
        """
        frames = []
        for b in bodies:
            if b["parent"] is None:
                rotation, translation = ca.SX.eye(3), ca.SX.zeros(3, 1)
            else:
                rotation, translation = frames[b["parent"]]
            translation = translation + ca.mtimes(rotation, ca.DM(b["translation"]))
            rotation = ca.mtimes(rotation, ca.DM(b["rotation"]))
            joint = b["joint"]
            if joint["type"] == "revolute":
                rotation = ca.mtimes(rotation, about_axis(b["axis"], self.q[joint["coordinate"]]))
            elif joint["type"] == "prismatic":
                translation = translation + ca.mtimes(rotation, ca.DM(b["axis"])) * self.q[joint["coordinate"]]
            frames.append((rotation, translation))
            for k, name in enumerate("xyz"):
                symbols[f"{b['name']}.{name}"] = translation[k]
            for i in range(3):
                for j in range(3):
                    symbols[f"{b['name']}.r{i}{j}"] = rotation[i, j]

    def robot(self, dynamics, symbols):
        """M and F of eq. (1) of a URDF robot, by the recursive algorithms over its body
        tree in the bodies' own frames: M by the composite rigid body algorithm
        (`crba`), F = C(q, q') q' + G(q) - Q by the recursive Newton-Euler algorithm at
        q'' = 0 (`rnea`), minus the declared forces Q.

        This is Lagrange's M = d2T/dq'2 and F of the links' energies (docs/MATH.md)
        without differentiating T: M is symmetric and independent of q' by
        construction, so no M_of_velocity is kept for the quadratic-ness check.
        """
        bodies = dynamics["robot"]
        joints = [Joint(b, self.q, self.qd) for b in bodies]
        inertials = [None if b["mass"] is None else (symbols[b["mass"]], [float(c) for c in b["com"]],
                                                     [[float(e) for e in row] for row in b["inertia"]])
                     for b in bodies]
        for b in bodies:
            if b["joint"]["type"] != "fixed" and not 0 <= b["joint"]["coordinate"] < self.n:
                raise BridgeError(f"body `{b['name']}`: joint coordinate {b['joint']['coordinate']} is not one of "
                                  f"the {self.n} coordinates")
        self.M_of_velocity = None
        self.M = self.crba(bodies, joints, inertials)
        gravity = [float(g) for g in dynamics["gravity"]]
        self.F = self.rnea(bodies, joints, inertials, gravity) - self.forces(dynamics, symbols)

    def crba(self, bodies, joints, inertials):
        """M(q) by the composite rigid body algorithm (Featherstone, Rigid Body Dynamics
        Algorithms, Table 6.2), in body frames.

        Backward pass: each body's composite inertia (mass m, first moment h = m c and
        rotational inertia I_O about its origin, in its axes) is its own plus its
        children's, moved to its frame by I_O' = E I_O E^T + 2 (r . h') 1 - r h'^T -
        h' r^T + m (|r|^2 1 - r r^T), h' = E h (+ m r). Then for each joint j the force
        F = I^c_j S_j gives M_jj = S_j^T F and, carried to each ancestor i by ^iX^T,
        M_ij = S_i^T F. Only the upper triangle is built; the lower is its mirror, so
        M is exactly symmetric.
        """
        n = len(bodies)
        composite = []
        for inertial in inertials:
            if inertial is None:
                composite.append((0, [0, 0, 0], [[0] * 3 for _ in range(3)]))
                continue
            mass, com, inertia = inertial
            square = vdot(com, com)
            composite.append((mass, vscale(mass, com), [
                [linear([(1, inertia[i][j]), ((square if i == j else 0.0) - com[i] * com[j], mass)])
                 for j in range(3)] for i in range(3)]))
        for i in reversed(range(n)):
            parent = bodies[i]["parent"]
            if parent is None:
                continue
            mass, first, inertia = composite[i]
            joint = joints[i]
            r = joint.r
            first = joint.to_parent(first)
            inertia = joint.rotate_inertia(inertia)
            along = vdot(r, first)
            square = vdot(r, r)
            moved = [[None] * 3 for _ in range(3)]
            for a in range(3):
                for b in range(a, 3):
                    delta = 1 if a == b else 0
                    spread = linear([(delta, square), (-1, mul(r[a], r[b]))])
                    moved[a][b] = moved[b][a] = linear([(1, inertia[a][b]), (2 * delta, along),
                                                        (-1, mul(r[a], first[b])), (-1, mul(first[a], r[b])),
                                                        (spread, mass)])
            first = vadd(first, vscale(mass, r))
            p_mass, p_first, p_inertia = composite[parent]
            composite[parent] = (linear([(1, p_mass), (1, mass)]), vadd(p_first, first),
                                 [[linear([(1, p_inertia[a][b]), (1, moved[a][b])]) for b in range(3)]
                                  for a in range(3)])
        upper = [[0] * self.n for _ in range(self.n)]
        for j in range(n):
            joint = joints[j]
            if joint.coordinate is None:
                continue
            mass, first, inertia = composite[j]
            if joint.kind == "revolute":
                moment, force = matvec(inertia, joint.axis), vcross(joint.axis, first)
            else:
                moment, force = vcross(first, joint.axis), vscale(mass, joint.axis)
            k = joint.coordinate
            upper[k][k] = joint.project(moment, force)
            i = j
            while bodies[i]["parent"] is not None:
                moment, force = joints[i].force(moment, force)
                i = bodies[i]["parent"]
                if joints[i].coordinate is not None:
                    a, b = sorted((joints[i].coordinate, k))
                    upper[a][b] = joints[i].project(moment, force)
        return matrix([[ca.SX(upper[min(i, j)][max(i, j)]) for j in range(self.n)] for i in range(self.n)])

    def rnea(self, bodies, joints, inertials, gravity):
        """C(q, q') q' + G(q) by the recursive Newton-Euler algorithm (Featherstone,
        Rigid Body Dynamics Algorithms, Table 5.1) at q'' = 0, in body frames, with
        gravity as the base's acceleration -g.

        Forward pass: v_i = ^iX_p v_p + S_i q'_i, a_i = ^iX_p a_p + v_i x S_i q'_i
        (spatial velocity and acceleration, angular part first); each body with mass m,
        centre of mass c and rotational inertia I_c exerts f = m (a + alpha x c +
        omega x (v + omega x c)) (its centre's classical acceleration) and
        n = I_c alpha + omega x I_c omega + c x f about its origin. Backward pass:
        tau_i = S_i^T f_i, f_p += ^iX_p^T f_i.
        """
        n = len(bodies)
        motion, wrench = [None] * n, [None] * n
        for i, (body, joint) in enumerate(zip(bodies, joints)):
            if body["parent"] is None:
                omega, v, alpha, a = [0] * 3, [0] * 3, [0] * 3, [-g for g in gravity]
            else:
                omega, v, alpha, a = motion[body["parent"]]
            omega, v = joint.motion(omega, v)
            alpha, a = joint.motion(alpha, a)
            if joint.kind == "revolute":
                s = vscale(joint.rate, joint.axis)
                omega = vadd(omega, s)
                alpha, a = vadd(alpha, vcross(omega, s)), vadd(a, vcross(v, s))
            elif joint.kind == "prismatic":
                s = vscale(joint.rate, joint.axis)
                a = vadd(a, vcross(omega, s))
                v = vadd(v, s)
            motion[i] = (omega, v, alpha, a)
            if inertials[i] is None:
                wrench[i] = ([0] * 3, [0] * 3)
                continue
            mass, com, inertia = inertials[i]
            centre = vadd(a, vcross(alpha, com), vcross(omega, vadd(v, vcross(omega, com))))
            force = vscale(mass, centre)
            moment = vadd(matvec(inertia, alpha), vcross(omega, matvec(inertia, omega)), vcross(com, force))
            wrench[i] = (moment, force)
        tau = [0] * self.n
        for i in reversed(range(n)):
            moment, force = wrench[i]
            if joints[i].coordinate is not None:
                tau[joints[i].coordinate] = joints[i].project(moment, force)
            parent = bodies[i]["parent"]
            if parent is not None:
                moment, force = joints[i].force(moment, force)
                wrench[parent] = (vadd(wrench[parent][0], moment), vadd(wrench[parent][1], force))
        return column([ca.SX(t) for t in tau])

    def forces(self, dynamics, symbols):
        """The declared generalized forces Q(q, q'), zero when there are none."""
        if dynamics.get("forces") is None:
            return ca.SX.zeros(self.n, 1)
        forces = expr_list(dynamics, "forces", self.n)
        forces = column([self.convert(e, f"forces[{i}]") for i, e in enumerate(forces)])
        self.declared.append(("forces", [([i], forces[i]) for i in range(self.n)]))
        return forces

    def lagrange(self, kinetic, potential, forces):
        """M and F of eq. (1) from Lagrange's equations d/dt dT/dq' - dT/dq + dV/dq = Q:

            M = d2T/dq'2,    F = (d2T/dq'dq) q' - dT/dq + dV/dq - Q.

        M_of_velocity is d2T/dq'2 as derived, which the checks evaluate at several q'
        (it must not depend on q': T quadratic in q'); M is it at q' = 0, so that no
        velocity symbol is left in M(q) when it cancels only numerically.
        """
        dt_dqd = ca.gradient(kinetic, self.qd)
        self.M_of_velocity = ca.jacobian(dt_dqd, self.qd)
        self.M = ca.substitute(self.M_of_velocity, self.qd, ca.DM.zeros(self.n, 1))
        self.F = (ca.jtimes(dt_dqd, self.q, self.qd) - ca.gradient(kinetic, self.q)
                  + ca.gradient(potential, self.q) - forces)

    @cached_property
    def J(self):
        """J = dphi/dq, eq. (1)."""
        return ca.jacobian(self.phi, self.q)

    @cached_property
    def gamma(self):
        """gamma = J' q' = d(J q')/dq q', the term of eq. (4)."""
        return ca.jtimes(ca.mtimes(self.J, self.qd), self.q, self.qd)

    @cached_property
    def Y(self):
        """Y = M^-1 J^T (so Y^T = J M^-1 since M is symmetric)."""
        return ldl_solve(self.M, self.J.T)

    @cached_property
    def A(self):
        """A = J M^-1 J^T, eq. (5)."""
        return ca.mtimes(self.J, self.Y)

    @cached_property
    def lam(self):
        """lambda = A^-1 [J M^-1 (F - u) - gamma], eq. (5)."""
        return ldl_solve(self.A, ca.mtimes(self.Y.T, self.F - self.groups["u"]) - self.gamma)

    @cached_property
    def K(self):
        """K = I - J^T A^-1 J M^-1, eq. (6)."""
        return ca.SX.eye(self.n) - ca.mtimes(self.J.T, ldl_solve(self.A, self.Y.T))

    @cached_property
    def K_pinv(self):
        """K^+ = P_null(J) P_null(J M^-1) for eq. (32), with P_null(B) the orthogonal
        projector onto null(B), i.e. (I - J^T (J J^T)^-1 J)(I - Y (Y^T Y)^-1 Y^T) for
        Y = M^-1 J^T.

        K is an oblique projector with null space range(J^T) and range
        null(J M^-1) = range(Y)^perp; its pseudoinverse is the orthogonal projector onto
        its row space null(J) times the orthogonal projector onto its range. Both are
        computed from Householder QR (complement_projector), not the Gram matrices.
        """
        onto_null_j = complement_projector(self.J.T)
        onto_range_k = complement_projector(self.Y)
        return ca.mtimes(onto_null_j, onto_range_k)

    @cached_property
    def H(self):
        """H = K F + J^T A^-1 gamma, eq. (6)."""
        return ca.mtimes(self.K, self.F) + ca.mtimes(self.J.T, ldl_solve(self.A, self.gamma))

    @cached_property
    def dX2(self):
        """dX2/dq, the lower block of D = dX/dq."""
        return ca.jacobian(self.X2, self.q)

    @cached_property
    def x2dot(self):
        """x2' = dX2/dq q'."""
        return ca.mtimes(self.dX2, self.qd)

    @cached_property
    def D(self):
        """D = dX/dq for X = [phi; X2], so that x' = D q'."""
        return ca.vertcat(self.J, self.dX2)

    @cached_property
    def T(self):
        """T = D^-1, so that q' = T x' (eq. 8-12)."""
        return householder_inverse(self.D)

    @cached_property
    def Tdot_xdot(self):
        """T' x' = -T (d(D q')/dq q'), from d/dt (T D) = 0, for eq. (12)."""
        return -ca.mtimes(self.T, ca.jtimes(ca.mtimes(self.D, self.qd), self.q, self.qd))

    @cached_property
    def M_bar(self):
        """M_bar = T^T M T, eq. (11)."""
        return ca.mtimes([self.T.T, self.M, self.T])

    @cached_property
    def F_bar(self):
        """F_bar = T^T (F + M T' x'), eq. (12)."""
        return ca.mtimes(self.T.T, self.F + ca.mtimes(self.M, self.Tdot_xdot))

    def e1t(self, x):
        """E1^T x = [x; 0] for an m-vector x."""
        return ca.vertcat(x, ca.SX(self.n - self.m, 1))

    def transformed_law(self, u_n):
        """u = D^T T^T u for the transformed model's law, eq. (35) and (59):

            T^T u = E1^T G_f (lambda - lambda_d) - E1^T lambda_d + F_bar0 + M_bar0 E2^T u_N,

        with T^T J^T = E1^T (J T = E1, so E1^T G_f E1 T^T J^T = E1^T G_f), F_bar0 and
        M_bar0 the model at the parameters `p`, and T^-T = D^T (no inversion).
        """
        g = self.groups
        lam, lam_d = g["lambda"], g["lambda_d"]
        t_t_u = (self.e1t(ca.mtimes(g["g_f"], lam - lam_d)) - self.e1t(lam_d) + self.F_bar
                 + ca.mtimes(self.M_bar[:, self.m:], u_n))
        return ca.mtimes(self.D.T, t_t_u)

    @cached_property
    def ns_vsc(self):
        """u = K^+ R of Theorem 1, eq. (14)-(32), with the boundary layer of eq. (29)-(30):

            S = C e + e',  b = C e' - q_d'',  e = q - q_d,  C = diag(c_q),
            R = -M0 b + H0 - S o (N_hat 1) / 2 - sat(S / eps) o (M_hat |b| + H_hat)

        (eq. 27-28: the dotted M, H, N there are the bounds M_hat, H_hat, N_hat of eq. 21;
        M0 = M(q), H0 = H(q, q') at the parameters `p`). See `boundary_layer` for eps and
        the sgn limit epsilon1 = epsilon2 = 0. K u = P_range(K) R: only the part of R in
        range(K) is realised.
        """
        g = self.groups
        e, de, c = self.q - g["q_d"], self.qd - g["dq_d"], g["c_q"]
        s = c * e + de
        b = c * de - g["ddq_d"]
        sat = boundary_layer(s, e, g["epsilon1"], g["epsilon2"])
        r = (-ca.mtimes(self.M, b) + self.H - s * ca.sum2(g["n_hat"]) / 2
             - sat * (ca.mtimes(g["m_hat"], ca.fabs(b)) + g["h_hat"]))
        return ca.mtimes(self.K_pinv, r)

    @cached_property
    def t_vsc(self):
        """u of Theorem 2 / Corollary 3, eq. (35) with u_N of eq. (43)-(47) or (64)-(66).

        With e = x2 - x2_d, e' = x2' - x2_d', iota = `surface` (0 proportional, 1 integral),
        k = 1 + iota and C = diag(c_x2):

            S   = e' + k C e + iota C^2 integral,
            u_N = x2_d'' - k C e' - iota C^2 e - W_hat o sat(S / eps),

        i.e. eq. (64)-(66) for iota = 0 and eq. (43)-(47) for iota = 1, selected by
        multiplication so that the law stays branch-free.
        """
        g = self.groups
        e, de, c, iota = self.X2 - g["x2_d"], self.x2dot - g["dx2_d"], g["c_x2"], g["surface"]
        k, c2 = 1 + iota, c * c
        s = de + k * c * e + iota * c2 * g["integral"]
        sat = boundary_layer(s, e, g["epsilon1"], g["epsilon2"])
        u_n = g["ddx2_d"] - k * c * de - iota * c2 * e - g["w_hat"] * sat
        return self.transformed_law(u_n)

    @cached_property
    def ctc(self):
        """u of the computed torque controller, eq. (59) with the force term of eq. (35):

            T^T u = M_bar0 E2^T v - E1^T lambda_d + F_bar0 + E1^T G_f (lambda - lambda_d),
            v = x2_d'' + G_v (x2_d' - x2') + G_d (x2_d - x2),  G_v, G_d diagonal.
        """
        g = self.groups
        v = g["ddx2_d"] + g["g_v"] * (g["dx2_d"] - self.x2dot) + g["g_d"] * (g["x2_d"] - self.X2)
        return self.transformed_law(v)

    @cached_property
    def t_vsc_force_sensitivity(self):
        """B = du/dlambda of `t_vsc` (= D^T E1^T G_f): the law is u = u0 + B lambda."""
        return ca.jacobian(self.t_vsc, self.groups["lambda"])

    @cached_property
    def ctc_force_sensitivity(self):
        """B = du/dlambda of `ctc` (= D^T E1^T G_f): the law is u = u0 + B lambda."""
        return ca.jacobian(self.ctc, self.groups["lambda"])


def boundary_layer(s, e, eps1, eps2):
    """sat(S_i / eps_i) of eq. (29)-(30), branch-free:

        eps_i = fmax(fmax(epsilon1, epsilon2 |e_i|), 1e-30),  sat(z) = fmin(1, fmax(-1, z)).

    The floor EPSILON_FLOOR = 1e-30 makes epsilon1 = epsilon2 = 0 the pure sgn law of
    eq. (17)-(28) with sgn(0) = 0: S / 1e-30 saturates to +-1 (for |S| >= 1e-30, and an
    overflow to +-inf saturates too) and 0 / 1e-30 = 0, with no division by zero. Keep
    it: without it epsilon1 = epsilon2 = 0 would give 0 / 0 = NaN on the surface.
    """
    eps = ca.fmax(ca.fmax(eps1, eps2 * ca.fabs(e)), EPSILON_FLOOR)
    return ca.fmin(1, ca.fmax(-1, s / eps))


BUILDERS = {
    "inertia": (lambda p: [p.M], False),
    "bias": (lambda p: [p.F], False),
    "constraint": (lambda p: [p.phi], False),
    "jacobian": (lambda p: [p.J], False),
    "jacobian_dot_qdot": (lambda p: [p.gamma], False),
    "contact_force": (lambda p: [p.lam], False),
    "projector": (lambda p: [p.K], False),
    "projector_pinv": (lambda p: [p.K_pinv], False),
    "reduced_bias": (lambda p: [p.H], False),
    "chart": (lambda p: [p.X2, p.x2dot], True),
    "transform": (lambda p: [p.T], True),
    "transformed_inertia": (lambda p: [p.M_bar], True),
    "transformed_bias": (lambda p: [p.F_bar], True),
    "ns_vsc": (lambda p: [p.ns_vsc], False),
    "t_vsc": (lambda p: [p.t_vsc], True),
    "t_vsc_force_sensitivity": (lambda p: [p.t_vsc_force_sensitivity], True),
    "ctc": (lambda p: [p.ctc], True),
    "ctc_force_sensitivity": (lambda p: [p.ctc_force_sensitivity], True),
}
"""name -> (the plant's expressions it returns, whether it needs a `tangent`). The
request names each function's inputs and outputs with their shapes (the Rust
catalogue, codegen/src/items.rs); this is only how each is computed."""


def shape_of(value, where):
    """(rows, cols) of a request's {"rows", "cols"}, checked."""
    if not isinstance(value, dict):
        raise BridgeError(f"{where}: expected an object with `rows` and `cols`, got {value!r}")
    rows, cols = value.get("rows"), value.get("cols")
    if any(isinstance(x, bool) or not isinstance(x, int) or x < 0 for x in (rows, cols)):
        raise BridgeError(f"{where}: `rows` and `cols` must be non-negative integers, got {rows!r}, {cols!r}")
    return rows, cols


def resolve(request, plant):
    """Check the requested functions against BUILDERS and make the symbols of their
    input groups from the shapes given; return (name, groups, outputs) triples."""
    requested = request.get("functions")
    if not isinstance(requested, list):
        raise BridgeError("`functions` must be a list")
    resolved = []
    for spec in requested:
        name = spec.get("name") if isinstance(spec, dict) else None
        if name not in BUILDERS:
            raise BridgeError(f"unknown function `{name}`; known functions: {', '.join(BUILDERS)}")
        inputs, outputs = spec.get("inputs"), spec.get("outputs")
        if not isinstance(inputs, list) or not isinstance(outputs, list):
            raise BridgeError(f"function `{name}`: `inputs` and `outputs` must be lists")
        groups = []
        for entry in inputs:
            group = entry.get("group") if isinstance(entry, dict) else None
            if not isinstance(group, str) or not group.isidentifier() or group in groups:
                raise BridgeError(f"function `{name}`: input {entry!r} must name a distinct group")
            shape = shape_of(entry, f"function `{name}`, input `{group}`")
            if group in plant.groups:
                have = plant.groups[group].shape
                if have != shape:
                    raise BridgeError(f"function `{name}`: input `{group}` is {shape[0]} x {shape[1]}, but "
                                      f"{have[0]} x {have[1]} elsewhere")
            else:
                plant.groups[group] = ca.SX.sym(group, *shape)
            groups.append(group)
        wanted = []
        for k, entry in enumerate(outputs):
            out = entry.get("name") if isinstance(entry, dict) else None
            if not isinstance(out, str):
                raise BridgeError(f"function `{name}`: output {k} has no `name`")
            wanted.append((out, shape_of(entry, f"function `{name}`, output `{out}`")))
        if BUILDERS[name][1] and plant.X2 is None:
            raise BridgeError(f"function `{name}` needs a `tangent`")
        resolved.append((name, groups, wanted))
    return resolved


def build(plant, name, groups, outputs):
    """The CasADi Function `name` on the input groups `groups`, its results checked
    against the requested `outputs` ((name, (rows, cols)) pairs)."""
    results = [ca.sparsify(expr) for expr in BUILDERS[name][0](plant)]
    if len(results) != len(outputs):
        raise BridgeError(f"function `{name}` returns {len(results)} outputs, {len(outputs)} requested")
    for result, (out, shape) in zip(results, outputs):
        if result.shape != shape:
            raise BridgeError(f"function `{name}`: output `{out}` is {result.shape[0]} x {result.shape[1]}, "
                              f"{shape[0]} x {shape[1]} requested")
    try:
        return ca.Function(name, [plant.groups[g] for g in groups], results, list(groups),
                           [out for out, _ in outputs], {"cse": True})
    except RuntimeError as error:
        detail = str(error).strip().splitlines()[-1] if str(error).strip() else "CasADi refused it"
        raise BridgeError(f"function `{name}` cannot be built on its inputs {', '.join(groups)}: {detail}") from None


def bits(value):
    """The IEEE-754 bit pattern of a float as an unsigned 64-bit integer."""
    return struct.unpack("<Q", struct.pack("<d", value))[0]


def export(function, groups):
    """The response entry of a CasADi Function: inputs, outputs and instruction tape."""
    outputs = []
    for i in range(function.n_out()):
        sp = function.sparsity_out(i)
        rows, cols = sp.get_triplet()
        outputs.append({
            "name": function.name_out(i),
            "rows": sp.size1(),
            "cols": sp.size2(),
            "nonzeros": [[r, c] for r, c in zip(rows, cols)],
        })
    instructions = []
    for k in range(function.n_instructions()):
        op = function.instruction_id(k)
        constant = bits(function.instruction_constant(k)) if op == ca.OP_CONST else None
        instructions.append([OP_NAMES[op], function.instruction_input(k), function.instruction_output(k),
                             constant])
    return {
        "name": function.name(),
        "inputs": [{"group": g, "size": function.sparsity_in(i).nnz()} for i, g in enumerate(groups)],
        "outputs": outputs,
        "instructions": instructions,
    }


def fmt(value):
    """A number for a diagnostic message, to 3 significant digits."""
    return f"{value:.3g}"


class Diagnostics:
    """The model checks of docs/BRIDGE.md at seeded sample points.

    Coordinates are drawn uniformly from their domain (random.Random(SAMPLE_SEED);
    [-1, 1] unless the declaration's `domain` says otherwise), velocities from
    [-1, 1], parameters are at their nominal values. Every declared expression must be
    finite there; a check that another problem already explains is skipped (nothing
    more after a non-finite expression, no definiteness check of a non-symmetric
    inertia, no rank check when a constraint row is constant, no check of dX/dq when J
    is rank deficient), but every independent problem is reported.
    """

    def __init__(self, plant):
        self.plant = plant
        self.found = []
        rng = random.Random(SAMPLE_SEED)
        self.samples = [[rng.uniform(lo, hi) for lo, hi in plant.domain] for _ in range(SAMPLE_COUNT)]
        rng = random.Random(SAMPLE_SEED + 2)
        self.sample_velocities = [[rng.uniform(*DEFAULT_INTERVAL) for _ in range(plant.n)]
                                  for _ in range(SAMPLE_COUNT)]

    def domain(self):
        """The box the checks sample, as `q1 in [0.1, 2], q2 in [-1, 1]` for a message."""
        return ", ".join(f"{name} in [{lo:g}, {hi:g}]" for name, (lo, hi) in zip(self.plant.coordinates,
                                                                             self.plant.domain))

    def advice(self):
        """How to fix a model that is not finite at a sample point."""
        return (f"the model must be finite where it is checked ({self.domain()}, velocities in [-1, 1], "
                "parameters at their nominal values): remove the singularity (a division by zero, a root or "
                "logarithm of a negative number, a nominal value that makes it singular), or declare where the "
                "model is defined with `domain: { q1: [lo, hi], ... }`")

    def report(self, field, entry, message):
        """Record one diagnostic."""
        self.found.append({"field": field, "entry": entry, "message": message})

    def where(self, q):
        """The sample point as `q1 = 0.1, q2 = -0.5` for a message."""
        return ", ".join(f"{name} = {round(v, 3) + 0.0}" for name, v in zip(self.plant.coordinates, q))

    def velocities(self, qd):
        """The velocities as `dq1 = 0.1, dq2 = -0.5` for a message."""
        return ", ".join(f"{name} = {round(v, 3) + 0.0}" for name, v in zip(self.plant.velocity_names, qd))

    def evaluate(self, expr):
        """expr(q, p) at every sample point as numpy arrays (parameters nominal)."""
        f = ca.Function("check", [self.plant.q, self.plant.groups["p"]], [expr])
        return [np.array(f(q, self.plant.nominal).full(), dtype=float) for q in self.samples]

    def finite(self, field, values, what):
        """Report the first sample where `values` has a non-finite entry."""
        for q, v in zip(self.samples, values):
            if not np.all(np.isfinite(v)):
                self.report(field, None, f"{what} is not finite at {self.where(q)}; {self.advice()}")
                return False
        return True

    def run(self):
        """Run all checks; the list of diagnostics (empty when the model is fine)."""
        if not self.check_declared():
            return self.found
        if self.check_quadratic():
            self.check_inertia()
        self.check_tangent(self.check_constraint())
        return self.found

    def check_declared(self):
        """Every declared expression, and then the bias derived from energies, is finite
        at every sample point. Returns whether all are.
        """
        plant = self.plant
        ok = all([self.finite_entries(field, entries) for field, entries in plant.declared])
        if ok and plant.inertia_field != "inertia":
            ok = self.finite_entries(plant.inertia_field, [(None, plant.F[i]) for i in range(plant.n)])
        return ok

    def finite_entries(self, field, entries):
        """Report each of `entries` ((entry, SX) of `field`; entry None: F derived from
        `field`, reported once) that is not finite, at the first sample where it is not,
        and say whether it is nowhere finite. Returns whether all are finite.
        """
        plant = self.plant
        f = ca.Function("check", [plant.q, plant.qd, plant.groups["p"]], [ca.vertcat(*[sx for _, sx in entries])])
        values = [np.array(f(q, qd, plant.nominal).full(), dtype=float).ravel()
                  for q, qd in zip(self.samples, self.sample_velocities)]
        ok = True
        for k, (entry, sx) in enumerate(entries):
            bad = next((at for at, v in enumerate(values) if not math.isfinite(v[k])), None)
            if bad is None:
                continue
            ok = False
            where = self.where(self.samples[bad])
            if ca.depends_on(sx, plant.qd):
                where += ", " + self.velocities(self.sample_velocities[bad])
            if entry is None:
                what = f"the bias F(q, q') derived from `{field}`"
            elif field == "inertia":
                what = f"`inertia` entry [{entry[0]}][{entry[1]}]"
            elif field in ("kinetic", "potential"):
                what = f"`{field}`"
            else:
                what = f"`{field}` entry {entry[0]}"
            at = "at every sample point, e.g." if all(not math.isfinite(v[k]) for v in values) else "at"
            self.report(field, entry, f"{what} is {values[bad][k]} {at} {where}; {self.advice()}")
            if entry is None:
                break
        return ok

    def check_quadratic(self):
        """For energies: M = d2T/dq'2 does not depend on q' (T quadratic in q').

        Evaluated at each sample q with two velocities drawn from [-1, 1]; returns
        whether the check passed (always, for a declared inertia and for a URDF robot,
        whose M comes from CRBA as a function of q alone).
        """
        plant = self.plant
        if plant.M_of_velocity is None:
            return True
        f = ca.Function("check", [plant.q, plant.qd, plant.groups["p"]], [plant.M_of_velocity])
        rng = random.Random(SAMPLE_SEED + 1)
        field = plant.inertia_field
        for q in self.samples:
            velocities = [[rng.uniform(-1.0, 1.0) for _ in range(plant.n)] for _ in range(2)]
            a, b = (np.array(f(q, qd, plant.nominal).full(), dtype=float) for qd in velocities)
            if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
                self.report(field, None, f"the inertia \u2202\u00b2T/\u2202q'\u00b2 of `{field}` is not finite at "
                            f"{self.where(q)}; {self.advice()}")
                return False
            worst = np.unravel_index(np.argmax(np.abs(a - b)), a.shape)
            if abs(a[worst] - b[worst]) > 1e-9 * (1.0 + np.max(np.abs(a))):
                i, j = (int(k) for k in worst)
                self.report(field, None,
                            f"`{field}` is not quadratic in the velocities: entry [{i}][{j}] of the inertia "
                            f"\u2202\u00b2T/\u2202q'\u00b2 at {self.where(q)} is {fmt(a[i, j])} with "
                            f"{self.velocities(velocities[0])} but {fmt(b[i, j])} with "
                            f"{self.velocities(velocities[1])}; the kinetic energy must be T = \u00bd q'\u1d40 M(q) q' "
                            "(plus terms linear in q' or free of it), so that M(q) does not depend on q'")
                return False
        return True

    def check_inertia(self):
        """M symmetric and positive definite at every sample (eq. 18 needs both).

        M derived from energies (`kinetic`, `urdf`) is symmetric by construction, so
        only its definiteness can fail there; its message speaks of the kinetic energy
        and names a coordinate that moves no mass.
        """
        values = self.evaluate(self.plant.M)
        field = self.plant.inertia_field
        declared = field == "inertia"
        what = "`inertia`" if declared else f"the inertia \u2202\u00b2T/\u2202q'\u00b2 of `{field}`"
        if not self.finite(field, values, what):
            return
        n, symmetric = self.plant.n, True
        for i in range(n):
            for j in range(i + 1, n):
                for q, mat in zip(self.samples, values):
                    if abs(mat[i, j] - mat[j, i]) > 1e-9 * (1.0 + np.max(np.abs(mat))):
                        self.report(field, [i, j],
                                    f"`inertia` is not symmetric: entry [{i}][{j}] is {fmt(mat[i, j])} but entry "
                                    f"[{j}][{i}] is {fmt(mat[j, i])} at {self.where(q)}; an inertia matrix must "
                                    "equal its transpose, so write the same expression in both entries")
                        symmetric = False
                        break
        if not symmetric:
            return
        for q, mat in zip(self.samples, values):
            eig = np.linalg.eigvalsh(mat)
            if eig[0] > 1e-12 * np.max(np.abs(eig)):
                continue
            if declared:
                advice = ("an inertia matrix must be positive definite at every configuration (check the signs of "
                          "its entries and the parameters' nominal values)")
            else:
                still = [(name, d) for name, d in zip(self.plant.coordinates, np.diag(mat))
                         if d <= 1e-12 * np.max(np.abs(eig))]
                hint = (f"the coordinate `{still[0][0]}` moves no mass (its diagonal entry is {fmt(still[0][1])})"
                        if still else "every coordinate must move some mass; check the signs and the parameters' "
                        "nominal values")
                advice = f"the kinetic energy must be positive for every nonzero velocity, and {hint}"
            self.report(field, None, f"{what} is not positive definite: its smallest eigenvalue is {fmt(eig[0])} "
                        f"at {self.where(q)}; {advice}")
            return

    def check_constraint(self):
        """Every row of phi depends on q, and J has full row rank (eq. 5 needs A invertible).

        Returns whether the constraint passed, so that the tangent can be checked.
        """
        values = self.evaluate(self.plant.J)
        if not self.finite("constraint", values, "the jacobian of `constraint`"):
            return False
        m, ok = self.plant.m, True
        for i in range(m):
            if all(np.max(np.abs(jac[i]), initial=0.0) <= 1e-12 for jac in values):
                self.report("constraint", [i],
                            f"`constraint` entry {i} does not depend on the coordinates: its gradient is zero at "
                            "every sample point; write each constraint \u03c6(q) = 0 in terms of the coordinates "
                            f"({', '.join(self.plant.coordinates)}), or remove it")
                ok = False
        if not ok:
            return False
        for q, jac in zip(self.samples, values):
            sv = np.linalg.svd(jac, compute_uv=False)
            rank = int(np.sum(sv >= 1e-9 * sv[0]))
            if rank < m:
                self.report("constraint", None,
                            f"`constraint` rows are not independent: the jacobian of the constraint has rank "
                            f"{rank} < {m} at {self.where(q)}; every row must add an independent "
                            "restriction (remove or combine dependent rows)")
                return False
        return True

    def check_tangent(self, constraint_ok):
        """The tangent has n - m rows and D = dX/dq is invertible (T of eq. 8-12 exists).

        D is only checked when the constraint passed: dependent constraint rows make D
        singular whatever the tangent.
        """
        free = self.plant.n - self.plant.m
        if self.plant.X2 is None or free < 0:
            return
        if self.plant.X2.size1() != free:
            self.report("tangent", None,
                        f"`tangent` has {self.plant.X2.size1()} entries but needs n - m = {free}, one per "
                        "free coordinate")
            return
        if not constraint_ok:
            return
        values = self.evaluate(self.plant.D)
        if not self.finite("tangent", values, "the jacobian of `tangent`"):
            return
        for q, d in zip(self.samples, values):
            sv = np.linalg.svd(d, compute_uv=False)
            if sv[-1] < 1e-9 * sv[0]:
                self.report("tangent", None,
                            "`tangent` does not complete the constraint to a coordinate change: \u2202X/\u2202q of "
                            f"X = [constraint; tangent] is singular at {self.where(q)}; choose free coordinates x2 "
                            "that the constraint leaves free (for the paper's plant, `tangent: [q2]`)")
                return


def c_source(name, functions):
    """CasADi's own C code for `functions` (the very Functions whose tapes are exported)
    as one translation unit of `casadi.CodeGenerator` with its default options, for
    comparing CasADi's C with the emitted Rust (docs/BRIDGE.md, `c_source`).

    The exported C functions are named as the Functions are (`contact_force`, ...);
    the generator's file name, `<name>.c`, prefixes its internal symbols.
    """
    stem = name if isinstance(name, str) and name.isascii() and name.isidentifier() else "vsc"
    generator = ca.CodeGenerator(f"{stem}.c")
    for function in functions:
        generator.add(function)
    return generator.dump()


def respond(request):
    """The response to one request (docs/BRIDGE.md, section Response)."""
    if not isinstance(request, dict):
        raise BridgeError("the request must be a JSON object")
    plant = Plant(request)
    wanted = resolve(request, plant)
    want_c = request.get("c_source", False)
    if not isinstance(want_c, bool):
        raise BridgeError(f"`c_source` must be true or false, got {want_c!r}")
    diagnostics = Diagnostics(plant).run()
    built = [] if diagnostics else [(build(plant, name, groups, outputs), groups)
                                    for name, groups, outputs in wanted]
    response = {"casadi": ca.__version__, "diagnostics": diagnostics,
                "functions": [export(function, groups) for function, groups in built]}
    if want_c:
        response["c_source"] = c_source(request.get("name"), [f for f, _ in built]) if built else None
    return response


def main():
    """Read the request from stdin, write the response to stdout."""
    # A short-lived batch run whose request and CasADi graph are millions of objects
    # that live to the end: the cyclic collector would rescan them again and again
    # (over a third of a large plant's time) and has nothing to free.
    gc.disable()
    sys.setrecursionlimit(RECURSION_LIMIT)
    try:
        request = json.load(sys.stdin)
    except json.JSONDecodeError as exc:
        sys.exit(f"vsc_bridge: the request is not valid JSON: {exc}")
    try:
        response = respond(request)
    except BridgeError as exc:
        sys.exit(f"vsc_bridge: {exc}")
    sys.stdout.write(json.dumps(response, separators=(",", ":")) + "\n")


if __name__ == "__main__":
    main()
