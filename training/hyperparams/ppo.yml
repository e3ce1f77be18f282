# PPO hyperparameters for pih_gym, in the rl-baselines3-zoo layout: one section per env id,
# `policy`, `n_timesteps`, `n_envs`, `normalize` as in the zoo, every other key a keyword of
# stable_baselines3.PPO. policy_kwargs is a plain YAML mapping (pih_gym evaluates no strings).
# `pih-gym train --algo ppo --env ID` reads the section of ID; --n-envs, --total-timesteps and
# --params KEY=VALUE override it. Why these values: training/README.md.
#
# The task: 20 Hz agent, 300-step episodes (15 s), 12-dim observation already scaled to O(1),
# 15-dim action in [-1, 1] (the off-diagonal entries of K). An action changes the motion only
# through the admittance dynamics (time constants ~0.1-0.5 s), so exploration is made
# state-dependent and held for several steps (gSDE) instead of white noise at 20 Hz.

pih_gym/PegInHole-v0: &peg-in-hole
  policy: MlpPolicy
  n_timesteps: 500000        # ~20 min at the ~400 agent steps/s of pih-gym bench --training
  n_envs: 16                 # the default layout: a batched loop of 8 envs on each core
  normalize: true            # VecNormalize: observation and reward (gamma below)
  n_steps: 128               # per env: 2048 samples (~7 episodes) per update
  batch_size: 128            # 16 minibatches per epoch
  n_epochs: 10
  gamma: 0.99                # horizon ~100 steps = 5 s; the progress reward is dense
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: true              # generalised state-dependent exploration
  sde_sample_freq: 8         # new exploration matrix every 8 steps = 0.4 s
  policy_kwargs:
    log_std_init: -2.0       # gSDE: std = exp(-2) x |latent features|, ~0.5-1 at the start
    ortho_init: false
    net_arch:
      pi: [256, 256]
      vf: [256, 256]

pih_gym/PegInHole30-v0: *peg-in-hole

# The machined parts (v1): the same settings (nothing was tuned on them yet).
pih_gym/PegInHole-v1: *peg-in-hole
pih_gym/PegInHole30-v1: *peg-in-hole

# The experiment's readings (v2): the same settings again (nothing tuned on them yet).
pih_gym/PegInHole-v2: *peg-in-hole
pih_gym/PegInHole30-v2: *peg-in-hole
