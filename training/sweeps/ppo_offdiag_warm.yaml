# Issue "Learned stiffness that beats the analytic design gently": ppo_offdiag_budget.yaml
# (same env, reward, force budget and PPO settings; its comments say why each is what it is),
# with one change: the policy's mean action starts at the analytic design's
# (`initial_mean: analytic`, pih_gym.training.warm_start). The action space is still the
# env's default `offdiag` mode, all 15 entries free; only where the search starts moves.
# Started from the zero K (ppo_offdiag_budget), training success rose to 0.5-0.9 and fell
# back (docs/learned/offdiag_budget/); the analytic design alone makes 0.80 on the 20 mm
# training distribution (docs/training_throughput/time_to_analytic/), so a policy that
# starts there has only to improve on it.
#
#   pih-gym sweep training/sweeps/ppo_offdiag_warm.yaml --out sweeps/ppo_offdiag_warm
#   pih-gym sweep-report sweeps/ppo_offdiag_warm
name: ppo_offdiag_warm
algorithms:
  ppo:
    hyperparams:
      initial_mean: analytic   # the mean K starts at the analytic design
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
