"""The tries of training/sweeps/ppo_offdiag_budget.yaml (the first six stopped early, the
seventh the sweep's first trial): rolling success and episode length of their training
episodes against agent steps, with the analytic design's success on the training distribution.

    python docs/learned/offdiag_budget/tries.py   # writes tries.png beside this file
"""

from pathlib import Path

import numpy as np

from pih_gym.plots import pyplot
from pih_gym.training.curves import load_curves, rolling_mean

HERE = Path(__file__).resolve().parent
TRIES = {
    "try_first": "per-step budget cost, no stop, YAML exploration",
    "try_second": "protective stop, YAML exploration (gSDE log_std -2)",
    "try_third": "stop, small exploration (log_std -4, ortho_init), env force term",
    "try_fourth": "stop, small exploration, no force term",
    "try_fifth": "no stop: the episode's peak excess once, uncapped",
    "try_sixth": "capped at 20, failure 30 (PPO's updates too large)",
    "try_seventh": "the sweep's trial: the sixth with target_kl 0.03 (500k steps)",
}
WINDOW = 100
ANALYTIC_TRAINING_SUCCESS = 0.80
"""160 of 200 resets of the default env at 15 s (docs/training_throughput/time_to_analytic)."""
AGENT_STEP_S = 0.05


def main() -> Path:
    plt = pyplot()
    fig, (ax_success, ax_length) = plt.subplots(1, 2, figsize=(11, 5.5), layout="constrained")
    for name, label in TRIES.items():
        curves = load_curves(HERE / name)
        steps = curves.train_timesteps
        lengths = np.diff(steps, prepend=0) * AGENT_STEP_S
        full = slice(WINDOW - 1, None)
        ax_success.plot(steps[full], rolling_mean(curves.train_success, WINDOW)[full],
                        label=label)
        ax_length.plot(steps[full], rolling_mean(lengths, WINDOW)[full], label=label)
    ax_success.axhline(ANALYTIC_TRAINING_SUCCESS, color="0.3", ls="--", lw=1,
                       label="analytic on the training distribution")
    ax_success.set(xlabel="agent steps", ylabel=f"success, last {WINDOW} episodes",
                   ylim=(-0.03, 1.03), title="training success")
    ax_length.set(xlabel="agent steps", ylabel="episode length [s]", ylim=(0, 15.5),
                  title=f"episode length, last {WINDOW} episodes (15 s: time limit)")
    for ax in (ax_success, ax_length):
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_formatter(lambda value, _: f"{value / 1000:g}k")
    fig.legend(*ax_success.get_legend_handles_labels(), loc="outside lower center", ncol=3,
               fontsize=7)
    path = HERE / "tries.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


if __name__ == "__main__":
    print(main())
