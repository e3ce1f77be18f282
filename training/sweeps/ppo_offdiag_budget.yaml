# Issue "Learned stiffness that beats the analytic design gently": PPO in the env's default
# `offdiag` mode (15 actions), conditioned on a force budget, 3 seeds per peg.
#
# The budget: each training episode draws F_max uniformly in 100-300 N, the policy observes it
# (observe_force_budget), and a step whose peak measured force exceeds it ends the episode as a
# failure (stop_over_budget: a protective stop; the failure costs 10, the budget term
# 10 x (peak - F_max) / F_max once). The budget replaces the per-step force cost (reward_force:
# 0): any cost that grows with the time spent in contact makes giving up cheaper than trying.
# Three first tries, each stopped (docs/learned/offdiag_budget/README.md): a per-step budget
# cost without the stop learned to fail within 2 s; the YAML's exploration failed every
# episode; the env's force term (0.01 per N over 30 N, per step: -60 for 10 s of sliding at
# 60 N) taught the policy to push the peg 25 mm off the hole (a failure, -10).
# The evaluation holds F_max at the nominal 150 N without the stop, so every policy's episodes
# run to the end and their peaks are counted as the analytic design's are.
#
# Exploration starts small: random K with entries of std 0.3 of their ranges fail every
# episode within 3-7 s (a k_xz of 300 N/m moves the tip 12 mm sideways under the 20 mm
# command), std 0.15 and less fail none. gSDE's noise is exp(log_std) x |latent| (256
# features), ~0.5-1 per action at the YAML's log_std_init -2, so here -4 (~0.1); ortho_init:
# SB3's orthogonal init with gain 0.01 on the action layer, so the first mean K is near the
# off-diagonal zero (the YAML's ortho_init: false starts elsewhere).
#
#   pih-gym sweep training/sweeps/ppo_offdiag_budget.yaml --out sweeps/ppo_offdiag_budget
#   pih-gym sweep-report sweeps/ppo_offdiag_budget
name: ppo_offdiag_budget
algorithms:
  ppo:
    hyperparams:
      policy_kwargs:
        log_std_init: -4.0
        ortho_init: true
        net_arch: {pi: [256, 256], vf: [256, 256]}
envs:
  - id: pih_gym/PegInHole-v0
    kwargs: &budget {force_budget_n: 150.0, force_budget_range_n: [100.0, 300.0],
                     observe_force_budget: true, stop_over_budget: true, reward_force: 0.0}
  - id: pih_gym/PegInHole30-v0
    kwargs: *budget
seeds: 3
total_timesteps: 500000
resources: {cpus: 2}         # the default subproc-batched layout: one worker per CPU
training:
  checkpoint_freq: 50000
  eval_freq: 25000
evaluation:
  grid: paper                # {-5, 0, 5}^2 mm, the task's own 15 s
  trials: 1
  env_kwargs: {force_budget_range_n: null, stop_over_budget: false}
  baselines: [analytic]
