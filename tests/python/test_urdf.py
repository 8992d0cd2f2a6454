"""URDF import and export (seapkm.urdf): the shipped torso URDF and every general-topology example
round-trip to the same u, du, d2u; fixed joints are merged with the parallel-axis theorem (checked
against a hand computation); an open home pose is closed by Newton; free platforms (floating or
fixed placeholder joints) work; hostile inputs give one-line errors naming the element.

Measured (relative to max |.| over a few hundred samples of each example's trajectory): torso
<= 7e-15, planar 3-RRR <= 3e-14, Delta <= 5e-15, 4-RRR <= 1e-15 for u, du and d2u -- the rounding
of the rpy angles and printed numbers of the URDF. Tolerance 1e-11: a wrong inertia rotation, COM
or axis gives 1e-3 or more.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
import yaml

pytest.importorskip("yourdfpy")  # the [urdf] extra (it brings lxml)
from lxml import etree  # noqa: E402

import seapkm  # noqa: E402
from close_compare import assert_same_structure, assert_same_text  # noqa: E402
from pkm_references import ROOT, TRAJ_DIR  # noqa: E402
from seapkm.cli import EXIT_INPUT, EXIT_OK, main  # noqa: E402
from seapkm.urdf import UrdfError, combine_inertials, model_from_urdf, model_to_urdf  # noqa: E402

URDF_DIR = os.path.join(ROOT, "examples", "urdf")
TORSO_URDF = os.path.join(URDF_DIR, "recupera_torso.urdf")
TORSO_CLOSURES = os.path.join(URDF_DIR, "recupera_torso_closures.yaml")
TOL = 1e-11

EXAMPLES = [("recupera_torso", "torso_rehab"), ("planar_3rrr", "planar_3rrr_circle"),
            ("delta_3ruu", "delta_pick"), ("planar_4rrr_redundant", "planar_4rrr_circle"),
            ("five_bar", "five_bar_circle")]


def _model(name):
    return seapkm.load_model(os.path.join(ROOT, "examples", "models", f"{name}.yaml"))


_REFERENCE = {}


def _reference(model_name, traj_name, samples=300):
    if model_name not in _REFERENCE:
        traj = seapkm.load_trajectory(os.path.join(TRAJ_DIR, f"{traj_name}.yaml"))
        t = traj.times()
        times = t[:: max(1, len(t) // samples)]
        _REFERENCE[model_name] = (traj, times, seapkm.solve(_model(model_name), traj, times=times))
    return _REFERENCE[model_name]


def _max_rel_diff(model_name, traj_name, model):
    traj, times, ref = _reference(model_name, traj_name)
    res = seapkm.solve(model, traj, times=times)
    return {k: float(np.abs(getattr(res, k) - getattr(ref, k)).max() / np.abs(getattr(ref, k)).max())
            for k in ("u", "du", "d2u")}


def _assert_same(model_name, traj_name, model, tol=TOL):
    diff = _max_rel_diff(model_name, traj_name, model)
    assert max(diff.values()) < tol, diff


# -- round trips -----------------------------------------------------------------------------------
def test_shipped_torso_urdf_gives_the_yaml_models_forces():
    model = model_from_urdf(TORSO_URDF, TORSO_CLOSURES)
    assert model.n_limbs == 6 and model.n_actuators == 6 and model.limb_is_ups == [True] * 6
    assert model.urdf_info["newton_iterations"] == 0 and model.urdf_info["residual_before"] < 1e-12
    _assert_same("recupera_torso", "torso_rehab", model)


def test_shipped_torso_files_are_the_exporters_output():
    """examples/urdf is `seapkm export-urdf examples/models/recupera_torso.yaml --out examples/urdf`."""
    text, closures = model_to_urdf(_model("recupera_torso"))
    stale = "regenerate: seapkm export-urdf examples/models/recupera_torso.yaml --out examples/urdf"
    with open(TORSO_URDF, encoding="utf-8") as f:
        shipped = f.read()
    try:  # to rounding: the exporter's numbers come from numpy (close_compare.py)
        assert_same_text(shipped, text)
        with open(TORSO_CLOSURES, encoding="utf-8") as f:
            assert_same_structure(yaml.safe_load(f), closures)
    except AssertionError as e:
        raise AssertionError(f"{stale} ({e})") from None


@pytest.mark.parametrize("model_name,traj_name", EXAMPLES[1:])
def test_general_topologies_export_and_reimport(tmp_path, model_name, traj_name):
    from seapkm.urdf import export_urdf

    original = _model(model_name)
    urdf_path, closures_path = export_urdf(original, str(tmp_path), model_name)
    model = model_from_urdf(urdf_path, closures_path)
    assert model.task == original.task and model.n_actuators == original.n_actuators
    assert model.redundant == original.redundant
    assert [n for n in model.limb_names] == original.limb_names
    _assert_same(model_name, traj_name, model)


def test_rotated_platform_frame_round_trips():
    """A platform frame turned about all three axes (seapkm rpy, Rx Ry Rz) goes through the URDF's
    rpy (Rz Ry Rx) and back; the platform's COM and inertia are in the turned frame."""
    spec = _model("recupera_torso").to_dict()
    spec["platform"]["rpy"] = [0.05, -0.1, 0.3]
    for limb in spec["limbs"]:
        limb.pop("attach")
    original = seapkm.model_from_dict(spec)
    text, closures = model_to_urdf(original)
    model = model_from_urdf(text.encode(), closures)
    assert np.allclose(model.spec["platform"]["rpy"], [0.05, -0.1, 0.3], atol=1e-15)
    traj, times, _ = _reference("recupera_torso", "torso_rehab")
    a, b = seapkm.solve(original, traj, times=times), seapkm.solve(model, traj, times=times)
    for key in ("u", "du", "d2u"):
        assert np.abs(getattr(a, key) - getattr(b, key)).max() < TOL * np.abs(getattr(a, key)).max()


