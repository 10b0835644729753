"""Separation monitoring as the run goes: losses of separation and predicted conflicts every step,
turned into events, plus the closest approach per replication. Consumes states; changes nothing."""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from viz_sim.physics.geodesy import ground_ecef
from viz_sim.separation import search as sep
from viz_sim.separation.pairlist import PairList

#: Pairs are searched within this multiple of the horizontal minimum, to track the closest approach
#: per replication even when it never gets below the minimum.
PROXIMITY_FACTOR = 3.0
#: Skins of the kept pair lists, in multiples of the minima: larger means fewer rebuilds but longer
#: lists (see :mod:`viz_sim.separation.pairlist`; the pairs found do not depend on them). The
#: vertical skin of two minima: half a skin of one, 152 m, is 10 s of a 15 m/s climb (70 builds in
#: 600 s of the 1,000-aircraft bench fleet with one; 36 with two, for a list 1.4 times as long).
SKIN_H, SKIN_V = 1.0, 2.0


@njit(cache=True)
def _closest(rep, i, j, d2, dv, h2, min_h, min_v):
    """Fold the near pairs into the closest approaches per replication (horizontal: all of them,
    vertical: those within the horizontal minimum) and return the losses among them:
    (i, j, d_h, d_v) of the pairs with d^2 < h2 (the vertical test is the pair search's)."""
    n = i.shape[0]
    keep = np.empty(n, dtype=np.int64)
    m = 0
    for k in range(n):
        r = rep[i[k]]
        dh = np.sqrt(d2[k])
        if dh < min_h[r]:
            min_h[r] = dh
        if d2[k] < h2:
            if dv[k] < min_v[r]:
                min_v[r] = dv[k]
            keep[m] = k
            m += 1
    keep = keep[:m]
    return i[keep], j[keep], np.sqrt(d2[keep]), dv[keep]


class SeparationMonitor:
    """Observe each state; read :attr:`events` (a numpy record array) after :meth:`finish`."""

    def __init__(self, separation, rep, ac_id, n_reps, predict=True, probe_s=None, wake=None):
        """``wake``: a :class:`viz_sim.separation.wake.WakeCheck` (wake infringements on final, events
        of kind ``wake``), or None."""
        self.h_sep = separation.horizontal_m
        self.v_sep = separation.vertical_m
        self.lookahead = separation.lookahead_s
        self.rep = np.ascontiguousarray(rep, dtype=np.int64)
        self.ids = np.asarray(ac_id)
        self.predict = predict
        self.tracker = sep.EventTracker()
        self.min_h = np.full(n_reps, np.inf)  # closest horizontal approach within the vertical min.
        self.min_v = np.full(n_reps, np.inf)  # closest vertical approach within the horizontal min.
        self.t_last = 0.0
        # (predicted conflicts every probe_s of simulated time, like a ground conflict probe on each radar
        # update; losses of separation and the closest approach every step)
        self.probe_s = float(separation.probe_s if probe_s is None else probe_s)
        self.next_probe = -np.inf
        # kept candidate lists (exact: rebuilt whenever an aircraft moved half a skin or appeared)
        self.near = PairList(PROXIMITY_FACTOR * self.h_sep, self.v_sep, SKIN_H * self.h_sep, SKIN_V * self.v_sep)
        self._probe_cache = {}
        self._h2 = (self.h_sep - sep.TOL_M) ** 2
        #: the pairs (i, j) in loss of separation at the last state observed, and the predicted
        #: conflicts of the last probe (indices into the state), for sinks that draw them
        self.now_los = (sep._EMPTY_I, sep._EMPTY_I)
        self.now_predicted = (sep._EMPTY_I, sep._EMPTY_I)
        #: the simulated time (s) of each predicted conflict's closest approach, as last probed
        self.now_predicted_t_cpa = np.zeros(0)
        self.wake = wake if wake is not None and wake.enabled else None
        #: the (leader, follower) pairs in wake infringement at the last state observed
        self.now_wake = (sep._EMPTY_I, sep._EMPTY_I)
        #: a dict, or None: the wall seconds of each part of :meth:`observe` summed (``bench --profile``):
        #: ``losses`` (the candidate pairs and the closest approaches), ``events`` (the losses' tracking),
        #: ``wake``, ``predicted`` (the probe and its tracking)
        self.timings = None

    def observe(self, state, ground=None) -> None:
        """Check one state. ``ground``: its (x, y, z, vx, vy, vz, h, vv, active), contiguous, if the
        stepper already has them (else they come from the state, by
        :func:`viz_sim.physics.geodesy.ground_ecef_s`)."""
        if ground is None:
            x, y, z, vx, vy, vz = ground_ecef(state.lat, state.lon, state.track_true, state.gs)
            h, vv, active = state.h, state.vv, state.active
        else:
            x, y, z, vx, vy, vz, h, vv, active = ground
        clock = time.perf_counter
        c0 = clock()
        # every pair within PROXIMITY_FACTOR x the horizontal minimum and the vertical minimum
        i, j, d2, dv = self.near.near(x, y, z, h, self.rep, active)
        i, j, dh, dv = _closest(self.rep, i, j, d2, dv, self._h2, self.min_h, self.min_v)
        c1 = clock()
        self.now_los = (i, j)
        self.tracker.update(state.t, i, j, dh, dv, "los", ids=self.ids)
        c2 = clock()
        if self.wake is not None:
            wl, wf, wdh, wdv, _req = self.wake.pairs(state, x, y, z, h, active, self.rep, self.ids)
            self.now_wake = (wl, wf)
            self.tracker.update(state.t, wl, wf, wdh, wdv, "wake", ids=self.ids)
        c3 = clock()
        if self.predict and state.t + 1e-9 >= self.next_probe:
            self.next_probe = state.t + self.probe_s
            pi, pj, t_cpa, pdh, pdv = sep.predicted(x, y, z, vx, vy, vz, h, vv, self.rep, active,
                                                 self.h_sep, self.v_sep, self.lookahead, cache=self._probe_cache)
            self.now_predicted = (pi, pj)
            self.now_predicted_t_cpa = state.t + t_cpa
            self.tracker.update(state.t, pi, pj, pdh, pdv, "predicted", ids=self.ids)
        c4 = clock()
        if self.timings is not None:
            for key, secs in (("losses", c1 - c0), ("events", c2 - c1), ("wake", c3 - c2), ("predicted", c4 - c3)):
                self.timings[key] = self.timings.get(key, 0.0) + secs
        self.t_last = state.t

    def emitted_since(self, mark=0):
        """:meth:`EventTracker.emitted_since`, wake events labelled (leader, follower, minimum)."""
        ev, mark = self.tracker.emitted_since(mark)
        if self.wake is not None and len(ev):
            self.wake.label(ev)
        return ev, mark

    def finish(self):
        self.tracker.close_all(self.t_last)
        events = self.tracker.events()
        if self.wake is not None:  # (a wake event's a, b: leader, follower; and its minimum)
            self.wake.label(events)
        return events
