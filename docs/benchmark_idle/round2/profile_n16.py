"""Where the per-env tick of ``BatchedPegInHole(16)`` goes (CPU µs per env tick).

Run as ``python docs/benchmark_idle/round2/profile_n16.py``. It times an instrumented copy of
``BatchedLoop.run`` (``pih_gym/loop.py``: an agent step's ticks), with a timer between each of
its calls (the copy is made from the source; an assertion fails if the source no longer has
the lines it instruments), plus the env's per-agent-step code (``apply_action``,
``finish_step``). It takes 20 agent steps from the pressed state, median of 3, with
a constant K and with a new random K every step. The figures are in docs/benchmark.md.
"""

from __future__ import annotations

import inspect
import textwrap
import time

import numpy as np

import pih_gym.envs.vector as vector
import pih_gym.loop as loop
from pih_gym.envs.peg_in_hole import PegInHoleEnv

LOOP_PARTS = ("vertical commands", "plant reads", "controller", "plant steps", "force stats")
TIMERS = [  # (a line of the dedented method, what it becomes)
    ("        vertical_approach_commands(",
     "        _t = _pc()\n        vertical_approach_commands("),
    ("        plants.read_robot_interface(",
     "        _t1 = _pc(); T['vertical commands'] += _t1 - _t\n"
     "        plants.read_robot_interface("),
    ("        controller.tick(",
     "        _t2 = _pc(); T['plant reads'] += _t2 - _t1\n        controller.tick("),
    ("        ticks += active\n",
     "        _t3 = _pc(); T['controller'] += _t3 - _t2\n        ticks += active\n"),
    ("        _accumulate_force(",
     "        _t4 = _pc(); T['plant steps'] += _t4 - _t3\n        _accumulate_force("),
    ("    return TickStats(", "        T['force stats'] += _pc() - _t4\n    return TickStats("),
]
T: dict[str, float] = dict.fromkeys(LOOP_PARTS, 0.0)


def instrument() -> None:
    source = textwrap.dedent(inspect.getsource(loop.BatchedLoop.run))
    for anchor, replacement in TIMERS:
        assert anchor in source, f"BatchedLoop.run changed: {anchor.strip()!r} not found"
        source = source.replace(anchor, replacement)
    namespace = dict(loop.__dict__, _pc=time.process_time, T=T)
    exec(source, namespace)  # a measurement copy of the package's own method
    loop.BatchedLoop.run = namespace["run"]
    for name, key in (("apply_action", "env: action -> K"),
                      ("finish_step", "env: reward, obs, info")):
        original = getattr(PegInHoleEnv, name)

        def timed(*args, _original=original, _key=key, **kwargs):
            start = time.process_time()
            result = _original(*args, **kwargs)
            T[_key] = T.get(_key, 0.0) + time.process_time() - start
            return result

        setattr(PegInHoleEnv, name, timed)


def main(n: int = 16, steps: int = 20, repeats: int = 3) -> None:
    instrument()
    for changing in (False, True):
        envs = vector.BatchedPegInHole(n)
        shape = (n, envs.single_action_space.shape[0])
        rng = np.random.default_rng(1)

        def actions(changing=changing, shape=shape, rng=rng):
            if changing:
                return rng.uniform(-0.3, 0.3, shape).astype(np.float32)
            return np.zeros(shape, np.float32)

        runs = []
        for _ in range(repeats):
            envs.reset(seed=0, options={"hole_offset": (0.005, 0.0)})
            for _ in range(10):
                envs.step(actions())
            sequence = [actions() for _ in range(steps)]
            for key in T:
                T[key] = 0.0
            start = time.process_time()
            for a in sequence:
                envs.step(a)
            total = time.process_time() - start
            env_ticks = steps * n * envs.config.control_steps_per_action
            runs.append({**{k: v / env_ticks * 1e6 for k, v in T.items()},
                         "total": total / env_ticks * 1e6})
        envs.close()
        print("K changing every step" if changing else "constant K")
        for key in runs[0]:
            print(f"  {key:28s} {np.median([r[key] for r in runs]):6.2f}")


if __name__ == "__main__":
    main()
