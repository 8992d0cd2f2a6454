"""URDF import and export: a seapkm model from the open tree of a URDF plus a small closures file,
and the URDF + closures pair of any seapkm model.

A URDF describes a tree; a parallel robot's URDF (as CAD exporters and robot description packages
write it) is the open tree of the mechanism: every limb a chain of links from the base, the loops
cut where the limbs meet the platform. The closures file (YAML, docs/formats.md "URDF import and
export") says what the tree does not: which link is the platform, where each limb is cut and which
platform frame it meets, the actuated joints with their SEA parameters, the task coordinates and,
optionally, a home configuration.

**Convention of the open tree.** The world is the URDF's root link. Every limb is the chain of
movable joints from the root down to its *cut link*. The platform link is either

- rigidly attached (directly or through fixed joints) to one limb's cut link, or is that cut link
  itself: the usual export, and what `model_to_urdf` writes (the platform a fixed child of the
  first limb's last link); or
- a child of the root group through a ``floating`` joint or a ``fixed`` placeholder joint: then the
  placeholder only gives the platform's initial pose, the platform is free and closed by the limbs.

Each limb's cut link is welded to the platform: with ``meets: LINK`` (a link fixed to the
platform) the cut link's frame must coincide with that link's frame; without ``meets`` the cut link
keeps the relative pose it has at home (the URDF then states the closed configuration). With
``joint: spherical`` only the two frames' origins must coincide: the limb ends in a ball joint
there, added to the model as three revolutes through that point along the ``meets`` frame's x, y,
z axes (the chain is singular only when the middle one has turned by 90 deg; a Stewart leg written
as a U-P chain with a tip link at the S centre is closed this way). Limbs
hanging from the platform, shared joints, mimic joints and movable joints that belong to no limb
are rejected with the joint's name.

**Construction (`model_from_urdf`).**

- Home: the URDF joint values given in the closures' ``home`` (default 0). When a ``meets`` pair
  does not coincide there (the URDF's zero pose does not close the loops), Newton's method
  (Gauss-Newton, minimum-norm steps, finite-difference Jacobian) changes the *passive* joints (and
  the pose of a free platform) until every pair coincides to rounding (an error when more than
  1e-9 m or rad remains, naming the limb), the actuated joints held at
  their home values (the forward kinematics problem: the closest assembly mode). The loader's
  model is at that configuration: seapkm joint value 0 = the URDF joint value found there, limits
  shifted by it. ``model.urdf_info`` records the home values, the residual before and after and
  the iterations.
- Joints: ``revolute`` and ``prismatic`` (``continuous`` = a revolute without limits); axis and
  point in world coordinates at home from the joint frame (URDF: the child link frame at joint
  value 0, axis in it). A spherical or universal joint written as a chain of revolutes through one
  point (massless links between them) is exactly what seapkm's limbs are, so it needs nothing
  special; UPS legs are recognised by the model loader. Limits with lower = upper are taken as
  "no limits given" (some exporters write 0 0 for passive joints).
- Fixed joints are merged: every link belongs to the rigid group of its nearest ancestor reached by
  a movable joint. A group's mass, centre of mass and inertia are the sums of its links' with the
  parallel-axis theorem, ``I = sum_i R_i I_i R_i^T + m_i (|d_i|^2 E - d_i d_i^T)``, d_i from the
  group's COM to link i's COM, all in world coordinates at home (URDF: ``<inertial><origin>`` in
  the link frame, inertia about the COM in the inertial frame's axes; seapkm: COM in world
  coordinates at home, inertia about the COM in world axes). Links of the root group (the base)
  carry no dynamics. The platform group (the platform link, everything fixed to it, and so the
  cut link it is attached to) becomes ``platform`` (COM and inertia in the platform frame); the
  terminal body of that limb is then massless (the same u: the terminal body moves with the
  platform).
- The platform frame is the platform link's frame at home, or ``platform.frame`` (xyz, rpy in URDF
  order Rz Ry Rx, in the platform link frame); its orientation is written as seapkm ``rpy``
  (Rx Ry Rz order, converted).

**Construction (`model_to_urdf`).** Link k of a limb has its frame on joint k's axis (revolute: at
the joint point; prismatic: at the previous frame's origin) with z along the axis, so every joint
has ``axis="0 0 1"``; the platform link ``platform`` is the platform frame, a fixed child of the
first limb's last link; for each limb a massless link ``platform_<limb>`` fixed to the platform at
that limb's last link frame is its ``meets`` frame, so a re-import checks the closure. Inertias are
written about the COM in the link frame's axes (``<inertial><origin rpy="0 0 0">``). Massless
bodies get no ``<inertial>``. Revolutes without limits are ``continuous``; gravity, task
coordinates, actuators and redundancy go to the closures dict. The optional ``attach`` points of
the model are not exported (the ``meets`` frames check more: the whole pose). For viewers only
(the import ignores them) the links get visuals: a rod from each link frame to the next, from each
``meets`` frame to the platform origin, and a ball at the platform origin.

**Parser.** yourdfpy (PyPI, maintained, pure Python on lxml, the URDF loader of e.g. viser and
robot_descriptions): it reads the whole URDF specification into plain dataclasses without loading
meshes or building a scene graph (``load_meshes=False``, ``build_scene_graph=False``), and writes
URDF back from the same dataclasses, which the export uses. urchin (the urdfpy fork) would read as
well but builds its own kinematics objects we do not need; Pinocchio's parser is a large C++
dependency (a test reference here, not a runtime one) that builds its own model, fixed joints
merged in its frame convention, from which the link-level data would have to be recovered. yourdfpy parses with lxml's recovering parser when the XML is malformed,
which would silently drop elements, so the file is first parsed strictly with lxml (no DTD, no
entities, no network) and checked element by element (required names, links referenced by joints,
numbers in origins, axes, limits, masses and inertias), each error one line naming the element.
yourdfpy is the optional extra ``seapkm[urdf]``; without it the functions raise a ModelError
saying so.
"""

