# Issue "Learned stiffness that beats the analytic design gently": PPO in the env's default
# `offdiag` mode (15 actions), conditioned on a force budget, 3 seeds per peg.
#
# The budget: each training episode draws F_max uniformly in 75-300 N and the policy observes
# it (observe_force_budget); a step whose peak measured force exceeds F_max costs
# 10 x (peak - F_max) / F_max. The evaluation holds F_max at the nominal 150 N
# (force_budget_range_n: null). The analytic design's p95 peak on the paper protocol is
# 207-212 N (docs/paper_protocol).
#
#   pih-gym sweep training/sweeps/ppo_offdiag_budget.yaml --out sweeps/ppo_offdiag_budget
#   pih-gym sweep-report sweeps/ppo_offdiag_budget
name: ppo_offdiag_budget
algorithms: [ppo]
envs:
  - id: pih_gym/PegInHole-v0
    kwargs: &budget {force_budget_n: 150.0, force_budget_range_n: [75.0, 300.0],
                     observe_force_budget: true}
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