def test_platform_frame_option_moves_the_platform_frame():
    closures = yaml.safe_load(open(TORSO_CLOSURES))
    closures["platform"]["frame"] = {"xyz": [0.01, 0.02, 0.03], "rpy": [0.1, 0.2, 0.3]}
    model = model_from_urdf(TORSO_URDF, closures)
    p = model.spec["platform"]
    assert np.allclose(p["position"], [0.01, 0.02, 0.31], atol=1e-15)
    r, pi, y = 0.1, 0.2, 0.3  # URDF order: Rz(y) Ry(p) Rx(r)
    Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    Ry = np.array([[np.cos(pi), 0, np.sin(pi)], [0, 1, 0], [-np.sin(pi), 0, np.cos(pi)]])
    Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    from seapkm.pkm import rpy_matrix

    assert np.allclose(rpy_matrix(p["rpy"]), Rz @ Ry @ Rx, atol=1e-15)
    # the platform's mass properties are the same body, expressed in the new frame
    R = Rz @ Ry @ Rx
    ref = _model("recupera_torso").spec["platform"]
    com_world = np.array(ref["position"]) + np.array(ref["com"])
    assert np.allclose(R @ np.array(p["com"]) + p["position"], com_world, atol=1e-15)
    assert np.allclose(R @ np.array(p["inertia"]) @ R.T, ref["inertia"], atol=1e-15)


def _random_pose(rng, axis=None):
    """A random rotation and translation; for a link on a revolute joint the translation is along the
    joint axis (the joint frame, which is the link frame, must stay on the axis)."""
    from scipy.spatial.transform import Rotation

    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(rng.uniform(-2, 2, 3)).as_matrix()
    T[:3, 3] = rng.uniform(-0.1, 0.1) * axis if axis is not None else rng.uniform(-0.1, 0.1, 3)
    return T


