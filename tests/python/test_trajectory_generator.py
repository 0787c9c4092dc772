"""TrajectoryGenerator FMU, checked on its own through fmpy.

The expected values come from an independent Python model of the profile math below
(`ReferenceModel`): physical-time polynomials solved with numpy, rotations as matrices with
Rodrigues' formula, the left Jacobian in its axis-angle form and its time derivative by the
complex-step method. `reference/TrajectoryGenerator_ref.csv` holds that model's inputs and
outputs for a handful of segments (regenerate with
`python tests/python/test_trajectory_generator.py --write-reference`); the tests check that the
CSV still matches the model and that the FMU matches the CSV.
"""

import csv
import math
import pathlib
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from tolerances import EPS, EXACT_PATH, ROUNDING, assert_close, scale_of

REPO = pathlib.Path(__file__).resolve().parents[2]
REFERENCE_CSV = pathlib.Path(__file__).resolve().parent / "reference" / "TrajectoryGenerator_ref.csv"
MODEL_IDENTIFIER = "TrajectoryGenerator"

PROFILES = {"quintic": 1, "septic": 2, "cubic": 3, "trapezoidal": 4}
VECTOR_INPUTS = [("p", 3), ("quat", 4), ("v", 3), ("omega", 3), ("a", 3), ("alpha", 3)]
INPUT_NAMES = ["seg_t0", "seg_duration"] + [
    f"{side}_{name}[{i}]" for side in ("start", "end") for name, n in VECTOR_INPUTS for i in range(1, n + 1)
]
OUTPUT_VECTORS = [("ref_p", 3), ("ref_quat", 4), ("ref_v", 3), ("ref_omega", 3), ("ref_a", 3), ("ref_alpha", 3)]
OUTPUT_NAMES = [f"{name}[{i}]" for name, n in OUTPUT_VECTORS for i in range(1, n + 1)] + ["seg_progress"]


# ----------------------------------------------------------------------------------------------
# Independent reference model
# ----------------------------------------------------------------------------------------------

def quat_mul(a, b):
    """Hamilton product of (w, x, y, z) quaternions."""
    aw, av = a[0], np.asarray(a[1:])
    bw, bv = b[0], np.asarray(b[1:])
    return np.concatenate(([aw * bw - av @ bv], aw * bv + bw * av + np.cross(av, bv)))


def quat_conj(q):
    return np.array([q[0], -q[1], -q[2], -q[3]])


def quat_to_matrix(q):
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]], dtype=np.result_type(v, float))


def rotvec_to_quat(r):
    angle = math.sqrt(float(r @ r))
    if angle == 0.0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return np.concatenate(([math.cos(angle / 2)], math.sin(angle / 2) * r / angle))


def shortest_rotvec(q):
    """Rotation vector of q with angle in [0, pi]."""
    if q[0] < 0:
        q = -q
    s = np.linalg.norm(q[1:])
    if s == 0.0:
        return np.zeros(3)
    return 2 * math.atan2(s, q[0]) * q[1:] / s


def left_jacobian(r):
    """J_l(r) = (sin t / t) I + (1 - sin t / t) u u^T + ((1 - cos t) / t) [u]x, complex-safe."""
    r = np.asarray(r)
    theta = np.sqrt(r @ r)  # no conjugate: stays analytic for the complex step
    if abs(theta) < 1e-8:
        return np.eye(3) + 0.5 * skew(r) + skew(r) @ skew(r) / 6
    u = r / theta
    sinc = np.sin(theta) / theta
    return sinc * np.eye(3) + (1 - sinc) * np.outer(u, u) + (1 - np.cos(theta)) / theta * skew(u)


def left_jacobian_rate(r, r_dot):
    """d/dt J_l(r(t)) by the complex-step derivative along r_dot (exact to rounding)."""
    h = 1e-30
    return np.imag(left_jacobian(np.asarray(r, dtype=complex) + 1j * h * np.asarray(r_dot))) / h


def polynomial_coefficients(order, duration, start, end):
    """Physical-time coefficients c (x = sum c_j tau^j) meeting derivatives 0..order at
    tau = 0 and tau = duration; derivative 3 (septic) is zero at both ends."""
    n = 2 * order + 2
    rows, rhs = [], []
    for tau, state in ((0.0, start), (duration, end)):
        for d in range(order + 1):
            row = [0.0] * n
            for j in range(d, n):
                row[j] = math.factorial(j) / math.factorial(j - d) * tau ** (j - d)
            rows.append(row)
            rhs.append(state[d] if d < 3 else np.zeros(3))
    return np.linalg.solve(np.array(rows), np.array(rhs))  # shape (n, 3)


