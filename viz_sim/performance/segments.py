"""Flight segments of a climb and a descent, and a profile's mean vertical rate in each.

The segments are those of WRAP's ADS-B statistics (Sun, Ellerbroek and Hoekstra, Transportation
Research Part C 98, 2019), with the altitude edges OpenAP's flight generator uses for them: the
initial climb ends at 1,500 ft, the climb before constant CAS ends at the constant-CAS altitude,
the constant-CAS climb at the CAS/Mach crossover, the constant-Mach climb at the initial cruise
altitude; the descent at constant Mach ends at the Mach/CAS crossover, at constant CAS where the
constant CAS ends, and the descent after constant CAS at 1,000 ft, where the final approach begins.
WRAP's rate of a segment is a flight's mean vertical rate over it: the altitude it spans divided by
the time taken (:func:`band_rates`). Pure functions of arrays; SI units.
"""

from __future__ import annotations

import numpy as np

from viz_sim import units

CLIMB_SEGMENTS = ("climb_initial", "climb_pre_cas", "climb_cas", "climb_mach")
DESCENT_SEGMENTS = ("descent_mach", "descent_cas", "descent_after_cas", "descent_final")
SEGMENTS = CLIMB_SEGMENTS + DESCENT_SEGMENTS
INITIAL_CLIMB_TOP = 1500.0 * units.FT  # WRAP's initial-climb cut-off altitude
FINAL_APPROACH_TOP = 1000.0 * units.FT  # OpenAP's generator: the final approach below 1,000 ft


def climb_edges(h_cas, h_mach, h_cruise):
    """Altitudes (m) bounding the four climb segments, bottom to top: 0, 1,500 ft, the constant-CAS
    altitude, the crossover, the initial cruise altitude."""
    return np.array([0.0, INITIAL_CLIMB_TOP, h_cas, h_mach, h_cruise], dtype=float)


def descent_edges(h_cruise, h_mach, h_cas):
    """Altitudes (m) bounding the four descent segments, top to bottom: the cruise altitude, the
    Mach/CAS crossover, the end of constant CAS, 1,000 ft, 0."""
    return np.array([h_cruise, h_mach, h_cas, FINAL_APPROACH_TOP, 0.0], dtype=float)


def crossing_times(t, h, levels):
    """Times (s) at which a climb or descent ``(t, h)`` first reaches each altitude in ``levels``,
    interpolated linearly between samples; NaN for a level it does not reach."""
    t, h = np.asarray(t, float), np.asarray(h, float)
    climbing = h[-1] >= h[0]
    out = np.full(len(levels), np.nan)
    for k, lev in enumerate(np.asarray(levels, float)):
        past = np.nonzero(h >= lev if climbing else h <= lev)[0]
        if past.size == 0:
            continue
        j = past[0]
        if j == 0:
            out[k] = t[0] if h[0] == lev else np.nan
            continue
        frac = (lev - h[j - 1]) / (h[j] - h[j - 1])
        out[k] = t[j - 1] + frac * (t[j] - t[j - 1])
    return out


def band_rates(t, h, edges):
    """Mean vertical rate (m/s) in each band between consecutive ``edges``: the altitude between the
    edges over the time between their crossings. A band the profile enters but does not finish is
    measured up to the profile's last point; one it never enters is NaN."""
    t, h = np.asarray(t, float), np.asarray(h, float)
    edges = np.asarray(edges, float)
    tc = crossing_times(t, h, edges)
    rates = np.full(edges.size - 1, np.nan)
    for k in range(edges.size - 1):
        t0, t1, h1 = tc[k], tc[k + 1], edges[k + 1]
        if np.isnan(t0):
            if k == 0 and (edges[0] - h[0]) * (edges[1] - edges[0]) <= 0.0:  # starts inside the band
                t0, h0 = t[0], h[0]
            else:
                continue
        else:
            h0 = edges[k]
        if np.isnan(t1):
            t1, h1 = t[-1], h[-1]
        if t1 > t0:
            rates[k] = (h1 - h0) / (t1 - t0)
    return rates


def band_means(t, h, x, edges):
    """Time-mean of ``x`` (e.g. the CAS) in each band between consecutive ``edges``: the integral of x
    over the time the profile spends in the band, over that time (trapezoids between the samples,
    each interval given to the band its midpoint altitude is in); NaN for a band never entered. WRAP's
    segment speeds (e.g. ``fa_va_avg``, the final approach's mean airspeed) are such time-means."""
    t, h, x = (np.asarray(a, float) for a in (t, h, x))
    edges = np.asarray(edges, float)
    dt = np.diff(t)
    hm, xm = 0.5 * (h[1:] + h[:-1]), 0.5 * (x[1:] + x[:-1])
    out = np.full(edges.size - 1, np.nan)
    for k in range(edges.size - 1):
        a, b = sorted((edges[k], edges[k + 1]))
        sel = (hm >= a) & (hm <= b)
        if dt[sel].sum() > 0.0:
            out[k] = float((xm[sel] * dt[sel]).sum() / dt[sel].sum())
    return out


def reached_fraction(h, edges):
    """Fraction of each band's altitude span the profile covers (1 = the whole band)."""
    h = np.asarray(h, float)
    lo, hi = float(h.min()), float(h.max())
    edges = np.asarray(edges, float)
    out = np.zeros(edges.size - 1)
    for k in range(edges.size - 1):
        a, b = sorted((edges[k], edges[k + 1]))
        if b > a:
            out[k] = max(0.0, min(b, hi) - max(a, lo)) / (b - a)
    return out


def piecewise_time(edges, rates, h_from, h_to):
    """Time (s) to fly from ``h_from`` to ``h_to`` at a constant mean rate in each band (the WRAP
    figure of a climb or descent time)."""
    edges, rates = np.asarray(edges, float), np.asarray(rates, float)
    total = 0.0
    lo_q, hi_q = sorted((h_from, h_to))
    for k in range(edges.size - 1):
        a, b = sorted((edges[k], edges[k + 1]))
        span = max(0.0, min(b, hi_q) - max(a, lo_q))
        if span > 0.0:
            total += span / abs(rates[k])
    return total
