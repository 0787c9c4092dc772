"""The rigid-body library against Pinocchio (PyPI `pin`) on the same URDF files.

For each shipped robot, >= 1000 random states inside the joint limits, spread over 12 option
sets (base upright / tilted / upside down x payload and tool offset on/off x mass multiplier
1 / 1.37). The Rust side runs in `rigid_body_probe` (fmus/rigid-body/src/bin), which reads
states on stdin and prints every algorithm's result. Tolerances (issue 2): forward kinematics
and Jacobian 1e-12 absolute; RNEA, CRBA, gravity, nonlinear effects, ABA (and C, J̇q̇)
1e-9 relative to the largest entry. `pytest -s` prints the largest deviation per algorithm.
"""

import subprocess
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from conftest import cargo_target_dir, seed

REPO = Path(__file__).resolve().parents[2]
ROBOTS = {
    "panda": ("panda.urdf", "panda_link0", "panda_link8"),
    "kinova_gen3": ("kinova_gen3.urdf", "base_link", "end_effector_link"),
    "ur10": ("ur10.urdf", "base_link", "flange"),
}
STATES_PER_OPTION_SET = 90  # x 12 option sets = 1080 states per robot
BASES = {
    "upright": ([0.1, -0.2, 0.3], [0.0, 0.0, 0.0]),
    "tilted": ([0.5, 0.2, 1.1], [0.4, -0.3, 0.7]),
    "upside_down": ([0.0, 0.0, 2.0], [np.pi, 0.0, 0.0]),
}
GRAVITY_WORLD = [0.0, 0.0, -9.81]
PAYLOAD = dict(mass=0.7, com=[0.01, -0.02, 0.05], inertia=[2e-3, 1e-4, -2e-4, 3e-3, 3e-4, 1.5e-3])
TOOL = ([0.02, -0.01, 0.1], [0.1, 0.2, 0.3])
# Forward kinematics (m, and unit rotation entries) and Jacobian columns (m/rad, 1) of arms with
# ~1 m reach: an absolute bound is relative to that unit scale. 1e-12 is ~4 500 ulps of it: our
# Rust and Pinocchio's C++ differ only in evaluation order (measured ~1e-15), so a Pinocchio or
# numpy build with other last digits still passes, while a wrong frame or axis shows at 1e-3.
ABS_KINEMATICS = 1e-12
# Dynamics relative to the largest entry of each result (torques from 1e-3 to 350 N m, so an
# absolute bound would mean nothing); 1e-9 leaves room for the condition number of M(q) in ABA.
REL_DYNAMICS = 1e-9


@pytest.fixture(scope="module")
def rigid_body_probe() -> Path:
    subprocess.run(
        ["cargo", "build", "--quiet", "-p", "rigid-body", "--bin", "rigid_body_probe"],
        cwd=REPO, check=True,
    )
    exe = cargo_target_dir() / "debug" / "rigid_body_probe"
    assert exe.exists(), exe
    return exe


def option_sets():
    for base_name, base in BASES.items():
        for with_payload in (False, True):
            for multiplier in (1.0, 1.37):
                yield dict(base_name=base_name, base=base, payload=with_payload,
                           multiplier=multiplier)


def options_line(o) -> str:
    xyz, rpy = o["base"]
    p = PAYLOAD if o["payload"] else dict(mass=0.0, com=[0, 0, 0], inertia=[0] * 6)
    tool = TOOL if o["payload"] else ([0, 0, 0], [0, 0, 0])
    nums = [*xyz, *rpy, *GRAVITY_WORLD, o["multiplier"], p["mass"], *p["com"], *p["inertia"],
            *tool[0], *tool[1]]
    return "options " + " ".join(repr(float(x)) for x in nums)


