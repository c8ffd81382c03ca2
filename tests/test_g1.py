"""Tests of the Unitree G1, built at load time from example-robot-data's URDF (src/poise/robot/specs/g1.yaml).

Real MuJoCo, nothing mocked (except the missing-package message). The tests that need
the URDF skip when example-robot-data is not installed (``pip install 'poise[robots]'``):
the wheel has no importable module, so ``pytest.importorskip`` cannot see it; its
distribution metadata can.
"""

from __future__ import annotations

import importlib.metadata
import json
import math
from functools import cache

import mujoco
import numpy as np
import pytest

from sim_helpers import needs_g1

from poise.config import build_scenario
from poise.control.integrated import INTEGRATED_PITCH
from poise.loop import RunOutcome
import poise
from poise.robot.info import robot_info
from poise.robot.model import RobotModel
from poise.robot.registry import SPECS, load_robot
from poise.robot.robot_data import RobotDataMissing, example_robot_data_dir
from poise.robot.urdf import load_urdf
from poise.robot.user_robot import load_robot_spec
from poise.yaml_file import read_yaml

try:
    URDF = example_robot_data_dir("g1_description") / "urdf" / "g1_29dof_rev_1_0.urdf"
except RobotDataMissing:
    URDF = None
G1 = load_robot("g1") if URDF is not None else None
#: The spec file's sole: the rectangle and F/T height (in the RobotSpec) and the plane below the ankle (its build).
G1_FILE = read_yaml(SPECS / "g1.yaml")
G1_SOLE_X_M = tuple(G1_FILE["feet"]["left"]["sole_x_m"])
G1_SOLE_Y_M = tuple(G1_FILE["feet"]["left"]["sole_y_m"])
G1_FT_HEIGHT_M = G1_FILE["feet"]["left"]["ft_height_m"]
G1_SOLE_PLANE_Z_M = G1_FILE["build"]["soles"]["left"]["plane_z_m"]

G = 9.81
COMAN_MASS_KG = 31.2  # the paper's robot: its 180 N push is scaled by m_G1 / this
LEGS = ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    """The compiled G1 model."""
    return G1.compile()


@pytest.fixture(scope="module")
def urdf_model() -> mujoco.MjModel:
    """The URDF as MuJoCo imports it, before poise's additions."""
    return load_urdf(URDF).compile()


def stand_data(model: mujoco.MjModel) -> mujoco.MjData:
    """Fresh data at the ``stand`` keyframe, kinematics computed."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    mujoco.mj_forward(model, data)
    return data


def box_corners(model: mujoco.MjModel, data: mujoco.MjData, geom: str) -> np.ndarray:
    """World positions (8 × 3) of the corners of box geom ``geom``."""
    g = model.geom(geom).id
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return data.geom_xpos[g] + (signs * model.geom_size[g]) @ data.geom_xmat[g].reshape(3, 3).T


@cache
def _run(key: str) -> RunOutcome:
    """Run the scenario of these JSON fields."""
    return poise.run(build_scenario(json.loads(key), "test"))


def run(controller: str, push: dict | None = None, duration_s: float = 5.0) -> RunOutcome:
    """Run (once per test process) a G1 scenario."""
    fields = {"robot": "g1", "controller": controller, "duration_s": duration_s}
    if push is not None:
        fields["push"] = push
    return _run(json.dumps(fields, sort_keys=True))


def paper_push_at_pelvis(model: mujoco.MjModel) -> dict:
    """The paper's 180 N, 0.1 s half-sine push, scaled to the G1's mass, at the pelvis."""
    mass = float(model.body_subtreemass[model.body("pelvis").id])
    return {"peak_n": 180.0 * mass / COMAN_MASS_KG, "duration_s": 0.1, "shape": "half-sine", "body": "pelvis",
            "at_s": 1.0}


def test_missing_package_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without example-robot-data, building the G1 fails with one line naming the extra to install."""
    def missing(name: str) -> None:
        """The metadata lookup of an uninstalled package."""
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "distribution", missing)
    with pytest.raises(RobotDataMissing, match=r"pip install 'poise\[robots\]'") as error:
        load_robot_spec(SPECS / "g1.yaml")
    assert "\n" not in str(error.value)


