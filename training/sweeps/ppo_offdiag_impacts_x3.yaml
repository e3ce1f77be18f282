# Issue "Learned stiffness that beats the analytic design gently": ppo_offdiag_impacts.yaml (the
# same env, force budget range, warm start, budget term and PPO settings; its comments and
# ppo_offdiag_gentle's say why each is what it is) with every impact charged three times as much.
#
# The impacts sweep's policies still win their time by crossing the hole at 20-100 mm/s and
# dropping in at 7-14 mm/s; their p95 peak on the paper protocol is about twice the analytic
# design's (docs/learned/offdiag_gentle/). There an impact of 430 N at F_max 150 N cost about
# 3.75 per step over budget, at most 25 per episode, against a success worth 10. Here the
# over_budget weight is 15 (about 11 for such a step) with a bound of 75 per episode, and a
# failure costs 150 so that leaving the hole still never pays: 25 (budget) + 75 + 3 (time).
# Only the 20 mm peg: it asks whether the price of an impact moves the p95 peak before more
# seeds and the 30 mm peg are spent on it.
#
#   pih-gym sweep training/sweeps/ppo_offdiag_impacts_x3.yaml --out sweeps/ppo_offdiag_impacts_x3
#   pih-gym sweep-report sweeps/ppo_offdiag_impacts_x3
name: ppo_offdiag_impacts_x3
algorithms:
  ppo:
    hyperparams:
      initial_mean: analytic   # the mean K starts at the analytic design
      learning_rate: lin_3e-4
      target_kl: 0.03
      policy_kwargs:
        log_std_init: -4.0
        ortho_init: true
        net_arch: {pi: [256, 256], vf: [256, 256]}
envs:
  - id: pih_gym/PegInHole-v0
    kwargs: {force_budget_n: 150.0, force_budget_range_n: [100.0, 300.0],
             observe_force_budget: true, reward_force: 0.0, reward_failure: 150.0,
             reward_budget_excess_shape: saturating, reward_budget_excess_cap: 1.25,
             reward_over_budget: 15.0, reward_over_budget_bound: 75.0}
seeds: 3
total_timesteps: 300000
resources: {cpus: 2}         # the default subproc-batched layout: one worker per CPU
training:
  checkpoint_freq: 50000
  eval_freq: 25000
evaluation:
  grid: paper                # {-5, 0, 5}^2 mm, the task's own 15 s
  trials: 1
  env_kwargs: {force_budget_range_n: null}
  baselines: [analytic]
