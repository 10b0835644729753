"""One step of the hybrid kinematic/kinetic model for the whole fleet (all replications at once).

``step`` composes the physics modules in the order of the paper's model; it holds no physics of its
own beyond the flip-flop wiring:

1. spawn; cleared altitudes turn cruise into climb/descent;
2. lateral guidance (heading, route fly-by, approach intercept) -> commanded heading and bank;
3. speed: target CAS (command or BADA/APF schedule), flown at a bounded longitudinal acceleration;
4. vertical: BADA Vv/av (Eq. 2-10) in climb and descent, with the commanded Vv set to BADA's; the
   vertical-turning code (Eq. 11) for a commanded Vv and for level-off at a cleared altitude; the
   kinematic glide onto the runway threshold in approach; Eq. 12 for the altitude;
5. roll and turn (bank angle and roll rate only), magnetic -> true heading with the local WMM
   declination, wind, and the midpoint position update on the WGS-84 radii;
6. touchdown at the threshold.

Energy split while accelerating (step 3-4): Eq. 1 with an explicit speed change reads
(T - D) V/(m g) = dz/dt + (V/g) (dV/dh Vv + dV/dCAS dCAS/dt); the last term is the share of the
specific excess power that goes into speed, so BADA's Vv is reduced by theta_r f (V/g) dV/dCAS a_CAS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from viz_sim import units
from viz_sim.performance.coefficients import LD, TO, GlobalValues
from viz_sim.performance.configuration import configuration, max_altitude
from viz_sim.performance.vertical import vertical
from viz_sim.physics import atmosphere as atm
from viz_sim.physics import geodesy, lateral
from viz_sim.physics import tas_model as tm
from viz_sim.physics.vertical_turn import altitude_step, level_off_vv, vertical_turn
from viz_sim.sim import guidance as gd
from viz_sim.sim.state import (
    APPROACH,
    BADA,
    CLIMB,
    CRUISE,
    DESCENT,
    HDG,
    KINEMATIC,
    LANDED,
    LOC,
    ROUTE,
    FleetSetup,
    FleetState,
)

#: Kinematic-only defaults (``vertical_model: kinematic``): the paper's mean climb Vv (Fig. 1).
KINEMATIC_CLIMB_VV = 2500.0 * units.FPM
KINEMATIC_DESCENT_VV = -1500.0 * units.FPM
CAPTURE_TOL_M = 0.3  # snap onto a cleared altitude once this close and level
LEVEL_VV_MS = 0.01  # "level" for that snap (2 ft/min)
#: BADA 3 energy share (User Manual 3.2, ESF): a speed change in climb or descent takes at most this
#: share of the specific excess power; f = 0.3 (accelerating in climb, decelerating in descent) or
#: f = 1.7 (decelerating in climb, accelerating in descent) leaves |1 - f| = 0.7 for the speed.
SPEED_SHARE = 0.7
LANDING_XTE_M = 150.0  # a threshold crossing further off the centreline is a go-around
GO_AROUND_HEIGHT_M = 3000.0 * units.FT


@dataclass(frozen=True)
class StepConfig:
    """Scenario-wide settings the step needs (SI)."""

    dt: float
    glob: GlobalValues
    declination: object  # has .declination_rad(lat, lon, h)
    dt_isa: float | np.ndarray = 0.0  # K: one value, or one per aircraft (Monte Carlo replications)
    tas_model: str = "bada"
    bada_vertical: bool = True  # False: ``vertical_model: kinematic``
    wind_n: float = 0.0  # m/s, the wind blows toward north
    wind_e: float = 0.0


def step(state: FleetState, setup: FleetSetup, cfg: StepConfig) -> FleetState:
    """Advance every aircraft by cfg.dt. Pure: returns a new state."""
    dt, glob, dt_isa, model = cfg.dt, cfg.glob, cfg.dt_isa, cfg.tas_model
    coef = setup.coef
    t_new = state.t + dt
    # the state at t_new shows the aircraft spawned by then; those spawned by t move now
    spawned = state.spawned | (setup.spawn_t <= t_new + 1e-9)
    flying = state.spawned & (state.phase != LANDED)
    phase = np.where(flying, gd.phase_after_clearance(state.phase, state.h, state.alt_cmd),
                     state.phase)
    st = state.replace(spawned=spawned, phase=phase)

    # ---- airspeeds and local declination at the start of the step
    decl = cfg.declination.declination_rad(st.lat, st.lon, st.h)
    tas0, dtas0, _ = tm.cas_hold(st.ias, st.h, dt_isa, model)
    gs0 = np.maximum(st.gs, 1.0)

    # ---- lateral guidance -> commanded magnetic heading
    bank_nom = np.where(st.config == TO, setup.bank_nom_low,
                        np.where(st.config == LD, setup.bank_nom_low, setup.bank_nom))
    r_track, wp_next, passed = gd.route_track(st, setup, gs0, bank_nom)
    to_go, xte, l_track = gd.approach_geometry(st, setup)
    track_cmd = np.where(st.lat_mode == LOC, l_track, r_track)
    steer = (st.lat_mode == ROUTE) & (st.wp_next < st.wp_end) | (st.lat_mode == LOC)
    hdg_true_cmd = gd.wind_correction(track_cmd, tas0, cfg.wind_n, cfg.wind_e)
    hdg_cmd = np.where(steer, lateral.wrap_2pi(hdg_true_cmd - decl), st.hdg_cmd)
    lat_mode = np.where((st.lat_mode == ROUTE) & (wp_next >= st.wp_end), HDG, st.lat_mode)
    # waypoint constraints become clearances when the waypoint becomes active
    new_wp = passed & (wp_next < st.wp_end)
    kw = np.minimum(wp_next, max(len(setup.wp_alt) - 1, 0))
    alt_cmd, spd_cmd, spd_mach = st.alt_cmd, st.spd_cmd, st.spd_cmd_mach
    if len(setup.wp_alt):
        wp_alt, wp_ias = setup.wp_alt[kw], setup.wp_ias[kw]
        alt_cmd = np.where(new_wp & np.isfinite(wp_alt), wp_alt, alt_cmd)
        spd_cmd = np.where(new_wp & np.isfinite(wp_ias), wp_ias, spd_cmd)
        spd_mach = np.where(new_wp & np.isfinite(wp_ias), False, spd_mach)

    # ---- speed: target CAS and the bounded longitudinal acceleration
    rwy = np.maximum(st.rwy, 0)
    elev = setup.rwy_elev[rwy] if len(setup.rwy_elev) else np.zeros(len(setup))
    h_ground = np.where(st.phase == APPROACH, elev, 0.0)
    st = st.replace(spd_cmd=spd_cmd, spd_cmd_mach=spd_mach)
    cas_target, mach_target = gd.speed_target(st, setup, glob, st.h - elev, dt_isa)
    dcas = cas_target - st.ias
    mach_held = mach_target & (np.abs(dcas) <= setup.acc_long * dt)

    # ---- vertical: BADA (Eq. 2-10) or kinematic (Eq. 11), flip-flop
    ceiling = max_altitude(coef, setup.mass, dt_isa)
    h_tgt = gd.altitude_target(st, ceiling)
    speed_held = np.where(mach_held, tas0 / atm.speed_of_sound(st.h, dt_isa), st.ias)
    v = vertical(coef, glob, np.minimum(st.phase, DESCENT), st.h, speed_held, mach_held, setup.mass,
                 dt_isa, model, st.bank, h_ground)
    in_bada_phase = (st.phase == CLIMB) | (st.phase == DESCENT)
    # energy split (BADA ESF): a speed change takes at most SPEED_SHARE of the specific excess
    # power, either way: accelerating in climb (f = 0.3) leaves Vv >= 0.3 of the energy rate,
    # decelerating in climb (f = 1.7) makes it at most 1.7 times; mirrored in descent
    theta_f = atm.geometric_factor(st.h, dt_isa) * v.f_mach
    v_per_cas = tm.tas_per_cas(st.ias, st.h, dt_isa, model)
    a_energy = v.vv / theta_f * atm.G0 / (v.tas * v_per_cas)  # all excess power into speed
    bada_now = in_bada_phase & cfg.bada_vertical & ~st.vv_cmd_set
    # held at a Mach, the CAS change is the hold's own, already in Eq. 2's f_mach: not split again
    split = bada_now & ~mach_held
    upper = np.where(split, np.minimum(SPEED_SHARE * np.abs(a_energy), setup.acc_long),
                     setup.acc_long)
    a_cas = np.clip(dcas / dt, -upper, upper)
    vv_bada = v.vv - theta_f * v.tas / atm.G0 * v_per_cas * np.where(split, a_cas, 0.0)
    default_kin = np.where(st.phase == CLIMB, KINEMATIC_CLIMB_VV, KINEMATIC_DESCENT_VV)
    vv_free = np.where(st.vv_cmd_set, st.vv_cmd, vv_bada if cfg.bada_vertical else default_kin)
    # level-off: the cleared altitude is captured with the vertical roll-out of Eq. 11
    toward = np.sign(h_tgt - st.h)
    vv_cap = level_off_vv(st.h, h_tgt, np.where(toward * vv_free > 0, vv_free, 0.0), setup.av_cmd,
                          st.vv, dt)
    capturing = in_bada_phase & (np.abs(vv_cap) < np.abs(vv_free) - 1e-9)
    use_bada = in_bada_phase & cfg.bada_vertical & ~st.vv_cmd_set & ~capturing
    vv_target = np.where(in_bada_phase, np.where(capturing, vv_cap, vv_free), 0.0)
    # approach: the kinematic glide that lands exactly on the threshold
    gs_along = np.maximum(gs0 * np.cos(st.track_true - setup.rwy_course_true[rwy]
                                       if len(setup.rwy_lat) else 0.0), 1.0)
    # distance still to fly: straight to the threshold (the intercept shortens as it converges)
    t_to_go = np.maximum(np.hypot(to_go, xte), 1.0) / gs_along
    vv_app = -(st.h - elev) / t_to_go
    vv_target = np.where(st.phase == APPROACH, vv_app, vv_target)
    av_kin = vertical_turn(st.vv, vv_target, setup.av_cmd, dt)
    vv_now = np.where(use_bada, vv_bada, np.where(st.phase == APPROACH, vv_app, st.vv))
    av_now = np.where(use_bada, v.av, np.where(st.phase == APPROACH, 0.0, av_kin))
    vsrc = np.where(use_bada | (st.phase == CRUISE) & cfg.bada_vertical, BADA, KINEMATIC)
    h_new, vv_new = altitude_step(st.h, vv_now, av_now, dt)  # Eq. 12 and Eq. 11
    # reaching the cleared altitude: level, cruise
    # (reached: crossed the level, or within CAPTURE_TOL_M of it slowly enough to stop in a step)
    crossed = in_bada_phase & ((h_new - h_tgt) * toward >= 0.0) & (toward != 0)
    slow = np.abs(vv_new) <= LEVEL_VV_MS
    near = in_bada_phase & slow & ((np.abs(h_tgt - h_new) <= CAPTURE_TOL_M)
                                   | (np.abs(h_tgt - st.h) <= CAPTURE_TOL_M))
    reached = crossed | near
    h_new = np.where(reached, h_tgt, h_new)
    vv_new = np.where(reached | (st.phase == CRUISE), 0.0, vv_new)
    av_now = np.where(st.phase == CRUISE, 0.0, av_now)
    phase_new = np.where(reached, CRUISE, st.phase)
    vv_cmd_set = st.vv_cmd_set & ~reached
    vv_cmd = np.where(use_bada, vv_bada, vv_target)  # BADA-dominated flip-flop: cmd = BADA Vv

    # ---- roll, turn, position
    herr = lateral.wrap_pi(hdg_cmd - st.hdg_mag)
    bank_cmd = lateral.bank_command(herr, tas0, bank_nom, setup.roll_rate, st.bank, dt)
    bank_new = lateral.roll(st.bank, bank_cmd, setup.roll_rate, dt)
    hdg_new, hdg_mid = lateral.turn(st.hdg_mag, st.bank, bank_new, tas0, dt)
    hdg_new, bank_new = lateral.capture(st.hdg_mag, hdg_new, bank_new, hdg_cmd, setup.roll_rate,
                                        dt)
    ias_new = st.ias + a_cas * dt
    # TAS at the end of the step, first order in the (small) CAS and altitude changes
    tas_mid = tas0 + 0.5 * (v_per_cas * (ias_new - st.ias) + dtas0 * (h_new - st.h))
    hdg_true_mid = hdg_mid + decl
    v_n = tas_mid * np.cos(hdg_true_mid) + cfg.wind_n
    v_e = tas_mid * np.sin(hdg_true_mid) + cfg.wind_e
    lat_new, lon_new = geodesy.advance(st.lat, st.lon, 0.5 * (st.h + h_new), v_n, v_e, dt)

    # ---- touchdown: crossing the threshold in approach
    app = st.phase == APPROACH
    to_go_new = gd.approach_geometry(st.replace(lat=lat_new, lon=lon_new), setup)[0]
    crossing = app & (to_go_new <= 0.0)
    touch = crossing & (np.abs(xte) <= LANDING_XTE_M)
    go_around = crossing & ~touch
    frac = np.clip(to_go / np.maximum(to_go - to_go_new, 1e-9), 0.0, 1.0)
    lat_new = np.where(touch, st.lat + frac * (lat_new - st.lat), lat_new)
    lon_new = np.where(touch, st.lon + frac * lateral.wrap_pi(lon_new - st.lon), lon_new)
    h_new = np.where(touch, elev, h_new)
    phase_new = np.where(touch, LANDED, np.where(go_around, CLIMB, phase_new))
    alt_cmd = np.where(go_around, elev + GO_AROUND_HEIGHT_M, alt_cmd)
    lat_mode = np.where(go_around, HDG, lat_mode)
    hdg_cmd = np.where(go_around, setup.rwy_course_mag[rwy] if len(setup.rwy_lat) else hdg_cmd,
                       hdg_cmd)

    # frozen: not yet spawned or landed aircraft keep their state
    keep = ~flying

    def sel(new, old):
        return np.where(keep, old, new)

    cfg_new = configuration(coef, glob, np.minimum(phase_new, DESCENT), h_new - h_ground,
                            ias_new, setup.mass)
    cfg_new = np.where(phase_new == APPROACH,
                       configuration(coef, glob, DESCENT, h_new - elev, ias_new, setup.mass),
                       cfg_new)
    return FleetState(
        t=t_new,
        lat=sel(lat_new, st.lat), lon=sel(lon_new, st.lon), h=sel(h_new, st.h),
        hdg_mag=sel(hdg_new, st.hdg_mag), ias=sel(ias_new, st.ias), bank=sel(bank_new, st.bank),
        roll_rate=sel((bank_new - st.bank) / dt, 0.0 * st.bank),
        vv=sel(np.where(touch, 0.0, vv_new), st.vv), av=sel(np.where(touch, 0.0, av_now), st.av),
        phase=sel(phase_new, st.phase).astype(np.int8), vsrc=sel(vsrc, st.vsrc).astype(np.int8),
        config=sel(cfg_new, st.config).astype(np.int8), spawned=spawned,
        bank_cmd=sel(bank_cmd, st.bank_cmd), hdg_cmd=sel(hdg_cmd, st.hdg_cmd),
        vv_cmd=sel(vv_cmd, st.vv_cmd), vv_cmd_set=sel(vv_cmd_set, st.vv_cmd_set),
        alt_cmd=sel(alt_cmd, st.alt_cmd),
        spd_cmd=sel(st.spd_cmd, state.spd_cmd), spd_cmd_mach=sel(st.spd_cmd_mach, state.spd_cmd_mach),
        lat_mode=sel(lat_mode, st.lat_mode).astype(np.int8), wp_next=sel(wp_next, st.wp_next), wp_end=st.wp_end,
        rwy=np.where(go_around, -1, st.rwy),
        hdg_true=sel(lateral.wrap_2pi(hdg_new + decl), st.hdg_true),
        tas=sel(tas_mid, st.tas), gs=sel(np.hypot(v_n, v_e), st.gs),
        track_true=sel(lateral.wrap_2pi(np.arctan2(v_e, v_n)), st.track_true),
    )


__all__ = ["StepConfig", "step", "APPROACH", "CRUISE", "LOC"]
