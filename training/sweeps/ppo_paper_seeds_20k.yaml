# 5 seeds of PPO in action mode `paper` on the default env (20 mm peg), a short budget of
# 20 000 agent steps each (~3-4 min per trial on 2 idle cores), each final model evaluated on
# the paper's 3 x 3 grid, with the analytic baseline on the same offsets and episode seeds.
# The multi-seed result of docs/sweeps.md was made with it:
#
#   pih-gym sweep training/sweeps/ppo_paper_seeds_20k.yaml --out sweeps/ppo_paper_seeds_20k
#   pih-gym sweep-report sweeps/ppo_paper_seeds_20k
#
# That result predates the batched default layout: its trials ran 2 envs in `subproc` with
# `n_steps` 1024 (the same 2048 samples per update as today's 16 x 128).
name: ppo_paper_seeds_20k
algorithms: [ppo]
envs:
  - id: pih_gym/PegInHole-v0
    kwargs: {action_mode: paper}
seeds: [0, 1, 2, 3, 4]
total_timesteps: 20000
resources: {cpus: 2}         # the default subproc-batched layout: one worker per CPU
training:
  checkpoint_freq: 10000
  eval_freq: 10000
evaluation:
  grid: paper                # {-5, 0, 5}^2 mm
  trials: 2                  # the default sensor noise makes trials differ
  baselines: [analytic]