@pytest.mark.parametrize("model_name,traj_name", [EXAMPLES[0], EXAMPLES[2]])
def test_arbitrary_link_and_inertial_frames(model_name, traj_name):
    """A URDF as CAD exporters write it: every link frame turned (and moved where the joint allows),
    every inertial frame turned, a `world` root with a fixed joint to the base: the same mechanism,
    the same forces (the import does not rely on the exporter's frames)."""
    import io

    import yourdfpy

    text, closures = model_to_urdf(_model(model_name))
    robot = yourdfpy.URDF.load(io.BytesIO(text.encode()), build_scene_graph=False, load_meshes=False).robot
    rng = np.random.default_rng(7)
    parent_joint = {j.child: j for j in robot.joints}
    F = {"base": np.eye(4)}
    for link in robot.links:
        j = parent_joint.get(link.name)
        if j is None:
            continue
        axis = np.asarray(j.axis, float) if j.type in ("revolute", "continuous") else None
        F[link.name] = _random_pose(rng, axis)
    for limb in closures["limbs"]:  # a meets frame coincides with its cut link's frame: turn both alike
        F[limb["meets"]] = F[limb["link"]]
    from scipy.spatial.transform import Rotation

    back = np.linalg.inv(F["platform"])  # the platform frame stays where it was: platform.frame undoes F
    closures["platform"]["frame"] = {"xyz": back[:3, 3].tolist(),
                                     "rpy": Rotation.from_matrix(back[:3, :3]).as_euler("xyz").tolist()}
    for j in robot.joints:
        j.origin = np.linalg.inv(F[j.parent]) @ j.origin @ F[j.child]
        if j.type != "fixed":
            j.axis = F[j.child][:3, :3].T @ np.asarray(j.axis, float)
    for link in robot.links:
        link.visuals = []
        if link.inertial is not None:
            G = _random_pose(rng)
            G[:3, 3] = 0
            link.inertial.origin = np.linalg.inv(F[link.name]) @ link.inertial.origin @ G
            link.inertial.inertia = G[:3, :3].T @ link.inertial.inertia @ G[:3, :3]
    robot.links.append(yourdfpy.Link(name="world"))
    shift = np.eye(4)
    shift[:3, 3] = [0.3, -0.2, 0.1]
    robot.joints.append(yourdfpy.Joint(name="world_to_base", type="fixed", parent="world", child="base", origin=shift))
    xml = etree.tostring(yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False).write_xml())
    assert b'axis xyz="0.0 0.0 1.0"' not in xml  # the exporter's frames are gone
    model = model_from_urdf(xml, closures)
    assert np.allclose(model.spec["platform"]["position"], np.array(_model(model_name).spec["platform"]["position"])
                       + [0.3, -0.2, 0.1], atol=1e-14)
    _assert_same(model_name, traj_name, model)


def test_cli_export_then_import(tmp_path, capsys):
    code = main(["export-urdf", os.path.join(ROOT, "examples", "models", "delta_3ruu.yaml"), "--out", str(tmp_path)])
    assert code == EXIT_OK
    assert os.path.isfile(tmp_path / "delta_3ruu.urdf") and os.path.isfile(tmp_path / "delta_3ruu_closures.yaml")
    out_model = tmp_path / "model.yaml"
    code = main(["import-urdf", str(tmp_path / "delta_3ruu.urdf"), "--closures", str(tmp_path / "delta_3ruu_closures.yaml"),
                 "--out", str(out_model)])
    out, err = capsys.readouterr()
    assert code == EXIT_OK, err
    assert "wrote" in out and err == ""
    _assert_same("delta_3ruu", "delta_pick", seapkm.load_model(str(out_model)))


