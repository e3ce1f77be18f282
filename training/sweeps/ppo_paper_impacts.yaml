# Issue "Learned stiffness that beats the analytic design gently": the impacts sweep
# (ppo_offdiag_impacts.yaml: the same force budget, reward terms, warm start and PPO settings;
# its comments say why each is what it is) in the paper's action mode, for comparison with the
# env's default `offdiag` mode. The agent sets only the paper's two cross terms k_{x r_y} and
# k_{y r_x} (the diagonal is the paper's); everything else is as in the 20 mm half of the
# impacts sweep, so the two modes differ in the action space alone.
#
#   pih-gym sweep training/sweeps/ppo_paper_impacts.yaml --out sweeps/ppo_paper_impacts
#   pih-gym sweep-report sweeps/ppo_paper_impacts
name: ppo_paper_impacts
algorithms:
  ppo:
    hyperparams:
      initial_mean: analytic   # the mean of the two cross terms starts at the analytic design
      learning_rate: lin_3e-4
      target_kl: 0.03
      policy_kwargs:
        log_std_init: -4.0
        ortho_init: true
        net_arch: {pi: [256, 256], vf: [256, 256]}
envs:
  - id: pih_gym/PegInHole-v0
    kwargs: {action_mode: paper,
             force_budget_n: 150.0, force_budget_range_n: [100.0, 300.0],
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