def inertia_matrix(i6):
    ixx, ixy, ixz, iyy, iyz, izz = i6
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def pinocchio_model(urdf: Path, base: str, tip: str, o):
    model = pin.buildModelFromUrdf(str(urdf))
    base_frame = model.frames[model.getFrameId(base)]
    # The shipped robots' base link is the URDF root: pinocchio's world frame is our base frame.
    assert base_frame.parentJoint == 0 and base_frame.placement.isIdentity()
    tip_id = model.getFrameId(tip)
    chain, j = set(), model.frames[tip_id].parentJoint
    while j != 0:
        chain.add(j)
        j = model.parents[j]
    lock = [j for j in range(1, model.njoints) if j not in chain]
    if lock:
        model = pin.buildReducedModel(model, lock, pin.neutral(model))
        tip_id = model.getFrameId(tip)
    r_world_base = pin.rpy.rpyToMatrix(*o["base"][1])
    model.gravity = pin.Motion(r_world_base.T @ np.array(GRAVITY_WORLD), np.zeros(3))
    k = o["multiplier"]
    for j in range(1, model.njoints):
        body = model.inertias[j]
        model.inertias[j] = pin.Inertia(body.mass * k, body.lever, body.inertia * k)
    tip_frame = model.frames[tip_id]
    tool_in_flange = pin.SE3.Identity()
    if o["payload"]:
        payload = pin.Inertia(PAYLOAD["mass"], np.array(PAYLOAD["com"]),
                              inertia_matrix(PAYLOAD["inertia"]))
        model.inertias[tip_frame.parentJoint] += tip_frame.placement.act(payload)
        tool_in_flange = pin.SE3(pin.rpy.rpyToMatrix(*TOOL[1]), np.array(TOOL[0]))
    tool_id = model.addFrame(pin.Frame("probe_tool", tip_frame.parentJoint, tip_id,
                                       tip_frame.placement * tool_in_flange,
                                       pin.FrameType.OP_FRAME))
    return model, tip_id, tool_id


def random_states(model: pin.Model, rng, count):
    """States (q, q̇, q̈, τ) in our coordinates (one angle per joint, also for continuous
    joints, which Pinocchio holds as cos/sin): q inside the joint limits."""
    vmax = np.minimum(model.velocityLimit, 3.0)
    emax = np.minimum(model.effortLimit, 400.0)
    for _ in range(count):
        q = np.empty(model.nv)
        for joint in model.joints[1:]:
            if joint.nq == 2:  # continuous joint: unbounded angle
                q[joint.idx_v] = rng.uniform(-np.pi, np.pi)
            else:
                lo = model.lowerPositionLimit[joint.idx_q]
                hi = model.upperPositionLimit[joint.idx_q]
                q[joint.idx_v] = rng.uniform(lo, hi)
        qd = rng.uniform(-vmax, vmax)
        qdd = rng.uniform(-5.0, 5.0, model.nv)
        tau = rng.uniform(-emax, emax)
        yield q, qd, qdd, tau


def pinocchio_configuration(model: pin.Model, q):
    """Our joint angles as a Pinocchio configuration (cos/sin for continuous joints)."""
    config = np.empty(model.nq)
    for joint in model.joints[1:]:
        angle = q[joint.idx_v]
        if joint.nq == 2:
            config[joint.idx_q:joint.idx_q + 2] = [np.cos(angle), np.sin(angle)]
        else:
            config[joint.idx_q] = angle
    return config


def pinocchio_results(model, data, tip_id, tool_id, q, qd, qdd, tau):
    n = model.nv
    q = pinocchio_configuration(model, q)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    poses = [np.concatenate([data.oMi[j].rotation.ravel(), data.oMi[j].translation])
             for j in range(1, model.njoints)]
    flange = np.concatenate([data.oMf[tip_id].rotation.ravel(), data.oMf[tip_id].translation])
    tool = np.concatenate([data.oMf[tool_id].rotation.ravel(), data.oMf[tool_id].translation])
    j_base = pin.computeFrameJacobian(model, data, q, tool_id, pin.LOCAL_WORLD_ALIGNED).copy()
    j_local = pin.computeFrameJacobian(model, data, q, tool_id, pin.LOCAL).copy()
    pin.forwardKinematics(model, data, q, qd, np.zeros(n))
    jd_base = pin.getFrameClassicalAcceleration(model, data, tool_id, pin.LOCAL_WORLD_ALIGNED).vector
    jd_local = pin.getFrameAcceleration(model, data, tool_id, pin.LOCAL).vector
    m = pin.crba(model, data, q).copy()
    m = np.triu(m) + np.triu(m, 1).T
    jjt = j_base @ j_base.T
    return {
        "fk": np.concatenate(poses + [flange, tool]),
        "jacobian": np.concatenate([j_base.ravel(), j_local.ravel()]),
        "jdot_qd": np.concatenate([jd_base, jd_local]),
        "rnea": pin.rnea(model, data, q, qd, qdd).copy(),
        "gravity": pin.computeGeneralizedGravity(model, data, q).copy(),
        "nle": pin.nonLinearEffects(model, data, q, qd).copy(),
        "crba": m.ravel(),
        "coriolis": pin.computeCoriolisMatrix(model, data, q, qd).copy().ravel(),
        "aba": pin.aba(model, data, q, qd, tau).copy(),
        "manipulability": np.array([np.linalg.det(jjt)]),
        # det(J Jᵀ) rounds with an absolute error ~ eps ‖J Jᵀ‖⁶: its natural scale near
        # singular poses, where the value itself goes to 0.
        "manipulability_scale": np.linalg.norm(jjt, 2) ** 6,
    }