from __future__ import annotations

import io
import os

import numpy as np

from seapkm.pkm import ModelError, Pkm, parse_task, rpy_matrix, urdf_rpy_matrix

__all__ = ["model_from_urdf", "model_to_urdf", "export_urdf", "UrdfError", "register_cli"]

MAX_BYTES = 64 << 20            # a URDF without meshes of a large robot is well below 1 MB
_CLOSED_TOL = 1e-12             # m / rad: a meets pair coincides at home (no Newton)
_NEWTON_TOL = 1e-12             # m / rad: Newton's target
_ACCEPT_TOL = 1e-9              # m / rad: Newton's result accepted
_ONE_DOF = ("revolute", "continuous", "prismatic")
_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_CLOSURE_KEYS = {"seapkm_closures", "name", "gravity", "platform", "limbs", "actuators", "redundancy", "home",
                 "description"}


class UrdfError(ModelError):
    """A URDF or closures file that cannot be turned into a model; the message names the element."""


def _fail(msg):
    raise UrdfError(msg)


# -- rotations -------------------------------------------------------------------------------------
def _urdf_rpy_matrix(rpy) -> np.ndarray:
    """URDF/ROS order: R = Rz(y) Ry(p) Rx(r)."""
    return urdf_rpy_matrix(rpy)


def _seapkm_rpy(R) -> list[float]:
    """Inverse of seapkm's rpy_matrix (R = Rx(r) Ry(p) Rz(y))."""
    c = float(np.hypot(R[0, 0], R[0, 1]))
    p = float(np.arctan2(R[0, 2], c))  # better conditioned than arcsin near +-90 deg
    if c > 1e-12:
        r = float(np.arctan2(-R[1, 2], R[2, 2]))
        y = float(np.arctan2(-R[0, 1], R[0, 0]))
    else:  # gimbal lock: put the whole rotation about x
        r, y = float(np.arctan2(R[2, 1], R[1, 1])), 0.0
    return [r, p, y]


def _rot(axis, angle) -> np.ndarray:
    k = np.asarray(axis, float)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _pose(R=None, p=None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def _inv(T) -> np.ndarray:
    R, p = T[:3, :3], T[:3, 3]
    return _pose(R.T, -R.T @ p)


def _log(T) -> np.ndarray:
    """(rotation vector, translation) of a pose close to the identity."""
    from scipy.spatial.transform import Rotation

    return np.concatenate([Rotation.from_matrix(T[:3, :3]).as_rotvec(), T[:3, 3]])


def _exp(xi) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return _pose(Rotation.from_rotvec(xi[:3]).as_matrix(), xi[3:])


# -- reading the URDF ------------------------------------------------------------------------------
def _yourdfpy():
    try:
        import lxml.etree  # noqa: F401 -- yourdfpy's XML library, also used here directly
        import yourdfpy
    except ImportError:
        _fail("URDF support needs the package yourdfpy: pip install 'seapkm[urdf]' (or pip install yourdfpy)")
    return yourdfpy


def _numbers(text, n, where):
    try:
        v = [float(x) for x in str(text).split()]
    except ValueError:
        _fail(f"{where}: expected {n} numbers, got {text!r}")
    if len(v) != n or not all(np.isfinite(v)):
        _fail(f"{where}: expected {n} finite numbers, got {text!r}")
    return v


def _number(text, where, allow_inf=False):
    try:
        v = float(text)
    except (TypeError, ValueError):
        _fail(f"{where}: expected a number, got {text!r}")
    if np.isnan(v) or (not allow_inf and not np.isfinite(v)):
        _fail(f"{where}: expected a finite number, got {text!r}")
    return v


def _check_xml(root, label):
    """Strict element checks before yourdfpy reads the tree (it would default or crash)."""
    if root.tag != "robot":
        _fail(f"{label}: not a URDF: the root element is <{root.tag}>, expected <robot>")
    if not root.get("name"):
        _fail(f"{label}: <robot> has no name attribute")

    def origin(el, where):
        o = el.find("origin")
        if o is not None:
            for key in ("xyz", "rpy"):
                if o.get(key) is not None:
                    _numbers(o.get(key), 3, f"{where} <origin {key}>")

    names = set()
    for i, link in enumerate(root.findall("link")):
        name = link.get("name")
        if not name:
            _fail(f"{label}: <link> number {i + 1} (line {link.sourceline}) has no name attribute")
        if name in names:
            _fail(f"{label}: link '{name}' is defined twice (line {link.sourceline})")
        names.add(name)
        inertial = link.find("inertial")
        if inertial is None:
            continue
        where = f"{label}: link '{name}' <inertial>"
        origin(inertial, where)
        mass = inertial.find("mass")
        if mass is None or mass.get("value") is None:
            _fail(f"{where}: missing <mass value=...>")
        if _number(mass.get("value"), f"{where} <mass value>") < 0:
            _fail(f"{where} <mass value>: negative mass {mass.get('value')}")
        inertia = inertial.find("inertia")
        if inertia is None:
            _fail(f"{where}: missing <inertia ixx=... ixy=... ixz=... iyy=... iyz=... izz=...>")
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            if inertia.get(key) is None:
                _fail(f"{where} <inertia>: missing attribute {key}")
            _number(inertia.get(key), f"{where} <inertia {key}>")
    jnames = set()
    for i, joint in enumerate(root.findall("joint")):
        name = joint.get("name")
        if not name:
            _fail(f"{label}: <joint> number {i + 1} (line {joint.sourceline}) has no name attribute")
        if name in jnames:
            _fail(f"{label}: joint '{name}' is defined twice (line {joint.sourceline})")
        jnames.add(name)
        where = f"{label}: joint '{name}'"
        kind = joint.get("type")
        if kind not in _TYPES:
            _fail(f"{where}: type {kind!r} is not a URDF joint type ({', '.join(_TYPES)})")
        for tag in ("parent", "child"):
            el = joint.find(tag)
            if el is None or not el.get("link"):
                _fail(f"{where}: missing <{tag} link=...>")
            if el.get("link") not in names:
                _fail(f"{where}: {tag} link '{el.get('link')}' is not defined (no <link name=\"{el.get('link')}\">)")
        origin(joint, where)
        axis = joint.find("axis")
        if axis is not None and axis.get("xyz") is not None:
            a = _numbers(axis.get("xyz"), 3, f"{where} <axis xyz>")
            if kind in _ONE_DOF and np.linalg.norm(a) < 1e-12:
                _fail(f"{where} <axis xyz>: zero axis")
        limit = joint.find("limit")
        if limit is not None:
            for key in ("lower", "upper", "effort", "velocity"):
                if limit.get(key) is not None:
                    _number(limit.get(key), f"{where} <limit {key}>", allow_inf=True)
        if joint.find("mimic") is not None:
            _fail(f"{where}: mimic joints are not supported (a seapkm limb joint is an independent coordinate)")


def _read_urdf(urdf):
    """(yourdfpy.Robot, label) from a path or the XML bytes; strict checks first."""
    if isinstance(urdf, (bytes, bytearray)):
        data, label = bytes(urdf), "URDF"
    else:
        label = os.fspath(urdf)
        try:
            if os.path.getsize(label) > MAX_BYTES:
                _fail(f"{label}: larger than {MAX_BYTES >> 20} MiB: not a URDF of a mechanism")
            with open(label, "rb") as f:
                data = f.read()
        except OSError as e:
            _fail(f"{label}: cannot read the URDF ({e.strerror})")
    if b"\x00" in data[:65536]:
        _fail(f"{label}: not a URDF (binary data)")
    yourdfpy = _yourdfpy()
    from lxml import etree

    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)
    try:
        tree = etree.parse(io.BytesIO(data), parser)
    except etree.XMLSyntaxError as e:
        _fail(f"{label}: malformed XML: {e.msg if hasattr(e, 'msg') else e}".replace("\n", " "))
    if tree.docinfo.internalDTD is not None or tree.docinfo.doctype:
        _fail(f"{label}: a DOCTYPE/DTD is not allowed in a URDF read by seapkm")
    root = tree.getroot()
    _check_xml(root, label)
    import logging

    logging.getLogger("yourdfpy").setLevel(logging.CRITICAL)
    try:
        robot = yourdfpy.URDF.load(io.BytesIO(data), build_scene_graph=False, build_collision_scene_graph=False,
                                   load_meshes=False, load_collision_meshes=False).robot
    except Exception as e:  # noqa: BLE001 -- the strict checks above should leave nothing; never a traceback
        _fail(f"{label}: yourdfpy cannot read the URDF ({type(e).__name__}: {e})".replace("\n", " "))
    return robot, label


