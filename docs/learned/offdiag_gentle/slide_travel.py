"""How far the tip slides in contact beyond an allowed speed: the analytic design against a
learned policy, on the paper grid (one 15 s episode per location, episode seed 7).

It runs each policy with ``reward.slide`` at 1000 per metre and no allowance, so each step's
term is the travel in contact [mm] as the env measures it (the tip from the measured joints,
contact when the step's peak measured force exceeds 5 N), and sums the travel beyond
5, 10, 15 and 20 mm/s (0.25, 0.5, 0.75, 1 mm per 50 ms agent step). The allowance of
``training/sweeps/ppo_offdiag_slide.yaml`` was chosen from it.

    D=docs/learned/offdiag_gentle
    python $D/slide_travel.py $D/impacts_seed0/model.zip > $D/slide_travel_impacts_seed0.txt
"""

from __future__ import annotations

import argparse

import numpy as np

from pih_gym.envs.peg_in_hole import PegInHoleEnv
from pih_gym.policies import load_policy, policy_env_kwargs

ALLOWANCES_M_S = (0.005, 0.010, 0.015, 0.020)
MEASURE = {"reward_slide": 1000.0, "reward_slide_speed_m_s": 0.0, "reward_slide_bound": 1e9,
           "max_episode_s": 15.0}


def make(policy: str):
    """The env (the policy's own interface settings, the measuring slide term) and policy."""
    env = PegInHoleEnv(**{**policy_env_kwargs(policy), **MEASURE})
    return env, load_policy(policy, env)


def travels(policy: str) -> list[tuple[float, float, bool, float, np.ndarray]]:
    """Per paper-grid location: (dx, dy) [mm], inserted, peak [N], the travel in contact of
    each agent step [m]."""
    env, actor = make(policy)
    out = []
    for dx in (-5.0, 0.0, 5.0):
        for dy in (-5.0, 0.0, 5.0):
            observation, _ = env.reset(seed=7, options={"hole_offset": (dx / 1e3, dy / 1e3)})
            steps, done = [], False
            while not done:
                observation, _, terminated, truncated, info = env.step(
                    actor.predict(observation, deterministic=True)[0])
                steps.append(-info["reward_slide"] / MEASURE["reward_slide"])
                done = terminated or truncated
            out.append((dx, dy, info["is_success"], info["max_force_n"], np.array(steps)))
    return out


def beyond_mm(steps: np.ndarray, allowance_m_s: float, period_s: float = 0.05) -> float:
    """The travel beyond ``allowance_m_s`` × the agent period, summed [mm]."""
    return 1e3 * float(np.sum(np.maximum(0.0, steps - allowance_m_s * period_s)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy", help="a model (.zip or run directory) or a shipped name")
    args = parser.parse_args()
    header = " / ".join(f"{1e3 * a:.0f}" for a in ALLOWANCES_M_S)
    for policy in ("analytic", args.policy):
        rows = travels(policy)
        print(f"{policy}: travel in contact beyond {header} mm/s [mm]")
        for dx, dy, inserted, peak, steps in rows:
            cells = " / ".join(f"{beyond_mm(steps, a):.2f}" for a in ALLOWANCES_M_S)
            print(f"  ({dx:+.0f}, {dy:+.0f}) mm  {'inserted' if inserted else 'not     '}  "
                  f"peak {peak:4.0f} N  {cells}")
        totals = " / ".join(f"{sum(beyond_mm(r[4], a) for r in rows):.1f}"
                            for a in ALLOWANCES_M_S)
        print(f"  all nine: {totals}")


if __name__ == "__main__":
    main()
