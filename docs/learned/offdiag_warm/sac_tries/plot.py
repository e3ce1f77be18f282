"""The six SAC tries of docs/learned/offdiag_warm/README.md (20 mm peg, seed 0, each stopped):
rolling success and return of their training episodes against agent steps.

    python docs/learned/offdiag_warm/sac_tries/plot.py   # writes sac_tries.png beside this file
"""

from pathlib import Path

from pih_gym.training.curves import plot_curves

HERE = Path(__file__).resolve().parent
TRIES = {
    "1 gSDE": "try1",
    "2 std e^-4": "try2",
    "3 frozen 20k": "try3",
    "4 lr 3e-5": "try4",
    "5 gSDE tanh": "try5",
    "6 lr 1e-5": "try6",
}
ANALYTIC_TRAINING_SUCCESS = 0.80
"""160 of 200 resets of the default env at 15 s (docs/training_throughput/time_to_analytic)."""


if __name__ == "__main__":
    print(plot_curves({label: HERE / name for label, name in TRIES.items()},
                      HERE / "sac_tries.png", window=100,
                      baselines={"analytic on the training distribution":
                                 ANALYTIC_TRAINING_SUCCESS}))