# -- the closures file -----------------------------------------------------------------------------
def _read_closures(closures):
    from seapkm import _yaml

    if isinstance(closures, dict):
        return closures, "closures"
    label = os.fspath(closures)
    try:
        with open(label, "rb") as f:
            data = f.read(_yaml.MAX_BYTES + 1)
    except OSError as e:
        _fail(f"{label}: cannot read the closures file ({e.strerror})")
    if b"\x00" in data:
        _fail(f"{label}: not a closures file (binary data)")
    try:
        import yaml

        d = _yaml.load(data.decode("utf-8"))
    except UnicodeDecodeError:
        _fail(f"{label}: not a closures file (not UTF-8 text)")
    except yaml.YAMLError as e:
        from seapkm._validate import yaml_error_line

        _fail(f"{label}: {yaml_error_line(e)}")
    if not isinstance(d, dict):
        _fail(f"{label}: expected a mapping at the top level (platform, limbs, actuators, ...)")
    return d, label


def _keys(d, allowed, where):
    if not isinstance(d, dict):
        _fail(f"{where}: expected a mapping")
    for k in d:
        if k not in allowed:
            _fail(f"{where}.{k}: unknown field (allowed: {', '.join(sorted(allowed))})")


def _frame(d, where):
    _keys(d, {"xyz", "rpy"}, where)
    from seapkm._validate import as_vector

    try:
        xyz = as_vector(d.get("xyz", [0, 0, 0]), 3, f"{where}.xyz")
        rpy = as_vector(d.get("rpy", [0, 0, 0]), 3, f"{where}.rpy")
    except ValueError as e:
        _fail(str(e))
    return _pose(_urdf_rpy_matrix(rpy), xyz)


# -- the tree --------------------------------------------------------------------------------------
class _Tree:
    def __init__(self, robot, label):
        self.label = label
        self.robot_name = robot.name
        self.links = {link.name: link for link in robot.links}
        self.joints = {j.name: j for j in robot.joints}
        self.parent_joint = {}
        self.children = {name: [] for name in self.links}
        for j in robot.joints:
            if j.child in self.parent_joint:
                _fail(f"{label}: link '{j.child}' is the child of two joints ('{self.parent_joint[j.child].name}' "
                      f"and '{j.name}'): a URDF is a tree; cut the loop and name the closure in the closures file")
            self.parent_joint[j.child] = j
            self.children[j.parent].append(j)
        roots = [n for n in self.links if n not in self.parent_joint]
        if len(roots) != 1:
            what = "no root link (the joints form a loop)" if not roots else f"{len(roots)} root links {roots}"
            _fail(f"{label}: {what}; a URDF has exactly one link that is no joint's child (the base)")
        self.root = roots[0]
        self.order = []  # joints, parents before children
        stack = [self.root]
        seen = {self.root}
        while stack:
            name = stack.pop()
            for j in self.children[name]:
                self.order.append(j)
                if j.child in seen:
                    _fail(f"{label}: joint '{j.name}' closes a loop: a URDF is a tree")
                seen.add(j.child)
                stack.append(j.child)
        missing = [n for n in self.links if n not in seen]
        if missing:
            _fail(f"{label}: link '{missing[0]}' is not connected to the root link '{self.root}' (the joints form a loop)")

    def origin(self, j):
        return np.asarray(j.origin, float) if j.origin is not None else np.eye(4)

    def axis(self, j):
        a = np.asarray(j.axis if j.axis is not None else [1.0, 0, 0], float)
        return a / np.linalg.norm(a)

    def motion(self, j, q):
        if j.type == "prismatic":
            return _pose(p=self.axis(j) * q)
        if j.type in ("revolute", "continuous"):
            return _pose(_rot(self.axis(j), q))
        return np.eye(4)

    def poses(self, q, free=None):
        """World poses of all links: q joint values by name; free = {link: world pose} overrides."""
        T = {self.root: np.eye(4)}
        for j in self.order:
            if free and j.child in free:
                T[j.child] = free[j.child]
            else:
                T[j.child] = T[j.parent] @ self.origin(j) @ self.motion(j, q.get(j.name, 0.0))
        return T


