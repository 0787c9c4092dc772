"""Independent Pinocchio (PyPI `pin`) models of the JointController and RobotPlant FMUs.

Shared by tests/python/test_joint_controller.py and test_robot_plant.py, and the writer of their
reference results: `python tests/python/jcplant_reference.py` rewrites
reference/JointController_ref.csv and reference/RobotPlant_ref.csv from the models below.

The robot model is Pinocchio's, built from the repo's robots/ URDFs (the files the FMUs carry in
resources/robots/), with the FMU parameters applied the Pinocchio way: gravity R_world_baseᵀ g
in the base frame, every body's inertia scaled by the mass multiplier, the payload inertia
placed at the flange frame and added to the last joint's body. Torque limits: the thesis's
Table B.1, typed here from the thesis, not read from the Rust code.
"""

import csv
import math
import pathlib

import numpy as np
import pinocchio as pin

REPO = pathlib.Path(__file__).resolve().parents[2]
REFERENCE_DIR = pathlib.Path(__file__).resolve().parent / "reference"
GRAVITY_WORLD = np.array([0.0, 0.0, -9.81])
READY = np.array([0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4])
MAX_JOINTS = 7

# name: (file, base link, flange link, thesis Table B.1 limits in N m)
ROBOTS = {
    "panda": ("panda.urdf", "panda_link0", "panda_link8", [87, 87, 87, 87, 12, 12, 12]),
    "kinova_gen3": ("kinova_gen3.urdf", "base_link", "end_effector_link", [54, 54, 54, 54, 34, 34, 34]),
    "ur10": ("ur10.urdf", "base_link", "flange", [330, 330, 150, 56, 56, 56]),
}


def joint_names(base, n=MAX_JOINTS):
    return [f"{base}[{i}]" for i in range(1, n + 1)]


