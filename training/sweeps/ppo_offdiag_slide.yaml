# Issue "Learned stiffness that beats the analytic design gently": ppo_offdiag_impacts.yaml (the
# same env, force budget range, warm start, budget terms and PPO settings; its comments and
# ppo_offdiag_gentle's say why each is what it is) with the lateral speed in contact charged.
#
# The impacts sweep's policies win their time by sliding over the hole at 20-100 mm/s and
# dropping in at 7-14 mm/s; the drop and the overshoot are their peaks (p95 ~2x the analytic
# design's, docs/learned/offdiag_gentle/). The analytic design slides at ~1 mm/s (median
# 0.4 mm/s, p99 7.5 mm/s from 5 mm off the hole). The budget terms charge an impact once it
# happened; reward.slide charges the speed that causes it, from what the robot knows (the tip
# from its measured joints, contact from its measured force): 1000 per metre of travel in
# contact beyond 5 mm/s (0.25 mm per agent step), at most 25 per episode. Sliding 5 mm at
# 50 mm/s costs ~4.5; at 5 mm/s it is free and takes 1 s, so the goal's 20 % of time is still
# there to win (the design takes ~10 s where both insert). A failure costs 100, more than
# staying ever can: 25 (budget) + 25 (over budget) + 25 (slide) + 3 (time).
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
             reward_slide: 1000.0, reward_slide_speed_m_s: 0.005, reward_slide_bound: 25.0}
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
