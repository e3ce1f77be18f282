# Issue "Learned stiffness that beats the analytic design gently": PPO in the env's default
# `offdiag` mode (15 actions), conditioned on a force budget, 3 seeds per peg.
#
# The budget: each training episode draws F_max uniformly in 100-300 N and the policy observes
# it (observe_force_budget). The env's budget term charges the growth of the episode's peak
# force beyond F_max: 20 x (peak - F_max) / F_max in all, once for the highest peak. No cost may
# grow with the time spent in contact, or giving up (a failure, -10) wins: the env's per-step
# force term is off (reward_force: 0). Four first tries, each stopped, showed it
# (docs/learned/offdiag_budget/README.md):
#   1. a per-step budget cost learned to fail within 2 s;
#   2. the YAML's exploration failed every episode;
#   3. the per-step force term (0.01 per N over 30 N: -60 for 10 s of sliding at 60 N) taught
#      the policy to push the peg 25 mm off the hole;
#   4. a protective stop at F_max (stop_over_budget) fell from 0.5 to 0.15 success in 300k
#      steps, 9 of 12 probe episodes stopped at 190-500 N near the hole.
# The evaluation holds F_max at the nominal 150 N (force_budget_range_n: null).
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
                     observe_force_budget: true, reward_force: 0.0}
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
  env_kwargs: {force_budget_range_n: null}
  baselines: [analytic]
