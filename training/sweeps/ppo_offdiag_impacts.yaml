# Issue "Learned stiffness that beats the analytic design gently": ppo_offdiag_gentle.yaml (the
# same env, force budget, warm start, saturating budget term and PPO settings; its comments and
# ppo_offdiag_budget's say why each is what it is) with every impact charged.
#
# The gentle sweep's first trial inserted 32/45 on the paper protocol (the analytic design 23)
# at 0.49x the time, but with p95 peaks of 628 N. Its episodes show why: it hops the peg across
# the surface, the tip rising 1.5-6 mm and landing every 0.1-0.2 s, each landing at 300-640 N
# (docs/learned/offdiag_gentle/). The budget term charges only the episode's highest peak, so
# once one landing has set it the others are free. Here every step whose peak exceeds F_max pays
# too (reward.over_budget): 5 x 1.25 e / (1.25 + e), e = (step peak - F_max) / F_max, about
# 3-4.5 per such landing, at most 25 per episode (over_budget_bound). The budget term still
# charges the highest peak (at most 25), and a failure now costs 60, more than staying ever
# can: 25 + 25 + 3 (time).
#
#   pih-gym sweep training/sweeps/ppo_offdiag_impacts.yaml --out sweeps/ppo_offdiag_impacts
#   pih-gym sweep-report sweeps/ppo_offdiag_impacts
name: ppo_offdiag_impacts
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
                     observe_force_budget: true, reward_force: 0.0, reward_failure: 60.0,
                     reward_budget_excess_shape: saturating, reward_budget_excess_cap: 1.25,
                     reward_over_budget: 5.0, reward_over_budget_bound: 25.0}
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