def test_cli_unwritable_output_exits_3(tmp_path, capsys):
    from seapkm.cli import EXIT_OUTPUT

    (tmp_path / "a_file").write_text("")
    code = main(["export-urdf", os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml"), "--out",
                 str(tmp_path / "a_file" / "dir")])
    err = capsys.readouterr().err
    assert code == EXIT_OUTPUT and "cannot write" in err and err.count("\n") == 1
    code = main(["import-urdf", TORSO_URDF, "--closures", TORSO_CLOSURES, "--out", str(tmp_path / "a_file" / "m.yaml")])
    err = capsys.readouterr().err
    assert code == EXIT_OUTPUT and "cannot write" in err and err.count("\n") == 1
    code = main(["import-urdf", TORSO_URDF, "--closures", TORSO_CLOSURES, "--out", str(tmp_path / "new" / "m.yaml")])
    assert code == EXIT_OK and os.path.isfile(tmp_path / "new" / "m.yaml")


# -- Newton closure of the home pose ---------------------------------------------------------------
def test_open_home_pose_is_closed_by_newton():
    text, closures = model_to_urdf(_model("planar_3rrr"))
    closures["home"] = {"elbow1": 0.1, "pin1": 0.3, "pin2": -0.2, "elbow3": 0.05}  # passive joints off
    model = model_from_urdf(text.encode(), closures)
    info = model.urdf_info
    assert info["residual_before"] > 0.1 and info["residual_after"] < 1e-12 and info["newton_iterations"] > 0
    assert max(abs(v) for v in info["home"].values()) < 1e-10  # back at the assembled home
    _assert_same("planar_3rrr", "planar_3rrr_circle", model, tol=1e-9)


def test_torso_open_home_is_closed_by_newton():
    closures = yaml.safe_load(open(TORSO_CLOSURES))
    closures["home"] = {"leg1_j4": 0.05, "leg2_j1": -0.04, "leg3_j5": 0.1, "leg6_j2": 0.02}
    model = model_from_urdf(TORSO_URDF, closures)
    assert model.urdf_info["newton_iterations"] > 0 and model.urdf_info["residual_after"] < 1e-12
    _assert_same("recupera_torso", "torso_rehab", model, tol=1e-9)


def test_home_that_cannot_close_is_one_error():
    text, closures = model_to_urdf(_model("planar_3rrr"))
    closures["home"] = {"base1": 2.5}  # an actuator far outside the workspace
    with pytest.raises(UrdfError, match=r"the loops do not close at home: limb '.*' \('limb\d_b3' against"):
        model_from_urdf(text.encode(), closures)


@pytest.mark.parametrize("kind", ["floating", "fixed"])
def test_platform_on_a_placeholder_joint_is_free(kind):
    """The platform a child of the base (floating, or a fixed placeholder) at a wrong pose: every limb
    closes on it through its `meets` frame; Newton moves the platform (and the passive joints)."""
    text, closures = model_to_urdf(_model("planar_3rrr"))
    root = etree.fromstring(text.encode())
    joint = next(j for j in root.findall("joint") if j.get("name") == "platform_fixed")
    joint.set("type", kind)
    joint.find("parent").set("link", "base")
    joint.find("origin").set("xyz", "0.01 0.02 0")
    joint.find("origin").set("rpy", "0 0 0.1")
    model = model_from_urdf(etree.tostring(root), closures)
    assert model.urdf_info["newton_iterations"] > 0
    _assert_same("planar_3rrr", "planar_3rrr_circle", model, tol=1e-9)


def test_spherical_closure_adds_the_s_joint():
    """Stewart legs written as U-P chains ending in a tip link at the S centre (a frequent URDF form), the
    platform free on a floating joint at a wrong pose, each leg closed by `joint: spherical` on its
    `meets` frame: the import adds the three S revolutes, Newton assembles the platform, the legs are
    recognised as UPS and the forces are the torso's."""
    root = _torso_root()
    for j in list(root.findall("joint")):
        if j.get("name")[-3:] in ("_j5", "_j6"):
            root.remove(j)
        elif j.get("name")[-3:] == "_j4":  # keep b4 as a tip link fixed at the S centre
            j.set("type", "fixed")
            j.remove(j.find("axis"))
    for link in list(root.findall("link")):
        if link.get("name")[-3:] in ("_b5", "_b6"):
            root.remove(link)
    joint = root.find("joint[@name='platform_fixed']")
    joint.set("type", "floating")
    joint.find("parent").set("link", "base")
    joint.find("origin").set("xyz", "0.003 -0.002 0.29")
    joint.find("origin").set("rpy", "0.02 0 0")
    closures = yaml.safe_load(open(TORSO_CLOSURES))
    for i, limb in enumerate(closures["limbs"]):
        limb.update({"link": f"leg{i + 1}_b4", "joint": "spherical"})
    model = model_from_urdf(etree.tostring(root), closures)
    assert model.urdf_info["newton_iterations"] > 0 and model.limb_is_ups == [True] * 6
    assert [j["name"] for j in model.spec["limbs"][0]["joints"]][3:] == ["leg1_s1", "leg1_s2", "leg1_s3"]
    _assert_same("recupera_torso", "torso_rehab", model, tol=1e-9)