def polynomial_eval(coeffs, tau):
    """Value, first and second derivatives at tau."""
    out = []
    for d in range(3):
        total = np.zeros(3)
        for j in range(d, len(coeffs)):
            total = total + coeffs[j] * math.factorial(j) / math.factorial(j - d) * tau ** (j - d)
        out.append(total)
    return out


def trapezoid_scaling(fraction, duration, tau):
    """Normalised path coordinate sigma in [0, 1] and its time derivatives."""
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau >= duration:
        return 1.0, 0.0, 0.0
    t_acc = fraction * duration
    v_max = 1.0 / (duration - t_acc)  # covers the path in T - t_acc
    acc = v_max / t_acc
    if tau < t_acc:
        return 0.5 * acc * tau * tau, acc * tau, acc
    if tau <= duration - t_acc:
        return v_max * (tau - 0.5 * t_acc), v_max, 0.0
    rest = duration - tau
    return 1.0 - 0.5 * acc * rest * rest, acc * rest, -acc


class ReferenceModel:
    """The expected TrajectoryGenerator outputs for one segment (dict of input values)."""

    def __init__(self, inputs, profile="quintic", accel_fraction=0.25):
        self.profile = profile
        self.accel_fraction = accel_fraction
        self.t0 = inputs["seg_t0"]
        self.duration = inputs["seg_duration"]
        get = lambda side, name, n: np.array([inputs[f"{side}_{name}[{i}]"] for i in range(1, n + 1)])
        self.start = {name: get("start", name, n) for name, n in VECTOR_INPUTS}
        self.end = {name: get("end", name, n) for name, n in VECTOR_INPUTS}
        for side in (self.start, self.end):
            norm = np.linalg.norm(side["quat"])
            if norm == 0.0:
                raise ValueError("zero quaternion")
            side["quat"] = side["quat"] / norm
        if self.duration <= 0.0:
            return
        q0 = self.start["quat"]
        self.rot0 = quat_to_matrix(q0)
        self.r_end = shortest_rotvec(quat_mul(quat_conj(q0), self.end["quat"]))
        r0t = self.rot0.T
        jl_inv = np.linalg.inv(left_jacobian(self.r_end))
        rdot_end = jl_inv @ r0t @ self.end["omega"]
        rddot_end = jl_inv @ (r0t @ self.end["alpha"] - left_jacobian_rate(self.r_end, rdot_end) @ rdot_end)
        self.position_start = (self.start["p"], self.start["v"], self.start["a"])
        self.position_end = (self.end["p"], self.end["v"], self.end["a"])
        self.rotation_start = (np.zeros(3), r0t @ self.start["omega"], r0t @ self.start["alpha"])
        self.rotation_end = (self.r_end, rdot_end, rddot_end)
        order = {"cubic": 1, "quintic": 2, "septic": 3}.get(profile)
        if order is not None:
            self.position_coeffs = polynomial_coefficients(order, self.duration, self.position_start, self.position_end)
            self.rotation_coeffs = polynomial_coefficients(order, self.duration, self.rotation_start, self.rotation_end)

    def _law(self, which, tau):
        if self.profile == "trapezoidal":
            sigma, dsigma, ddsigma = trapezoid_scaling(self.accel_fraction, self.duration, tau)
            start, end = (self.position_start, self.position_end) if which == "p" else (self.rotation_start, self.rotation_end)
            delta = end[0] - start[0]
            return start[0] + sigma * delta, dsigma * delta, ddsigma * delta
        coeffs = self.position_coeffs if which == "p" else self.rotation_coeffs
        return polynomial_eval(coeffs, min(max(tau, 0.0), self.duration))

    def outputs(self, t):
        """Dict of output name -> value at time t."""
        if self.duration <= 0.0:
            s = self.start
            vectors = dict(ref_p=s["p"], ref_quat=s["quat"], ref_v=s["v"], ref_omega=s["omega"],
                           ref_a=s["a"], ref_alpha=s["alpha"])
            progress = 0.0
        else:
            tau = min(max(t - self.t0, 0.0), self.duration)
            p, v, a = self._law("p", tau)
            r, r_dot, r_ddot = self._law("r", tau)
            jl = left_jacobian(r)
            jl_rate = left_jacobian_rate(r, r_dot) if np.any(r_dot) else np.zeros((3, 3))
            vectors = dict(
                ref_p=p, ref_quat=quat_mul(self.start["quat"], rotvec_to_quat(r)), ref_v=v,
                ref_omega=self.rot0 @ jl @ r_dot, ref_a=a,
                ref_alpha=self.rot0 @ (jl @ r_ddot + jl_rate @ r_dot),
            )
            progress = tau / self.duration
            if t > self.t0 + self.duration:
                # Ended with no successor: the end pose held at rest.
                for name in ("ref_v", "ref_omega", "ref_a", "ref_alpha"):
                    vectors[name] = np.zeros(3)
        out = {f"{name}[{i + 1}]": float(np.real(vectors[name][i])) for name, n in OUTPUT_VECTORS for i in range(n)}
        out["seg_progress"] = progress
        return out


