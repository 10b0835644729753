"""Verlet pair lists against a fresh pair search at every step of a moving, changing fleet.

The fleet flies straight and turns, climbs and descends, changes speed, spawns and lands; at every
step the pairs from the kept lists must be exactly those of :mod:`viz_sim.separation`'s fresh search
(which is itself held to brute force in test_separation), while the lists are rebuilt on only a
fraction of the steps.
"""

import numpy as np
import pytest

from viz_sim.separation import pairlist
from viz_sim.separation import search as sep
from viz_sim.units import FT, NM

R_EARTH = 6371e3
H_SEP = 5 * NM
V_SEP = 1000 * FT


class _Fleet:
    """Aircraft on a sphere: ECEF ground positions and tangent velocities, altitude and Vv."""

    def __init__(self, n, seed, region_m=150 * NM):
        rng = self.rng = np.random.default_rng(seed)
        self.lat = np.radians(50.0) + rng.uniform(-0.5, 0.5, n) * region_m / R_EARTH
        self.lon = np.radians(8.0) + rng.uniform(-0.5, 0.5, n) * region_m / (R_EARTH * np.cos(np.radians(50)))
        self.hdg = rng.uniform(0, 2 * np.pi, n)
        self.turn = rng.choice([0.0, 0.0, np.radians(3.0), -np.radians(3.0)], n)
        self.speed = rng.uniform(120.0, 250.0, n)
        self.alt = rng.uniform(0.0, 4000.0, n)
        self.vv = rng.choice([-15.0, -5.0, 0.0, 0.0, 0.0, 5.0, 15.0], n)
        self.rep = rng.integers(0, 2, n)
        self.active = rng.random(n) < 0.8

    def ecef(self):
        up = np.stack((np.cos(self.lat) * np.cos(self.lon), np.cos(self.lat) * np.sin(self.lon), np.sin(self.lat)))
        east = np.stack((-np.sin(self.lon), np.cos(self.lon), np.zeros_like(self.lon)))
        north = np.cross(up.T, east.T).T
        vel = self.speed * (np.sin(self.hdg) * east + np.cos(self.hdg) * north)
        return R_EARTH * up, vel

    def step(self, dt=1.0):
        rng = self.rng
        self.lat = self.lat + self.speed * np.cos(self.hdg) * dt / R_EARTH
        self.lon = self.lon + self.speed * np.sin(self.hdg) * dt / (R_EARTH * np.cos(self.lat))
        self.hdg = self.hdg + self.turn * dt
        self.alt = self.alt + self.vv * dt
        # now and then: a speed change, a new vertical rate, a spawn or a landing
        k = rng.random(self.lat.size)
        self.speed = np.where(k < 0.02, self.speed + rng.uniform(-20, 40, k.size), self.speed)
        self.vv = np.where((k > 0.02) & (k < 0.03), rng.choice([-15.0, 0.0, 15.0], k.size), self.vv)
        self.active = np.where((k > 0.03) & (k < 0.0302), ~self.active, self.active)


def _set(i, j):
    return set(zip(np.minimum(i, j).tolist(), np.maximum(i, j).tolist(), strict=True))


@pytest.mark.parametrize("serial_pairs", [0, 10**9])  # (the parallel and the one-core test of the list)
def test_pair_list_equals_fresh_search_every_step(monkeypatch, serial_pairs):
    monkeypatch.setattr(pairlist, "SERIAL_PAIRS", serial_pairs)
    fleet = _Fleet(600, seed=4)
    lst = pairlist.PairList(3 * H_SEP, V_SEP, H_SEP, V_SEP)
    n_steps, total = 120, 0
    for _ in range(n_steps):
        pos, _vel = fleet.ecef()
        i, j, d2, dv = lst.near(*pos, fleet.alt, fleet.rep, fleet.active)
        ri, rj, rd2, rdv = sep.pairs_within(*pos, fleet.alt, fleet.rep, fleet.active, 3 * H_SEP, V_SEP)
        assert _set(i, j) == _set(ri, rj)
        got = dict(zip(zip(np.minimum(i, j).tolist(), np.maximum(i, j).tolist(), strict=True), d2, strict=True))
        for a, b, e in zip(np.minimum(ri, rj), np.maximum(ri, rj), rd2, strict=True):
            assert got[(a, b)] == pytest.approx(e, rel=1e-12)
        total += i.size
        fleet.step()
    assert total > 1000  # the configuration exercises the search
    assert 1 < lst.builds < n_steps / 3  # the list is reused, and rebuilt when it must be
    assert lst.adds > 0  # (and aircraft that appeared were taken in without a rebuild)


def test_bad_reaches_rejected():
    with pytest.raises(ValueError, match="positive"):
        pairlist.PairList(1.0, 1.0, 0.0, 1.0)
