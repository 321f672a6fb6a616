"""M and F of URDF robots (CRBA and RNEA in vsc_bridge.Plant.robot) against Lagrange's
equations of the links' energies, the derivation the bridge used before, kept here
only as the witness.

The robots are the three of tests/urdf, read by a small reader of this file's own
(the Rust side's reader is codegen/src/urdf.rs): any tree is as good a witness, so the
two need not agree on anything but the URDF conventions.
"""

import math
import pathlib
import unittest
import xml.etree.ElementTree as ElementTree

import casadi as ca
import numpy as np

import vsc_bridge

URDFS = pathlib.Path(__file__).resolve().parents[2] / "tests" / "urdf"
GRAVITY = [0.0, 0.0, -9.81]


def rpy(values):
    """R = Rz(yaw) Ry(pitch) Rx(roll) of a URDF `rpy` attribute."""
    roll, pitch, yaw = (float(v) for v in values.split())
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    return np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]) @ np.array(
        [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]) @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])


def origin(element):
    """(rotation, translation) of an element's `<origin>` (identity when absent)."""
    tag = element.find("origin")
    if tag is None:
        return np.eye(3), np.zeros(3)
    return rpy(tag.get("rpy", "0 0 0")), np.array([float(v) for v in tag.get("xyz", "0 0 0").split()])


def robot(path):
    """The request's `robot` bodies (docs/BRIDGE.md) of a URDF, root first and depth
    first with each link's child joints in file order, and the coordinates (the
    movable joints in that order)."""
    root = ElementTree.parse(path).getroot()
    links = {link.get("name"): link for link in root.findall("link")}
    joints = root.findall("joint")
    children = {joint.find("child").get("link") for joint in joints}
    bodies, coordinates = [], []

    def visit(name, parent, joint):
        link = links[name]
        kind = "fixed" if joint is None else joint.get("type")
        rotation, translation = (np.eye(3), np.zeros(3)) if joint is None else origin(joint)
        axis_tag = None if joint is None else joint.find("axis")
        axis = np.array([1.0, 0.0, 0.0] if axis_tag is None else [float(v) for v in axis_tag.get("xyz").split()])
        body = {"name": name, "parent": parent, "rotation": rotation.tolist(), "translation": translation.tolist(),
                "axis": (axis / np.linalg.norm(axis)).tolist(), "mass": None, "com": [0.0] * 3,
                "inertia": [[0.0] * 3] * 3}
        if kind == "fixed":
            body["joint"] = {"type": "fixed"}
        else:
            body["joint"] = {"type": "prismatic" if kind == "prismatic" else "revolute",
                             "coordinate": len(coordinates)}
            coordinates.append(joint.get("name"))
        inertial = link.find("inertial")
        if inertial is not None:
            frame, com = origin(inertial)
            tag = inertial.find("inertia")
            i = {k: float(tag.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            tensor = np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]],
                               [i["ixz"], i["iyz"], i["izz"]]])
            body.update(mass=f"{name}_mass", com=com.tolist(), inertia=(frame @ tensor @ frame.T).tolist(),
                        nominal=float(inertial.find("mass").get("value")))
        index = len(bodies)
        bodies.append(body)
        for child in joints:
            if child.find("parent").get("link") == name:
                visit(child.find("child").get("link"), index, child)

    visit(next(name for name in links if name not in children), None, None)
    return bodies, coordinates


def request(path):
    """A request for the robot of `path`: its tool's height as the constraint and a
    damping force on the first coordinate that reads a link's frame."""
    bodies, coordinates = robot(path)
    parameters = [{"name": b["mass"], "nominal": b.pop("nominal")} for b in bodies if b["mass"] is not None]
    velocities = [f"d{name}" for name in coordinates]
    nodes = [{"var": "tool.z"}, {"var": velocities[0]}, {"op": "mul", "args": [0, 1]}, {"lit": 0.0}]
    return {
        "protocol": vsc_bridge.PROTOCOL, "name": path.stem, "coordinates": coordinates, "velocities": velocities,
        "parameters": parameters, "nodes": nodes, "constraint": [0], "tangent": None, "functions": [],
        "dynamics": {"robot": bodies, "gravity": GRAVITY, "forces": [2] + [3] * (len(coordinates) - 1)},
    }


