#!/usr/bin/env python3
"""Writes simplan's bundled robots: problems/robots/NAME/NAME.urdf and NAME.yaml.

    python3 problems/robots/generate_robots.py            # writes all robots, prints a summary
    python3 problems/robots/generate_robots.py --check    # checks only, writes nothing

Standard library only and deterministic: the same script always writes the same bytes.

Robots (they mimic the robots of Noda et al., JSK, University of Tokyo; the vertex counts are the
paper's Fig. 2):
  humanoid32  life-size humanoid like RHP4B   32 revolute joints, ~1.7 m, ~90 kg,  1322 vertices
  biped12     legs-only biped like CHIDORI    12 revolute joints, ~1.3 m, ~55 kg,   642 vertices
  humanoid33  tall heavy humanoid like JAXON  33 revolute joints, ~1.9 m, ~130 kg, 1799 vertices

Frames: x forward, y left, z up; at q = 0 the robot stands straight with the arms hanging. The root
link is `pelvis` (the simulator adds the floating base). All pitch joints turn about +y, roll about
+x, yaw about +z, on both sides; so mirroring left <-> right maps pitch with +1, roll and yaw with -1.

Every link's inertia is computed from solid primitives (its collision primitives, or for links
without collision geometry a stand-in shape for the actuator) carrying the link's target mass at a
uniform density, combined with the parallel-axis theorem about the link's centre of mass.

The script checks, and fails (exit 1) when a check fails:
  - the contact vertex count (simplan's primitive sampling rules, below) within 5 % of the target;
  - joint counts, positive masses, valid inertias, limits containing the postures;
  - in `stand`: soles flat and lowest; in `kneel`: knee pads and toes on the ground and lowest,
    the rest of the legs clear, hands clear, centre of mass over the support;
  - no overlap between the convex hulls of non-adjacent bodies at q = 0, `stand` and `kneel`;
  - the URDF parses as XML and every overlay pattern matches something.
"""
import fnmatch
import math
import os
import sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))

# ----------------------------------------------------------------------------------------------
# Vertex counts: simplan's sampling of primitives with spacing h (exact rules).


def cl(x):
    return math.ceil(x - 1e-9)


def count_box(size, h):
    n = [max(1, cl(s / h)) for s in size]
    return (n[0] + 1) * (n[1] + 1) * (n[2] + 1) - (n[0] - 1) * (n[1] - 1) * (n[2] - 1)


def count_sphere(r, h):
    if r < h / 2:
        return 1
    return max(12, cl(4 * math.pi * r * r / (h * h)))


def count_cylinder(r, length, h):
    n_a = max(8, cl(2 * math.pi * r / h))
    n_l = max(1, cl(length / h))
    n_r = max(1, cl(r / h))
    cap = 1 + sum(max(6, cl(2 * math.pi * r * m / (n_r * h))) for m in range(1, n_r))
    return (n_l + 1) * n_a + 2 * cap


# ----------------------------------------------------------------------------------------------
# Small 3-D linear algebra on tuples / lists.


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def norm(a):
    return math.sqrt(dot(a, a))


def matmul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def matvec(A, v):
    return (dot(A[0], v), dot(A[1], v), dot(A[2], v))


def transpose(A):
    return [[A[j][i] for j in range(3)] for i in range(3)]