# ----------------------------------------------------------------------------------------------
# Segments used by the tests
# ----------------------------------------------------------------------------------------------

def axis_angle_quat(axis, angle):
    axis = np.asarray(axis, dtype=float)
    return rotvec_to_quat(axis / np.linalg.norm(axis) * angle)


READY_QUAT = quat_mul(axis_angle_quat([0, 0, 1], -math.pi / 4), axis_angle_quat([1, 0, 0], math.pi))


def segment(t0, duration, start, end):
    """Input dict from start/end dicts of vectors (missing rates are zero)."""
    values = {"seg_t0": t0, "seg_duration": duration}
    for side_name, side in (("start", start), ("end", end)):
        for name, n in VECTOR_INPUTS:
            vec = side.get(name, np.zeros(n))
            for i in range(n):
                values[f"{side_name}_{name}[{i + 1}]"] = float(vec[i])
    return values


def lively_segment(t0=0.25, duration=0.5, angle=2.5):
    """A segment with every boundary value non-zero and a large rotation."""
    start = dict(p=[0.3069, 0.0, 0.5903], quat=READY_QUAT, v=[0.05, -0.02, 0.01], omega=[0.3, -0.2, 0.5],
                 a=[0.4, 0.1, -0.3], alpha=[-1.0, 0.7, 0.2])
    end = dict(p=[0.4069, 0.05, 0.55], quat=quat_mul(axis_angle_quat([0.4, -0.3, 1.0], angle), READY_QUAT),
               v=[-0.1, 0.08, 0.0], omega=[-0.4, 0.6, 0.1], a=[-0.2, 0.5, 0.9], alpha=[0.8, -1.5, 0.6])
    return segment(t0, duration, start, end)


def reference_cases():
    """(case name, profile, accel_fraction, inputs) for the reference CSV."""
    z = [0, 0, 1]
    through_pi = segment(0.25, 0.75, dict(p=[0.3, 0.1, 0.5], quat=axis_angle_quat(z, math.radians(170)), omega=[0, 0, 0.2]),
                         dict(p=[0.35, 0.1, 0.5], quat=axis_angle_quat(z, math.radians(-170)), omega=[0.05, 0, 0.3]))
    unnormalised = lively_segment(0.125, 1.0, 1.0)
    for i in range(1, 5):
        unnormalised[f"start_quat[{i}]"] *= 2.0
        unnormalised[f"end_quat[{i}]"] *= 0.5
    default = segment(0.2, 1.0, dict(p=[0.3069, 0.0, 0.5903], quat=READY_QUAT),
                      dict(p=[0.3069, 0.1, 0.5903],
                           quat=[0.0, math.cos(math.radians(12.5)), -math.sin(math.radians(12.5)), 0.0]))
    return [
        ("default_quintic", "quintic", 0.25, default),
        ("lively_quintic", "quintic", 0.25, lively_segment()),
        ("lively_septic", "septic", 0.25, lively_segment()),
        ("lively_cubic", "cubic", 0.25, lively_segment()),
        ("lively_trapezoidal", "trapezoidal", 0.3, lively_segment()),
        ("through_pi_septic", "septic", 0.25, through_pi),
        ("near_pi_quintic", "quintic", 0.25, lively_segment(0.25, 1.0, math.pi - 1e-3)),
        ("unnormalised_quintic", "quintic", 0.25, unnormalised),
        ("zero_duration", "quintic", 0.25, lively_segment(0.5, 0.0)),
    ]


REFERENCE_STEP = 1.0 / 32.0
REFERENCE_STOP = 1.5


