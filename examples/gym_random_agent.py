"""A random agent in the arena, through the Gymnasium interface (``cga.gym``, issue 12).

Each step the agent picks one of the 9 motor actions (each wheel forward, off or
reverse) uniformly at random and holds it for one control period (0.2 s); an episode
ends when the robot reaches the light (``terminated``) or at the 250 s timer
(``truncated``).  One seed at the top is split with ``numpy.random.SeedSequence``
into the environment's seed and the agent's stream, so a seed gives the same
episodes on every machine::

    pip install 'cga[gym]'
    python examples/gym_random_agent.py --task paper-2 --seed 1 --episodes 3

It prints each episode's return (the change of Equation (1) fitness over the
episode, divided by 180,000: ``cga.gym``'s reward), its steps and whether the
robot reached the light.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from cga.controllers.reactive import MOTOR_SIGNS
from cga.gym import ArenaEnv


def main(argv: list[str] | None = None) -> int:
    """Run the random agent; print one line per episode."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default="paper-2", help="a built-in task or a task file (default paper-2)")
    parser.add_argument("--seed", type=int, default=1, help="the one seed (default 1)")
    parser.add_argument("--episodes", type=int, default=3, help="episodes to run (default 3)")
    args = parser.parse_args(argv)
    env = ArenaEnv(args.task)
    env_seed, agent_seed = np.random.SeedSequence(args.seed).spawn(2)
    agent = np.random.default_rng(agent_seed)
    first_reset_seed = int(env_seed.generate_state(1)[0])
    for episode in range(args.episodes):
        # Seed the first reset only: later resets go on drawing from the env's generator.
        obs, info = env.reset(seed=first_reset_seed if episode == 0 else None)
        total, steps, terminated, truncated = 0.0, 0, False, False
        while not (terminated or truncated):
            action = int(agent.integers(len(MOTOR_SIGNS)))  # an index of MOTOR_SIGNS
            obs, reward, terminated, truncated, info = env.step(action)
            total += float(reward)
            steps += 1
        outcome = (f"reached the light at {info['ticks'] / 100.0:.1f} s" if terminated else
                   f"did not reach the light (closest {info['min_distance']:.1f} units)")
        print(f"episode {episode + 1}: return {total:.6f}, {steps} steps, {outcome}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
