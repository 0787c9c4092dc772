"""Time plots of one case of this study, drawn like the thesis's figures by the orchestrator's own
plots (a title in words, units on both axes, errors in mm, limits dashed and labelled).

Runs the case again with the values the sweep gave it (read from sweep.toml and the committed
results/sweep.csv) in a copy of its system whose plot annotation is replaced by the plots below,
and writes results/time_<plot>.png. Needs only the standard library (no matplotlib).

    .venv/bin/python studies/heterogeneous_followers/time_plot.py [ORCHESTRATOR] [FMU_DIR]

defaults: target/release/orchestrator (else target/debug), target/fmus.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import case_time_plot  # noqa: E402  (studies/case_time_plot.py: the shared runner)

HERE = Path(__file__).resolve().parent
RESULTS = "results"

# The cases shown: the Kinova Gen3 follower (the thesis's Figs. 5.7/5.8 robot) and the UR10.
CASES = {'1': 'kinova_gen3', '2': 'ur10'}

# Signals recorded (enough for the plots).
SIGNALS = ['main.*', '*_jc.*share']

# name, signals, title, vertical axis
PLOTS = [
    ("torque_share",
     "follower_jc.feedforward_share,follower_jc.torque_share,leader_jc.feedforward_share,limit:1:torque limit",
     "Share of the torque limit: follower required (feed-forward) and asked, leader required",
     "share of the joint's torque limit"),
    ("position_error",
     "main.leader_position_error,main.follower_position_error,main.total_error,limit:0.001:tolerance 1 mm",
     "Tool position errors and the 1 mm tolerance",
     "position error"),
]


if __name__ == "__main__":
    case_time_plot.main(sys.argv, HERE, RESULTS, CASES, SIGNALS, PLOTS)
