# Issue "Learned stiffness that beats the analytic design gently": ppo_offdiag_warm.yaml (the
# same env, force budget, warm start and PPO settings; its comments and ppo_offdiag_budget's
# say why each is what it is) with two changes.
#
# 1. The budget term saturates instead of capping (reward.budget_excess_shape: saturating,
#    bound 1.25). The warm sweep's policies inserted as often as the analytic design, faster,
#    but with p95 peaks of 324-830 N against its 207-212 N: drop-in impacts on the hole's
#    wall. Its capped term charged 20 x min(1, e), e = (peak - F_max) / F_max, so every peak
#    above 2 x F_max cost the same and a policy had nothing to gain from turning a 600 N
#    impact into a 350 N one. Here 20 x 1.25 e / (1.25 + e): the same slope at F_max, 11 at
#    2 x F_max, 17.6 at 4 x, 22 at 11 x, never 25. Staying still never costs more than a
#    failure: 25 + 3 (time) < 30.
# 2. The learning rate decays linearly to zero over the run (lin_3e-4), so that the curves,
#    which wandered between 0.65 and 0.95 at a constant 3e-4, settle.
#
#   pih-gym sweep training/sweeps/ppo_offdiag_gentle.yaml --out sweeps/ppo_offdiag_gentle
#   pih-gym sweep-report sweeps/ppo_offdiag_gentle
name: ppo_offdiag_gentle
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
    kwargs: &budget {force_budget_n: 150.0, force_budget_range_n: [100.0, 300.0],
                     observe_force_budget: true, reward_force: 0.0, reward_failure: 30.0,
                     reward_budget_excess_shape: saturating, reward_budget_excess_cap: 1.25}
  - id: pih_gym/PegInHole30-v0
    kwargs: *budget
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