def _inertial_world(link, T):
    """(mass, com, inertia about the com) of a link in world coordinates, or None."""
    ine = link.inertial
    if ine is None or ine.mass is None:
        return None
    m = float(ine.mass)
    Ti = T @ (np.asarray(ine.origin, float) if ine.origin is not None else np.eye(4))
    I = np.asarray(ine.inertia, float) if ine.inertia is not None else np.zeros((3, 3))
    R = Ti[:3, :3]
    return m, Ti[:3, 3].copy(), R @ I @ R.T


def combine_inertials(parts):
    """Mass, COM and inertia about the COM of rigidly joined parts [(m, com, I about its com)], all in one
    frame: the parallel-axis theorem."""
    parts = [p for p in parts if p is not None]
    m = sum(p[0] for p in parts)
    if m <= 0:
        I = sum((p[2] for p in parts), np.zeros((3, 3)))
        return 0.0, np.zeros(3), I
    c = sum(p[0] * p[1] for p in parts) / m
    I = np.zeros((3, 3))
    for mi, ci, Ii in parts:
        d = ci - c
        I += Ii + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, I


def _body(m, c, I, name=None):
    b = {}
    if name:
        b["name"] = name
    if m == 0.0 and not np.any(np.abs(I) > 0):
        b["mass"] = 0.0
        return b
    I = 0.5 * (I + I.T)
    b.update({"mass": float(m), "com": [float(x) for x in c], "inertia": [[float(x) for x in row] for row in I]})
    return b


# -- import ----------------------------------------------------------------------------------------
def model_from_urdf(urdf, closures) -> Pkm:
    """A seapkm model from a URDF (path, or the XML as bytes) and a closures file (path or dict).

    Errors are one-line :class:`UrdfError` (a :class:`ModelError`) naming the file and element.
    The returned model has ``urdf_info``: the URDF joint values at home, the closure residual
    before and after Newton and its iterations.
    """
    robot, label = _read_urdf(urdf)
    cl, clabel = _read_closures(closures)
    tree = _Tree(robot, label)
    try:
        spec, info = _build(tree, cl, clabel)
    except UrdfError:
        raise
    except ValueError as e:
        _fail(f"{clabel}: {e}")
    try:
        model = Pkm(spec, source=label)
    except ModelError as e:
        _fail(f"{label} with {clabel}: the model built from them is not valid: {_urdf_names(str(e), spec)}")
    model.urdf_info = info
    return model


def _urdf_names(message, spec):
    """Add the URDF element to the model field paths of a loader message (limbs[0].bodies[1] -> link)."""
    import re

    def name(m):
        limb = spec["limbs"][int(m.group(1))] if int(m.group(1)) < len(spec["limbs"]) else None
        items = limb[m.group(2)] if limb else []
        k = int(m.group(3))
        if k >= len(items) or "name" not in items[k]:
            return m.group(0)
        what = "link" if m.group(2) == "bodies" else "joint"
        return f"{m.group(0)} (URDF {what} '{items[k]['name']}')"

    return re.sub(r"limbs\[(\d+)\]\.(bodies|joints)\[(\d+)\]", name, message, count=1)