def split_probe_line(line: str, n: int):
    x = np.array([float(t) for t in line.split()[1:]])
    sizes = [("fk", 12 * n + 24), ("jacobian", 12 * n), ("jdot_qd", 12), ("rnea", n),
             ("gravity", n), ("nle", n), ("crba", n * n), ("coriolis", n * n), ("aba", n),
             ("manipulability", 1), ("manipulability_sqrt", 1)]
    out, k = {}, 0
    for name, size in sizes:
        out[name] = x[k:k + size]
        k += size
    assert k == len(x), (k, len(x))
    return out


ABSOLUTE = {"fk", "jacobian"}
ALGORITHMS = ["fk", "jacobian", "jdot_qd", "rnea", "crba", "gravity", "nle", "coriolis", "aba",
              "manipulability"]


def compare_with_pinocchio(label, urdf: Path, base, tip, probe, states_per_option_set):
    rng = np.random.default_rng(seed("RIGID_BODY_SEED", 20261213))
    commands = [f"model {urdf} {base} {tip}"]
    expected = []
    for o in option_sets():
        model, tip_id, tool_id = pinocchio_model(urdf, base, tip, o)
        data = model.createData()
        commands.append(options_line(o))
        for q, qd, qdd, tau in random_states(model, rng, states_per_option_set):
            commands.append("state " + " ".join(repr(float(v)) for v in (*q, *qd, *qdd, *tau)))
            expected.append(pinocchio_results(model, data, tip_id, tool_id, q, qd, qdd, tau))
    run = subprocess.run([str(probe)], input="\n".join(commands) + "\n",
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    lines = [l for l in run.stdout.splitlines() if l.startswith("result ")]
    assert len(lines) == len(expected)
    n = len(expected[0]["aba"])
    worst = dict.fromkeys(ALGORITHMS, 0.0)
    for line, ref in zip(lines, expected):
        got = split_probe_line(line, n)
        # Both from our probe: sqrt(m)^2 equals m to a few ulps of m itself (relative, since
        # the manipulability spans many decades; atol only so that m = 0 compares equal).
        assert np.isclose(got["manipulability_sqrt"][0] ** 2, max(got["manipulability"][0], 0.0),
                          rtol=1e-12, atol=1e-300)
        for name in ALGORITHMS:
            dev = np.max(np.abs(got[name] - ref[name]))
            if name == "manipulability":
                dev /= ref["manipulability_scale"]
            elif name not in ABSOLUTE:
                dev /= max(np.max(np.abs(ref[name])), 1e-300)
            worst[name] = max(worst[name], dev)
    print(f"\n{label}: {len(expected)} states, largest deviation from Pinocchio "
          "(fk, jacobian absolute; manipulability relative to ‖J Jᵀ‖⁶; others relative to the "
          "largest entry):")
    for name in ALGORITHMS:
        print(f"  {name:15s} {worst[name]:.2e}")
    for name in ALGORITHMS:
        limit = ABS_KINEMATICS if name in ABSOLUTE else REL_DYNAMICS
        assert worst[name] <= limit, f"{label} {name}: {worst[name]:.3e} > {limit:.0e}"
    return len(expected)


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_rigid_body_agrees_with_pinocchio(robot, rigid_body_probe):
    file_name, base, tip = ROBOTS[robot]
    count = compare_with_pinocchio(robot, REPO / "robots" / file_name, base, tip,
                                   rigid_body_probe, STATES_PER_OPTION_SET)
    assert count >= 1000


def inertial_xml(mass, xyz, rpy, i6):
    ixx, ixy, ixz, iyy, iyz, izz = i6
    return (f'<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>'
            '</inertial>')


# Every feature the shipped robots do not exercise: an unaligned and a negative axis, a
# prismatic and a continuous joint, inertial origins with rpy, fixed links with mass merged into
# the moving body (also one hanging from a massless moving link), a massive fixed link before
# the first moving joint (belongs to the base), an off-chain revolute joint (locked at 0, its
# link merged), and fixed joints before the flange.
FEATURE_URDF = f"""<?xml version="1.0"?>
<robot name="features">
  <link name="root"/>
  <link name="mount">{inertial_xml(2.0, "0 0 0.05", "0 0 0", [0.01, 0, 0, 0.01, 0, 0.02])}</link>
  <joint name="mount_joint" type="fixed"><parent link="root"/><child link="mount"/>
    <origin xyz="0.1 0 0.1" rpy="0 0 0.3"/></joint>
  <link name="l1">{inertial_xml(1.5, "0.02 0.01 0.1", "0.2 -0.1 0.4", [0.02, 0.001, -0.002, 0.025, 0.003, 0.015])}</link>
  <joint name="j1" type="revolute"><parent link="mount"/><child link="l1"/>
    <origin xyz="0 0.05 0.2" rpy="0.1 0.2 -0.3"/><axis xyz="0.3 -0.5 0.8"/>
    <limit lower="-2.5" upper="2.0" effort="80" velocity="2"/></joint>
  <link name="l1_cover">{inertial_xml(0.4, "0.01 0 0", "0.5 0.5 0", [0.002, 0, 0, 0.003, 0, 0.004])}</link>
  <joint name="l1_cover_joint" type="fixed"><parent link="l1"/><child link="l1_cover"/>
    <origin xyz="0 0.1 0.1" rpy="0 0.4 0"/></joint>
  <link name="l2">{inertial_xml(1.1, "0 0.1 0", "0 0 0", [0.01, 0, 0.001, 0.004, 0, 0.01])}</link>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.3" rpy="-0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.3" effort="200" velocity="0.5"/></joint>
  <link name="l3"/>
  <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.05 0.2 0" rpy="0 1.5707963267948966 0"/><axis xyz="1 0 0"/>
    <limit effort="40" velocity="3"/></joint>
  <link name="l3_body">{inertial_xml(0.8, "0 0 0.1", "0 0 0", [0.006, 0, 0, 0.006, 0, 0.002])}</link>
  <joint name="l3_body_joint" type="fixed"><parent link="l3"/><child link="l3_body"/>
    <origin xyz="0 0 0.05" rpy="0.3 0 0"/></joint>
  <link name="l4">{inertial_xml(0.6, "0.01 0.02 0.03", "0 0 0", [0.002, 0.0001, 0, 0.0025, 0, 0.0015])}</link>
  <joint name="j4" type="revolute"><parent link="l3_body"/><child link="l4"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="20" velocity="3"/></joint>
  <link name="finger">{inertial_xml(0.1, "0 0 0.02", "0 0 0", [1e-4, 0, 0, 1e-4, 0, 5e-5])}</link>
  <joint name="finger_joint" type="revolute"><parent link="l4"/><child link="finger"/>
    <origin xyz="0.03 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
  <link name="wrist_frame"/>
  <joint name="wrist_frame_joint" type="fixed"><parent link="l4"/><child link="wrist_frame"/>
    <origin xyz="0 0 0.04" rpy="0 0 1.0"/></joint>
  <link name="tip"/>
  <joint name="tip_joint" type="fixed"><parent link="wrist_frame"/><child link="tip"/>
    <origin xyz="0.01 0 0.06" rpy="3.141592653589793 0 0"/></joint>
</robot>
"""


def test_rigid_body_urdf_features_agree_with_pinocchio(rigid_body_probe, tmp_path):
    urdf = tmp_path / "features.urdf"
    urdf.write_text(FEATURE_URDF)
    compare_with_pinocchio("feature robot", urdf, "root", "tip", rigid_body_probe, 25)
