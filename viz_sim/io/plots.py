"""Pictures of results, drawn off-screen with matplotlib's object API (a :class:`~matplotlib.figure.Figure`
on its own Agg canvas: no pyplot, no global backend or figure state). Units at this edge: ft, NM,
ft/min, ft/min/s, s."""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from viz_sim import units
from viz_sim.io.atomic import atomic_path


def new_figure(**kwargs) -> Figure:
    """A Figure on its own Agg canvas (``kwargs``: ``figsize``, ``layout``, ...)."""
    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Figure, target, dpi: int) -> None:
    """Write ``fig`` to ``target`` as PNG, whole or not at all."""
    with atomic_path(target, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")


def profile_figure(profile, title: str, target) -> None:
    """The paper's Fig. 3 (altitude vs time), Fig. 4 (Vv vs altitude) and Fig. 5 (av vs altitude), and
    the BADA 3.9 fuel flow vs altitude."""
    alt_ft = units.m_to_ft(profile.h)
    fig = new_figure(figsize=(20, 4.6), layout="constrained")
    axes = fig.subplots(1, 4)
    axes[0].plot(profile.t, alt_ft, color="tab:blue")
    axes[0].set(xlabel="time (s)", ylabel="altitude (ft)", title="Altitude vs. time (Fig. 3)")
    axes[1].plot(alt_ft, units.ms_to_fpm(profile.vv), color="tab:green")
    axes[1].set(xlabel="altitude (ft)", ylabel="Vv (ft/min)", title="Vertical velocity (Fig. 4)")
    axes[2].plot(alt_ft, units.ms2_to_fpm_s(profile.av), color="tab:red")
    axes[2].set(xlabel="altitude (ft)", ylabel="av (ft/min/s)",
                title="Vertical acceleration (Fig. 5)")
    axes[3].plot(alt_ft, np.asarray(profile.fuel_flow) * 60.0, color="tab:brown")
    axes[3].set(xlabel="altitude (ft)", ylabel="fuel flow (kg/min)",
                title=f"Fuel flow (BADA 3.9), {profile.fuel_burnt[-1]:.0f} kg in all")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    save_png(fig, target, 110)


def weather_arrows(grid, lat_deg, lon_deg, alt_ft: float, t_s: float, n: int = 14) -> dict:
    """The wind of a :class:`~viz_sim.physics.weather.WeatherGrid` on an n x n lattice over the
    box of the tracks ``lat_deg``, ``lon_deg``, at one pressure altitude and time: what
    :func:`run_figure` draws under the tracks."""
    la = np.linspace(np.nanmin(lat_deg), np.nanmax(lat_deg), n)
    lo = np.linspace(np.nanmin(lon_deg), np.nanmax(lon_deg), n)
    la2, lo2 = np.meshgrid(la, lo, indexing="ij")
    u, v, _d, _o = grid.at(np.radians(la2), np.radians(lo2), alt_ft * units.FT, t_s)
    return {"lat_deg": la2, "lon_deg": lo2, "u_kt": units.ms_to_kt(u), "v_kt": units.ms_to_kt(v),
            "label": f"wind at {alt_ft:,.0f} ft, t = {t_s:.0f} s"}


def run_figure(trajectories, alerts, title: str, target, wind: dict | None = None) -> None:
    """Plan view of every track (LoS pairs' segments in red) and altitude vs time (the paper's
    Fig. 6), from the recorded trajectory columns (aviation units) and the alert rows
    (:class:`~viz_sim.io.tables.AlertRow`); ``wind``: :func:`weather_arrows`, drawn under the tracks."""
    fig = new_figure(figsize=(15, 6), layout="constrained")
    ax_map, ax_alt = fig.subplots(1, 2)
    cs = np.asarray(trajectories["callsign"])
    t = np.asarray(trajectories["t_s"])
    lat, lon = np.asarray(trajectories["lat_deg"]), np.asarray(trajectories["lon_deg"])
    alt = np.asarray(trajectories["alt_ft"])
    if wind is not None:
        q = ax_map.quiver(wind["lon_deg"], wind["lat_deg"], wind["u_kt"], wind["v_kt"], color="0.6", zorder=0,
                          angles="uv", width=0.003)
        speed = float(np.nanmax(np.hypot(wind["u_kt"], wind["v_kt"])))
        ref = max(10.0 * round(speed / 20.0), 10.0)
        ax_map.quiverkey(q, 0.92, 0.04, ref, f"{ref:.0f} kt", labelpos="W", coordinates="axes",
                         fontproperties={"size": 8})
    runs = np.asarray(trajectories["run"])
    first_run = runs.min() if runs.size else 0
    sel_run = runs == first_run
    for c in dict.fromkeys(cs[sel_run]):
        m = sel_run & (cs == c)
        line = ax_map.plot(lon[m], lat[m], lw=1.0)[0]
        ax_map.plot(lon[m][:1], lat[m][:1], "o", ms=3, color=line.get_color())
        ax_alt.plot(t[m], alt[m], lw=1.0, color=line.get_color(), label=str(c))
    for a in alerts:
        if a.kind != "los" or a.run != first_run:
            continue
        for c in (a.callsign_a, a.callsign_b):
            m = sel_run & (cs == c) & (t >= a.start_s) & (t <= a.end_s)
            ax_map.plot(lon[m], lat[m], color="red", lw=2.5, alpha=0.6)
    ax_map.set(xlabel="longitude (deg)", ylabel="latitude (deg)",
               title="Tracks (red: during a loss of separation)" + (f"; grey: {wind['label']}" if wind else ""))
    ax_map.set_aspect(1.0 / max(np.cos(np.radians(np.nanmean(lat) if lat.size else 0.0)), 0.1))
    ax_alt.set(xlabel="time (s)", ylabel="altitude (ft)", title="Altitude vs. time")
    if len(set(cs[sel_run])) <= 24:
        ax_alt.legend(fontsize=7, ncol=2, loc="best")
    for ax in (ax_map, ax_alt):
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    save_png(fig, target, 100)


def approach_figure(trajectories, runways, unstable, title: str, target, gate_ft: float = 1000.0,
                    sink_fpm: float = 1000.0) -> None:
    """Height above the threshold against the distance to it (WGS-84 geodesic, pyproj) of every
    approach of the first replication, with each runway's glide path and the stabilised-approach
    gate; the unstable approaches (``unstable``: their callsigns) in red. ``runways``: (lat_deg,
    lon_deg, elevation_ft, glide_deg) per runway; a flight is drawn against the threshold nearest to
    where its approach ends."""
    from pyproj import Geod

    from viz_sim.sim.guidance import glide_path_height

    geod = Geod(ellps="WGS84")
    fig = new_figure(figsize=(11, 6), layout="constrained")
    ax = fig.subplots()
    cs = np.asarray(trajectories["callsign"])
    runs = np.asarray(trajectories["run"])
    on = (runs == (runs.min() if runs.size else 0)) & (np.asarray(trajectories["phase"]) == "approach")
    lat, lon = np.asarray(trajectories["lat_deg"])[on], np.asarray(trajectories["lon_deg"])[on]
    alt, cs = np.asarray(trajectories["alt_ft"])[on], cs[on]
    bad = set(unstable)
    far_nm = 1.0
    starts = []  # (height, distance, callsign) where each unstable approach begins
    for c in dict.fromkeys(cs):
        m = cs == c
        ends = [geod.inv(lon[m][-1], lat[m][-1], r[1], r[0])[2] for r in runways]
        r = runways[int(np.argmin(ends))]
        d_nm = units.m_to_nm(geod.inv(lon[m], lat[m], np.full(m.sum(), r[1]), np.full(m.sum(), r[0]))[2])
        far_nm = max(far_nm, float(np.max(d_nm)))
        red = c in bad
        ax.plot(d_nm, alt[m] - r[2], lw=1.4 if red else 0.8, color="tab:red" if red else "tab:blue",
                alpha=0.9 if red else 0.45, zorder=3 if red else 2)
        if red:
            starts.append((float(alt[m][0] - r[2]), float(d_nm[0]), str(c)))
    last = np.inf
    for h, d, c in sorted(starts, reverse=True):  # (a label where the approach begins, none piled on another)
        if last - h >= 250.0:
            ax.annotate(c, (d, h), fontsize=7, color="tab:red", xytext=(3, 0), textcoords="offset points",
                        va="center", zorder=4, bbox={"fc": "white", "ec": "none", "alpha": 0.75, "pad": 0.5})
            last = h
    x = np.array([0.0, far_nm])
    for g in dict.fromkeys(round(r[3], 3) for r in runways):
        ax.plot(x, units.m_to_ft(glide_path_height(units.nm_to_m(x), np.radians(g))), color="k", lw=1.2, ls="--",
                label=f"{g:g} deg glide path")
    ax.axhline(gate_ft, color="tab:orange", lw=1.0, label=f"stabilised-approach gate ({gate_ft:,.0f} ft, "
               f"at most {sink_fpm:,.0f} ft/min below it)")
    ax.plot([], [], color="tab:red", label=f"unstable ({len(bad)})")
    ax.plot([], [], color="tab:blue", alpha=0.45, label="stable")
    ax.set(xlabel="distance to the threshold (NM)", ylabel="height above the threshold (ft)", xlim=(far_nm, 0.0),
           ylim=(0.0, None), title=title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    save_png(fig, target, 100)


def compare_figure(series, title: str, target) -> None:
    """Altitude (ft) vs time (s), every flight of each mix a thin line in the mix's colour (the
    paper's Fig. 6 overlays types the same way); beside it the ground distance flown (NM) vs time
    (on a shared route, lines that cross are one flight overtaking another); and the fuel burnt by
    all the mix's flights (kg, cumulative) vs time.
    ``series``: ``(label, t_s, h_m, flown_m, fuel_kg)`` per mix, h and flown (samples, flights),
    fuel (samples,)."""
    fig = new_figure(figsize=(20, 6), layout="constrained")
    ax_alt, ax_d, ax_f = fig.subplots(1, 3)
    for k, (label, t, h, flown, fuel) in enumerate(series):
        colour = f"C{k % 10}"
        if h.size:
            ax_alt.plot(t, units.m_to_ft(h), color=colour, lw=0.8, alpha=0.75)
            ax_d.plot(t, units.m_to_nm(flown), color=colour, lw=0.8, alpha=0.75)
        ax_f.plot(t, fuel, color=colour, lw=2.0)
        ax_alt.plot([], [], color=colour, lw=2.0, label=label)  # one legend entry per mix
    ax_alt.set(xlabel="time (s)", ylabel="altitude (ft)", title="Altitude vs. time, by fleet mix")
    ax_d.set(xlabel="time (s)", ylabel="distance flown since spawn (NM)",
             title="Distance flown (on a shared route, crossing lines = overtaking)")
    ax_f.set(xlabel="time (s)", ylabel="fuel burnt, all flights (kg)", title="Cumulative fuel (BADA 3.9)")
    for ax in (ax_alt, ax_d, ax_f):
        ax.grid(True, alpha=0.3)
    ax_alt.legend(fontsize=8, loc="best")
    fig.suptitle(title)
    save_png(fig, target, 100)


def min_separation_figure(values, runs: int, title: str, separation) -> Figure:
    """Histogram of the closest horizontal approach within the vertical minimum per replication,
    one per mix, and the horizontal minimum as a line; labelled with the scenario's own minima.
    ``values``: ``(mix name or None, [NM, ...])`` per mix; ``separation``: the scenario's
    :class:`~viz_sim.scenario.schema.Separation`."""
    h_nm = float(units.m_to_nm(separation.horizontal_m))
    v_ft = float(units.m_to_ft(separation.vertical_m))
    fig = new_figure(figsize=(8, 4.5))
    ax = fig.subplots()
    allv = [v for _, vs in values for v in vs]
    bins = np.linspace(0, max(allv + [1.2 * h_nm]), 40)
    for name, v in values:
        ax.hist(v, bins=bins, alpha=0.6, label=f"{name or 'scenario'} ({len(v)} of {runs})")
    ax.axvline(h_nm, color="red", lw=1, ls="--", label=f"{h_nm:,.4g} NM minimum")
    ax.set_xlabel(f"closest horizontal approach within {v_ft:,.6g} ft per replication (NM)")
    ax.set_ylabel("replications")
    ax.set_title(f"{title}: minimum separation")
    ax.legend()
    fig.tight_layout()
    return fig


def fleet_figure(panels, title: str, target) -> None:
    """A grid of small panels, one per type: vertical rate (ft/min) against altitude (ft), the model's
    climb and descent curves (``curves``: ``(alt_ft, vv_fpm, mass_case)``, the reference mass solid)
    over the real-flight bands (``bands``: ``(alt_lo_ft, alt_hi_ft, lo_fpm, hi_fpm, mean_fpm, model_fpm)``:
    the 95% range shaded, its mean in black, the model's segment mean in red)."""
    n = max(len(panels), 1)
    cols = int(np.ceil(np.sqrt(n * 1.3)))
    rows = int(np.ceil(n / cols))
    fig = new_figure(figsize=(2.7 * cols, 2.5 * rows + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, sharey=True, squeeze=False)).ravel()
    style = {"ref": dict(color="tab:blue", lw=1.2), "min": dict(color="tab:green", lw=0.6, ls="--"),
             "max": dict(color="tab:orange", lw=0.6, ls="--")}
    for ax, panel in zip(axes, panels, strict=False):
        for lo_h, hi_h, lo, hi, mean, model in panel["bands"]:
            ax.fill_betweenx([lo_h, hi_h], lo, hi, color="0.6", alpha=0.35, lw=0)
            ax.plot([mean, mean], [lo_h, hi_h], color="black", lw=1.0)
            if model is not None and np.isfinite(model):
                ax.plot([model, model], [lo_h, hi_h], color="tab:red", lw=1.6)
        for alt_ft, vv_fpm, case in panel["curves"]:
            ax.plot(vv_fpm, alt_ft, **style[case])
        ax.axvline(0.0, color="0.3", lw=0.5)
        ax.set_title(panel["title"], fontsize=8)
        ax.tick_params(labelsize=6)
        ax.grid(True, alpha=0.25)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    fig.supxlabel("vertical rate (ft/min): descent < 0 < climb", fontsize=9)
    fig.supylabel("altitude (ft)", fontsize=9)
    fig.suptitle(title + "\nblue: model at m_ref (dashed: m_min green, m_max orange); red: its segment mean; "
                 "black: WRAP mean, grey: WRAP 95% range", fontsize=9)
    save_png(fig, target, 90)