@needs_g1
def test_model_loads_and_spec_checks(model: mujoco.MjModel) -> None:
    """The model has a free pelvis, 29 servoed joints with 6-DOF legs, and every name the spec needs."""
    G1.check(model)
    assert model.joint("root").type == mujoco.mjtJoint.mjJNT_FREE
    assert model.body(int(model.jnt_bodyid[model.joint("root").id])).name == "pelvis"
    assert model.nu == 29 and model.nq == 7 + 29
    for foot in G1.feet:
        assert foot.leg_joints == tuple(f"{foot.name}_{j}_joint" for j in LEGS)
    assert model.opt.timestep == pytest.approx(0.001)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    mass = float(model.body_subtreemass[model.body("pelvis").id])
    assert mass == pytest.approx(33.34, abs=0.01)
    upper = float(model.body_subtreemass[model.body("waist_yaw_link").id])
    assert G1.upper_mass_kg == pytest.approx(upper, abs=1e-4)
    assert G1.lower_mass_kg == pytest.approx(mass - upper, abs=1e-4)


@needs_g1
def test_servos_use_the_urdf_limits(model: mujoco.MjModel, urdf_model: mujoco.MjModel) -> None:
    """Each joint has a position servo: effort from the URDF, kp = effort / 0.1 rad, kv = 0.05 s·kp, armature."""
    for a in range(model.nu):
        joint = model.joint(int(model.actuator_trnid[a, 0]))
        assert model.actuator(a).name == joint.name
        effort = float(urdf_model.jnt_actfrcrange[urdf_model.joint(joint.name).id, 1])
        kp, kv = model.actuator_gainprm[a, 0], -model.actuator_biasprm[a, 2]
        assert model.actuator_biasprm[a, 1] == -kp
        assert kp == pytest.approx(effort / 0.1) and kv == pytest.approx(0.05 * kp)
        assert np.allclose(model.actuator_forcerange[a], [-effort, effort])
        assert np.allclose(model.actuator_ctrlrange[a], model.jnt_range[joint.id])
        assert 0.003 <= model.dof_armature[joint.dofadr[0]] <= 0.03
    # Passive stance: the two ankles' stiffness well above what gravity takes, m·g·z_c.
    info = robot_info(RobotModel(G1, model), 0.005)
    ankle = model.actuator_gainprm[model.actuator("left_ankle_pitch_joint").id, 0]
    assert 2 * ankle > 3 * info.mass_kg * G * info.com_height_m


@needs_g1
def test_collision_geometry(model: mujoco.MjModel) -> None:
    """Robot geoms touch only the floor; collision uses primitives only; the visual meshes collide with nothing."""
    floor = model.geom("floor").id
    assert (model.geom_contype[floor], model.geom_conaffinity[floor]) == (1, 2)
    colliding = [g for g in range(model.ngeom) if g != floor and (model.geom_contype[g] or model.geom_conaffinity[g])]
    assert len(colliding) > 20
    for g in colliding:
        assert (model.geom_contype[g], model.geom_conaffinity[g]) == (2, 1)
        assert model.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH
    meshes = [g for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH]
    assert len(meshes) >= 30  # the visuals are kept
    assert all(model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0 for g in meshes)
    for side in ("left", "right"):  # only the sole collides below the ankle
        ankle = {model.body(f"{side}_ankle_pitch_link").id, model.body(f"{side}_ankle_roll_link").id}
        assert not [g for g in colliding if model.geom_bodyid[g] in ankle]


@needs_g1
def test_sole_is_the_urdf_foot_contact(model: mujoco.MjModel, urdf_model: mujoco.MjModel) -> None:
    """The sole box spans the URDF's four foot contact spheres; sole and F/T sites sit where the spec says."""
    for side in ("left", "right"):
        ankle = urdf_model.body(f"{side}_ankle_roll_link").id
        spheres = [g for g in range(urdf_model.ngeom) if urdf_model.geom_bodyid[g] == ankle
                   and urdf_model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE]
        assert len(spheres) == 4
        low = np.min([urdf_model.geom_pos[g] - urdf_model.geom_size[g][0] for g in spheres], axis=0)
        high = np.max([urdf_model.geom_pos[g] + urdf_model.geom_size[g][0] for g in spheres], axis=0)
        assert np.allclose([low[0], high[0]], G1_SOLE_X_M) and np.allclose([low[1], high[1]], G1_SOLE_Y_M)
        assert low[2] == pytest.approx(G1_SOLE_PLANE_Z_M)
        sole = model.body(f"{side}_sole")
        assert model.body(int(model.body_parentid[sole.id])).name == f"{side}_ankle_roll_link"
        assert model.body_jntnum[sole.id] == 0
        assert np.allclose(model.body_pos[sole.id], [0, 0, G1_SOLE_PLANE_Z_M])
        assert np.allclose(model.site(f"{side}_sole_site").pos, 0.0)
        assert np.allclose(model.site(f"{side}_ft").pos, [0, 0, G1_FT_HEIGHT_M])
        g = model.geom(f"{side}_sole_geom").id
        assert model.geom_bodyid[g] == sole.id and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
        assert np.allclose(model.geom_pos[g][:2] - model.geom_size[g][:2], [G1_SOLE_X_M[0], G1_SOLE_Y_M[0]])
        assert np.allclose(model.geom_pos[g][:2] + model.geom_size[g][:2], [G1_SOLE_X_M[1], G1_SOLE_Y_M[1]])
        assert model.geom_pos[g][2] - model.geom_size[g][2] == pytest.approx(0.0)


