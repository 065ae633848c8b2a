"""What a step of ``cga.gym.ArenaEnv`` costs, beside the compiled evaluator (issue 12).

    python benchmarks/gym.py [--episodes 5] [--task paper-2]

The environment runs the reference ``ControlLoop`` in Python, one control period
per ``step``; the compiled ``ReactiveEvaluator`` runs the same policy as a table to
the timer in one call.  Both drive the same policy (a random table, seeded), so the
episodes are the same track; the difference is what stepping from Python costs.
Thread CPU time, medians of ``--episodes`` episodes; the machine is shared and noisy.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from cga.controllers.reactive import STATES, ReactiveController, Sensing, state_of
from cga.scoring.fast.evaluator import ReactiveEvaluator
from cga.gym import ArenaEnv


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=5)
    ap.add_argument("--task", default="paper-2")
    args = ap.parse_args()
    env = ArenaEnv(args.task)
    table = np.random.default_rng(np.random.SeedSequence(2026)).integers(9, size=STATES[Sensing.READING])
    fast = ReactiveEvaluator(env.trials, Sensing.READING)
    policy = ReactiveController.policy(table, env.period)
    fast.run(policy)  # compile (or load) the kernel first
    env_times, steps, fast_times = [], [], []
    for e in range(args.episodes):
        obs, _ = env.reset(seed=e)
        t0 = time.thread_time()
        n, over = 0, False
        while not over:
            obs, _, terminated, truncated, _ = env.step(int(table[state_of(Sensing.READING, *obs)]))
            n, over = n + 1, terminated or truncated
        env_times.append(time.thread_time() - t0)
        steps.append(n)
        t0 = time.thread_time()
        fast.run(policy, key=env.key, trial=env.trial)
        fast_times.append(time.thread_time() - t0)
    per_step = statistics.median(t / n for t, n in zip(env_times, steps))
    print(f"task {args.task}: {statistics.median(steps):.0f} steps per episode")
    print(f"ArenaEnv.step: {per_step * 1e6:.1f} µs per step, {statistics.median(env_times) * 1e3:.1f} ms per episode")
    print(f"ReactiveEvaluator.run, the same episode to the timer: {statistics.median(fast_times) * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
