"""Pictures of results (matplotlib, off-screen). Units at this edge: ft, ft/min, ft/min/s, s."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from viz_sim import units
from viz_sim.io.atomic import atomic_path


def profile_figure(profile, title: str, target) -> None:
    """The paper's Fig. 3 (altitude vs time), Fig. 4 (Vv vs altitude) and Fig. 5 (av vs altitude)."""
    alt_ft = units.m_to_ft(profile.h)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
    axes[0].plot(profile.t, alt_ft, color="tab:blue")
    axes[0].set(xlabel="time (s)", ylabel="altitude (ft)", title="Altitude vs. time (Fig. 3)")
    axes[1].plot(alt_ft, units.ms_to_fpm(profile.vv), color="tab:green")
    axes[1].set(xlabel="altitude (ft)", ylabel="Vv (ft/min)", title="Vertical velocity (Fig. 4)")
    axes[2].plot(alt_ft, units.ms2_to_fpm_s(profile.av), color="tab:red")
    axes[2].set(xlabel="altitude (ft)", ylabel="av (ft/min/s)",
                title="Vertical acceleration (Fig. 5)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    with atomic_path(target, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def run_figure(trajectories, alerts, title: str, target) -> None:
    """Plan view of every track (LoS pairs' segments in red) and altitude vs time (the paper's
    Fig. 6), from the recorded trajectory columns (aviation units)."""
    import numpy as np

    fig, (ax_map, ax_alt) = plt.subplots(1, 2, figsize=(15, 6), constrained_layout=True)
    cs = np.asarray(trajectories["callsign"])
    t = np.asarray(trajectories["t_s"])
    lat, lon = np.asarray(trajectories["lat_deg"]), np.asarray(trajectories["lon_deg"])
    alt = np.asarray(trajectories["alt_ft"])
    runs = np.asarray(trajectories["run"])
    sel_run = runs == (runs.min() if runs.size else 0)
    for c in dict.fromkeys(cs[sel_run]):
        m = sel_run & (cs == c)
        line = ax_map.plot(lon[m], lat[m], lw=1.0)[0]
        ax_map.plot(lon[m][:1], lat[m][:1], "o", ms=3, color=line.get_color())
        ax_alt.plot(t[m], alt[m], lw=1.0, color=line.get_color(), label=str(c))
    for a in alerts:
        if a[1] != "los" or a[0] != (runs.min() if runs.size else 0):
            continue
        for c in (a[2], a[3]):
            m = sel_run & (cs == c) & (t >= a[4]) & (t <= a[5])
            ax_map.plot(lon[m], lat[m], color="red", lw=2.5, alpha=0.6)
    ax_map.set(xlabel="longitude (deg)", ylabel="latitude (deg)",
               title="Tracks (red: during a loss of separation)")
    ax_map.set_aspect(1.0 / max(np.cos(np.radians(np.nanmean(lat) if lat.size else 0.0)), 0.1))
    ax_alt.set(xlabel="time (s)", ylabel="altitude (ft)", title="Altitude vs. time")
    if len(set(cs[sel_run])) <= 24:
        ax_alt.legend(fontsize=7, ncol=2, loc="best")
    for ax in (ax_map, ax_alt):
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    with atomic_path(target, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)