def _build(tree, cl, clabel):
    from seapkm._validate import as_number, as_vector

    _keys(cl, _CLOSURE_KEYS, clabel)
    if cl.get("seapkm_closures", 1) != 1:
        _fail(f"{clabel}: seapkm_closures: unsupported version {cl.get('seapkm_closures')!r} (this library reads 1)")
    W = tree.label

    def link_named(name, where):
        if not isinstance(name, str):
            _fail(f"{clabel}: {where}: expected a link name")
        if name not in tree.links:
            _fail(f"{clabel}: {where}: no link '{name}' in {W}")
        return name

    # platform
    p = cl.get("platform")
    if p is None:
        _fail(f"{clabel}: platform: missing (platform: {{link: NAME}})")
    if isinstance(p, str):
        p = {"link": p}
    _keys(p, {"link", "task", "frame"}, f"{clabel}: platform")
    plat = link_named(p.get("link"), "platform.link")
    task = parse_task(p["task"], f"{clabel}: platform.task") if "task" in p else None
    plat_offset = _frame(p["frame"], f"{clabel}: platform.frame") if "frame" in p else np.eye(4)

    # rigid groups: a link's group is its nearest ancestor reached by a movable joint (or the root);
    # the platform's own parent joint is a placeholder when it is floating or fixed to the base group
    pj = tree.parent_joint.get(plat)
    group = {tree.root: tree.root}
    placeholder = None
    for j in tree.order:
        if j.child == plat and j.type in ("floating", "fixed") and (j.type == "floating" or group[j.parent] == tree.root):
            placeholder = j
            group[j.child] = j.child
        elif j.type == "fixed":
            group[j.child] = group[j.parent]
        else:
            group[j.child] = j.child
    if pj is not None and pj.type == "planar":
        _fail(f"{W}: joint '{pj.name}' (the platform's parent) is planar: use floating or fixed for a placeholder")
    pgroup = group[plat]
    if pgroup == tree.root:
        _fail(f"{clabel}: platform.link: link '{plat}' is fixed to the base '{tree.root}'")

    # limbs
    limbs_in = cl.get("limbs")
    if not isinstance(limbs_in, list) or not limbs_in:
        _fail(f"{clabel}: limbs: expected a list of limbs, each {{link: CUT_LINK}}")
    owner = {}
    limbs = []
    for i, li in enumerate(limbs_in):
        where = f"limbs[{i}]"
        if isinstance(li, str):
            li = {"link": li}
        _keys(li, {"name", "link", "meets", "joint"}, f"{clabel}: {where}")
        cut = link_named(li.get("link"), f"{where}.link")
        lname = str(li.get("name", f"limb{i + 1}"))
        meets = link_named(li["meets"], f"{where}.meets") if "meets" in li else None
        if meets is not None and group[meets] != pgroup:
            _fail(f"{clabel}: {where}.meets: link '{meets}' is not fixed to the platform link '{plat}'")
        closure = li.get("joint", "weld")
        if closure not in ("weld", "spherical"):
            _fail(f"{clabel}: {where}.joint: expected 'weld' (default) or 'spherical', got {closure!r}")
        if closure == "spherical" and group[cut] == pgroup:
            _fail(f"{clabel}: {where}.joint: a spherical closure joins a limb link to the platform, but '{cut}' is "
                  f"fixed to the platform")
        path = []
        node = cut
        while node != tree.root:
            j = tree.parent_joint[node]
            if j is placeholder:
                _fail(f"{clabel}: {where} ({lname}): the chain from '{cut}' to the base passes through the platform "
                      f"placeholder joint '{j.name}': a limb's cut link must not be fixed below the free platform")
            if j.type != "fixed":
                if j.type not in _ONE_DOF:
                    _fail(f"{clabel}: {where} ({lname}): joint '{j.name}' is {j.type}: a limb is a chain of one-DOF "
                          f"joints (revolute, continuous, prismatic); write a {j.type} joint as revolutes/prismatics")
                path.append(j)
            node = j.parent
        path.reverse()
        if not path:
            _fail(f"{clabel}: {where}.link: link '{cut}' is fixed to the base: a limb needs at least one joint")
        for k, j in enumerate(path[:-1]):
            if group[j.child] == pgroup:
                _fail(f"{clabel}: {where} ({lname}): joint '{path[k + 1].name}' lies beyond the platform "
                      f"(limbs hanging from the platform are not supported: every limb runs from the base to the platform)")
        for j in path:
            if j.name in owner:
                _fail(f"{clabel}: {where} ({lname}): joint '{j.name}' is also in limb '{owner[j.name]}': limbs are "
                      f"separate chains from the base")
            owner[j.name] = lname
        limbs.append({"name": lname, "cut": cut, "meets": meets, "path": path, "closure": closure})
    names = [l["name"] for l in limbs]
    if len(set(names)) != len(names):
        _fail(f"{clabel}: limbs: limb names must be unique")
    for j in tree.order:
        if j.type != "fixed" and j is not placeholder and j.name not in owner:
            _fail(f"{W}: joint '{j.name}' ({j.type}, parent '{j.parent}') belongs to no limb: name its limb's cut link in "
                  f"{clabel} or make it fixed")
    if placeholder is None and not any(group[l["path"][-1].child] == pgroup for l in limbs):
        _fail(f"{clabel}: platform.link: link '{plat}' moves with no limb's last link: attach it to one limb's cut link "
              f"(fixed joints) or to the base by a floating or fixed placeholder joint")

    # actuators
    acts = cl.get("actuators")
    if not isinstance(acts, dict) or not acts:
        _fail(f"{clabel}: actuators: expected a mapping JOINT: {{stiffness: K, motor_inertia: M_m, motor_damping: D_m}}")
    for jn, a in acts.items():
        where = f"{clabel}: actuators.{jn}"
        if jn not in tree.joints:
            _fail(f"{where}: no joint '{jn}' in {W}")
        if jn not in owner:
            _fail(f"{where}: joint '{jn}' ({tree.joints[jn].type}) is in no limb")
        _keys(a, {"stiffness", "motor_inertia", "motor_damping", "weight"}, where)
        for key in ("stiffness", "motor_inertia"):
            if key not in a:
                _fail(f"{where}.{key}: missing")
    redundancy = cl.get("redundancy")
    if redundancy is not None and redundancy != "minimum-norm":
        _fail(f"{clabel}: redundancy: expected 'minimum-norm', got {redundancy!r}")

    # home configuration
    home_in = cl.get("home", {}) or {}
    if not isinstance(home_in, dict):
        _fail(f"{clabel}: home: expected a mapping JOINT: value (rad or m)")
    q = {}
    for jn, v in home_in.items():
        if jn not in owner:
            _fail(f"{clabel}: home.{jn}: no limb joint '{jn}' in {W}")
        q[jn] = as_number(v, f"home.{jn}")

    # closure at home, Newton on the passive joints (and a free platform's pose) when open
    free0 = None
    if placeholder is not None:
        T0 = tree.poses(q)
        free0 = T0[plat]
    passive = [j.name for l in limbs for j in l["path"] if j.name not in acts]
    pairs = [(l["cut"], l["meets"], l["name"], l["closure"]) for l in limbs if l["meets"] is not None]
    n_free = 6 if placeholder is not None else 0

    def unpack(z):
        qq = dict(q)
        for n, v in zip(passive, z[:len(passive)]):
            qq[n] = q.get(n, 0.0) + v
        free = {plat: free0 @ _exp(z[len(passive):])} if placeholder is not None else None
        return qq, free

    def residuals(z):
        """Per pair: the cut frame in the meets frame (weld: 6 rows; spherical: the origin, 3 rows)."""
        qq, free = unpack(z)
        T = tree.poses(qq, free)
        out = []
        for a, b, _, kind in pairs:
            E = _inv(T[b]) @ T[a]
            out.append(E[:3, 3] if kind == "spherical" else _log(E))
        return out

    def residual(z):
        return np.concatenate(residuals(z)) if pairs else np.zeros(0)

    z = np.zeros(len(passive) + n_free)
    r = residual(z)
    r0 = float(np.max(np.abs(r))) if r.size else 0.0
    iterations = 0
    if r0 > _CLOSED_TOL:
        h = 1e-7
        best, stalled = r0, 0
        for iterations in range(1, 101):
            J = np.empty((r.size, z.size))
            for k in range(z.size):
                e = np.zeros(z.size)
                e[k] = h
                J[:, k] = (residual(z + e) - residual(z - e)) / (2 * h)
            dz = np.linalg.lstsq(J, -r, rcond=1e-10)[0]
            step = np.max(np.abs(dz))
            if step > 0.5:  # at most 0.5 rad (or m) per iteration: stay in the assembly mode nearest home
                dz *= 0.5 / step
            z = z + dz
            r = residual(z)
            rn = float(np.max(np.abs(r)))
            if rn < _NEWTON_TOL * 1e-2 or step < 1e-15:
                break
            stalled = stalled + 1 if rn > 0.5 * best else 0
            best = min(best, rn)
            if stalled >= 20:
                break
        r1 = float(np.max(np.abs(r)))
        if not np.isfinite(r1) or r1 > _ACCEPT_TOL:
            k = int(np.argmax([np.max(np.abs(x)) if np.all(np.isfinite(x)) else np.inf for x in residuals(z)]))
            _fail(f"{clabel}: the loops do not close at home: limb '{pairs[k][2]}' ('{pairs[k][0]}' against "
                  f"'{pairs[k][1]}') is {r1:.3g} m or rad apart after {iterations} Newton iterations on the passive "
                  f"joints; give a home configuration closer to an assembled pose (home: {{JOINT: value}})")
    else:
        r1 = r0
    qq, free = unpack(z)
    T = tree.poses(qq, free)

    # bodies: rigid groups in world coordinates at home
    parts = {}
    for name, link in tree.links.items():
        g = group[name]
        parts.setdefault(g, []).append(_inertial_world(link, T[name]))
    mass_of = {g: combine_inertials(v) for g, v in parts.items()}
    Tp = T[plat] @ plat_offset
    Rp, pp = Tp[:3, :3], Tp[:3, 3]
    mp, cp, Ip = mass_of[pgroup]
    platform = {"position": [float(x) for x in pp], "rpy": _seapkm_rpy(Rp)}
    if task is not None:
        platform["task"] = task
    platform["mass"] = float(mp)
    platform["com"] = [float(x) for x in (Rp.T @ (cp - pp))] if mp > 0 else [0.0, 0.0, 0.0]
    Ipp = Rp.T @ Ip @ Rp
    platform["inertia"] = [[float(x) for x in row] for row in 0.5 * (Ipp + Ipp.T)]

    stiffness, inertia_m, damping, weights = [], [], [], []
    limbs_out = []
    for l in limbs:
        joints, bodies = [], []
        for j in l["path"]:
            Tj = T[j.parent] @ tree.origin(j)
            axis = Tj[:3, :3] @ tree.axis(j)
            js = {"name": j.name, "type": "prismatic" if j.type == "prismatic" else "revolute",
                  "axis": [float(x) for x in axis]}
            if js["type"] == "revolute":
                js["point"] = [float(x) for x in Tj[:3, 3]]
            if j.name in acts:
                js["actuated"] = True
            lim = j.limit
            if j.type != "continuous" and lim is not None and lim.lower is not None and lim.upper is not None \
                    and lim.lower != lim.upper:
                qh = qq.get(j.name, 0.0)
                lo, hi = float(lim.lower) - qh, float(lim.upper) - qh
                if not (lo <= 0.0 <= hi):
                    _fail(f"{W}: joint '{j.name}': its home value {qh:.6g} is outside its limits "
                          f"[{lim.lower:g}, {lim.upper:g}]")
                js["limits"] = [lo, hi]
            joints.append(js)
            g = group[j.child]
            if g == pgroup:
                bodies.append({"name": j.child, "mass": 0.0})
            else:
                bodies.append(_body(*mass_of[g], name=j.child))
            if j.name in acts:
                a = acts[j.name]
                stiffness.append(a["stiffness"])
                inertia_m.append(a["motor_inertia"])
                damping.append(a.get("motor_damping", 0.0))
                weights.append(a.get("weight", 1.0))
        if l["closure"] == "spherical":
            # three revolutes through the cut link's origin along the meets frame's x, y, z axes (the
            # cut link's own axes without meets); massless between them, the last body is the platform
            Ts = T[l["meets"]] if l["meets"] is not None else T[l["cut"]]
            used = set(tree.joints) | {js["name"] for js in joints}
            for k in range(3):
                name = f"{l['name']}_s{k + 1}"
                while name in used:
                    name += "_"
                used.add(name)
                joints.append({"name": name, "type": "revolute", "axis": [float(x) for x in Ts[:3, k]],
                               "point": [float(x) for x in T[l["cut"]][:3, 3]]})
                bodies.append({"mass": 0.0})
        limbs_out.append({"name": l["name"], "joints": joints, "bodies": bodies})
    actuators = {"stiffness": stiffness, "motor_inertia": inertia_m, "motor_damping": damping}
    if redundancy is not None:
        actuators["redundancy"] = redundancy
    if any("weight" in a for a in acts.values()):
        actuators["weights"] = weights
    try:
        gravity = [float(x) for x in as_vector(cl.get("gravity", [0.0, 0.0, -9.81]), 3, "gravity")]
    except ValueError as e:
        _fail(f"{clabel}: {e}")
    spec = {"seapkm": 1, "name": str(cl.get("name", getattr(tree, "robot_name", None) or "urdf-model")),
            "gravity": gravity, "platform": platform, "limbs": limbs_out, "actuators": actuators,
            "description": f"imported from {os.path.basename(W)} with {os.path.basename(clabel)} by seapkm import-urdf"}
    spec = _no_negative_zero(spec)
    info = {"home": {n: float(qq.get(n, 0.0)) for n in owner}, "residual_before": r0, "residual_after": r1,
            "newton_iterations": iterations}
    return spec, info