# -- fixed joints: merged inertia ------------------------------------------------------------------
PENDULUM = """<?xml version="1.0"?>
<robot name="pendulum">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0.5 0 0"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
  </link>
  <link name="tip">
    <inertial><origin xyz="0.1 0 0" rpy="1.5707963267948966 0 0"/><mass value="1"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.006"/></inertial>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="weld" type="fixed">
    <parent link="arm"/><child link="tip"/><origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
</robot>
"""
PENDULUM_CLOSURES = {"gravity": [0, -9.81, 0], "platform": {"link": "arm", "task": ["c"]},
                     "limbs": [{"name": "arm", "link": "arm"}],
                     "actuators": {"hinge": {"stiffness": 100.0, "motor_inertia": 0.01}}}


def test_fixed_joint_is_merged_with_the_parallel_axis_theorem():
    """A 2 kg arm (COM 0.5 m out) with a 1 kg tip welded 1 m out, turned 90 deg about z, its inertial
    frame turned 90 deg about x. By hand: the tip's COM is at (1, 0.1, 0) in the world, its inertia
    in world axes diag(0.006, 0.004, 0.005) (Rz(90) Rx(90) permutes the principal axes); together
    m = 3, COM = (2/3, 1/30, 0), and the inertia about it adds m_i (|d|^2 E - d d^T) for
    d_arm = (-1/6, -1/30, 0), d_tip = (1/3, 1/15, 0)."""
    model = model_from_urdf(PENDULUM.encode(), PENDULUM_CLOSURES)
    p = model.spec["platform"]
    assert p["mass"] == pytest.approx(3.0, abs=1e-15)
    assert np.allclose(p["com"], [2 / 3, 1 / 30, 0], atol=1e-15)
    ixx = 0.01 + 0.006 + 2 * (1 / 30) ** 2 + (1 / 15) ** 2
    iyy = 0.02 + 0.004 + 2 * (1 / 6) ** 2 + (1 / 3) ** 2
    izz = 0.03 + 0.005 + 2 * ((1 / 6) ** 2 + (1 / 30) ** 2) + (1 / 3) ** 2 + (1 / 15) ** 2
    ixy = -(2 * (1 / 6) * (1 / 30) + (1 / 3) * (1 / 15))
    expected = np.array([[ixx, ixy, 0], [ixy, iyy, 0], [0, 0, izz]])
    assert np.allclose(p["inertia"], expected, atol=1e-15, rtol=1e-13)
    assert model.spec["limbs"][0]["bodies"] == [{"name": "arm", "mass": 0.0}]  # moves with the platform
    # static check: holding the pendulum horizontal takes m g x_com = 3 * 9.81 * 2/3 N m
    out = seapkm.Solver(model).solve_task(np.zeros((5, 1)))
    assert out["u"][0] == pytest.approx(19.62, rel=1e-12)


