# 5 seeds of PPO on the default env (20 mm peg, 40 µm clearance) with the shipped
# hyperparameters (training/hyperparams/ppo.yml: 500 000 agent steps, 2 envs), each final model
# evaluated on the paper's 3 x 3 grid, and the analytic baseline on the same offsets and episode
# seeds. About 75 min per trial on 2 cores: 5 trials run side by side on a cluster with
# >= 10 CPUs, one after the other on one 2-core machine.
#
#   pih-gym sweep training/sweeps/ppo_seeds.yaml --out sweeps/ppo_seeds   [--address HEAD:6379]
#   pih-gym sweep-report sweeps/ppo_seeds
name: ppo_seeds
algorithms: [ppo]
envs: [pih_gym/PegInHole-v0]
seeds: [0, 1, 2, 3, 4]
resources: {cpus: 2}         # the default subproc-batched layout: one worker per CPU
evaluation:
  grid: paper                # {-5, 0, 5}^2 mm
  trials: 1                  # no randomisation in the default env: trials would repeat
  baselines: [analytic]
