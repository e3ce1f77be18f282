"""Train PPO or SAC on pih_gym: ``python training/train.py --algo ppo --env pih_gym/PegInHole-v0
--out runs/ppo``. The same as ``pih-gym train ...`` (see ``training/README.md``); the work is
done by :mod:`pih_gym.training`."""

from __future__ import annotations

import sys

from pih_gym.cli import main

if __name__ == "__main__":  # the guard SubprocVecEnv's forkserver/spawn workers need
    raise SystemExit(main(["train", *sys.argv[1:]]))