def _no_negative_zero(x):
    if isinstance(x, dict):
        return {k: _no_negative_zero(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_no_negative_zero(v) for v in x]
    return x + 0.0 if isinstance(x, float) else x


# -- export ----------------------------------------------------------------------------------------
def _frame_z(axis) -> np.ndarray:
    """A rotation whose z column is the unit axis (x from the world x axis, or y when parallel)."""
    z = np.asarray(axis, float) / np.linalg.norm(axis)
    ref = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    x = ref - (ref @ z) * z
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(z, x), z])
    if np.allclose(z, [0, 0, 1], atol=0, rtol=0):
        R = np.eye(3)
    return R


def _clean(a, scale=None):
    """Rounding noise (below 1e-14 of the array's scale, or of 1 m for positions) written as 0."""
    a = np.array(a, float)
    tol = 1e-14 * (np.max(np.abs(a)) if scale is None else scale)
    a[np.abs(a) < tol] = 0.0
    return a + 0.0  # no -0.0


def _clean_pose(T):
    T = np.array(T, float)
    T[:3, 3] = _clean(T[:3, 3], 1.0)
    return T


def model_to_urdf(model: Pkm) -> tuple[str, dict]:
    """(URDF text, closures dict) of a model: the open tree and what closes it (module docstring)."""
    yourdfpy = _yourdfpy()
    from lxml import etree

    spec = model.spec
    p = spec["platform"]
    Tp = np.asarray(model.platform_home, float)  # any of the orientation forms, as the loader read it
    link_names, joint_names = {"base"}, set()

    def unique(name, used, fallback):
        name = str(name) if name else fallback
        if name in used:
            name = fallback
        k = 2
        base = name
        while name in used:
            name, k = f"{base}_{k}", k + 1
        used.add(name)
        return name

    Y = yourdfpy
    links = [Y.Link(name="base")]
    joints = []
    closures_limbs = []
    actuators = {}
    act_index = 0
    weights = spec["actuators"].get("weights")
    terminal = []
    chains = []  # per limb [(Link, world frame at home)] for the visuals
    for l, limb in enumerate(spec["limbs"]):
        lname = model.limb_names[l]
        parent, T_prev = "base", np.eye(4)
        chains.append([])
        for k, (j, b) in enumerate(zip(limb["joints"], limb["bodies"])):
            child = unique(b.get("name"), link_names, f"{lname}_b{k + 1}")
            jname = unique(j.get("name"), joint_names, f"{lname}_j{k + 1}")
            e = np.asarray(j["axis"], float)
            e = e / np.linalg.norm(e)
            o = np.asarray(j["point"], float) if j["type"] == "revolute" else T_prev[:3, 3]
            Tk = _pose(_frame_z(e), o)
            lim = j.get("limits")
            lo, hi = (float(lim[0]), float(lim[1])) if lim is not None else (-np.inf, np.inf)
            kind = j["type"]
            limit = None
            if kind == "revolute" and np.isinf(lo) and np.isinf(hi):
                kind = "continuous"
            else:
                limit = Y.Limit(effort=0.0, velocity=0.0, lower=lo, upper=hi)
            joints.append(Y.Joint(name=jname, type=kind, parent=parent, child=child, origin=_clean_pose(_inv(T_prev) @ Tk),
                                  axis=np.array([0.0, 0.0, 1.0]), limit=limit))
            inertial = None
            m = float(b.get("mass", 0.0))
            I = np.asarray(b.get("inertia", np.zeros((3, 3))), float)
            if m != 0.0 or np.any(I):
                c = np.asarray(b.get("com", [0, 0, 0]), float)
                R = Tk[:3, :3]
                inertial = Y.Inertial(origin=_pose(p=_clean(R.T @ (c - o), 1.0)), mass=m, inertia=_clean(R.T @ I @ R))
            links.append(Y.Link(name=child, inertial=inertial))
            chains[-1].append((links[-1], Tk))
            if j.get("actuated", False):
                a = {"stiffness": float(model.stiffness[act_index]), "motor_inertia": float(model.motor_inertia[act_index]),
                     "motor_damping": float(model.motor_damping[act_index])}
                if weights is not None:
                    a["weight"] = float(weights[act_index])
                actuators[jname] = a
                act_index += 1
            parent, T_prev = child, Tk
        terminal.append((lname, parent, T_prev))
    plat = unique("platform", link_names, "platform")
    m = float(p["mass"])
    I = np.asarray(p.get("inertia", np.zeros((3, 3))), float)
    inertial = None
    if m != 0.0 or np.any(I):
        inertial = Y.Inertial(origin=_pose(p=p.get("com", [0, 0, 0])), mass=m, inertia=I)
    links.append(Y.Link(name=plat, inertial=inertial))
    lname0, cut0, T0 = terminal[0]
    joints.append(Y.Joint(name=unique(f"{plat}_fixed", joint_names, "platform_fixed"), type="fixed", parent=cut0,
                          child=plat, origin=_clean_pose(_inv(T0) @ Tp)))
    for lname, cut, Tc in terminal:
        meet = unique(f"{plat}_{lname}", link_names, f"platform_{lname}")
        links.append(Y.Link(name=meet))
        joints.append(Y.Joint(name=unique(f"{meet}_fixed", joint_names, f"{meet}_fixed"), type="fixed", parent=plat,
                              child=meet, origin=_clean_pose(_inv(Tp) @ Tc)))
        closures_limbs.append({"name": lname, "link": cut, "meets": meet})
        chains[len(closures_limbs) - 1].append((links[-1], Tc, Tp[:3, 3]))
    # visuals only (viewers; the import ignores them): a rod from each link's frame origin to the next
    # link's, from each meets frame to the platform origin, a ball at the platform origin
    points = [T[:3, 3] for chain in chains for _, T, *rest in chain] + [Tp[:3, 3]]
    size = max(float(np.max(np.linalg.norm(np.array(points) - Tp[:3, 3], axis=1))), 1e-3)
    radius = 0.015 * size
    for chain in chains:
        for k, (link, T, *end) in enumerate(chain):
            b = end[0] if end else (chain[k + 1][1][:3, 3] if k + 1 < len(chain) else None)
            if b is None:
                continue
            d = _clean(T[:3, :3].T @ (b - T[:3, 3]))
            if np.linalg.norm(d) < 1e-6 * size:
                continue
            link.visuals.append(Y.Visual(origin=_clean_pose(_pose(_frame_z(d), d / 2)), geometry=Y.Geometry(
                cylinder=Y.Cylinder(radius=float(f"{radius:.3g}"), length=float(np.linalg.norm(d))))))
    next(x for x in links if x.name == plat).visuals.append(
        Y.Visual(origin=np.eye(4), geometry=Y.Geometry(sphere=Y.Sphere(radius=float(f"{2 * radius:.3g}")))))
    robot = Y.Robot(name=model.name, links=links, joints=joints)
    xml = Y.URDF(robot=robot, build_scene_graph=False, load_meshes=False).write_xml().getroot()
    xml.insert(0, etree.Comment(f" {model.name}: the open tree of a parallel mechanism, written by seapkm export-urdf; "
                                f"the loops are closed by the closures file (docs/formats.md) "))
    text = etree.tostring(xml, pretty_print=True, xml_declaration=True, encoding="utf-8").decode("utf-8")
    platform = {"link": plat}
    if "task" in p:
        platform["task"] = list(p["task"])
    closures = {"seapkm_closures": 1, "name": model.name, "gravity": [float(x) for x in model.gravity],
                "platform": platform, "limbs": closures_limbs, "actuators": actuators}
    if spec["actuators"].get("redundancy"):
        closures["redundancy"] = spec["actuators"]["redundancy"]
    return text, closures