def eye():
    return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def rot_axis(axis, q):
    """Rotation by q about a unit axis (Rodrigues)."""
    x, y, z = axis
    c, s = math.cos(q), math.sin(q)
    C = 1 - c
    return [[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]


def rpy_matrix(rpy):
    """URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    return matmul(rot_axis((0, 0, 1), y), matmul(rot_axis((0, 1, 0), p), rot_axis((1, 0, 0), r)))


class Pose:
    def __init__(self, R=None, p=(0.0, 0.0, 0.0)):
        self.R = R if R is not None else eye()
        self.p = tuple(p)

    def __mul__(self, other):
        return Pose(matmul(self.R, other.R), add(self.p, matvec(self.R, other.p)))

    def apply(self, v):
        return add(self.p, matvec(self.R, v))


# ----------------------------------------------------------------------------------------------
# Robot description.


class Prim:
    """A URDF primitive in its link's frame: box (sx, sy, sz), sphere (r,), cylinder (r, length)."""

    def __init__(self, kind, dims, xyz=(0, 0, 0), rpy=(0, 0, 0)):
        assert kind in ("box", "sphere", "cylinder")
        self.kind, self.dims, self.xyz, self.rpy = kind, tuple(dims), tuple(xyz), tuple(rpy)
        self.R = rpy_matrix(self.rpy)

    def volume(self):
        if self.kind == "box":
            return self.dims[0] * self.dims[1] * self.dims[2]
        if self.kind == "sphere":
            return 4.0 / 3.0 * math.pi * self.dims[0] ** 3
        r, length = self.dims
        return math.pi * r * r * length

    def unit_inertia(self):
        """Inertia of unit mass about the primitive's centre, in its own frame (diagonal)."""
        if self.kind == "box":
            a, b, c = self.dims
            return ((b * b + c * c) / 12, (a * a + c * c) / 12, (a * a + b * b) / 12)
        if self.kind == "sphere":
            r = self.dims[0]
            return (0.4 * r * r,) * 3
        r, length = self.dims
        t = (3 * r * r + length * length) / 12
        return (t, t, r * r / 2)

    def vertex_count(self, h):
        if self.kind == "box":
            return count_box(self.dims, h)
        if self.kind == "sphere":
            return count_sphere(self.dims[0], h)
        return count_cylinder(self.dims[0], self.dims[1], h)

    def support(self, pose, d):
        """Farthest point of the solid, placed at world `pose` (of its link), along world direction d."""
        R = matmul(pose.R, self.R)
        c = pose.apply(self.xyz)
        if self.kind == "box":
            dl = matvec(transpose(R), d)
            local = tuple((s / 2 if x >= 0 else -s / 2) for s, x in zip(self.dims, dl))
            return add(c, matvec(R, local))
        if self.kind == "sphere":
            n = norm(d)
            return add(c, scale(d, self.dims[0] / n)) if n > 0 else c
        r, length = self.dims
        a = (R[0][2], R[1][2], R[2][2])
        da = dot(a, d)
        p = add(c, scale(a, (length / 2) if da >= 0 else (-length / 2)))
        radial = sub(d, scale(a, da))
        nr = norm(radial)
        return add(p, scale(radial, r / nr)) if nr > 1e-12 else p


class Link:
    def __init__(self, name, mass, prims=(), mass_prims=None, color="grey"):
        self.name, self.mass, self.prims, self.color = name, mass, list(prims), color
        self.mass_prims = list(mass_prims) if mass_prims is not None else list(prims)
        assert self.mass_prims, name + ": no primitive to compute the inertia from"

    def inertial(self):
        """(mass, com, 3x3 inertia about com in the link frame) of the mass primitives."""
        vol = sum(p.volume() for p in self.mass_prims)
        parts = [(self.mass * p.volume() / vol, p) for p in self.mass_prims]
        com = (0.0, 0.0, 0.0)
        for m, p in parts:
            com = add(com, scale(p.xyz, m / self.mass))
        inertia = [[0.0] * 3 for _ in range(3)]
        for m, p in parts:
            d = p.unit_inertia()
            local = [[m * d[i] if i == j else 0.0 for j in range(3)] for i in range(3)]
            rotated = matmul(p.R, matmul(local, transpose(p.R)))
            r = sub(p.xyz, com)
            rr = dot(r, r)
            for i in range(3):
                for j in range(3):
                    inertia[i][j] += rotated[i][j] + m * ((rr if i == j else 0.0) - r[i] * r[j])
        return self.mass, com, inertia


class Joint:
    def __init__(self, name, kind, parent, child, xyz, axis=None, limit=None):
        self.name, self.kind, self.parent, self.child = name, kind, parent, child
        self.xyz, self.axis = tuple(xyz), axis
        self.lower, self.upper, self.effort, self.velocity = limit if limit else (0, 0, 0, 0)

    def motion(self, q):
        if self.kind == "fixed":
            return Pose(p=self.xyz)
        return Pose(rot_axis(self.axis, q), self.xyz)


AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
SUFFIX_AXIS = {"r": "x", "p": "y", "y": "z"}  # joint-name suffix (roll, pitch, yaw) -> axis


class Robot:
    def __init__(self, name):
        self.name = name
        self.links, self.joints = [], []
        self.link_by_name, self.joint_by_name = {}, {}
        self.gains, self.postures = [], {}
        self.spacing, self.link_spacing = None, {}
        self.target_vertices = None
        self.height_range = self.mass_range = None
        self.target_joints = None

    def link(self, *args, **kwargs):
        link = Link(*args, **kwargs)
        assert link.name not in self.link_by_name, link.name
        self.links.append(link)
        self.link_by_name[link.name] = link
        return link

    def revolute(self, name, parent, child, xyz, axis, limits, effort, velocity, side=1):
        """`limits` are those of the left (or central) joint; a right roll/yaw joint gets them
        mirrored (-upper, -lower) since it turns about the same axis direction."""
        lower, upper = limits
        if side < 0 and axis in "xz":
            lower, upper = -upper, -lower
        self._add(Joint(name, "revolute", parent, child, xyz, AXES[axis],
                        (lower, upper, effort, velocity)))

    def fixed(self, name, parent, child, xyz):
        self._add(Joint(name, "fixed", parent, child, xyz))

    def _add(self, joint):
        assert joint.name not in self.joint_by_name, joint.name
        assert joint.parent in self.link_by_name and joint.child in self.link_by_name, joint.name
        self.joints.append(joint)
        self.joint_by_name[joint.name] = joint

    def revolute_joints(self):
        return [j for j in self.joints if j.kind == "revolute"]


# ----------------------------------------------------------------------------------------------
# Body parts. `P` holds a robot's dimensions [m], masses [kg], limits [rad], efforts [N m],
# velocities [rad/s]. `s` is +1 for the left side, -1 for the right one.

SIDES = (("l", 1), ("r", -1))


def cyl_y(r, length, xyz=(0, 0, 0)):
    """Cylinder with its axis along y (roll the z axis onto y)."""
    return Prim("cylinder", (r, length), xyz, (math.pi / 2, 0, 0))


def cyl_x(r, length, xyz=(0, 0, 0)):
    """Cylinder with its axis along x (pitch the z axis onto x)."""
    return Prim("cylinder", (r, length), xyz, (0, math.pi / 2, 0))


def build_pelvis(rb, P):
    sx, sy, sz = P["pelvis_box"]
    rb.link("pelvis", P["m_pelvis"], [Prim("box", (sx, sy, sz), (P["pelvis_box_x"], 0, P["pelvis_box_z"]))],
            color="dark")


def build_leg(rb, P, side, s):
    n = side + "_"
    hw, hz, drop = P["hip_width"], P["hip_z"], P["hip_yaw_drop"]
    th, sh, ah = P["thigh"], P["shank"], P["ankle_height"]
    v, e = P["v_leg"], P["effort"]
    lim = P["limits"]
    # hip yaw: actuator stand-in only (no collision geometry, inside the pelvis / hip housing)
    rb.link(n + "hip_y_link", P["m_hip_y"], [], [Prim("cylinder", (0.045, drop), (0, 0, -drop / 2))])
    rb.revolute(n + "hip_y", "pelvis", n + "hip_y_link", (0, s * hw, hz), "z", lim["hip_y"], e["hip_y"], v, s)
    # hip roll: the hip actuator housing, a cylinder along x around the hip centre
    hr = P["hip_housing"]
    rb.link(n + "hip_r_link", P["m_hip_r"], [cyl_x(hr[0], hr[1])])
    rb.revolute(n + "hip_r", n + "hip_y_link", n + "hip_r_link", (0, 0, -drop), "x", lim["hip_r"], e["hip_r"], v, s)
    # hip pitch: thigh
    tb = P["thigh_box"]
    gap_t = P["thigh_gap"]
    rb.link(n + "thigh", P["m_thigh"],
            [Prim("box", (tb[0], tb[1], th - gap_t[0] - gap_t[1]), (tb[2], 0, -(gap_t[0] + th - gap_t[1]) / 2))])
    rb.revolute(n + "hip_p", n + "hip_r_link", n + "thigh", (0, 0, 0), "y", lim["hip_p"], e["hip_p"], v, s)
    # knee pitch: shank with the knee actuator housing (cylinder along y around the knee axis)
    kh = P["knee_housing"]
    sb = P["shank_box"]
    gap_s = P["shank_gap"]
    rb.link(n + "shank", P["m_shank"],
            [cyl_y(kh[0], kh[1]),
             Prim("box", (sb[0], sb[1], sh - gap_s[0] - gap_s[1]), (sb[2], 0, -(gap_s[0] + sh - gap_s[1]) / 2))])
    rb.revolute(n + "knee_p", n + "thigh", n + "shank", (0, 0, -th), "y", lim["knee_p"], e["knee_p"], v, s)
    # knee pad: a sphere on its own link, fixed to the shank in front of (and just below) the knee
    pr, px, pz = P["knee_pad"]
    rb.link(n + "knee_pad", P["m_knee_pad"], [Prim("sphere", (pr,))], color="orange")
    rb.fixed(n + "knee_pad_joint", n + "shank", n + "knee_pad", (px, 0, pz))
    # ankle pitch: the ankle actuator (cylinder along y around the ankle axis)
    ak = P["ankle_housing"]
    rb.link(n + "ankle_p_link", P["m_ankle_p"], [cyl_y(ak[0], ak[1])])
    rb.revolute(n + "ankle_p", n + "shank", n + "ankle_p_link", (0, 0, -sh), "y", lim["ankle_p"], e["ankle_p"], v, s)
    # ankle roll: foot, a box sole whose bottom is `ankle_height` below the ankle axes
    fl, fw, ft, fx = P["foot"]
    rb.link(n + "foot", P["m_foot"], [Prim("box", (fl, fw, ft), (fx, 0, -ah + ft / 2))], color="dark")
    rb.revolute(n + "ankle_r", n + "ankle_p_link", n + "foot", (0, 0, 0), "x", lim["ankle_r"], e["ankle_r"], v, s)


def build_torso(rb, P):
    """Waist joints (yaw, pitch[, roll]) from the pelvis to the chest, neck and head on top."""
    lim, e, v = P["limits"], P["effort"], P["v_torso"]
    names = P["torso_joints"]  # e.g. ["torso_y", "torso_p"]
    parent = "pelvis"
    for i, jn in enumerate(names):
        last = i == len(names) - 1
        child = "chest" if last else jn + "_link"
        if last:
            cb = P["chest_box"]
            prims = [Prim("box", cb[:3], (cb[3], 0, cb[4]))]
            if "backpack" in P:
                bp = P["backpack"]
                prims.append(Prim("box", bp[:3], (bp[3], 0, bp[4])))
            rb.link(child, P["m_chest"], prims, color="white")
        else:
            rb.link(child, P["m_torso_link"], [], [Prim("cylinder", (0.06, 0.06), (0, 0, 0))])
        rb.revolute(jn, parent, child, (0, 0, P["torso_z"]) if i == 0 else (0, 0, 0), SUFFIX_AXIS[jn[-1]],
                    lim[jn], e["torso"], v)
        parent = child
    # neck yaw: a neck cylinder; neck pitch: head box
    nr, nl = P["neck"]
    rb.link("neck_y_link", P["m_neck"], [Prim("cylinder", (nr, nl), (0, 0, nl / 2))])
    rb.revolute("neck_y", "chest", "neck_y_link", (0, 0, P["neck_z"]), "z", lim["neck_y"], e["neck"], P["v_arm"])
    hb = P["head_box"]
    rb.link("head", P["m_head"], [Prim("box", hb[:3], (hb[3], 0, hb[4]))], color="white")
    rb.revolute("neck_p", "neck_y_link", "head", (0, 0, nl), "y", lim["neck_p"], e["neck"], P["v_arm"])


def build_arm(rb, P, side, s):
    n = side + "_"
    lim, e, v = P["limits"], P["effort"], P["v_arm"]
    cy, cz, so = P["collar_y"], P["collar_z"], P["shoulder_offset"]
    ua, fa = P["upper_arm"], P["forearm"]
    # collar yaw (JAXON's LARM_JOINT0): the shoulder block reaching out of the chest
    cb = P["collar_box"]
    rb.link(n + "collar", P["m_collar"], [Prim("box", cb[:3], (0, s * cb[3], cb[4]))])
    rb.revolute(n + "collar_y", "chest", n + "collar", (0, s * cy, cz), "z", lim["collar_y"], e["collar"], v, s)
    # shoulder pitch: actuator stand-in; shoulder roll: the round shoulder (deltoid) sphere
    rb.link(n + "shoulder_p_link", P["m_shoulder_p"], [], [cyl_y(0.045, 0.08)])
    rb.revolute(n + "shoulder_p", n + "collar", n + "shoulder_p_link", (0, s * so, 0), "y",
                lim["shoulder_p"], e["shoulder"], v, s)
    rb.link(n + "shoulder_r_link", P["m_shoulder_r"], [Prim("sphere", (P["shoulder_sphere"],))])
    rb.revolute(n + "shoulder_r", n + "shoulder_p_link", n + "shoulder_r_link", (0, 0, 0), "x",
                lim["shoulder_r"], e["shoulder"], v, s)
    # shoulder yaw: upper arm
    ur, ug = P["upper_arm_cyl"]
    rb.link(n + "upper_arm", P["m_upper_arm"], [Prim("cylinder", (ur, ua - ug[0] - ug[1]), (0, 0, -(ug[0] + ua - ug[1]) / 2))])
    rb.revolute(n + "shoulder_y", n + "shoulder_r_link", n + "upper_arm", (0, 0, 0), "z",
                lim["shoulder_y"], e["shoulder"], v, s)
    # elbow pitch: elbow housing (cylinder along y) and forearm
    eh = P["elbow_housing"]
    fr, fg = P["forearm_cyl"]
    rb.link(n + "forearm", P["m_forearm"],
            [cyl_y(eh[0], eh[1]), Prim("cylinder", (fr, fa - fg[0] - fg[1]), (0, 0, -(fg[0] + fa - fg[1]) / 2))])
    rb.revolute(n + "elbow_p", n + "upper_arm", n + "forearm", (0, 0, -ua), "y", lim["elbow_p"], e["elbow"], v, s)
    # wrist yaw, roll: actuator stand-ins; wrist pitch: hand
    rb.link(n + "wrist_y_link", P["m_wrist_y"], [], [Prim("cylinder", (0.035, 0.05), (0, 0, 0.02))])
    rb.revolute(n + "wrist_y", n + "forearm", n + "wrist_y_link", (0, 0, -fa), "z", lim["wrist_y"], e["wrist"], v, s)
    rb.link(n + "wrist_r_link", P["m_wrist_r"], [], [cyl_x(0.03, 0.05)])
    rb.revolute(n + "wrist_r", n + "wrist_y_link", n + "wrist_r_link", (0, 0, 0), "x", lim["wrist_r"], e["wrist"], v, s)
    hb = P["hand_box"]
    rb.link(n + "hand", P["m_hand"], [Prim("box", hb[:3], (0, 0, hb[3]))], color="dark")
    rb.revolute(n + "wrist_p", n + "wrist_r_link", n + "hand", (0, 0, 0), "y", lim["wrist_p"], e["wrist"], v, s)


# ----------------------------------------------------------------------------------------------
# Robot parameters.

# Ranges of motion of the left (or central) joints [rad]. Signs: pitch +y (hip_p < 0 swings the
# thigh forward, knee_p > 0 bends the knee, ankle_p > 0 tips the toes down, shoulder_p < 0 raises the
# arm forward, elbow_p < 0 bends the elbow, torso_p / neck_p > 0 bend forward / look down);
# roll +x and yaw +z: > 0 moves the left limb outward (abduction, toes out).
LIMITS = {
    "hip_y": (-0.50, 0.80), "hip_r": (-0.45, 0.80), "hip_p": (-2.40, 0.70),
    "knee_p": (0.0, 2.45), "ankle_p": (-1.20, 1.05), "ankle_r": (-0.60, 0.60),
    "torso_y": (-1.00, 1.00), "torso_p": (-0.30, 1.20), "torso_r": (-0.40, 0.40),
    "neck_y": (-1.20, 1.20), "neck_p": (-0.50, 0.90),
    "collar_y": (-0.50, 0.50), "shoulder_p": (-3.00, 1.10), "shoulder_r": (-0.20, 2.70),
    "shoulder_y": (-1.80, 1.80), "elbow_p": (-2.50, 0.05),
    "wrist_y": (-1.80, 1.80), "wrist_r": (-0.80, 0.80), "wrist_p": (-1.20, 1.20),
}


def humanoid32_params():
    return {
        # legs
        "hip_width": 0.09, "hip_z": -0.03, "hip_yaw_drop": 0.07,
        "thigh": 0.37, "shank": 0.37, "ankle_height": 0.09,
        "hip_housing": (0.05, 0.12), "thigh_box": (0.14, 0.13, 0.0), "thigh_gap": (0.07, 0.06),
        "knee_housing": (0.055, 0.12), "shank_box": (0.12, 0.115, 0.0), "shank_gap": (0.07, 0.07),
        "knee_pad": (0.055, 0.045, -0.06),  # radius, x, z of the centre in the shank frame
        "ankle_housing": (0.04, 0.10),
        "foot": (0.24, 0.13, 0.035, 0.03),  # length, width, thickness, x of the centre
        # pelvis, torso, head
        "pelvis_box": (0.22, 0.30, 0.16), "pelvis_box_x": 0.0, "pelvis_box_z": 0.02,
        "torso_joints": ["torso_y", "torso_p"], "torso_z": 0.08,
        "chest_box": (0.24, 0.32, 0.38, 0.0, 0.23),  # size, x, z (from the last waist joint)
        "neck_z": 0.43, "neck": (0.04, 0.06), "head_box": (0.20, 0.17, 0.19, 0.01, 0.105),
        # arms
        "collar_y": 0.10, "collar_z": 0.36, "collar_box": (0.12, 0.10, 0.11, 0.06, 0.0),
        "shoulder_offset": 0.14, "shoulder_sphere": 0.06,
        "upper_arm": 0.28, "upper_arm_cyl": (0.05, (0.07, 0.05)),
        "elbow_housing": (0.045, 0.10), "forearm": 0.26, "forearm_cyl": (0.04, (0.05, 0.04)),
        "hand_box": (0.09, 0.05, 0.15, -0.10),
        # masses [kg]
        "m_pelvis": 10.0, "m_hip_y": 1.5, "m_hip_r": 2.5, "m_thigh": 7.0, "m_shank": 5.0,
        "m_knee_pad": 0.3, "m_ankle_p": 1.2, "m_foot": 2.0,
        "m_torso_link": 1.5, "m_chest": 20.0, "m_neck": 0.5, "m_head": 3.5,
        "m_collar": 1.5, "m_shoulder_p": 1.2, "m_shoulder_r": 1.2, "m_upper_arm": 2.5,
        "m_forearm": 1.8, "m_wrist_y": 0.5, "m_wrist_r": 0.4, "m_hand": 0.6,
        # actuators
        "limits": LIMITS,
        "effort": {"hip_y": 200, "hip_r": 300, "hip_p": 350, "knee_p": 350, "ankle_p": 250,
                   "ankle_r": 180, "torso": 250, "neck": 30, "collar": 120, "shoulder": 120,
                   "elbow": 100, "wrist": 50},
        "v_leg": 7.0, "v_torso": 6.0, "v_arm": 8.0,
    }


def humanoid33_params():
    P = humanoid32_params()
    P.update({
        "hip_width": 0.10, "hip_z": -0.03, "hip_yaw_drop": 0.08,
        "thigh": 0.40, "shank": 0.40, "ankle_height": 0.10,
        "hip_housing": (0.06, 0.14), "thigh_box": (0.16, 0.15, 0.0), "thigh_gap": (0.08, 0.07),
        "knee_housing": (0.065, 0.14), "shank_box": (0.14, 0.13, 0.0), "shank_gap": (0.08, 0.08),
        "knee_pad": (0.065, 0.05, -0.07),
        "ankle_housing": (0.05, 0.12),
        "foot": (0.27, 0.15, 0.04, 0.035),
        "pelvis_box": (0.26, 0.34, 0.18), "pelvis_box_x": 0.0, "pelvis_box_z": 0.02,
        "torso_joints": ["torso_y", "torso_p", "torso_r"], "torso_z": 0.09,
        "chest_box": (0.28, 0.38, 0.44, 0.0, 0.27),
        "backpack": (0.10, 0.28, 0.30, -0.19, 0.27),
        "neck_z": 0.50, "neck": (0.045, 0.06), "head_box": (0.22, 0.19, 0.22, 0.01, 0.13),
        "collar_y": 0.12, "collar_z": 0.42, "collar_box": (0.14, 0.11, 0.12, 0.065, 0.0),
        "shoulder_offset": 0.16, "shoulder_sphere": 0.065,
        "upper_arm": 0.31, "upper_arm_cyl": (0.055, (0.075, 0.055)),
        "elbow_housing": (0.05, 0.11), "forearm": 0.29, "forearm_cyl": (0.045, (0.055, 0.045)),
        "hand_box": (0.10, 0.055, 0.17, -0.11),
        "m_pelvis": 14.0, "m_hip_y": 2.0, "m_hip_r": 3.5, "m_thigh": 9.0, "m_shank": 7.0,
        "m_knee_pad": 0.4, "m_ankle_p": 1.5, "m_foot": 3.0,
        "m_torso_link": 2.0, "m_chest": 30.0, "m_neck": 0.6, "m_head": 4.0,
        "m_collar": 2.0, "m_shoulder_p": 1.5, "m_shoulder_r": 1.8, "m_upper_arm": 3.0,
        "m_forearm": 2.3, "m_wrist_y": 0.6, "m_wrist_r": 0.5, "m_hand": 0.8,
        "effort": {"hip_y": 250, "hip_r": 400, "hip_p": 400, "knee_p": 400, "ankle_p": 300,
                   "ankle_r": 220, "torso": 350, "neck": 40, "collar": 150, "shoulder": 150,
                   "elbow": 120, "wrist": 60},
        "v_leg": 6.0, "v_torso": 5.0, "v_arm": 7.0,
    })
    return P


def biped12_params():
    P = humanoid32_params()
    P.update({
        "hip_width": 0.09, "hip_z": -0.05, "hip_yaw_drop": 0.07,
        "thigh": 0.36, "shank": 0.36, "ankle_height": 0.085,
        "foot": (0.23, 0.13, 0.035, 0.03),
        # the pelvis is the whole upper body: a block carrying the electronics and batteries
        "pelvis_box": (0.24, 0.30, 0.34), "pelvis_box_x": -0.01, "pelvis_box_z": 0.15,
        "knee_pad": (0.05, 0.045, -0.06),
        "m_pelvis": 20.0, "m_hip_y": 1.5, "m_hip_r": 2.5, "m_thigh": 6.0, "m_shank": 4.5,
        "m_knee_pad": 0.25, "m_ankle_p": 1.0, "m_foot": 1.8,
        "effort": {"hip_y": 150, "hip_r": 250, "hip_p": 300, "knee_p": 300, "ankle_p": 200,
                   "ankle_r": 150},
        "v_leg": 8.0,
    })
    return P


# Overlay joint settings: (pattern, armature [kg m^2], damping [N m s/rad], kp [N m/rad], kd [N m s/rad]).
# Armature is the reflected rotor inertia (rotor inertia x gear ratio^2) of a life-size robot's
# harmonic-drive joints. kd is about kp/15 on legs and waist: with kp/50 the whole body sways on its
# ankles with a damping ratio under 0.1 (two ankles at 4000 N m/rad against m g h = 830 N m/rad and
# m h^2 = 76 kg m^2), which a position-controlled robot standing still does not do. The simulator's
# PD terms are implicit, so such damping is stable at 1 ms.
LEG_GAINS = [
    ("*_hip_y", 0.30, 1.0, 3000, 200),
    ("*_hip_r", 0.50, 1.0, 5000, 330),
    ("*_hip_p", 0.50, 1.0, 5000, 330),
    ("*_knee_p", 0.60, 1.5, 6000, 400),
    ("*_ankle_p", 0.40, 1.0, 4000, 270),
    ("*_ankle_r", 0.30, 1.0, 3000, 200),
]
UPPER_GAINS = [
    ("torso_*", 0.40, 1.0, 4000, 270),
    ("neck_*", 0.02, 0.5, 200, 10),
    ("*_collar_y", 0.15, 0.5, 1000, 50),
    ("*_shoulder_?", 0.15, 0.5, 1000, 50),
    ("*_elbow_p", 0.10, 0.5, 800, 40),
    ("*_wrist_?", 0.02, 0.5, 200, 10),
]
DEFAULT_GAINS = (0.05, 0.5, 1000, 50)


def make_robot(name):
    rb = Robot(name)
    if name == "humanoid32":
        P = humanoid32_params()
        rb.spacing, rb.link_spacing = 0.064, {"*_knee_pad": 0.019}
        rb.target_vertices, rb.target_joints = 1322, 32
        rb.height_range, rb.mass_range = (1.60, 1.80), (80, 100)
    elif name == "humanoid33":
        P = humanoid33_params()
        rb.spacing, rb.link_spacing = 0.063, {"*_knee_pad": 0.019}
        rb.target_vertices, rb.target_joints = 1799, 33
        rb.height_range, rb.mass_range = (1.80, 2.00), (120, 150)
    elif name == "biped12":
        P = biped12_params()
        rb.spacing, rb.link_spacing = 0.075, {"*_knee_pad": 0.02}
        rb.target_vertices, rb.target_joints = 642, 12
        rb.height_range, rb.mass_range = (1.20, 1.40), (40, 60)
    else:
        raise ValueError(name)
    rb.P = P
    build_pelvis(rb, P)
    for side, s in SIDES:
        build_leg(rb, P, side, s)
    upper = name != "biped12"
    if upper:
        build_torso(rb, P)
        for side, s in SIDES:
            build_arm(rb, P, side, s)
    rb.gains = LEG_GAINS + (UPPER_GAINS if upper else [])
    rb.postures["stand"] = stand_posture(rb)
    rb.postures["kneel"] = kneel_posture(rb)
    return rb


# ----------------------------------------------------------------------------------------------
# Kinematics and geometric checks.


class Kin:
    """Forward kinematics of the link tree with the root (pelvis) at the world origin, upright."""

    def __init__(self, rb):
        self.rb = rb
        self.children = {}
        for j in rb.joints:
            self.children.setdefault(j.parent, []).append(j)
        self.root = rb.links[0].name
        # bodies: fixed joints merge a link into its parent's body
        self.body_of = {self.root: self.root}
        self.parent_body = {self.root: None}
        stack = [self.root]
        while stack:
            ln = stack.pop()
            for j in self.children.get(ln, []):
                if j.kind == "fixed":
                    self.body_of[j.child] = self.body_of[ln]
                else:
                    self.body_of[j.child] = j.child
                    self.parent_body[j.child] = self.body_of[ln]
                stack.append(j.child)

    def poses(self, q):
        out = {self.root: Pose()}
        stack = [self.root]
        while stack:
            ln = stack.pop()
            for j in self.children.get(ln, []):
                out[j.child] = out[ln] * j.motion(q.get(j.name, 0.0))
                stack.append(j.child)
        return out

    def body_prims(self):
        """body -> [(link name, prim)]"""
        out = {}
        for link in self.rb.links:
            for p in link.prims:
                out.setdefault(self.body_of[link.name], []).append((link.name, p))
        return out

    def geometric_parent(self, body, bodies_with_geometry):
        b = self.parent_body[body]
        while b is not None and b not in bodies_with_geometry:
            b = self.parent_body[b]
        return b


def lowest(prim, pose):
    return prim.support(pose, (0, 0, -1))[2]


def highest(prim, pose):
    return prim.support(pose, (0, 0, 1))[2]


def ground_offset(rb, q, kin):
    """Height of the lowest collision point with the root at the origin (to put it on the ground)."""
    poses = kin.poses(q)
    return min(lowest(p, poses[l.name]) for l in rb.links for p in l.prims)


def hull_separation(prims_a, prims_b, poses, margin, iters=3000):
    """Lower bound on the distance between the convex hulls of two sets of placed primitives
    (Frank-Wolfe / Gilbert iteration on the Minkowski difference); <= 0 means they overlap."""
    def sup(prims, d):
        best, bv = None, -1e300
        for ln, p in prims:
            x = p.support(poses[ln], d)
            v = dot(x, d)
            if v > bv:
                best, bv = x, v
        return best

    def sup_diff(d):
        return sub(sup(prims_a, d), sup(prims_b, scale(d, -1)))

    x = sup_diff((1.0, 0.3, 0.1))
    lb = -1e300
    for _ in range(iters):
        nx = norm(x)
        if nx < 1e-6:
            return min(lb, 0.0) if lb > -1e300 else 0.0
        s = sup_diff(scale(x, -1))
        lb = max(lb, dot(x, s) / nx)
        if lb > margin or nx - lb < 1e-5:
            return lb
        d = sub(x, s)
        dd = dot(d, d)
        if dd < 1e-18:
            return lb
        t = min(1.0, max(0.0, dot(x, d) / dd))
        x = sub(x, scale(d, t))
    return lb


def self_collisions(rb, q, kin, margin=0.005):
    """Pairs of bodies, not adjacent in the tree of bodies that carry geometry, whose convex hulls
    are closer than `margin`."""
    poses = kin.poses(q)
    bp = kin.body_prims()
    bodies = list(bp)
    bad = []
    for i, a in enumerate(bodies):
        for b in bodies[i + 1:]:
            if kin.geometric_parent(a, bp) == b or kin.geometric_parent(b, bp) == a:
                continue
            d = hull_separation(bp[a], bp[b], poses, margin)
            if d < margin:
                bad.append((a, b, d))
    return bad


def com_world(rb, q, kin):
    poses = kin.poses(q)
    total, c = 0.0, (0.0, 0.0, 0.0)
    for link in rb.links:
        m, com, _ = link.inertial()
        c = add(c, scale(poses[link.name].apply(com), m))
        total += m
    return scale(c, 1 / total)


# ----------------------------------------------------------------------------------------------
# Postures.

STAND_KNEE = 0.25
KNEEL_HIP = -0.45      # thighs leaning a little forward: the hips sit behind the knees
KNEEL_SHIN_TILT = 0.05  # shins 0.05 rad above horizontal towards the feet


def arm_posture(rb, shoulder_p, shoulder_r, elbow_p):
    q = {}
    if "l_shoulder_p" in rb.joint_by_name:
        for side, s in SIDES:
            q[side + "_shoulder_p"] = shoulder_p
            q[side + "_shoulder_r"] = s * shoulder_r
            q[side + "_elbow_p"] = elbow_p
    return q


def stand_posture(rb):
    k = STAND_KNEE
    q = {}
    for side, _ in SIDES:
        q[side + "_hip_p"] = -k / 2
        q[side + "_knee_p"] = k
        q[side + "_ankle_p"] = -k / 2
    q.update(arm_posture(rb, 0.0, 0.15, -0.30))
    return q


def kneel_posture(rb):
    """Thighs near vertical, shins near horizontal resting on the knee pads, feet on the toes.
    The ankle is solved so that the toes touch the ground as low as the knee pads."""
    kin = Kin(rb)
    knee = math.pi / 2 + KNEEL_SHIN_TILT - KNEEL_HIP
    q = {}
    for side, _ in SIDES:
        q[side + "_hip_p"] = KNEEL_HIP
        q[side + "_knee_p"] = knee
    q.update(arm_posture(rb, -0.20, 0.15, -0.60))
    foot, pad = rb.link_by_name["l_foot"], rb.link_by_name["l_knee_pad"]

    def gap(a):
        qq = dict(q, l_ankle_p=a)
        poses = kin.poses(qq)
        return lowest(foot.prims[0], poses["l_foot"]) - lowest(pad.prims[0], poses["l_knee_pad"])

    # at cumulative pitch pi/2 the toes point straight down (lowest); plantar flexion beyond raises them
    lo = math.pi / 2 - (KNEEL_HIP + knee)
    hi = lo + 1.2
    assert gap(lo) < 0 < gap(hi), "kneel: cannot put the toes on the ground"
    for _ in range(60):
        mid = (lo + hi) / 2
        if gap(mid) < 0:
            lo = mid
        else:
            hi = mid
    a = round((lo + hi) / 2, 4)
    for side, _ in SIDES:
        q[side + "_ankle_p"] = a
    return {k: round(v, 4) for k, v in q.items()}


# ----------------------------------------------------------------------------------------------
# Checks.


class CheckError(Exception):
    pass


def require(cond, msg):
    if not cond:
        raise CheckError(msg)


def vertex_counts(rb):
    per_link = {}
    for link in rb.links:
        h = rb.spacing
        for pat, sp in rb.link_spacing.items():
            if fnmatch.fnmatchcase(link.name, pat):
                h = sp
        per_link[link.name] = sum(p.vertex_count(h) for p in link.prims)
    return per_link


def leg_links(rb, side):
    out = []
    for link in rb.links:
        n = link.name
        if n.startswith(side + "_") and any(n.startswith(side + "_" + w) for w in ("hip", "thigh", "knee", "shank", "ankle", "foot")):
            out.append(n)
    return out


def check_robot(rb):
    """Runs every check; returns a dict of summary numbers. Raises CheckError."""
    kin = Kin(rb)
    info = {}
    rev = rb.revolute_joints()
    require(len(rev) == rb.target_joints, "%d revolute joints, want %d" % (len(rev), rb.target_joints))
    require(rb.links[0].name == "pelvis", "root link must be the pelvis")
    children = [j.child for j in rb.joints]
    require(len(set(children)) == len(children) and rb.links[0].name not in children, "not a tree")

    # masses and inertias
    total = 0.0
    for link in rb.links:
        m, com, I = link.inertial()
        require(m > 0, link.name + ": mass")
        for i in range(3):
            for j in range(3):
                require(abs(I[i][j] - I[j][i]) < 1e-12, link.name + ": inertia not symmetric")
        d = [I[i][i] for i in range(3)]
        require(all(x > 0 for x in d), link.name + ": inertia diagonal")
        require(d[0] + d[1] >= d[2] and d[1] + d[2] >= d[0] and d[0] + d[2] >= d[1],
                link.name + ": triangle inequality")
        det2 = I[0][0] * I[1][1] - I[0][1] ** 2
        det3 = (I[0][0] * (I[1][1] * I[2][2] - I[1][2] * I[2][1]) - I[0][1] * (I[1][0] * I[2][2] - I[1][2] * I[2][0])
                + I[0][2] * (I[1][0] * I[2][1] - I[1][1] * I[2][0]))
        require(det2 > 0 and det3 > 0, link.name + ": inertia not positive definite")
        total += m
    info["mass"] = total
    require(rb.mass_range[0] <= total <= rb.mass_range[1], "total mass %.1f kg" % total)

    # vertices
    counts = vertex_counts(rb)
    nv = sum(counts.values())
    info["vertices"], info["per_link"] = nv, counts
    require(abs(nv - rb.target_vertices) <= 0.05 * rb.target_vertices,
            "%d vertices, target %d +-5%%" % (nv, rb.target_vertices))

    # postures within limits
    for pname, q in rb.postures.items():
        for jn, v in q.items():
            j = rb.joint_by_name.get(jn)
            require(j is not None and j.kind == "revolute", "%s: unknown joint %s" % (pname, jn))
            require(j.lower <= v <= j.upper, "%s: %s = %g outside [%g, %g]" % (pname, jn, v, j.lower, j.upper))

    # stand: soles flat and lowest, height
    q = rb.postures["stand"]
    poses = kin.poses(q)
    z0 = ground_offset(rb, q, kin)
    top = max(highest(p, poses[l.name]) for l in rb.links for p in l.prims)
    info["height"] = top - z0
    require(rb.height_range[0] <= info["height"] <= rb.height_range[1], "standing height %.3f" % info["height"])
    for side, _ in SIDES:
        foot = rb.link_by_name[side + "_foot"]
        R = poses[foot.name].R
        require(abs(R[2][2] - 1) < 1e-9, "stand: %s z axis not vertical" % foot.name)
        require(abs(lowest(foot.prims[0], poses[foot.name]) - z0) < 1e-9, "stand: %s sole not lowest" % foot.name)
    for link in rb.links:
        if link.name.endswith("_foot"):
            continue
        for p in link.prims:
            require(lowest(p, poses[link.name]) - z0 > 0.02, "stand: %s within 2 cm of the ground" % link.name)
    c = com_world(rb, q, kin)
    xs = [rb.link_by_name[s + "_foot"].prims[0] for s, _ in SIDES]
    lo_x = min(poses[s + "_foot"].apply(p.xyz)[0] - p.dims[0] / 2 for (s, _), p in zip(SIDES, xs))
    hi_x = max(poses[s + "_foot"].apply(p.xyz)[0] + p.dims[0] / 2 for (s, _), p in zip(SIDES, xs))
    require(lo_x + 0.02 < c[0] < hi_x - 0.02, "stand: centre of mass x %.3f not over the feet [%.3f, %.3f]" % (c[0], lo_x, hi_x))
    info["stand_com"] = (c[0], c[2] - z0)

    # kneel: pads (and toes) on the ground, the rest of the legs clear, hands clear, CoM over support
    q = rb.postures["kneel"]
    poses = kin.poses(q)
    z0 = ground_offset(rb, q, kin)
    contact_x = []
    for side, _ in SIDES:
        pad = rb.link_by_name[side + "_knee_pad"]
        zp = lowest(pad.prims[0], poses[pad.name]) - z0
        require(zp < 1e-3, "kneel: %s not on the ground (%.4f)" % (pad.name, zp))
        contact_x.append(pad.prims[0].support(poses[pad.name], (0, 0, -1))[0])
        foot = rb.link_by_name[side + "_foot"]
        zt = lowest(foot.prims[0], poses[foot.name]) - z0
        require(zt < 0.002, "kneel: %s toes not on the ground (%.4f)" % (foot.name, zt))
        contact_x.append(foot.prims[0].support(poses[foot.name], (0, 0, -1))[0])
        for ln in leg_links(rb, side):
            if ln in (pad.name, foot.name):
                continue
            for p in rb.link_by_name[ln].prims:
                require(lowest(p, poses[ln]) - z0 > 0.015, "kneel: %s within 1.5 cm of the ground" % ln)
    info["kneel_clearance"] = min(lowest(p, poses[ln]) - z0 for s, _ in SIDES for ln in leg_links(rb, s)
                                  if not ln.endswith(("_knee_pad", "_foot")) for p in rb.link_by_name[ln].prims)
    for link in rb.links:
        if link.name.endswith(("_hand", "_forearm")) or link.name in ("pelvis", "chest", "head"):
            for p in link.prims:
                require(lowest(p, poses[link.name]) - z0 > 0.05, "kneel: %s within 5 cm of the ground" % link.name)
    c = com_world(rb, q, kin)
    require(min(contact_x) + 0.03 < c[0] < max(contact_x) - 0.03,
            "kneel: centre of mass x %.3f not over the support [%.3f, %.3f]" % (c[0], min(contact_x), max(contact_x)))
    info["kneel_support"] = (min(contact_x), max(contact_x), c[0], c[2] - z0)

    # self collision of convex hulls
    for pname, q in [("zero", {})] + list(rb.postures.items()):
        bad = self_collisions(rb, q, kin)
        require(not bad, "%s: hulls overlap: %s" % (pname, ", ".join("%s/%s (%.3f)" % b for b in bad)))

    # overlay patterns match
    names = [j.name for j in rb.joints]
    for pat, *_ in rb.gains:
        require(any(fnmatch.fnmatchcase(n, pat) for n in names), "joint pattern %s matches nothing" % pat)
    for pat in rb.link_spacing:
        require(any(fnmatch.fnmatchcase(l.name, pat) for l in rb.links), "link pattern %s matches nothing" % pat)
    return info


# ----------------------------------------------------------------------------------------------
# Writers.


def f(v, digits=6):
    if abs(v) < 1e-12:
        v = 0.0
    s = "%.*g" % (digits, v)
    return "0" if s in ("-0", "0") else s


def vec(v):
    return " ".join(f(x) for x in v)


COLORS = {"grey": "0.6 0.6 0.62 1", "dark": "0.25 0.25 0.28 1", "white": "0.9 0.9 0.9 1",
          "orange": "0.95 0.5 0.1 1"}


def geometry_xml(p):
    if p.kind == "box":
        return '<box size="%s"/>' % vec(p.dims)
    if p.kind == "sphere":
        return '<sphere radius="%s"/>' % f(p.dims[0])
    return '<cylinder radius="%s" length="%s"/>' % (f(p.dims[0]), f(p.dims[1]))


def urdf_text(rb):
    out = ['<?xml version="1.0"?>',
           "<!-- GENERATED by problems/robots/generate_robots.py: edit the script, not this file. -->",
           '<robot name="%s">' % rb.name]
    for name, rgba in COLORS.items():
        out.append('  <material name="%s"><color rgba="%s"/></material>' % (name, rgba))
    for link in rb.links:
        m, com, I = link.inertial()
        out.append('  <link name="%s">' % link.name)
        out.append("    <inertial>")
        out.append('      <origin xyz="%s" rpy="0 0 0"/>' % vec(com))
        out.append('      <mass value="%s"/>' % f(m))
        out.append('      <inertia ixx="%s" ixy="%s" ixz="%s" iyy="%s" iyz="%s" izz="%s"/>'
                   % tuple(f(x) for x in (I[0][0], I[0][1], I[0][2], I[1][1], I[1][2], I[2][2])))
        out.append("    </inertial>")
        for tag in ("visual", "collision"):
            for p in link.prims:
                out.append("    <%s>" % tag)
                out.append('      <origin xyz="%s" rpy="%s"/>' % (vec(p.xyz), " ".join(f(a, 9) for a in p.rpy)))
                out.append("      <geometry>%s</geometry>" % geometry_xml(p))
                if tag == "visual":
                    out.append('      <material name="%s"/>' % link.color)
                out.append("    </%s>" % tag)
        out.append("  </link>")
    for j in rb.joints:
        out.append('  <joint name="%s" type="%s">' % (j.name, j.kind))
        out.append('    <parent link="%s"/>' % j.parent)
        out.append('    <child link="%s"/>' % j.child)
        out.append('    <origin xyz="%s" rpy="0 0 0"/>' % vec(j.xyz))
        if j.kind == "revolute":
            out.append('    <axis xyz="%s"/>' % vec(j.axis))
            out.append('    <limit lower="%s" upper="%s" effort="%s" velocity="%s"/>'
                       % (f(j.lower), f(j.upper), f(j.effort), f(j.velocity)))
        out.append("  </joint>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


def yaml_posture(q, rb):
    order = [j.name for j in rb.revolute_joints()]
    items = ["%s: %s" % (n, f(q[n])) for n in order if n in q and q[n] != 0]
    lines, cur = [], ""
    for it in items:
        if len(cur) + len(it) > 88:
            lines.append(cur)
            cur = ""
        cur += (", " if cur else "") + it
    lines.append(cur)
    return "{" + (",\n           ").join(lines) + "}"


def yaml_text(rb):
    def gains(a, d, kp, kd):
        return "{armature: %s, damping: %s, kp: %s, kd: %s}" % (f(a), f(d), f(kp), f(kd))

    out = ["# %s: robot overlay for %s.urdf (format: docs/robot-overlay.md)." % (rb.name, rb.name),
           "# GENERATED by problems/robots/generate_robots.py: edit the script, not this file.",
           "urdf: %s.urdf" % rb.name,
           "fixed_base: false",
           "",
           "geometry:",
           "  spacing: %s                # [m] on every primitive but the knee pads" % f(rb.spacing),
           "  link_spacing:                # finer on the knee pads so that they roll smoothly"]
    for pat, sp in rb.link_spacing.items():
        out.append('    "%s": %s' % (pat, f(sp)))
    out += ["",
            "# armature: reflected rotor inertia [kg m^2]; damping [N m s/rad]; kp [N m/rad], kd [N m s/rad]",
            "# for 1 ms position control (implicit PD in the simulator; kd about kp/15 on legs and waist).",
            "joints:",
            "  default: %s" % gains(*DEFAULT_GAINS)]
    for pat, a, d, kp, kd in rb.gains:
        out.append('  "%s": %s' % (pat, gains(a, d, kp, kd)))
    out += ["",
            "# All joints of both sides turn about the same axis directions (pitch +y, roll +x, yaw +z),",
            "# so left <-> right maps pitch joints with +1 and roll / yaw joints with -1.",
            "mirror:"]
    for j in rb.revolute_joints():
        if j.name.startswith("l_"):
            other = "r_" + j.name[2:]
            assert other in rb.joint_by_name
            sign = 1 if j.name[-1] == "p" else -1
            assert j.axis == rb.joint_by_name[other].axis
            out.append("  - [%s, %s, %s]" % (j.name, other, "+1" if sign > 0 else "-1"))
    out += ["",
            "feet: {left: l_foot, right: r_foot}",
            "",
            "# Per vertex. kp: about 1 mm of sinking standing on 40 sole vertices. kd, kd_h: overdamped",
            "# ground (the simulator takes contact damping implicitly, so this is stable at 1 ms).",
            "contact:",
            "  default: {kp: 2.0e4, kd: 1.0e3, kp_h: 2.0e4, kd_h: 1.0e3, mu: 0.8}",
            "  groups:",
            '    knees: {links: ["*_knee_pad"], mu: 0.5}',
            "",
            "# Sign conventions (x forward, y left, z up; q = 0: standing straight, arms hanging):",
            "#   hip_p < 0 swings the thigh forward, knee_p > 0 bends the knee, ankle_p > 0 tips the toes down;",
            "#   so feet flat under a bent knee k take hip_p = ankle_p = -k/2 (the thigh-to-sole pitch sums to 0).",
            "#   roll / yaw > 0 moves a left limb outward and a right limb inward."]
    if "l_shoulder_p" in rb.joint_by_name:
        out.append("#   shoulder_p < 0 raises the arm forward, elbow_p < 0 bends the elbow.")
    out += ["# stand: upright, knees bent %s rad." % f(STAND_KNEE),
            "# kneel: thighs %s rad forward of vertical, shins %s rad above horizontal resting on the knee"
            % (f(-KNEEL_HIP), f(KNEEL_SHIN_TILT)),
            "#   pads, ankles stretched so the toes touch the ground; torso upright, hands clear of the ground.",
            "postures:"]
    for pname, q in rb.postures.items():
        out.append("  %s: %s" % (pname, yaml_posture(q, rb)))
    return "\n".join(out) + "\n"


# ----------------------------------------------------------------------------------------------


def main(argv):
    write = "--check" not in argv
    ok = True
    for name in ("humanoid32", "biped12", "humanoid33"):
        rb = make_robot(name)
        try:
            info = check_robot(rb)
        except CheckError as e:
            print("%s: CHECK FAILED: %s" % (name, e))
            ok = False
            continue
        urdf, yml = urdf_text(rb), yaml_text(rb)
        ET.fromstring(urdf.encode())  # well-formed XML
        if write:
            d = os.path.join(HERE, name)
            os.makedirs(d, exist_ok=True)
            for ext, text in (("urdf", urdf), ("yaml", yml)):
                with open(os.path.join(d, "%s.%s" % (name, ext)), "w", newline="\n") as fh:
                    fh.write(text)
        nv, target = info["vertices"], rb.target_vertices
        ks = info["kneel_support"]
        print("%-10s  %2d revolute joints  %2d links  %6.1f kg  standing %.3f m  %4d vertices (target %d, %+.1f%%)"
              % (name, len(rb.revolute_joints()), len(rb.links), info["mass"], info["height"], nv, target,
                 100.0 * (nv - target) / target))
        pads = sum(v for k, v in info["per_link"].items() if k.endswith("_knee_pad"))
        print("            spacing %s m (knee pads %s m: %d vertices); kneel: support x [%.3f, %.3f], CoM x %.3f z %.3f,"
              " legs clear by %.3f m" % (f(rb.spacing), f(list(rb.link_spacing.values())[0]), pads,
                                         ks[0], ks[1], ks[2], ks[3], info["kneel_clearance"]))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
