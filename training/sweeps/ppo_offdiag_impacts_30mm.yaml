# Issue "Learned stiffness that beats the analytic design gently": the impacts sweep
# (ppo_offdiag_impacts.yaml: the same env kwargs, force budget, reward terms, warm start and PPO
# settings; its comments say why each is what it is) on the 30 mm peg only. That file lists both
# pegs; its three 20 mm trials ran first (docs/learned/offdiag_gentle/impacts_seed{0,1,2}/) and
# this file runs the 30 mm ones without retraining them. The trial names and seeds are the same
# as the 30 mm half of that sweep would give.
#
#   pih-gym sweep training/sweeps/ppo_offdiag_impacts_30mm.yaml --out sweeps/ppo_offdiag_impacts_30mm
#   pih-gym sweep-report sweeps/ppo_offdiag_impacts_30mm
name: ppo_offdiag_impacts_30mm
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
  - id: pih_gym/PegInHole30-v0
    kwargs: {force_budget_n: 150.0, force_budget_range_n: [100.0, 300.0],
             observe_force_budget: true, reward_force: 0.0, reward_failure: 60.0,
             reward_budget_excess_shape: saturating, reward_budget_excess_cap: 1.25,
             reward_over_budget: 5.0, reward_over_budget_bound: 25.0}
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
