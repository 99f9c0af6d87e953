"""Noise processes shared by the sensor models."""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


class GaussMarkov:
    """First-order Gauss-Markov process per element: stationary std ``sigma``, correlation time
    ``tau_s``; exact discretisation b_{k+1} = a b_k + sigma sqrt(1 - a^2) xi, a = exp(-dt/tau).
    It starts from its stationary distribution (a turn-on value).

    The usual emulation of a bias instability (the flat part of the Allan deviation) and of the
    slowly varying error of a filtered estimate (AHRS attitude, GPS position).
    """

    def __init__(self, sigma, tau_s: float, shape: tuple[int, ...], rng: np.random.Generator) -> None:
        if not tau_s > 0.0:
            raise ValueError(f'Gauss-Markov correlation time {tau_s} s must be positive')
        self.sigma = np.broadcast_to(np.asarray(sigma, dtype=float), shape[-1:]).copy()
        self.tau_s = float(tau_s)
        self.rng = rng
        self.value = self.sigma * rng.standard_normal(shape)

    def step(self, dt: float) -> np.ndarray:
        """Advance by dt (s) and return the new value."""
        a = math.exp(-dt / self.tau_s)
        self.value = a * self.value + self.sigma * math.sqrt(1.0 - a * a) * self.rng.standard_normal(self.value.shape)
        return self.value

    def step_list(self, dt: float, xi: list[float]) -> list[float]:
        """``step`` of a one-row process with the standard normal draws ``xi`` given (the
        caller draws them from ``rng``); the new value as a list, the same IEEE result."""
        a = math.exp(-dt / self.tau_s)
        c = math.sqrt(1.0 - a * a)
        value = [a * v + s * c * x for v, s, x in zip(self.value[0].tolist(), self.sigma.tolist(), xi)]
        self.value = np.array([value])
        return value


class RandomWalk:
    """Integrated white noise per element: b_{k+1} = b_k + k sqrt(dt) xi, ``k`` in unit/sqrt(s)."""

    def __init__(self, k, shape: tuple[int, ...], rng: np.random.Generator) -> None:
        self.k = np.broadcast_to(np.asarray(k, dtype=float), shape[-1:]).copy()
        self.rng = rng
        self.value = np.zeros(shape)

    def step(self, dt: float) -> np.ndarray:
        """Advance by dt (s) and return the new value."""
        self.value = self.value + self.k * math.sqrt(dt) * self.rng.standard_normal(self.value.shape)
        return self.value

    def step_list(self, dt: float, xi: list[float]) -> list[float]:
        """``step`` of a one-row walk with the standard normal draws ``xi`` given; the new
        value as a list, the same IEEE result."""
        c = math.sqrt(dt)
        value = [v + k * c * x for v, k, x in zip(self.value[0].tolist(), self.k.tolist(), xi)]
        self.value = np.array([value])
        return value


class RowStreams:
    """One generator per vehicle (the same object for vehicles that share a seed) behind the
    generator calls of a sensor model of n vehicles.

    The model draws (n, ...) arrays; row i gets the numbers that a one-vehicle model with
    vehicle i's generator would draw, so each vehicle sees exactly the noise of a model of its
    own with its seed (as in the node graph), whichever other vehicles share the batch; vehicles
    with one seed see the same noise. Normal draws come from a block of ``block`` numbers per
    generator drawn ahead (a generator's normals are the same sequence however they are split
    into calls), so a draw costs a slice instead of a call per generator; the generators must
    not be used elsewhere, and a uniform draw after buffered normals is refused (it would come
    out of order).
    """

    def __init__(self, rngs: Sequence[np.random.Generator], block: int = 256) -> None:
        self.n = len(rngs)
        self.block = int(block)
        rows: dict[int, tuple[np.random.Generator, list[int]]] = {}
        for i, g in enumerate(rngs):
            rows.setdefault(id(g), (g, []))[1].append(i)
        self._groups = [(g, np.array(r)) for g, r in rows.values()]
        self._buf = np.empty((self.n, 0))
        self._pos = 0

    def _size(self, size) -> tuple[int, ...]:
        size = (size,) if isinstance(size, (int, np.integer)) else tuple(size)
        if not size or size[0] != self.n:
            raise ValueError(f'streams of {self.n} vehicles draw (n, ...) arrays, not {size}')
        return size

    def _refill(self, need: int) -> None:
        fresh = np.empty((self.n, max(self.block, need)))
        for g, rows in self._groups:
            fresh[rows] = g.standard_normal(fresh.shape[1])
        self._buf = np.concatenate([self._buf[:, self._pos:], fresh], axis=1)
        self._pos = 0

    def standard_normal(self, size) -> np.ndarray:
        """Standard normal draws of shape ``size`` = (n, ...), row i from vehicle i's stream."""
        size = self._size(size)
        k = math.prod(size[1:])
        if self._pos + k > self._buf.shape[1]:
            self._refill(k)
        out = self._buf[:, self._pos:self._pos + k].reshape(size).copy()
        self._pos += k
        return out

    def random(self, size) -> np.ndarray:
        """Uniform [0, 1) draws of shape ``size`` = (n, ...), row i from vehicle i's stream."""
        size = self._size(size)
        if self._buf.shape[1]:
            raise RuntimeError('RowStreams: a uniform draw after buffered normal draws would '
                               'come out of the streams out of order')
        out = np.empty((self.n, math.prod(size[1:])))
        for g, rows in self._groups:
            out[rows] = g.random(out.shape[1])
        return out.reshape(size)


def white_std(density, rate_hz: float):
    """Std of white noise sampled at ``rate_hz`` from a noise density N (unit/sqrt(Hz)):
    sigma = N sqrt(rate) (continuous white noise of PSD N^2 averaged over one sample period)."""
    return np.asarray(density, dtype=float) * math.sqrt(rate_hz)