def export_urdf(model: Pkm, out_dir: str, stem: str | None = None) -> tuple[str, str]:
    """Write OUT_DIR/STEM.urdf and OUT_DIR/STEM_closures.yaml; returns both paths."""
    import yaml

    from seapkm.io_utils import atomic_write_text

    text, closures = model_to_urdf(model)
    stem = stem or model.name
    os.makedirs(out_dir, exist_ok=True)
    urdf_path = os.path.join(out_dir, f"{stem}.urdf")
    cl_path = os.path.join(out_dir, f"{stem}_closures.yaml")
    head = (f"# Closures of {stem}.urdf (written by seapkm export-urdf; docs/formats.md, URDF import and export).\n"
            f"# seapkm import-urdf {stem}.urdf --closures {stem}_closures.yaml --out model.yaml\n")
    atomic_write_text(urdf_path, text)
    atomic_write_text(cl_path, head + yaml.safe_dump(closures, sort_keys=False, default_flow_style=None, width=120))
    return urdf_path, cl_path


# -- command line (hooked into seapkm.cli) ---------------------------------------------------------
def register_cli(subparsers) -> None:
    """Add `seapkm import-urdf` and `seapkm export-urdf` to the CLI's subparsers."""
    im = subparsers.add_parser(
        "import-urdf", help="a model file from a URDF (open tree) and a closures file",
        description="Build a seapkm model from ROBOT.urdf (the open tree of the mechanism) and CLOSURES.yaml (platform "
        "link, cut links, actuated joints with SEA parameters, task coordinates, optional home); write MODEL.yaml "
        "(docs/formats.md, URDF import and export).",
        epilog="example: seapkm import-urdf examples/urdf/recupera_torso.urdf --closures "
               "examples/urdf/recupera_torso_closures.yaml --out torso.yaml")
    im.add_argument("urdf", metavar="ROBOT.urdf")
    im.add_argument("--closures", required=True, metavar="CLOSURES.yaml")
    im.add_argument("--out", required=True, metavar="MODEL.yaml")
    im.set_defaults(func=cmd_import_urdf)
    ex = subparsers.add_parser(
        "export-urdf", help="write a URDF (open tree) and its closures file from a model",
        description="Write DIR/NAME.urdf (every limb a chain from the base, the platform fixed to the first limb) and "
        "DIR/NAME_closures.yaml, NAME the model file's name; `seapkm import-urdf` reads them back.",
        epilog="example: seapkm export-urdf examples/models/recupera_torso.yaml --out out/urdf")
    ex.add_argument("model", metavar="MODEL.yaml")
    ex.add_argument("--out", required=True, metavar="DIR")
    ex.set_defaults(func=cmd_export_urdf)


