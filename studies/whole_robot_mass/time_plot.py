"""Time plots of one case of this study, drawn like the thesis's figures by the orchestrator's own
plots (a title in words, units on both axes, errors in mm, limits dashed and labelled).

Runs the case again with the values the sweep gave it (read from sweep.toml and the committed
results/sweep.csv) in a copy of its system whose plot annotation is replaced by the plots below,
and writes results/time_<plot>.png. Needs only the standard library (no matplotlib).

    .venv/bin/python studies/whole_robot_mass/time_plot.py [ORCHESTRATOR] [FMU_DIR]

defaults: target/release/orchestrator (else target/debug), target/fmus.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import case_time_plot  # noqa: E402  (studies/case_time_plot.py: the shared runner)

HERE = Path(__file__).resolve().parent
RESULTS = "results"

# The cases shown: mass multiplier 1 and 2 (the thesis's Fig. 5.4 compares these two): the joint-4
# torque the reference requires and the control law asks, against the limit the thesis removed.
CASES = {'1': 'mass_x1', '2': 'mass_x2'}

# Signals recorded (enough for the plots).
SIGNALS = ['main.*', 'leader_jc.tau_feedforward[4]', 'leader_jc.tau_unsaturated[4]']

# name, signals, title, vertical axis
PLOTS = [
    ("joint4_torque",
     "leader_jc.tau_feedforward[4],leader_jc.tau_unsaturated[4],limit:87:joint-4 limit 87 N m (removed here)",
     "Joint-4 torque: required (feed-forward) and asked (control law)",
     "torque"),
    ("position_error",
     "main.leader_position_error,limit:0.001:tolerance 1 mm",
     "Tool position error and the 1 mm tolerance",
     "position error"),
]


if __name__ == "__main__":
    case_time_plot.main(sys.argv, HERE, RESULTS, CASES, SIGNALS, PLOTS)
