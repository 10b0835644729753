"""Radar data blocks and the rule that keeps them readable where traffic is dense.

A data block reads like a controller's label: the callsign and type, then the level and its trend
and the ground speed, e.g. ``BAW12 A320 / 085↓ 210``: flight level 85, descending, 210 kt. It is
one line: Rerun's viewer cuts a multi-line label to its first line once more than a few show.
Below the transition altitude the level is the altitude in hundreds of feet with an ``A`` (``A045``).

Declutter rule (:func:`declutter`): two aircraft whose plan positions are closer than a label's
width east-west *and* its height north-south, as the default plan camera draws them, never both show
a label. In priority order (an aircraft in a loss of separation, then one in a predicted conflict,
then the lowest: on a final approach that is the one nearest the runway, the leader of the stream)
each aircraft keeps its label unless one that comes before it is that close; a label shown counts
the ones it hides (``+2``). A grid of label-sized cells makes it one vectorised pass over a chunk.
"""

from __future__ import annotations

import numpy as np

from viz_sim import units

#: a climb or descent shows its arrow beyond this vertical rate (ft/min); level flight shows none
TREND_FPM = 300.0
#: the default transition altitude (ft): levels above it are flight levels (London TMA: 6,000 ft)
TRANSITION_FT = 6000.0
#: a data block's box as the viewer draws it (px: ~24 characters of its font by one line, measured)
LABEL_W_PX, LABEL_H_PX = 170.0, 24.0
_ARROWS = np.array(["", "↑", "↓"], dtype=object)
_FL = np.array([f"{k:03d}" for k in range(1000)], dtype=object)  # (table look-ups: no formatting per label)
_ALT = np.array([f"A{k:03d}" for k in range(1000)], dtype=object)
_KT = np.array([str(k) for k in range(1000)], dtype=object)


def level_text(alt_ft, transition_ft: float = TRANSITION_FT) -> np.ndarray:
    """``085`` (flight level, above the transition altitude) or ``A045`` (altitude in hundreds of
    feet, at or below it), per aircraft."""
    alt_ft = np.asarray(alt_ft, dtype=float)
    hundreds = np.clip(np.floor(np.nan_to_num(alt_ft) / 100.0 + 0.5), 0, 999).astype(int)  # (to the nearest 100 ft)
    return np.where(alt_ft > transition_ft, _FL[hundreds], _ALT[hundreds])


def trend(vv_fpm) -> np.ndarray:
    """0 level, 1 climbing, 2 descending (beyond :data:`TREND_FPM`)."""
    vv_fpm = np.asarray(vv_fpm, dtype=float)
    return np.where(vv_fpm > TREND_FPM, 1, np.where(vv_fpm < -TREND_FPM, 2, 0))


def data_blocks(head, alt_m, vv_ms, gs_ms, mode: str = "full", transition_ft: float = TRANSITION_FT,
                hidden=None) -> np.ndarray:
    """The labels of one batch of aircraft. ``head``: each one's first line (``callsign type``, or
    the callsign in ``callsign`` mode); ``hidden``: how many labels each one hides (:func:`declutter`;
    -1: its own is hidden, so its label is empty)."""
    head = np.asarray(head, dtype=object)
    if mode == "none":
        return np.full(head.shape, "", dtype=object)
    first = head.copy()
    if hidden is not None:
        hidden = np.asarray(hidden)
        more = hidden > 0
        first[more] = first[more] + " +" + hidden[more].astype(str).astype(object)
    if mode == "callsign":
        out = first
    else:
        gs = np.clip(np.rint(np.nan_to_num(units.ms_to_kt(np.asarray(gs_ms, dtype=float)))), 0, 999).astype(int)
        out = (first + " / " + level_text(units.m_to_ft(np.asarray(alt_m, dtype=float)), transition_ft)
               + _ARROWS[trend(units.ms_to_fpm(np.asarray(vv_ms, dtype=float)))] + " " + _KT[gs])
    if hidden is not None:
        out = np.where(np.asarray(hidden) < 0, "", out).astype(object)
    return out


