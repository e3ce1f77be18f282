# Issue "Learned stiffness that beats the analytic design gently": PPO in the env's default
# `offdiag` mode (15 actions), conditioned on a force budget, 3 seeds per peg.
#
# The budget: each training episode draws F_max uniformly in 100-300 N and the policy observes
# it (observe_force_budget). The env's budget term charges the growth of the episode's peak
# force beyond F_max: 20 x min(1, (peak - F_max) / F_max) in all, once for the highest peak.
# No cost may outgrow a failure, or leaving the hole wins: the per-step force term is off
# (reward_force: 0), the budget term is capped at 20 per episode, and a failure costs 30
# (reward_failure) against at most 20 + 3 (time) for staying. Five first tries, each stopped,
# showed why (docs/learned/offdiag_budget/README.md):
#   1. a per-step budget cost learned to fail within 2 s;
#   2. the YAML's exploration failed every episode;
#   3. the per-step force term (0.01 per N over 30 N: -60 for 10 s of sliding at 60 N) taught
#      the policy to push the peg 25 mm off the hole;
#   4. a protective stop at F_max (stop_over_budget) fell from 0.5 to 0.15 success in 300k
#      steps, 9 of 12 probe episodes stopped at 190-500 N near the hole;
#   5. an uncapped once-per-episode budget cost (impacts to 1.7 kN cost up to -210) fell to
#      0.08 success in 150k steps, with 4 of 12 probe episodes leaving the hole;
#   6. this reward rose to 0.9 success at 80k steps and fell to 0.13 at 280k: with an action
#      std of 0.02 (below) every PPO update moved the policy far (approx_kl 0.3-1.3, clip
#      fraction 0.8 against PPO's usual 0.01-0.02 and 0.1-0.2). target_kl: 0.03 stops an
#      update's epochs once the policy has moved that far.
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
      target_kl: 0.03
      policy_kwargs:
        log_std_init: -4.0
        ortho_init: true
        net_arch: {pi: [256, 256], vf: [256, 256]}
envs:
  - id: pih_gym/PegInHole-v0
    kwargs: &budget {force_budget_n: 150.0, force_budget_range_n: [100.0, 300.0],
                     observe_force_budget: true, reward_force: 0.0, reward_failure: 30.0}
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