def reference_rows():
    rows = []
    for name, profile, fraction, inputs in reference_cases():
        model = ReferenceModel(inputs, profile, fraction)
        for k in range(int(round(REFERENCE_STOP / REFERENCE_STEP)) + 1):
            t = k * REFERENCE_STEP
            row = {"case": name, "profile": PROFILES[profile], "trapezoid_accel_fraction": fraction, "time": t}
            row.update(inputs)
            row.update(model.outputs(t))
            rows.append(row)
    return rows


def write_reference_csv(path=REFERENCE_CSV):
    rows = reference_rows()
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()})


def read_reference_csv():
    with open(REFERENCE_CSV, newline="") as f:
        return list(csv.DictReader(f))


# ----------------------------------------------------------------------------------------------
# FMU access
# ----------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def tg_fmu(fmu_dir):
    """Path of TrajectoryGenerator.fmu in the FMU dir conftest decides; built there with the
    xtask if it is missing."""
    path = fmu_dir / f"{MODEL_IDENTIFIER}.fmu"
    if not path.exists():
        subprocess.run(["cargo", "xtask", "fmus", "--only", MODEL_IDENTIFIER, "--out", str(fmu_dir)],
                       cwd=REPO, check=True)
    if not path.exists():
        pytest.fail(f"{path} missing after `cargo xtask fmus --only {MODEL_IDENTIFIER}`")
    return str(path)


def simulate(fmu, inputs=None, profile="quintic", accel_fraction=0.25, stop_time=1.0, step=1.0 / 1024,
             signals=None):
    """Runs the FMU with `inputs` as start values (or `signals` as input table)."""
    import fmpy
    start_values = {"profile": PROFILES[profile], "trapezoid_accel_fraction": accel_fraction}
    if inputs is not None:
        start_values.update(inputs)
    return fmpy.simulate_fmu(fmu, stop_time=stop_time, step_size=step, output_interval=step,
                             start_values=start_values, input=signals, output=OUTPUT_NAMES)


def vector(result, name, n, row=slice(None)):
    return np.stack([result[f"{name}[{i}]"][row] for i in range(1, n + 1)], axis=-1)


def row_at(result, t):
    rows = np.nonzero(result["time"] == t)[0]
    assert len(rows) >= 1, f"no output row at t = {t}"
    return rows[-1]


# ----------------------------------------------------------------------------------------------
# Tests
# ----------------------------------------------------------------------------------------------