class RobotReference:
    """A Pinocchio model of one robot with the FMUs' per-robot parameters."""

    def __init__(self, robot="panda", base_p=(0, 0, 0), base_rpy=(0, 0, 0), payload_mass=0.0,
                 payload_com=(0, 0, 0), payload_inertia=(0,) * 6, mass_multiplier=1.0,
                 tool_p=(0, 0, 0), tool_rpy=(0, 0, 0)):
        file_name, base, tip, limits = ROBOTS[robot]
        self.params = dict(robot=robot, base_p=base_p, base_rpy=base_rpy, payload_mass=payload_mass,
                           payload_com=payload_com, payload_inertia=payload_inertia,
                           mass_multiplier=mass_multiplier, tool_p=tool_p, tool_rpy=tool_rpy)
        model = pin.buildModelFromUrdf(str(REPO / "robots" / file_name))
        assert model.frames[model.getFrameId(base)].parentJoint == 0
        assert model.nq == model.nv == len(limits)
        self.base_in_world = pin.SE3(pin.rpy.rpyToMatrix(*base_rpy), np.array(base_p, float))
        model.gravity = pin.Motion(self.base_in_world.rotation.T @ GRAVITY_WORLD, np.zeros(3))
        for j in range(1, model.njoints):
            body = model.inertias[j]
            model.inertias[j] = pin.Inertia(body.mass * mass_multiplier, body.lever,
                                            body.inertia * mass_multiplier)
        self.tip_id = model.getFrameId(tip)
        tip_frame = model.frames[self.tip_id]
        if payload_mass > 0:
            ixx, iyy, izz, ixy, ixz, iyz = payload_inertia
            inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            payload = pin.Inertia(payload_mass, np.array(payload_com, float), inertia)
            model.inertias[tip_frame.parentJoint] += tip_frame.placement.act(payload)
        tool_in_flange = pin.SE3(pin.rpy.rpyToMatrix(*tool_rpy), np.array(tool_p, float))
        self.tool_id = model.addFrame(pin.Frame("reference_tool", tip_frame.parentJoint, self.tip_id,
                                                tip_frame.placement * tool_in_flange,
                                                pin.FrameType.OP_FRAME))
        self.model, self.data = model, model.createData()
        self.n = model.nv
        self.limits = np.array(limits, float)

    def start_values(self):
        """The FMU parameters that describe this model."""
        p = self.params
        values = {"robot": p["robot"], "payload_mass": p["payload_mass"],
                  "mass_multiplier": p["mass_multiplier"]}
        for name, vec in [("base_p_world", p["base_p"]), ("base_rpy_world", p["base_rpy"]),
                          ("payload_com", p["payload_com"]), ("payload_inertia", p["payload_inertia"])]:
            values.update({f"{name}[{i + 1}]": float(v) for i, v in enumerate(vec)})
        return values

    def tool_start_values(self):
        p = self.params
        values = {f"tool_p_flange[{i + 1}]": float(v) for i, v in enumerate(p["tool_p"])}
        values.update({f"tool_rpy_flange[{i + 1}]": float(v) for i, v in enumerate(p["tool_rpy"])})
        return values

    # -- JointController ------------------------------------------------------------------------
    def gravity(self, q):
        return pin.computeGeneralizedGravity(self.model, self.data, np.asarray(q[:self.n], float)).copy()

    def computed_torque(self, q_des, dq_des, ddq_des, q, dq, omega_n=100.0):
        """τ_u = M(q)[q̈_d + 2ω(q̇_d − q̇) + ω²(q_d − q)] + C(q, q̇)q̇ + g(q); returns (τ, τ_u, saturated)."""
        n = self.n
        q, dq = np.asarray(q[:n], float), np.asarray(dq[:n], float)
        ddq_cmd = (np.asarray(ddq_des[:n]) + 2 * omega_n * (np.asarray(dq_des[:n]) - dq)
                   + omega_n ** 2 * (np.asarray(q_des[:n]) - q))
        m = pin.crba(self.model, self.data, q)
        m = np.triu(m) + np.triu(m, 1).T
        tau_u = m @ ddq_cmd + pin.nonLinearEffects(self.model, self.data, q, dq)
        return np.clip(tau_u, -self.limits, self.limits), tau_u, np.abs(tau_u) > self.limits

    # -- RobotPlant -----------------------------------------------------------------------------
    def aba(self, q, dq, tau):
        return pin.aba(self.model, self.data, q, dq, tau).copy()

    def simulate_plant(self, times, tau_samples, q0, dq0=None, integration_step=1e-4, damping=None):
        """The plant's contract: at each communication point t_k the torque τ(t_k) is clamped
        and held; n = ceil(h/δ) equal RK4 substeps (h/δ within 1e-9 of an integer counts as
        it) of q̈ = ABA(q, q̇, τ − D q̇). Returns q, dq at every t_k (rows)."""
        n = self.n
        q = np.array(q0[:n], float)
        dq = np.zeros(n) if dq0 is None else np.array(dq0[:n], float)
        d = np.zeros(n) if damping is None else np.array(damping[:n], float)
        qs, dqs = [q.copy()], [dq.copy()]
        for k in range(len(times) - 1):
            tau = np.clip(np.asarray(tau_samples[k][:n], float), -self.limits, self.limits)
            h = times[k + 1] - times[k]
            ratio = h / integration_step
            substeps = max(1, math.ceil(ratio - 1e-9 * max(ratio, 1.0)))
            dt = h / substeps
            f = lambda q_, v_: self.aba(q_, v_, tau - d * v_)
            for _ in range(substeps):
                a1 = f(q, dq)
                q2, v2 = q + dt / 2 * dq, dq + dt / 2 * a1
                a2 = f(q2, v2)
                q3, v3 = q + dt / 2 * v2, dq + dt / 2 * a2
                a3 = f(q3, v3)
                q4, v4 = q + dt * v3, dq + dt * a3
                a4 = f(q4, v4)
                q, dq = (q + dt / 6 * (dq + 2 * v2 + 2 * v3 + v4),
                         dq + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4))
            qs.append(q.copy())
            dqs.append(dq.copy())
        return np.array(qs), np.array(dqs)

    def poses(self, q):
        """Flange and tool: {name: (p, quat wxyz with w >= 0)} in base and world frames."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q[:self.n], float))
        out = {}
        for prefix, fid in [("flange", self.tip_id), ("tool", self.tool_id)]:
            in_base = self.data.oMf[fid]
            for suffix, pose in [("", in_base), ("_world", self.base_in_world * in_base)]:
                quat = pin.Quaternion(pose.rotation)
                wxyz = np.array([quat.w, quat.x, quat.y, quat.z])
                if wxyz[0] < 0:
                    wxyz = -wxyz
                out[prefix + suffix] = (pose.translation.copy(), wxyz)
        return out


def padded(x, n=MAX_JOINTS):
    out = np.zeros(n)
    out[:len(x)] = x
    return out


# -- Reference results ----------------------------------------------------------------------------

JC_REF = REFERENCE_DIR / "JointController_ref.csv"
RP_REF = REFERENCE_DIR / "RobotPlant_ref.csv"
JC_INPUTS = [n for base in ("q_des", "dq_des", "ddq_des", "q", "dq") for n in joint_names(base)]
JC_OUTPUTS = joint_names("tau") + joint_names("tau_unsaturated") + joint_names("saturated")
# RobotPlant reference: a tilted base, a payload and a mass multiplier (the "true" plant).
RP_PLANT = dict(robot="panda", base_p=(0.2, -0.1, 0.8), base_rpy=(0.3, -0.2, 0.5), payload_mass=0.7,
                payload_com=(0.01, 0.0, 0.06), payload_inertia=(1e-3, 1.2e-3, 8e-4, 0, 1e-4, 0),
                mass_multiplier=1.2, tool_p=(0.0, 0.0, 0.1), tool_rpy=(0.0, 0.0, -math.pi / 4))
RP_STEP = 1e-3
RP_STOP = 0.5
RP_OUTPUTS = (joint_names("q") + joint_names("dq") + [f"flange_p_world[{i}]" for i in (1, 2, 3)]
              + [f"flange_quat_world[{i}]" for i in (1, 2, 3, 4)] + [f"tool_p[{i}]" for i in (1, 2, 3)]
              + [f"tool_quat[{i}]" for i in (1, 2, 3, 4)])


def jc_reference_rows():
    """JointController at 40 states around the ready pose (upright Panda, 0.7 kg payload):
    one row per communication point, inputs then expected outputs."""
    ref = RobotReference("panda", payload_mass=0.7, payload_com=(0, 0, 0.05))
    rng = np.random.default_rng(4_5)
    rows = []
    for k in range(40):
        scale = 0.002 if k < 20 else 0.05  # the second half saturates some joints
        q = READY + rng.uniform(-0.3, 0.3, 7)
        q_des = q + rng.uniform(-scale, scale, 7)
        dq, dq_des = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
        ddq_des = rng.uniform(-3, 3, 7)
        tau, tau_u, sat = ref.computed_torque(q_des, dq_des, ddq_des, q, dq)
        rows.append([k * 1e-2, *q_des, *dq_des, *ddq_des, *q, *dq, *tau, *tau_u, *sat.astype(int)])
    return ref, rows


def rp_torque_profile(ref, times):
    """g(q0) plus sinusoids scaled to each joint's inertia, and a 20 ms pulse of 150 N m on
    joint 1 from t = 0.1 s, which the plant clamps to its 87 N m limit."""
    g0 = ref.gravity(READY)
    amplitude = np.array([5.0, 5.0, 3.0, 3.0, 0.2, 0.2, 0.02])
    freq = np.array([2.0, 1.5, 3.0, 1.0, 2.5, 2.0, 4.0])
    phase = np.linspace(0, 1.5, 7)
    rows = []
    for t in times:
        tau = g0 + amplitude * np.sin(2 * np.pi * freq * t + phase)
        if 0.1 <= t < 0.12:
            tau[0] = 150.0
        rows.append(tau)
    return np.array(rows)


def comm_times(stop, step):
    """Communication points as fmpy computes them: start + k * step."""
    return np.array([0.0 + k * step for k in range(int(round(stop / step)) + 1)])


def rp_reference_rows():
    ref = RobotReference(**RP_PLANT)
    times = comm_times(RP_STOP, RP_STEP)
    taus = rp_torque_profile(ref, times)
    qs, dqs = ref.simulate_plant(times, taus, READY)
    rows = []
    for t, tau, q, dq in zip(times, taus, qs, dqs):
        poses = ref.poses(q)
        fp, fq = poses["flange_world"]
        tp, tq = poses["tool"]
        rows.append([t, *tau, *q, *dq, *fp, *fq, *tp, *tq])
    return ref, rows


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([repr(float(x)) for x in r])


def read_csv(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        data = np.array([[float(x) for x in row] for row in r])
    return header, data


if __name__ == "__main__":
    _, jc_rows = jc_reference_rows()
    write_csv(JC_REF, ["time", *JC_INPUTS, *JC_OUTPUTS], jc_rows)
    _, rp_rows = rp_reference_rows()
    write_csv(RP_REF, ["time", *joint_names("tau"), *RP_OUTPUTS], rp_rows)
    print(f"wrote {JC_REF} ({len(jc_rows)} rows) and {RP_REF} ({len(rp_rows)} rows)")


# -- Running an FMU with our own logger -------------------------------------------------------------

WARNING, ERROR = 1, 3  # fmi2Status


def run_with_log(fmu, start_values, input_rows, step, outputs):
    """Runs `fmu` by hand with a logger callback: start values (Real, Boolean or str), then per
    communication point k: set input_rows[k] (a dict), read `outputs`, doStep(step) unless last.
    Returns (rows of outputs, [(status, category, message)], the exception or None).

    Not fmpy.simulate_fmu(logger=...): fmpy keeps that callback in a process-wide proxy that
    later FMUs call after it was freed."""
    import shutil
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    messages = []

    def log(env, instance, status, category, message):
        messages.append((status, category.decode(), message.decode(errors="replace").replace("%%", "%")))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    unzipped = extract(str(fmu))
    md = read_model_description(unzipped)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    instance = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                         modelIdentifier=md.coSimulation.modelIdentifier, instanceName="jcplant")
    instance.instantiate(callbacks=callbacks, loggingOn=False)
    rows, error = [], None

    def set_values(values):
        for name, value in values.items():
            if isinstance(value, str):
                instance.setString([refs[name]], [value])
            elif isinstance(value, bool):
                instance.setBoolean([refs[name]], [value])
            else:
                instance.setReal([refs[name]], [float(value)])

    try:
        instance.setupExperiment(startTime=0.0)
        set_values(start_values)
        if input_rows:
            set_values(input_rows[0])
        instance.enterInitializationMode()
        instance.exitInitializationMode()
        real_out = [n for n in outputs if not n.startswith("saturated")]
        bool_out = [n for n in outputs if n.startswith("saturated")]
        for k, inputs in enumerate(input_rows):
            set_values(inputs)
            row = dict(zip(real_out, instance.getReal([refs[n] for n in real_out])))
            if bool_out:
                row.update(zip(bool_out, instance.getBoolean([refs[n] for n in bool_out])))
            rows.append(row)
            if k + 1 < len(input_rows):
                instance.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
    except Exception as e:  # the FMU answered fmi2Error: the caller asserts on it
        error = e
    finally:
        instance.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return rows, messages, error


def fmu_path(fmu_dir, model_identifier):
    """<fmu_dir>/<Id>.fmu, built with `cargo xtask fmus --only <Id>` when missing."""
    import subprocess
    path = pathlib.Path(fmu_dir) / f"{model_identifier}.fmu"
    if not path.exists():
        subprocess.run(["cargo", "xtask", "fmus", "--only", model_identifier], cwd=REPO, check=True)
    assert path.exists(), f"{path} missing after `cargo xtask fmus --only {model_identifier}`"
    return path