def lagrange(plant, req):
    """(M, F) of the links' energies by Lagrange's equations, as the bridge derived them
    before CRBA and RNEA: T = sum 1/2 m |v_c|^2 + 1/2 omega^T I omega with the
    velocities by differentiating the frames along q', V = -sum m g . c, M = d2T/dq'2,
    F = (d2T/dq'dq) q' - dT/dq + dV/dq - Q."""
    symbols = {name: plant.groups["p"][k] for k, name in enumerate(p["name"] for p in req["parameters"])}
    kinetic, potential, frames = ca.SX(0), ca.SX(0), []
    for b in req["dynamics"]["robot"]:
        rotation, translation = (ca.SX.eye(3), ca.SX.zeros(3, 1)) if b["parent"] is None else frames[b["parent"]]
        translation = translation + ca.mtimes(rotation, ca.DM(b["translation"]))
        rotation = ca.mtimes(rotation, ca.DM(b["rotation"]))
        joint = b["joint"]
        if joint["type"] == "revolute":
            x, y, z = b["axis"]
            k = ca.DM([[0, -z, y], [z, 0, -x], [-y, x, 0]])
            angle = plant.q[joint["coordinate"]]
            rotation = ca.mtimes(rotation, ca.DM.eye(3) + ca.sin(angle) * k + (1 - ca.cos(angle)) * ca.mtimes(k, k))
        elif joint["type"] == "prismatic":
            translation = translation + ca.mtimes(rotation, ca.DM(b["axis"])) * plant.q[joint["coordinate"]]
        frames.append((rotation, translation))
        if b["mass"] is None:
            continue
        mass = symbols[b["mass"]]
        com = translation + ca.mtimes(rotation, ca.DM(b["com"]))
        com_velocity = ca.jtimes(com, plant.q, plant.qd)
        spin = ca.mtimes(rotation.T, ca.reshape(ca.jtimes(ca.vec(rotation), plant.q, plant.qd), 3, 3))
        omega = ca.vertcat(spin[2, 1], spin[0, 2], spin[1, 0])
        kinetic += 0.5 * mass * ca.dot(com_velocity, com_velocity)
        kinetic += 0.5 * ca.dot(omega, ca.mtimes(ca.DM(b["inertia"]), omega))
        potential -= mass * ca.dot(ca.DM(req["dynamics"]["gravity"]), com)
    tool_z = frames[[b["name"] for b in req["dynamics"]["robot"]].index("tool")][1][2]
    forces = ca.vertcat(tool_z * plant.qd[0], ca.SX.zeros(plant.n - 1, 1))
    momentum = ca.gradient(kinetic, plant.qd)
    mass_matrix = ca.jacobian(momentum, plant.qd)
    bias = (ca.jtimes(momentum, plant.q, plant.qd) - ca.gradient(kinetic, plant.q)
            + ca.gradient(potential, plant.q) - forces)
    return mass_matrix, bias


class UrdfDynamics(unittest.TestCase):
    def test_crba_and_rnea_equal_lagrange(self):
        rng = np.random.default_rng(11)
        for path in sorted(URDFS.glob("*.urdf")):
            with self.subTest(robot=path.stem):
                req = request(path)
                plant = vsc_bridge.Plant(req)
                self.assertIsNone(plant.M_of_velocity)
                witness = lagrange(plant, req)
                inputs = [plant.q, plant.qd, plant.groups["p"]]
                derived = ca.Function("derived", inputs, [plant.M, plant.F])
                expected = ca.Function("expected", inputs, list(witness))
                for _ in range(20):
                    q, qd = rng.uniform(-2, 2, plant.n), rng.uniform(-2, 2, plant.n)
                    p = np.array(plant.nominal) * rng.uniform(0.5, 1.5, len(plant.nominal))
                    m, f = (np.array(v) for v in derived(q, qd, p))
                    m_ref, f_ref = (np.array(v) for v in expected(q, qd, p))
                    np.testing.assert_array_equal(m, m.T)
                    np.testing.assert_allclose(m, m_ref, rtol=0, atol=1e-13 * np.max(np.abs(m_ref)))
                    np.testing.assert_allclose(f, f_ref, rtol=0, atol=1e-13 * (1 + np.max(np.abs(f_ref))))
                self.assertEqual(vsc_bridge.Diagnostics(plant).run(), [])

    def test_massless_bodies_move_nothing(self):
        req = request(URDFS / "arm6.urdf")
        bodies = req["dynamics"]["robot"]
        flange = next(b for b in bodies if b["name"] == "flange")
        flange["mass"] = None
        req["parameters"] = [p for p in req["parameters"] if p["name"] != "flange_mass"]
        plant = vsc_bridge.Plant(req)
        # flange_roll turns only the massless flange: its row and column of M are zero.
        k = flange["joint"]["coordinate"]
        m = ca.Function("m", [plant.q, plant.groups["p"]], [plant.M])(np.linspace(-1, 1, plant.n), plant.nominal)
        self.assertTrue(np.all(np.array(m)[k] == 0))
        self.assertEqual([d["message"].split(":")[0] for d in vsc_bridge.Diagnostics(plant).run()],
                         ["the inertia \u2202\u00b2T/\u2202q'\u00b2 of `urdf` is not positive definite"])


if __name__ == "__main__":
    unittest.main()
