# A small search: PPO and SAC, learning rate drawn log-uniformly (4 draws per algorithm),
# PPO's n_epochs on a grid, on both pegs, 3 seeds each: 2 envs x (4 x 2 PPO + 4 SAC) x 3 seeds
# = 72 trials of 200 000 agent steps. Plus the analytic baseline: 2 envs x 3 seeds.
name: ppo_sac_search
algorithms:
  ppo:
    hyperparams:
      n_epochs: {grid: [5, 10]}
  sac:
    hyperparams:
      buffer_size: 200000
hyperparams:                 # both algorithms
  learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
num_samples: 4
search_seed: 0
envs:
  - pih_gym/PegInHole-v0
  - pih_gym/PegInHole30-v0
seeds: 3
total_timesteps: 200000
resources: {cpus: 2}
training: {checkpoint_freq: 20000, eval_freq: 20000}
evaluation:
  grid: paper
  trials: 1
  baselines: [analytic]
