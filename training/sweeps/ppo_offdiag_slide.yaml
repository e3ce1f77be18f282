# Issue "Learned stiffness that beats the analytic design gently": ppo_offdiag_impacts.yaml (the
# same env, force budget range, warm start, budget terms and PPO settings; its comments and
# ppo_offdiag_gentle's say why each is what it is) with the lateral speed in contact charged.
#
# The impacts sweep's policies win their time by sliding over the hole fast; their worst peaks
# come as they cross it (20-100 mm/s at the tick, landings.py) and drop in (p95 ~2x the analytic
# design's, docs/learned/offdiag_gentle/). The budget terms charge an impact once it happened;
# reward.slide charges the speed that causes it, from what the robot knows (the tip from its
# measured joints, contact from its measured force). Measured over the agent step (20 Hz) on
# the paper grid (one 15 s episode per location, seed 7), the tip's travel in contact beyond
# 5 / 10 / 15 mm/s sums to 18.6 / 2.7 / 0.9 mm for the analytic design and 18.6 / 7.7 / 3.2 mm
# for impacts seed 0: at 5 mm/s the design's long slides cost as much as the policy's fast ones,
# so the allowance is 10 mm/s, where the policy pays about three times the design. At 3000 per
# metre that is ~2.6 per episode for the policy as it is, ~0.9 for the design, at most 25. A
# failure costs 100, more than staying ever can: 25 (budget) + 25 (over budget) + 25 (slide)
# + 3 (time).
#
#   pih-gym sweep training/sweeps/ppo_offdiag_slide.yaml --out sweeps/ppo_offdiag_slide
#   pih-gym sweep-report sweeps/ppo_offdiag_slide
name: ppo_offdiag_slide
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
             observe_force_budget: true, reward_force: 0.0, reward_failure: 100.0,
             reward_budget_excess_shape: saturating, reward_budget_excess_cap: 1.25,
             reward_over_budget: 5.0, reward_over_budget_bound: 25.0,
             reward_slide: 3000.0, reward_slide_speed_m_s: 0.010, reward_slide_bound: 25.0}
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