def declutter(x_m, y_m, prio, counts, box_m, max_passes: int = 32) -> np.ndarray:
    """Which labels show (see the module's rule), for rows of aircraft laid one after the other
    (``counts[r]`` aircraft in row r). ``x_m, y_m``: plan positions (east, north), m; ``prio``:
    lower first; ``box_m``: a label's (width, height) at the default plan camera, m. Returns per
    aircraft the number of labels it hides (>= 0: its own shows) or -1 (its own is hidden).

    Vectorised over a whole chunk of rows: in each label-sized cell only the first aircraft in
    priority order can show its label; the cells' leaders then settle in passes, each leader shown
    unless a shown leader of a neighbouring cell that comes before it is too close. The passes end
    at the greedy rule's result (the first leader is settled in pass one, the next in pass two at the
    latest, ...); after ``max_passes`` the undecided are hidden, so no two labels shown are ever close.
    """
    x, y = np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64)
    n = x.size
    out = np.zeros(n, dtype=np.int64)
    if n == 0:
        return out
    w, h = float(box_m[0]), float(box_m[1])
    row = np.repeat(np.arange(len(counts), dtype=np.int64), np.asarray(counts, dtype=np.int64))
    cx = np.floor((x - x.min()) / w).astype(np.int64) + 1
    cy = np.floor((y - y.min()) / h).astype(np.int64) + 1
    ny, nx = int(cy.max()) + 2, int(cx.max()) + 2
    key = (row * nx + cx) * ny + cy
    rank = np.empty(n, dtype=np.int64)  # the priority order (ties: the order given)
    rank[np.lexsort((np.arange(n), np.asarray(prio, dtype=np.float64)))] = np.arange(n)
    order = np.lexsort((rank, key))
    first = np.ones(n, dtype=bool)
    first[1:] = key[order][1:] != key[order][:-1]
    lead = order[first]  # the cells' leaders, sorted by key
    cell_of = np.empty(n, dtype=np.int64)  # each aircraft's cell (a position in ``lead``)
    cell_of[order] = np.cumsum(first) - 1
    lkey, lx, ly, lrank = key[lead], x[lead], y[lead], rank[lead]
    # each leader's close neighbours that come before it (up to 8: one per neighbouring cell)
    nbrs = []
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            if dx or dy:
                want = lkey + dx * ny + dy
                k = np.minimum(np.searchsorted(lkey, want), lkey.size - 1)
                close = (lkey[k] == want) & (lrank[k] < lrank) & (np.abs(lx[k] - lx) < w) & (np.abs(ly[k] - ly) < h)
                nbrs.append(np.where(close, k, -1))
    nbrs = np.stack(nbrs)  # (8, L)
    has = nbrs >= 0
    state = np.zeros(lead.size, dtype=np.int8)  # 0 undecided, 1 shown, 2 hidden
    for _ in range(max_passes):
        nb_state = np.where(has, state[np.maximum(nbrs, 0)], 2)  # (no neighbour: as if hidden)
        hidden = (nb_state == 1).any(axis=0)
        settled = (nb_state == 2).all(axis=0)
        new = np.where(state > 0, state, np.where(hidden, 2, np.where(settled, 1, 0))).astype(np.int8)
        if np.array_equal(new, state):
            break
        state = new
    state[state == 0] = 2
    shown_lead = state == 1
    # a hidden label counts on the first shown label close to it: its cell's leader, else the
    # leader's first shown neighbour (a leader hidden in the last resort counts nowhere)
    nb_shown = np.where(has, shown_lead[np.maximum(nbrs, 0)], False)
    by = np.where(nb_shown.any(axis=0), nbrs[np.argmax(nb_shown, axis=0), np.arange(lead.size)], -1)
    target_cell = np.where(shown_lead, np.arange(lead.size), by)[cell_of]  # per aircraft
    is_lead = np.zeros(n, dtype=bool)
    is_lead[lead[shown_lead]] = True
    counted = ~is_lead & (target_cell >= 0)
    np.add.at(out, lead[target_cell[counted]], 1)
    out[~is_lead] = -1
    return out


def priority(status, alt_m) -> np.ndarray:
    """The declutter order: a loss of separation (status 2), then a predicted conflict (1), then
    the lowest aircraft first."""
    return -1e6 * np.asarray(status, dtype=float) + np.asarray(alt_m, dtype=float)
