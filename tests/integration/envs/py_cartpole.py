"""CartPole-v1 in pure Python with numpy, written for the remote-environment tests.

The dynamics follow Gymnasium 1.3.0's CartPoleEnv (and /work/shared/golden/SPEC.md §1) operation
for operation in double precision, with the same parenthesisation as core/envs/cartpole.cc;
math.sin/math.cos are glibc's, as the C++ port's are. The generator is numpy's
np.random.default_rng(seed), re-created by reset(seed=...) and continued by reset(seed=None), as
Gymnasium seeds it. No Gymnasium import: the env server serves it by duck typing.
"""
import math

import numpy as np

GRAVITY = 9.8
MASS_POLE = 0.1
TOTAL_MASS = 1.0 + MASS_POLE
HALF_LENGTH = 0.5
POLE_MASS_LENGTH = MASS_POLE * HALF_LENGTH
FORCE_MAG = 10.0
TAU = 0.02
THETA_THRESHOLD = 12 * 2 * math.pi / 360
X_THRESHOLD = 2.4


class Box:
    def __init__(self, low, high):
        self.low = np.asarray(low, dtype=np.float32)
        self.high = np.asarray(high, dtype=np.float32)


class Discrete:
    def __init__(self, n):
        self.n = n


class PyCartPole:
    observation_names = ["Cart Position", "Cart Velocity", "Pole Angle", "Pole Angular Velocity"]
    action_names = ["Push cart to the left", "Push cart to the right"]
    max_episode_steps = 500
    reward_threshold = 475.0
    max_step_reward = 1.0

    def __init__(self):
        inf = np.inf
        self.observation_space = Box([-X_THRESHOLD * 2, -inf, -THETA_THRESHOLD * 2, -inf],
                                     [X_THRESHOLD * 2, inf, THETA_THRESHOLD * 2, inf])
        self.action_space = Discrete(2)
        self._rng = np.random.default_rng(0)
        self._state = [0.0, 0.0, 0.0, 0.0]
        self._terminated = False

    def reset(self, seed=None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._state = [float(v) for v in self._rng.uniform(-0.05, 0.05, size=(4,))]
        self._terminated = False
        return np.array(self._state, dtype=np.float32), {}

    def step(self, action):
        x, x_dot, theta, theta_dot = self._state
        force = FORCE_MAG if int(action) == 1 else -FORCE_MAG
        cos_theta = math.cos(theta)
        sin_theta = math.sin(theta)
        temp = (force + (POLE_MASS_LENGTH * (theta_dot * theta_dot)) * sin_theta) / TOTAL_MASS
        theta_acc = (GRAVITY * sin_theta - cos_theta * temp) / (
            HALF_LENGTH * (4.0 / 3.0 - (MASS_POLE * (cos_theta * cos_theta)) / TOTAL_MASS))
        x_acc = temp - ((POLE_MASS_LENGTH * theta_acc) * cos_theta) / TOTAL_MASS
        x = x + TAU * x_dot
        x_dot = x_dot + TAU * x_acc
        theta = theta + TAU * theta_dot
        theta_dot = theta_dot + TAU * theta_acc
        self._state = [x, x_dot, theta, theta_dot]
        terminated = (x < -X_THRESHOLD or x > X_THRESHOLD or theta < -THETA_THRESHOLD
                      or theta > THETA_THRESHOLD)
        reward = 0.0 if (terminated and self._terminated) else 1.0
        self._terminated = self._terminated or terminated
        return np.array(self._state, dtype=np.float32), reward, terminated, False, {}


class BrokenStep(PyCartPole):
    """Raises on the 30th step after a reset: for the exception test."""

    def reset(self, seed=None):
        self._steps = 0
        return super().reset(seed)

    def step(self, action):
        self._steps += 1
        if self._steps == 30:
            raise ValueError("pole snapped")
        return super().step(action)