def test_validates_in_fmpy_and_fmutool(tg_fmu):
    from fmpy.validation import validate_fmu
    assert validate_fmu(tg_fmu) == []
    fmutool = shutil.which("fmutool") or str(pathlib.Path(sys.executable).parent / "fmutool")
    done = subprocess.run([fmutool, "-input", tg_fmu, "-check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_bare_fmu_moves_the_panda_flange_10_cm(tg_fmu):
    import fmpy
    result = fmpy.simulate_fmu(tg_fmu, output=OUTPUT_NAMES)  # DefaultExperiment, start values
    assert result["time"][-1] == pytest.approx(1.5)
    p = vector(result, "ref_p", 3)
    # Start and end values are held exactly by the profile (s = 0 and s = 1): EXACT_PATH of the
    # workspace scale (1 m).
    assert_close(p[0], [0.3069, 0.0, 0.5903], EXACT_PATH, floor=1.0, what="start")
    assert_close(p[-1], [0.3069, 0.1, 0.5903], EXACT_PATH, floor=1.0, what="end")
    assert result["seg_progress"][-1] == 1.0


@pytest.mark.parametrize("profile", ["quintic", "septic"])
def test_boundary_values_met_at_both_ends(tg_fmu, profile):
    inputs = lively_segment(t0=0.25, duration=0.5)
    result = simulate(tg_fmu, inputs, profile)
    model = ReferenceModel(inputs, profile)
    # Boundary conditions are met by construction: 1e-9 in each quantity's unit, which at these
    # magnitudes (|values| <= 10) is over 1e5 times the rounding and far below any real miss.
    worst = 0.0
    for side, t in (("start", 0.25), ("end", 0.75)):
        k = row_at(result, t)
        side_values = model.start if side == "start" else model.end
        for out_name, in_name, n in (("ref_p", "p", 3), ("ref_v", "v", 3), ("ref_a", "a", 3),
                                     ("ref_omega", "omega", 3), ("ref_alpha", "alpha", 3)):
            error = np.max(np.abs(vector(result, out_name, n, k) - side_values[in_name]))
            worst = max(worst, error)
            assert error < 1e-9, f"{profile} {out_name} at segment {side}: error {error:.3g}"
        q = vector(result, "ref_quat", 4, k)
        error = min(np.max(np.abs(q - side_values["quat"])), np.max(np.abs(q + side_values["quat"])))
        worst = max(worst, error)
        assert error < 1e-9, f"{profile} ref_quat at segment {side}: error {error:.3g}"
    print(f"{profile}: max boundary error {worst:.3g}")
    # Held outside the segment: start before t0, end pose (no extrapolation) after the end, at
    # rest (a segment that has ended with no successor commands no twist).
    before, after = row_at(result, 0.125), row_at(result, 1.0)
    # Held values pass through unchanged: EXACT_PATH of the workspace scale (1 m).
    assert_close(vector(result, "ref_p", 3, before), model.start["p"], EXACT_PATH, floor=1.0)
    assert_close(vector(result, "ref_p", 3, after), model.end["p"], EXACT_PATH, floor=1.0)
    for name in ("ref_v", "ref_omega", "ref_a", "ref_alpha"):
        assert np.all(vector(result, name, 3, after) == 0.0), name
    assert result["seg_progress"][before] == 0.0 and result["seg_progress"][after] == 1.0


def two_segment_signals(profile_rot_axis=(0.2, -0.5, 1.0), angles=(0.0, 0.8, 1.9), junction=0.5):
    """Input table: segment A->B on [0.1, junction], B->C on [junction, 0.95], with non-zero
    velocity and acceleration at B; plus the two segments' input dicts."""
    quats = [quat_mul(axis_angle_quat(profile_rot_axis, a), READY_QUAT) for a in angles]
    a = dict(p=[0.30, 0.00, 0.59], quat=quats[0])
    b = dict(p=[0.36, 0.04, 0.55], quat=quats[1], v=[0.15, 0.1, -0.05], omega=[0.4, -0.3, 0.9],
             a=[0.5, -0.4, 0.3], alpha=[1.0, 0.5, -0.8])
    c = dict(p=[0.42, 0.00, 0.50], quat=quats[2])
    first = segment(0.1, junction - 0.1, a, b)
    second = segment(junction, 0.95 - junction, b, c)
    return signal_table([(0.0, first), (junction, first), (junction, second), (1.2, second)]), first, second


def signal_table(rows):
    dtype = [("time", np.float64)] + [(name, np.float64) for name in INPUT_NAMES]
    return np.array([tuple([t] + [values[name] for name in INPUT_NAMES]) for t, values in rows], dtype=dtype)


def worst_jump_ratio(x, k_junction, window=20):
    """Largest |x[k+1] - x[k]| next to the junction row over the largest such step elsewhere
    in a window: about 1 for a continuous signal sampled finely, large for a jump. (Steps
    k-2..k+1 count as next to it, since a differenced series shifts the junction by one.)"""
    d = np.abs(np.diff(x, axis=0))
    d = d.reshape(len(d), -1).max(axis=1)
    near = d[k_junction - 2:k_junction + 2]
    others = np.concatenate((d[k_junction - window:k_junction - 2], d[k_junction + 2:k_junction + window]))
    return near.max() / max(others.max(), 1e-300)


STEP_FINE = 1.0 / 4096


def chained(tg_fmu, profile, **kwargs):
    signals, first, second = two_segment_signals(**kwargs)
    result = simulate(tg_fmu, profile=profile, step=STEP_FINE, signals=signals, stop_time=1.0)
    k = row_at(result, 0.5)
    return result, k


def derivative_series(result, name, n, order):
    x = vector(result, name, n)
    for _ in range(order):
        x = np.diff(x, axis=0) / STEP_FINE
    return x


@pytest.mark.parametrize("profile", ["quintic", "septic", "cubic"])
def test_continuity_across_a_segment_junction_measured_on_the_output(tg_fmu, profile):
    result, k = chained(tg_fmu, profile)
    ratios = {
        "position": worst_jump_ratio(vector(result, "ref_p", 3), k),
        "velocity": worst_jump_ratio(vector(result, "ref_v", 3), k),
        "angular velocity": worst_jump_ratio(vector(result, "ref_omega", 3), k),
        "acceleration": worst_jump_ratio(vector(result, "ref_a", 3), k),
        "angular acceleration": worst_jump_ratio(vector(result, "ref_alpha", 3), k),
        # Jerk from first differences of the acceleration output.
        "jerk": worst_jump_ratio(derivative_series(result, "ref_a", 3, 1), k),
        "angular jerk": worst_jump_ratio(derivative_series(result, "ref_alpha", 3, 1), k),
    }
    print(profile, {name: f"{r:.3g}" for name, r in ratios.items()})
    continuous = ["position", "velocity", "angular velocity"]
    if profile in ("quintic", "septic"):
        continuous += ["acceleration", "angular acceleration"]
    if profile == "septic":
        continuous += ["jerk", "angular jerk"]
    for name in continuous:
        assert ratios[name] < 1.5, f"{profile}: {name} jumps at the junction (ratio {ratios[name]:.3g})"
    # And the measure can fail: what the profile does not make continuous visibly jumps.
    for name in set(ratios) - set(continuous):
        assert ratios[name] > 10, f"{profile}: {name} unexpectedly continuous (ratio {ratios[name]:.3g})"


def test_trapezoidal_is_a_straight_line_at_rest_at_both_ends(tg_fmu):
    inputs = lively_segment(t0=0.25, duration=0.5)
    result = simulate(tg_fmu, inputs, "trapezoidal", accel_fraction=0.2)
    p = vector(result, "ref_p", 3)
    start, end = np.array([inputs[f"start_p[{i}]"] for i in (1, 2, 3)]), np.array([inputs[f"end_p[{i}]"] for i in (1, 2, 3)])
    direction = (end - start) / np.linalg.norm(end - start)
    off_line = np.cross(p - start, direction)
    # A trapezoid moves along the straight line: the distance from it is rounding only, measured
    # at EXACT_PATH of the workspace scale (1 m).
    assert_close(off_line, np.zeros_like(off_line), EXACT_PATH, scale=1.0, what="off the line")
    v = vector(result, "ref_v", 3)
    k0, k1 = row_at(result, 0.25), row_at(result, 0.75)
    speed = np.linalg.norm(v, axis=1)
    cruise = np.linalg.norm(end - start) / (0.5 * (1 - 0.2))
    # At rest at both ends (exactly at the start; the end is a polynomial boundary, so rounding of
    # the speed scale, at least 1 m/s), the cruise speed and the end point to EXACT_PATH of their scale.
    assert np.max(np.abs(v[k0])) == 0.0
    assert_close(v[k1], np.zeros(3), EXACT_PATH, scale=max(cruise, 1.0), what="speed at the end")
    assert speed.max() == pytest.approx(cruise, rel=EXACT_PATH)
    assert_close(p[k1], end, EXACT_PATH, floor=1.0, what="end point")


def test_cubic_meets_position_and_velocity(tg_fmu):
    inputs = lively_segment(t0=0.25, duration=0.5)
    result = simulate(tg_fmu, inputs, "cubic")
    model = ReferenceModel(inputs, "cubic")
    for t, side in ((0.25, model.start), (0.75, model.end)):
        k = row_at(result, t)
        assert np.max(np.abs(vector(result, "ref_p", 3, k) - side["p"])) < 1e-9
        assert np.max(np.abs(vector(result, "ref_v", 3, k) - side["v"])) < 1e-9
        assert np.max(np.abs(vector(result, "ref_omega", 3, k) - side["omega"])) < 1e-9


def test_orientation_through_pi_has_no_jumps(tg_fmu):
    # 160 deg -> 180 deg -> -160 deg about a tilted axis, in two chained segments, turning
    # through the +-pi wrap of any angle parametrisation.
    axis = np.array([0.3, -0.2, 1.0])
    result, k = chained(tg_fmu, "quintic", profile_rot_axis=axis,
                        angles=(math.radians(160), math.pi, math.radians(-160)))
    q = vector(result, "ref_quat", 4)
    step = np.linalg.norm(np.diff(q, axis=0), axis=1)
    omega = vector(result, "ref_omega", 3)
    # |dq/dt| = |omega| / 2: no step may move the quaternion more than that explains.
    allowed = 0.5 * np.linalg.norm(omega, axis=1).max() * STEP_FINE * 1.01
    assert step.max() < allowed, f"quaternion step {step.max():.3g} > {allowed:.3g}"
    assert worst_jump_ratio(omega, k) < 1.5
    # The rotation turned the short way: 40 degrees in total about the axis (plus the
    # boundary-velocity detours), never the 320-degree way round.
    angles = [2 * math.atan2(np.linalg.norm(quat_mul(quat_conj(q[0]), qi)[1:]), abs(quat_mul(quat_conj(q[0]), qi)[0])) for qi in q[::64]]
    assert max(angles) < math.radians(60)
    end_q = quat_mul(axis_angle_quat(axis, math.radians(-160)), READY_QUAT)
    assert min(np.max(np.abs(q[-1] - end_q)), np.max(np.abs(q[-1] + end_q))) < 1e-9


def run_with_log(fmu, inputs, profile="quintic", stop_time=0.5, step=1.0 / 64):
    """Runs the FMU with our own logger callback; returns (output rows, messages, error).

    Not fmpy.simulate_fmu(logger=...): fmpy keeps that callback in a process-wide proxy and
    later FMUs that use fmpy's default logger call it after it was freed (a crash)."""
    from ctypes import byref
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    messages = []

    def log(env, instance, status, category, message):
        messages.append((status, category.decode(), message.decode(errors="replace").replace("%%", "%")))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    unzipped = extract(fmu)
    md = read_model_description(unzipped)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    instance = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                         modelIdentifier=md.coSimulation.modelIdentifier, instanceName="tg")
    instance.instantiate(callbacks=callbacks, loggingOn=True)
    rows, error = [], None
    try:
        instance.setupExperiment(startTime=0.0)
        instance.setInteger([refs["profile"]], [PROFILES[profile]])
        instance.setReal([refs[n] for n in inputs], list(inputs.values()))
        instance.enterInitializationMode()
        instance.exitInitializationMode()
        out_refs = [refs[n] for n in OUTPUT_NAMES]
        t = 0.0
        while True:
            rows.append(dict(zip(OUTPUT_NAMES, instance.getReal(out_refs))))
            if t >= stop_time:
                break
            instance.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            t += step
    except Exception as e:  # the FMU answered fmi2Error: the caller asserts on it
        error = e
    finally:
        instance.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return rows, messages, error


WARNING, ERROR = 1, 3  # fmi2Status


def test_zero_duration_holds_start_with_a_warning(tg_fmu):
    inputs = lively_segment(t0=0.25, duration=0.0)
    rows, messages, error = run_with_log(tg_fmu, inputs)
    assert error is None
    model = ReferenceModel(inputs)
    for row in rows:
        assert [row[f"ref_p[{i}]"] for i in (1, 2, 3)] == list(model.start["p"])
        assert [row[f"ref_v[{i}]"] for i in (1, 2, 3)] == list(model.start["v"])
        assert row["seg_progress"] == 0.0
    warnings = [text for status, _, text in messages if status == WARNING]
    # Reported once when it appears, not at every step.
    assert len([w for w in warnings if "seg_duration" in w]) == 1, messages


def test_zero_quaternion_is_an_error_naming_the_variable(tg_fmu):
    inputs = lively_segment()
    for i in range(1, 5):
        inputs[f"end_quat[{i}]"] = 0.0
    rows, messages, error = run_with_log(tg_fmu, inputs)
    assert error is not None and rows == []
    assert any(status == ERROR and "end_quat" in text for status, _, text in messages), messages


def test_unnormalised_quaternion_is_normalised_with_a_warning(tg_fmu):
    inputs = lively_segment()
    for i in range(1, 5):
        inputs[f"start_quat[{i}]"] *= 1.5
    rows, messages, error = run_with_log(tg_fmu, inputs)
    assert error is None
    q = np.array([[row[f"ref_quat[{i}]"] for i in range(1, 5)] for row in rows])
    # Unit quaternions: the normalisation and numpy's norm each round by a few ulps of 1, so 64
    # ulps of the unit scale.
    assert np.max(np.abs(np.linalg.norm(q, axis=1) - 1.0)) <= 64 * EPS
    normalised = np.array([inputs[f"start_quat[{i}]"] for i in range(1, 5)]) / 1.5
    assert_close(q[0], normalised, 64 * EPS, scale=1.0, what="normalised start quaternion")
    assert any(status == WARNING and "start_quat" in text for status, _, text in messages), messages


def measured_dependencies(fmu, profile, inputs, t=0.40625, step=1.0 / 64):
    """Which inputs change which outputs at time t (inside the segment, off its symmetric
    midpoint where some basis derivatives vanish), by perturbing each input
    of a running instance: {output name: set of input names}."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    unzipped = extract(fmu)
    md = read_model_description(unzipped)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    instance = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                         modelIdentifier=md.coSimulation.modelIdentifier, instanceName="deps")
    instance.instantiate()
    try:
        instance.setupExperiment(startTime=0.0)
        instance.setInteger([refs["profile"]], [PROFILES[profile]])
        instance.setReal([refs[n] for n in inputs], list(inputs.values()))
        instance.enterInitializationMode()
        instance.exitInitializationMode()
        time = 0.0
        while time < t:
            instance.doStep(currentCommunicationPoint=time, communicationStepSize=step)
            time += step
        out_refs = [refs[n] for n in OUTPUT_NAMES]
        baseline = np.array(instance.getReal(out_refs))
        found = {name: set() for name in OUTPUT_NAMES}
        for name, value in inputs.items():
            instance.setReal([refs[name]], [value + 0.01])
            changed = np.array(instance.getReal(out_refs)) != baseline
            instance.setReal([refs[name]], [value])
            for out_name, c in zip(OUTPUT_NAMES, changed):
                if c:
                    found[out_name].add(name)
        return found, md
    finally:
        instance.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)


def test_model_structure_dependencies_are_exact(tg_fmu):
    inputs = lively_segment(t0=0.25, duration=0.5)
    quintic, md = measured_dependencies(tg_fmu, "quintic", inputs)
    declared = {u.variable.name: {d.name for d in u.dependencies} for u in md.outputs}
    initial = {u.variable.name: {d.name for d in u.dependencies} for u in md.initialUnknowns}
    for name in OUTPUT_NAMES:
        # The quintic uses every boundary value: it shows each declared dependency.
        assert quintic[name] == declared[name], name
        assert initial[name] == declared[name] | {"profile", "trapezoid_accel_fraction"}, name
    for profile in ("septic", "cubic", "trapezoidal"):
        found, _ = measured_dependencies(tg_fmu, profile, inputs)
        for name in OUTPUT_NAMES:
            assert found[name] <= declared[name], (profile, name, found[name] - declared[name])


def test_reference_csv_matches_the_python_model():
    """The committed CSV is what the independent model computes now (not stale)."""
    stored = read_reference_csv()
    fresh = reference_rows()
    assert len(stored) == len(fresh)
    assert [s["case"] for s in stored] == [f["case"] for f in fresh]
    # The model is numpy arithmetic, whose last digits depend on the numpy build and the CPU:
    # compare each output column at ROUNDING (1e-11) of that column's largest magnitude, which
    # any real change of the model (>= 1e-9 relative) exceeds.
    for name in OUTPUT_NAMES:
        assert_close([float(s[name]) for s in stored], [f[name] for f in fresh], ROUNDING,
                     what=f"stored reference CSV column {name}")


def test_fmu_matches_reference_csv(tg_fmu):
    rows = read_reference_csv()
    # Our Rust profiles against the numpy model: the same formulas in another evaluation order,
    # so rounding differences only; 1e-10 of each column's largest magnitude (floor 1 so that
    # columns that stay near zero are held to 1e-10 in their unit).
    bound = {name: 1e-10 * scale_of([float(r[name]) for r in rows], floor=1.0) for name in OUTPUT_NAMES}
    worst = 0.0
    for case in dict.fromkeys(r["case"] for r in rows):
        case_rows = [r for r in rows if r["case"] == case]
        first = case_rows[0]
        inputs = {name: float(first[name]) for name in INPUT_NAMES}
        profile = {v: k for k, v in PROFILES.items()}[int(first["profile"])]
        result = simulate(tg_fmu, inputs, profile, float(first["trapezoid_accel_fraction"]),
                          stop_time=REFERENCE_STOP, step=REFERENCE_STEP)
        assert len(result) == len(case_rows)
        for k, row in enumerate(case_rows):
            assert result["time"][k] == float(row["time"])
            for name in OUTPUT_NAMES:
                error = abs(result[name][k] - float(row[name]))
                worst = max(worst, error / bound[name])
                assert error <= bound[name], f"{case} t={row['time']} {name}: {result[name][k]!r} vs {row[name]}"
    print(f"max deviation from reference CSV: {worst:.3g} of the bound")


if __name__ == "__main__":
    if sys.argv[1:] == ["--write-reference"]:
        write_reference_csv()
        print(f"wrote {REFERENCE_CSV.relative_to(REPO)}")
    else:
        sys.exit(f"usage: {sys.argv[0]} --write-reference")
