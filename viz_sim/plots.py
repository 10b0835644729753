"""Pictures of results (matplotlib, off-screen). Units at this edge: ft, ft/min, ft/min/s, s."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from . import units
from .atomic import atomic_path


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
