# SAC hyperparameters for pih_gym, in the rl-baselines3-zoo layout: one section per env id,
# `policy`, `n_timesteps`, `n_envs`, `normalize` as in the zoo, every other key a keyword of
# stable_baselines3.SAC. policy_kwargs is a plain YAML mapping (pih_gym evaluates no strings).
# `pih-gym train --algo sac --env ID` reads the section of ID; --n-envs, --total-timesteps and
# --params KEY=VALUE override it. Why these values: training/README.md.
#
# The task: 20 Hz agent, 300-step episodes (15 s), 12-dim observation already scaled to O(1),
# 15-dim action in [-1, 1] (the off-diagonal entries of K).

pih_gym/PegInHole-v0: &peg-in-hole
  policy: MlpPolicy
  n_timesteps: 200000        # ~25 min at the ~130 agent steps/s of pih-gym bench --training
  n_envs: 16                 # the default layout: a batched loop of 8 envs on each core
  normalize: true            # VecNormalize: observation and reward (the buffer keeps raw values)
  buffer_size: 200000        # the whole run: nothing is forgotten (~35 MB per checkpoint)
  learning_starts: 3000      # 10 episodes of random K before the first update
  batch_size: 256
  learning_rate: !!float 3e-4
  gamma: 0.99                # horizon ~100 steps = 5 s; the progress reward is dense
  tau: 0.005
  train_freq: 1              # every vectorised step (16 agent steps)...
  gradient_steps: 8          # ...8 updates: 0.5 updates per agent step (the learner's cost)
  ent_coef: auto
  policy_kwargs:
    net_arch: [256, 256]

pih_gym/PegInHole30-v0: *peg-in-hole

# The machined parts (v1): the same settings (nothing was tuned on them yet).
pih_gym/PegInHole-v1: *peg-in-hole
pih_gym/PegInHole30-v1: *peg-in-hole

# The experiment's readings (v2): the same settings again (nothing tuned on them yet).
pih_gym/PegInHole-v2: *peg-in-hole
pih_gym/PegInHole30-v2: *peg-in-hole