def test_fixed_joint_inside_a_limb_merges_into_that_body():
    model = _model("planar_3rrr")
    text, closures = model_to_urdf(model)
    root = etree.fromstring(text.encode())
    # a 0.1 kg point mass welded to proximal1, 0.05 m along its frame's x, rotated so that its
    # (non-isotropic) inertia is turned too
    etree.SubElement(root, "link", name="weight")
    w = root.find("link[@name='weight']")
    inertial = etree.SubElement(w, "inertial")
    etree.SubElement(inertial, "origin", xyz="0 0.01 0", rpy="0.3 0 0")
    etree.SubElement(inertial, "mass", value="0.1")
    etree.SubElement(inertial, "inertia", ixx="1e-5", ixy="0", ixz="0", iyy="2e-5", iyz="0", izz="3e-5")
    j = etree.SubElement(root, "joint", name="weight_weld", type="fixed")
    etree.SubElement(j, "parent", link="proximal1")
    etree.SubElement(j, "child", link="weight")
    etree.SubElement(j, "origin", xyz="0.05 0 0", rpy="0 0 0.7")
    merged = model_from_urdf(etree.tostring(root), closures)
    body = merged.spec["limbs"][0]["bodies"][0]
    # by hand, in the world: proximal1's frame is world-aligned at the base joint point (axis z)
    o = np.array(model.spec["limbs"][0]["joints"][0]["point"])
    c, s = np.cos(0.7), np.sin(0.7)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    c3, s3 = np.cos(0.3), np.sin(0.3)
    Rx = np.array([[1, 0, 0], [0, c3, -s3], [0, s3, c3]])
    com_w = o + np.array([0.05, 0, 0]) + Rz @ np.array([0, 0.01, 0])
    I_w = (Rz @ Rx) @ np.diag([1e-5, 2e-5, 3e-5]) @ (Rz @ Rx).T
    b0 = model.spec["limbs"][0]["bodies"][0]
    m, com, I = combine_inertials([(0.25, np.array(b0["com"]), np.array(b0["inertia"])), (0.1, com_w, I_w)])
    assert body["mass"] == pytest.approx(0.35)
    assert np.allclose(body["com"], com, atol=1e-15)
    assert np.allclose(body["inertia"], I, atol=1e-17, rtol=1e-12)
    d1, d2 = np.array(b0["com"]) - com, com_w - com  # the parallel-axis terms, written out once more
    by_hand = (np.array(b0["inertia"]) + I_w + 0.25 * (d1 @ d1 * np.eye(3) - np.outer(d1, d1))
               + 0.1 * (d2 @ d2 * np.eye(3) - np.outer(d2, d2)))
    assert np.allclose(body["inertia"], by_hand, atol=1e-17, rtol=1e-12)


# -- hostile inputs --------------------------------------------------------------------------------
def _torso_root():
    return etree.parse(TORSO_URDF).getroot()


def _edit(root, path, attr=None, value=None, remove=False):
    el = root.find(path)
    assert el is not None, path
    if remove:
        el.getparent().remove(el)
    else:
        el.set(attr, value)
    return root


def _closures(**changes):
    d = yaml.safe_load(open(TORSO_CLOSURES))
    for key, value in changes.items():
        d[key] = value
    return d