@needs_g1
def test_stand_keyframe(model: mujoco.MjModel) -> None:
    """At `stand` the soles are flat on z = 0, knees bent, CoM 0.66 m high over the soles' centre, torso upright."""
    data = stand_data(model)
    key = model.key("stand")
    assert np.allclose(key.ctrl, key.qpos[7:])  # the servos hold the posture
    for side in ("left", "right"):
        bottom = np.sort(box_corners(model, data, f"{side}_sole_geom")[:, 2])[:4]
        assert np.abs(bottom).max() < 1e-5 and np.ptp(bottom) < 1e-9  # flat, on the floor
        assert data.joint(f"{side}_knee_joint").qpos[0] > 0.5
    assert np.allclose(data.xmat[model.body("torso_link").id].reshape(3, 3), np.eye(3), atol=1e-9)
    com = data.subtree_com[model.body("pelvis").id]
    assert 0.6 <= com[2] <= 0.7
    info = robot_info(RobotModel(G1, model), 0.005)
    assert info.com_height_m == pytest.approx(0.66, abs=1e-4)
    polygon = info.support_polygon_m
    margin_x = min(com[0] - polygon[:, 0].min(), polygon[:, 0].max() - com[0])
    margin_y = min(com[1] - polygon[:, 1].min(), polygon[:, 1].max() - com[1])
    assert margin_x > 0.085 and margin_y > 0.14  # inside, at the centre of the feet
    for j in range(1, model.njnt):
        lo, hi = model.jnt_range[j]
        assert lo <= data.qpos[model.jnt_qposadr[j]] <= hi
    floor, fromto = model.geom("floor").id, np.zeros(6)
    soles = {model.geom(f"{s}_sole_geom").id for s in ("left", "right")}
    for g in range(model.ngeom):  # nothing but the soles near the floor
        if model.geom_contype[g] == 2 and g not in soles:
            assert mujoco.mj_geomDistance(model, data, g, floor, 1.0, fromto) > 0.05


@needs_g1
def test_open_loop_stands() -> None:
    """Holding the posture open loop for 5 s: no fall, the CoM stays within 1 mm, the loads equal the weight."""
    outcome = run("open-loop")
    log = outcome.result.log
    assert not outcome.result.fell
    com = log["com_true_m"]
    assert np.abs(com - com[0]).max() < 1e-3
    weight = outcome.result.info.mass_kg * G
    assert log["foot_loads_n"][-1].sum() == pytest.approx(weight, rel=0.01)
    assert log["foot_loads_n"][-1][0] == pytest.approx(weight / 2, rel=0.05)


@needs_g1
def test_integrated_rejects_the_scaled_pelvis_push(model: mujoco.MjModel) -> None:
    """Under the paper's push scaled to the G1 (192 N, 0.1 s, pelvis) integrated stays up, beating the open loop:
    its CoM moves less and settles sooner (measured 4.0 against 5.6 cm, 1.57 against 3.49 s). Its pitch loop,
    bounded by the trunk's reaction on the ZMP, does not brake the trunk while the ZMP is at the toes: the trunk
    yields to the push within its range (31°; held upright, 0.2°, the CoM ran 6.0 cm) and comes back upright."""
    push = paper_push_at_pelvis(model)
    assert push["peak_n"] == pytest.approx(192.4, abs=0.1)
    integrated, open_loop = run("integrated", push), run("open-loop", push)
    m, o = integrated.metrics, open_loop.metrics
    assert not integrated.result.fell
    assert m["com_dev_max_m"] < o["com_dev_max_m"]
    assert m["com_settling_time_s"] < min(2.5, o["com_settling_time_s"])
    assert abs(m["com_final_offset_m"]) < 0.005
    pitch = np.degrees(integrated.result.log["torso_pitch_true_rad"])
    assert m["torso_pitch_max_deg"] < np.degrees(INTEGRATED_PITCH.max_angle_rad) + 3.0
    assert abs(pitch[-1] - pitch[0]) < 2.0
    assert math.isfinite(m["zmp_margin_min_m"])


def test_a_missing_example_robot_data_says_how_to_install_it_from_a_checkout(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    import importlib.metadata

    def missing(name: str):  # type: ignore[no-untyped-def]
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "distribution", missing)
    with pytest.raises(RobotDataMissing, match=r"pip install '\.\[robots\]'"):
        example_robot_data_dir("g1_description")