def cmd_import_urdf(args) -> int:
    from seapkm.cli import EXIT_OUTPUT, UserError

    model = model_from_urdf(args.urdf, args.closures)
    try:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        model.save(args.out)
    except OSError as e:
        raise UserError(f"{args.out}: cannot write ({e.strerror})", EXIT_OUTPUT) from None
    info = model.urdf_info
    print(f"wrote {args.out}: {model.name!r}, {model.n_limbs} limbs, {model.n_actuators} actuators, "
          f"task [{', '.join(model.task)}]")
    if info["newton_iterations"]:
        print(f"  the URDF's home pose did not close the loops (residual {info['residual_before']:.3g}): closed by "
              f"Newton in {info['newton_iterations']} iterations (residual {info['residual_after']:.3g})")
    return 0


def cmd_export_urdf(args) -> int:
    from seapkm.cli import EXIT_OUTPUT, UserError
    from seapkm.pkm import load_model

    model = load_model(args.model)
    stem = os.path.splitext(os.path.basename(args.model))[0]
    try:
        paths = export_urdf(model, args.out, stem)
    except OSError as e:
        raise UserError(f"{args.out}: cannot write ({e.strerror})", EXIT_OUTPUT) from None
    print(f"wrote {paths[0]} and {paths[1]}")
    return 0