def _bad_urdf_cases():
    def limb_floating(r):
        return _edit(r, "joint[@name='leg2_j1']", "type", "floating")

    def limb_planar(r):
        return _edit(r, "joint[@name='leg2_j5']", "type", "planar")

    def mimic(r):
        etree.SubElement(r.find("joint[@name='leg1_j4']"), "mimic", joint="leg1_j1")
        return r

    def extra_joint(r):
        etree.SubElement(r, "link", name="loose")
        j = etree.SubElement(r, "joint", name="loose_hinge", type="revolute")
        etree.SubElement(j, "parent", link="leg1_b2")
        etree.SubElement(j, "child", link="loose")
        return r

    def second_root(r):
        etree.SubElement(r, "link", name="orphan")
        return r

    def loop(r):
        j = etree.SubElement(r, "joint", name="second_parent", type="fixed")
        etree.SubElement(j, "parent", link="leg2_b6")
        etree.SubElement(j, "child", link="platform")
        return r

    return [
        ("missing link", lambda r: _edit(r, "link[@name='leg3_b4']", remove=True),
         "joint 'leg3_j4': child link 'leg3_b4' is not defined"),
        ("floating joint in a limb", limb_floating, "joint 'leg2_j1' is floating"),
        ("planar joint in a limb", limb_planar, "joint 'leg2_j5' is planar"),
        ("mimic joint", mimic, "joint 'leg1_j4': mimic joints are not supported"),
        ("joint in no limb", extra_joint, "joint 'loose_hinge' (revolute, parent 'leg1_b2') belongs to no limb"),
        ("two roots", second_root, "2 root links"),
        ("a link with two parents", loop, "link 'platform' is the child of two joints"),
        ("bad number", lambda r: _edit(r, "joint[@name='leg4_j3']/origin", "xyz", "0 0 abc"),
         "joint 'leg4_j3' <origin xyz>: expected 3 numbers"),
        ("missing inertia attribute", lambda r: r.find("link[@name='leg1_b2']/inertial/inertia").attrib.pop("izz") and r,
         "link 'leg1_b2' <inertial> <inertia>: missing attribute izz"),
        ("unknown joint type", lambda r: _edit(r, "joint[@name='leg1_j1']", "type", "hinge"),
         "joint 'leg1_j1': type 'hinge' is not a URDF joint type"),
        ("zero axis", lambda r: _edit(r, "joint[@name='leg5_j2']/axis", "xyz", "0 0 0"),
         "joint 'leg5_j2' <axis xyz>: zero axis"),
        ("inertia not positive", lambda r: _edit(r, "link[@name='leg1_b2']/inertial/inertia", "ixx", "-0.5"),
         "limbs[0].bodies[1] (URDF link 'leg1_b2').inertia: not positive semidefinite"),
        ("home outside the limits", lambda r: _edit(r, "joint[@name='leg1_j3']/limit", "lower", "0.01"),
         "joint 'leg1_j3': its home value 0 is outside its limits [0.01, 0.045]"),
    ]


def _run(capsys, urdf, closures):
    code = main(["import-urdf", str(urdf), "--closures", str(closures), "--out", str(os.path.dirname(str(urdf))) + "/m.yaml"])
    out, err = capsys.readouterr()
    return code, out, err


def _assert_one_line_error(code, err, needle):
    assert code == EXIT_INPUT, err
    assert "Traceback" not in err
    assert err.count("\n") == 1 and err.startswith("seapkm import-urdf: error: "), err
    assert needle in err, err


@pytest.mark.parametrize("case", _bad_urdf_cases(), ids=lambda c: c[0])
def test_hostile_urdf_is_one_line_naming_the_element(tmp_path, capsys, case):
    _, edit, needle = case
    urdf = tmp_path / "robot.urdf"
    urdf.write_bytes(etree.tostring(edit(_torso_root())))
    code, _, err = _run(capsys, urdf, TORSO_CLOSURES)
    _assert_one_line_error(code, err, needle)


@pytest.mark.parametrize("content,needle", [
    (b"<robot name='x'><link name='a'></robot>", "malformed XML"),
    (open(TORSO_URDF, "rb").read()[:5000], "malformed XML"),
    (bytes(range(256)) * 40, "not a URDF (binary data)"),
    (b"\x89PNG\r\n\x1a\n" + os.urandom(3000).replace(b"\x00", b"\x01"), "malformed XML"),
    (b"<sdf version='1.6'><model name='m'/></sdf>", "not a URDF: the root element is <sdf>"),
    (b"<?xml version='1.0'?><!DOCTYPE r [<!ENTITY a 'aaaa'>]><robot name='r'>&a;</robot>", "DOCTYPE"),
    (b"", "malformed XML"),
], ids=["unclosed", "truncated", "binary", "png", "sdf", "entities", "empty"])
def test_malformed_or_binary_file_is_one_line(tmp_path, capsys, content, needle):
    urdf = tmp_path / "robot.urdf"
    urdf.write_bytes(content)
    code, _, err = _run(capsys, urdf, TORSO_CLOSURES)
    _assert_one_line_error(code, err, needle)


@pytest.mark.parametrize("changes,needle", [
    ({"limbs": [{"name": "leg1", "link": "no_such_link"}]}, "limbs[0].link: no link 'no_such_link'"),
    ({"platform": {"link": "plate"}}, "platform.link: no link 'plate'"),
    ({"actuators": {"leg1_j9": {"stiffness": 1.0, "motor_inertia": 1.0}}}, "actuators.leg1_j9: no joint 'leg1_j9'"),
    ({"actuators": {"leg1_j3": {"stiffness": 1.0}}}, "actuators.leg1_j3.motor_inertia: missing"),
    ({"home": {"leg1_j7": 0.1}}, "home.leg1_j7: no limb joint 'leg1_j7'"),
    ({"colour": "red"}, ".colour: unknown field"),
    ({"redundancy": "least-squares"}, "redundancy: expected 'minimum-norm'"),
    ({"platform": {"link": "platform", "task": ["x", "w"]}}, "platform.task: unknown task coordinate 'w'"),
    ({"limbs": [{"name": "leg1", "link": "leg1_b6", "meets": "leg2_b6"}]}, "limbs[0].meets: link 'leg2_b6' is not fixed to the platform"),
], ids=["cut link", "platform link", "actuator joint", "sea parameter", "home joint", "unknown field", "redundancy",
        "task", "meets"])
def test_bad_closures_are_one_line(tmp_path, capsys, changes, needle):
    closures = tmp_path / "closures.yaml"
    closures.write_text(yaml.safe_dump(_closures(**changes)))
    code, _, err = _run(capsys, TORSO_URDF, closures)
    _assert_one_line_error(code, err, needle)


def test_closures_file_malformed_or_binary(tmp_path, capsys):
    for content, needle in ((b"platform: [link", "closures.yaml"), (b"\x00\x01\x02" * 100, "binary data"),
                            (b"- just\n- a list\n", "expected a mapping at the top level")):
        closures = tmp_path / "closures.yaml"
        closures.write_bytes(content)
        code, _, err = _run(capsys, TORSO_URDF, closures)
        _assert_one_line_error(code, err, needle)


def test_missing_files_are_one_line(tmp_path, capsys):
    code, _, err = _run(capsys, tmp_path / "nope.urdf", TORSO_CLOSURES)
    _assert_one_line_error(code, err, "nope.urdf: cannot read the URDF")
    code, _, err = _run(capsys, TORSO_URDF, tmp_path / "nope.yaml")
    _assert_one_line_error(code, err, "nope.yaml: cannot read the closures file")


def test_without_yourdfpy_the_error_says_what_to_install(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "yourdfpy", None)  # import yourdfpy -> ImportError
    with pytest.raises(UrdfError, match=r"URDF support needs the package yourdfpy: pip install 'seapkm\[urdf\]'"):
        model_from_urdf(TORSO_URDF, TORSO_CLOSURES)
    with pytest.raises(UrdfError, match="needs the package yourdfpy"):
        model_to_urdf(_model("planar_3rrr"))


def test_continuous_joints_are_revolutes_without_limits():
    model = model_from_urdf(TORSO_URDF, TORSO_CLOSURES)
    assert all("limits" not in j for j in model.spec["limbs"][0]["joints"] if j["name"] != "leg1_j3")
    assert model.spec["limbs"][0]["joints"][2]["limits"] == pytest.approx([-0.045, 0.045])


def test_limb_hanging_from_the_platform_is_rejected():
    text, closures = model_to_urdf(_model("planar_3rrr"))
    root = etree.fromstring(text.encode())
    # re-parent limb 2's first link onto the platform: its chain now runs through the platform
    _edit(root, "joint[@name='base2']/parent", "link", "platform")
    with pytest.raises(UrdfError, match="lies beyond the platform"):
        model_from_urdf(etree.tostring(root), closures)
