"""The compiled twin of :func:`viz_sim.stepper.step`: the same step, one aircraft at a time, in numba.

The numpy modules (atmosphere, tas_model, performance, kinematics, guidance, stepper) are the
readable reference: vectorised, each tested against independent computations. This module compiles
exactly the same equations into one fused loop over aircraft (``prange``: both cores), because a
step of 5,000-10,000 aircraft through ~1,000 numpy array operations costs ~10 ms while the fused loop
costs well under 1 ms. ``tests/test_kernel.py`` holds the two to agreement (1e-9 relative) on every
state variable, for every phase and both TAS models, so the twin cannot drift from the reference.

Each helper below names the reference function it mirrors.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from viz_sim import units
from viz_sim.performance.configuration import max_altitude
from viz_sim.physics import atmosphere as atm
from viz_sim.physics.airspeed import crossover_altitude
from viz_sim.sim.guidance import DESCENT_FLOOR_M, INTERCEPT_LENGTH_M
from viz_sim.sim.state import APPROACH, BADA, CLIMB, CRUISE, DESCENT, HDG, KINEMATIC, LANDED, LOC, ROUTE
from viz_sim.stepper import (
    CAPTURE_TOL_M,
    GO_AROUND_HEIGHT_M,
    KINEMATIC_CLIMB_VV,
    KINEMATIC_DESCENT_VV,
    LANDING_XTE_M,
    LEVEL_VV_MS,
    SPEED_SHARE,
    FleetState,
)

#: fast-math without the no-NaN/no-Inf assumptions (NaN marks "no clearance" in the state)
FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}
KAPPA, R, G, B = atm.KAPPA, atm.R_AIR, atm.G0, atm.B_LAPSE
T0, P0, RHO0, TT, HT, MU = atm.T0_ISA, atm.P0_ISA, atm.RHO0_ISA, atm.T_TROP, atm.H_TROP_ISA, atm.MU
PEXP, PT = atm.PRESSURE_EXP, atm.P_TROP_ISA
FT, KT = units.FT, units.KT
TWO_PI = 2.0 * math.pi
RAD2DEG = 180.0 / math.pi
CR, IC, TO, AP, LD = 0, 1, 2, 3, 4
JET, TURBOPROP, PISTON = 0, 1, 2
A_WGS, E2_WGS = 6378137.0, (1.0 / 298.257223563) * (2.0 - 1.0 / 298.257223563)

# GlobalValues packed into one float array (see pack_globals)
(G_HTO, G_HIC, G_HAPP, G_HLD, G_CVMIN, G_CVMINTO) = range(6)
G_VDCL = 6  # 8 values
G_VDDES = 14  # 7 values
G_N = 21

# per-aircraft float parameters, columns of P (see pack_setup)
(P_MASS, P_MREF, P_MMIN, P_MMAX, P_VMO, P_S, P_CTC1, P_CTC2, P_CTC3, P_CTC4, P_CTC5, P_CTDL,
 P_CTDH, P_HPDES, P_CTDAPP, P_CTDLD, P_VCL1, P_VCL2, P_MCL, P_VCR1, P_VCR2, P_MCR, P_MDES, P_VDES2,
 P_VDES1, P_CRED, P_CEIL, P_XCL, P_XCR, P_XDES, P_BANK, P_BANKLOW, P_ROLL, P_AVCMD, P_ACC,
 P_SPAWN, P_SQM, P_DTI) = range(38)
P_N = 38  # P_SQM: sqrt(mass / mass_ref), the stall speeds' mass factor (mass is constant); P_DTI: dT_ISA, K


#: columns of the kernel's per-aircraft cache: h, CAS -> p, V, dV/dh, d2V/dh2, dV/dCAS; and
#: h, phase -> scheduled speed, Mach-held flag, scheduled CAS; lat -> sin, cos; lon -> sin, cos.
#: The sines and cosines of the new position come from the last step's by angle addition (a step
#: moves ~1e-5 rad): each adds ~1e-16 of rounding, some 1e-12 over 10^4 steps (micrometres).
CACHE_N = 18

# ----------------------------------------------------------------------------- atmosphere


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _std_t(h):
    return T0 - B * h if h < HT else TT


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _std_t_dh(h):
    return -B if h < HT else 0.0


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _temp(h, dti):
    return max(T0 + dti - B * h, TT)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _temp_dh(h, dti):
    return -B if h < HT + dti / B else 0.0


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _sound(h, dti):
    """atmosphere.speed_of_sound (only the Mach-held aircraft need it)."""
    return math.sqrt(KAPPA * R * _temp(h, dti))


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _pressure(h):
    if h < HT:
        return P0 * max(1.0 - B * h / T0, 1e-9) ** PEXP
    return PT * math.exp(-G / (R * TT) * (h - HT))


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _pow35(x):
    """x ** (1/mu) = x ** 3.5 for kappa = 1.4, without a general pow."""
    return x * x * x * math.sqrt(x)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _tas_to_cas_p(tas, h, dti, p):
    """airspeed.tas_to_cas with the static pressure p = pressure(h) already known."""
    rho = p / (R * _temp(h, dti))
    qcp = _pow35(1.0 + 0.5 * MU * rho / p * tas * tas) - 1.0
    return math.sqrt(2.0 / MU * P0 / RHO0 * ((1.0 + p / P0 * qcp) ** MU - 1.0))


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _paper_ratio(h, dti):
    """tas_model._paper_pressure_ratio."""
    h_trop = HT + dti / B
    b = G / (R * TT)
    return P0 / (_pressure(h_trop) * math.exp(-b * (h - h_trop)))


@njit(cache=True, error_model="numpy", fastmath=FAST, inline="always")
def _cas_hold(cas, h, dti, paper, p):
    """tas_model.cas_hold and tas_model.tas_per_cas together (shared powers):
    (V, dV/dh, d2V/dh2, dV/dCAS) at a held CAS; p = pressure(h), already known."""
    k = 0.5 * MU * RHO0 / P0
    base = 1.0 + k * cas * cas
    c = _pow35(base) - 1.0
    dc = c + 1.0
    dc = dc / base * 2.0 * k * cas / MU  # base^(1/mu - 1) 2 k cas / mu
    if paper and h < HT + dti / B:  # Eq. 6, A-3, A-7
        n = 0.5 * (PEXP - 1.0)
        bt = B / (T0 + dti)
        x = 1.0 - bt * h
        xn = x ** (-n)
        v = cas * xn
        return v, n * xn / x * bt * cas, n * (n + 1.0) * xn / (x * x) * bt * bt * cas, v / cas
    if paper:  # Eq. 7, A-5, A-8..A-10
        b = G / (R * TT)
        aeb = _paper_ratio(h, dti)
        a1 = 2.0 / MU * R * TT
        w = 1.0 + c * aeb
        wmu = w ** MU
        s = wmu - 1.0
        sa1 = math.sqrt(a1)
        g1 = MU * wmu / w * c * aeb * b
        e = sa1 * (-0.25) * s ** (-1.5) * g1 * g1
        f = sa1 * 0.5 / math.sqrt(s) * (MU * (MU - 1.0) * wmu / (w * w) * (c * aeb * b) ** 2
                                        + MU * wmu / w * c * aeb * b * b)
        dvdc = sa1 * 0.5 * MU * wmu / w * aeb * dc / math.sqrt(s)
        return sa1 * math.sqrt(s), sa1 * 0.5 * g1 / math.sqrt(s), e + f, dvdc
    t, dt_ = _temp(h, dti), _temp_dh(h, dti)
    ts, dts = _std_t(h), _std_t_dh(h)
    pt = P0 / p
    k1 = G / (R * ts)
    dpt = pt * k1
    d2pt = pt * k1 * k1 - pt * k1 * dts / ts
    u = 1.0 + c * pt
    umu = u ** MU
    f = umu - 1.0
    df = MU * umu / u * c * dpt
    d2f = MU * (MU - 1.0) * umu / (u * u) * (c * dpt) ** 2 + MU * umu / u * c * d2pt
    kk = 2.0 * R / MU
    w = kk * t * f
    dw = kk * (dt_ * f + t * df)
    d2w = kk * (2.0 * dt_ * df + t * d2f)
    v = math.sqrt(w)
    dv = dw / (2.0 * v)
    dvdc = kk * t * MU * umu / u * pt * dc / (2.0 * v)
    return v, dv, (d2w - 2.0 * dv * dv) / (2.0 * v), dvdc


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _mach_hold(mach, h, dti):
    """tas_model.mach_hold."""
    t, dt_ = _temp(h, dti), _temp_dh(h, dti)
    v = mach * math.sqrt(KAPPA * R * t)
    return v, v * dt_ / (2.0 * t), -v * dt_ * dt_ / (4.0 * t * t)


# ----------------------------------------------------------------------------- BADA performance


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _vstall(vst, i, config, P):
    """configuration.stall_speed."""
    return vst[i, config] * P[i, P_SQM]


@njit(cache=True, error_model="numpy", fastmath=FAST, inline="always")
def _configuration(phase, h_agl, cas, vst, i, P, Gv):
    """configuration.configuration."""
    if phase == CLIMB:
        if h_agl <= Gv[G_HTO]:
            return TO
        return IC if h_agl < Gv[G_HIC] else CR
    if phase == DESCENT:
        ten = 10.0 * KT
        vmin_cr = Gv[G_CVMIN] * _vstall(vst, i, CR, P)
        vmin_ap = Gv[G_CVMIN] * _vstall(vst, i, AP, P)
        if h_agl < Gv[G_HLD] and cas < vmin_ap + ten:
            return LD
        if h_agl < Gv[G_HAPP] and cas < vmin_cr + ten:
            return AP
    return CR


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _capped_step(h, base, Gv, first, n_inc, edges, cap, above):
    """schedule._steps(_capped(...)): increments over base below the edges (ft), capped."""
    # speeds[k] = min(base + inc[k], speeds[k+1]) with speeds[n_inc-1] capped at `cap`
    for k in range(n_inc):
        if h < edges[k] * FT:
            # walk down from the last increment to k, keeping each no faster than the next
            s = min(base + Gv[first + n_inc - 1], cap)
            for q in range(n_inc - 2, k - 1, -1):
                s = min(base + Gv[first + q], s)
            return s
    return above


@njit(cache=True, error_model="numpy", fastmath=FAST, inline="always")
def _climb_cas(h, engine, vst, i, P, Gv):
    base = Gv[G_CVMIN] * _vstall(vst, i, TO, P)
    v1 = min(P[i, P_VCL1], 250.0 * KT)
    if engine == JET:
        edges = (1500.0, 3000.0, 4000.0, 5000.0, 6000.0)
        s = _capped_step(h, base, Gv, G_VDCL, 5, edges, v1, -1.0)
    else:
        edges = (500.0, 1000.0, 1500.0, 0.0, 0.0)
        s = _capped_step(h, base, Gv, G_VDCL + 5, 3, edges, v1, -1.0)
    if s >= 0.0:
        return s
    return v1 if h < 10000.0 * FT else P[i, P_VCL2]


@njit(cache=True, error_model="numpy", fastmath=FAST, inline="always")
def _descent_cas(h, engine, vst, i, P, Gv):
    base = Gv[G_CVMIN] * _vstall(vst, i, LD, P)
    v1 = min(P[i, P_VDES1], 250.0 * KT)
    if engine == PISTON:
        edges = (500.0, 1000.0, 1500.0, 0.0, 0.0)
        s = _capped_step(h, base, Gv, G_VDDES + 4, 3, edges, v1, -1.0)
        if s >= 0.0:
            return s
        return v1 if h < 10000.0 * FT else P[i, P_VDES2]
    v220 = min(v1, 220.0 * KT)
    edges = (1000.0, 1500.0, 2000.0, 3000.0, 0.0)
    s = _capped_step(h, base, Gv, G_VDDES, 4, edges, v220, -1.0)
    if s >= 0.0:
        return s
    if h < 6000.0 * FT:
        return v220
    return v1 if h < 10000.0 * FT else P[i, P_VDES2]


@njit(cache=True, error_model="numpy", fastmath=FAST, inline="always")
def _scheduled(phase, h, engine, vst, i, P, Gv):
    """schedule.scheduled_speed: (CAS or Mach, mach_held)."""
    if phase == CLIMB:
        if h >= P[i, P_XCL]:
            return P[i, P_MCL], True
        return _climb_cas(h, engine, vst, i, P, Gv), False
    if phase == DESCENT:
        if h >= P[i, P_XDES]:
            return P[i, P_MDES], True
        return _descent_cas(h, engine, vst, i, P, Gv), False
    if h >= P[i, P_XCR]:
        return P[i, P_MCR], True
    return (min(P[i, P_VCR1], 250.0 * KT) if h < 10000.0 * FT else P[i, P_VCR2]), False


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _max_climb(engine, h, tas, dtas, dti, i, P):
    """thrust.max_climb: thrust and d/dh."""
    c1, c2, c3 = P[i, P_CTC1], P[i, P_CTC2], P[i, P_CTC3]
    v_kt, dv_kt = tas / KT, dtas / KT
    lin = 1.0 - h / c2
    if engine == JET:
        thr, dthr = c1 * (lin + c3 * h * h), c1 * (-1.0 / c2 + 2.0 * c3 * h)
    elif engine == TURBOPROP:
        thr = c1 / v_kt * lin + c3
        dthr = -c1 / (v_kt * v_kt) * dv_kt * lin - c1 / (v_kt * c2)
    else:
        thr = c1 * lin + c3 / v_kt
        dthr = -c1 / c2 - c3 / (v_kt * v_kt) * dv_kt
    k = 1.0 - min(max(max(P[i, P_CTC5], 0.0) * (dti - P[i, P_CTC4]), 0.0), 0.4)
    return thr * k, dthr * k


@njit(cache=True, error_model="numpy", fastmath=FAST, inline="always")
def _vertical(phase, h, tas, dtas, d2tas, cas, p, bank, h_ground, dti, engine, vst, cd0, cd2, i,
              P, Gv):
    """performance.vertical.vertical for one aircraft, given the held speed's TAS and its altitude
    derivatives: (vv, av, thrust, drag, config, f_mach)."""
    m = P[i, P_MASS]
    t = _temp(h, dti)
    ts = _std_t(h)
    rho = p / (R * t)
    drho = rho * (-G / (R * ts) - _temp_dh(h, dti) / t)
    config = _configuration(phase, h - h_ground, cas, vst, i, P, Gv)
    s = P[i, P_S]
    q = 0.5 * rho * tas * tas
    lift = m * G if bank == 0.0 else m * G / math.cos(bank)
    c0, c2 = cd0[i, config], cd2[i, config]
    d = q * s * c0 + c2 * lift * lift / (q * s)
    dq = 0.5 * drho * tas * tas + rho * tas * dtas
    dd = dq * (s * c0 - c2 * lift * lift / (q * q * s))
    tmax, dtmax = _max_climb(engine, h, tas, dtas, dti, i, P)
    ratio = 1.0
    if phase == DESCENT:
        if h > P[i, P_HPDES]:
            ratio = P[i, P_CTDH]
        elif config == AP:
            ratio = P[i, P_CTDAPP]
        elif config == LD:
            ratio = P[i, P_CTDLD]
        else:
            ratio = P[i, P_CTDL]
    if phase == CRUISE:
        thr, dthr = d, dd
    else:
        thr, dthr = ratio * tmax, ratio * dtmax
    c_pow = 1.0
    if phase == CLIMB and h < 0.8 * P[i, P_CEIL]:
        c_pow = 1.0 - P[i, P_CRED] * (P[i, P_MMAX] - m) / (P[i, P_MMAX] - P[i, P_MMIN])
    theta = ts / t
    dtheta = (_std_t_dh(h) * t - ts * _temp_dh(h, dti)) / (t * t)
    mg = m * G
    e = c_pow * (thr - d) * tas / mg
    de = c_pow * (dthr * tas + (thr - d) * dtas - dd * tas) / mg
    f = 1.0 / (1.0 + theta * tas * dtas / G)
    df = -f * f * (dtheta * tas * dtas + theta * (dtas * dtas + tas * d2tas)) / G
    vv = theta * e * f
    dvv = dtheta * e * f + theta * de * f + theta * e * df
    if phase == CRUISE:
        vv, dvv = 0.0, 0.0
    return vv, vv * dvv, thr, d, config, f


# ----------------------------------------------------------------------------- geometry


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _mod(x, m):
    """Python's x % m for m > 0, without the slow generic float modulo."""
    return x - m * math.floor(x / m)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _radii(lat):
    return _radii_sin(math.sin(lat))


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _radii_sin(s):
    """geodesy.radii from s = sin(lat): (meridional M, prime-vertical N)."""
    w2 = 1.0 - E2_WGS * s * s
    n = A_WGS / math.sqrt(w2)
    return n * (1.0 - E2_WGS) / w2, n


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _wrap_pi(a):
    return _mod(a + math.pi, TWO_PI) - math.pi


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _offset(lat, lon, lat_to, lon_to):
    """guidance.local_offset (h = 0): (north, east) metres."""
    m, n = _radii(lat)
    return (lat_to - lat) * m, _wrap_pi(lon_to - lon) * n * math.cos(lat)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _bearing_dist(lat, lon, lat_to, lon_to):
    dn, de = _offset(lat, lon, lat_to, lon_to)
    return _mod(math.atan2(de, dn), TWO_PI), math.hypot(dn, de)


@njit(cache=True, error_model="numpy", fastmath=FAST, inline="always")
def _declination(lat, lon, h, grid, gx, gy, alt):
    """magnetic.DeclinationGrid.declination_rad (grid = lat0, lon0, step, n_lat, n_lon, 1/step)."""
    inv = grid[5]
    n_lat, n_lon = int(grid[3]), int(grid[4])
    fi = (lat * RAD2DEG - grid[0]) * inv
    fj = _mod(lon * RAD2DEG - grid[1], 360.0) * inv
    if fi < -1e-9 or fi > n_lat - 1 + 1e-9 or fj > n_lon - 1 + 1e-9:
        return np.nan
    # floor by truncation: fi > -1e-9 and fj >= 0, and the clip below maps -1 to 0 anyway
    ii = min(max(int(fi), 0), n_lat - 2)
    jj = min(max(int(fj), 0), n_lon - 2)
    wi, wj = fi - ii, fj - jj
    na = alt.size
    if na == 2:  # the common case: two layers
        k, k1 = 0, 1
        wk = min(max((h - alt[0]) / (alt[1] - alt[0]), 0.0), 1.0)
    elif na == 1:
        k, k1, wk = 0, 0, 0.0
    else:  # searchsorted(alt, h) - 1, clipped
        k = na - 2
        for q in range(na):
            if h <= alt[q]:
                k = q - 1
                break
        k = min(max(k, 0), na - 2)
        k1 = k + 1
        wk = min(max((h - alt[k]) / (alt[k1] - alt[k]), 0.0), 1.0)
    w00, w01, w10, w11 = (1 - wi) * (1 - wj), (1 - wi) * wj, wi * (1 - wj), wi * wj
    x = _bilinear(gx, k, k1, ii, jj, w00, w01, w10, w11, wk)
    y = _bilinear(gy, k, k1, ii, jj, w00, w01, w10, w11, wk)
    return math.atan2(y, x)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _bilinear(tab, k, k1, ii, jj, w00, w01, w10, w11, wk):
    lo = (w00 * tab[k, ii, jj] + w01 * tab[k, ii, jj + 1] + w10 * tab[k, ii + 1, jj]
          + w11 * tab[k, ii + 1, jj + 1])
    hi = (w00 * tab[k1, ii, jj] + w01 * tab[k1, ii, jj + 1] + w10 * tab[k1, ii + 1, jj]
          + w11 * tab[k1, ii + 1, jj + 1])
    return lo + wk * (hi - lo)


# ----------------------------------------------------------------------------- the step


@njit(cache=True, parallel=True, error_model="numpy", fastmath=FAST)
def step_kernel(t, F, IB, IW, Fo, IBo, IWo, E, C, P, engine, vst, cd0, cd2, Gv, wp, rwy_tab, grid, gx, gy, alt,
                dt, paper, bada_vertical, wind_n, wind_e):
    """One step for all aircraft. F, IB, IW: the float, int8 and int64 state columns in (see
    STATE_F, STATE_B, STATE_W); Fo, IBo, IWo: out;
    E: out, the new ground position and ground velocity in ECEF (monitor.ground_ecef).
    C: per-aircraft cache kept between calls (see CACHE_N): the air data of (h, CAS), the
    scheduled speed of (h, phase), the sine and cosine of the position; NaN keys (never equal)
    force their computation."""
    n = F.shape[0]
    n_wp = wp.shape[0]
    n_rwy = rwy_tab.shape[0]
    bad = 0
    calm = wind_n == 0.0 and wind_e == 0.0
    for i in prange(n):
        dti = P[i, P_DTI]  # dT_ISA of this aircraft's replication (K)
        lat, lon, h, hdg, ias, bank = F[i, 0], F[i, 1], F[i, 2], F[i, 3], F[i, 4], F[i, 5]
        vv = F[i, 7]
        hdg_cmd, vv_cmd, alt_cmd, spd_cmd = F[i, 10], F[i, 11], F[i, 12], F[i, 13]
        gs, track = F[i, 16], F[i, 17]
        phase, vsrc, config, spawned = IB[i, 0], IB[i, 1], IB[i, 2], IB[i, 3]
        vv_set, spd_mach, lat_mode = IB[i, 4], IB[i, 5], IB[i, 6]
        wp_next, wp_end, rwy = IW[i, 0], IW[i, 1], IW[i, 2]
        for c in range(F.shape[1]):
            Fo[i, c] = F[i, c]
        for c in range(IB.shape[1]):
            IBo[i, c] = IB[i, c]
        for c in range(IW.shape[1]):
            IWo[i, c] = IW[i, c]
        IBo[i, 3] = 1 if (spawned == 1 or P[i, P_SPAWN] <= t + dt + 1e-9) else 0
        Fo[i, 6] = 0.0
        if spawned == 0 or phase == LANDED:  # frozen, but still the monitor's input
            _ground_ecef(lat, lon, track, gs, E, i)
            continue
        # phase_after_clearance
        if (phase == CRUISE or phase == CLIMB or phase == DESCENT) and not math.isnan(alt_cmd):
            if alt_cmd > h + 15.0:
                phase = CLIMB
            elif alt_cmd < h - 15.0:
                phase = DESCENT
        eng = engine[i]
        decl = _declination(lat, lon, h, grid, gx, gy, alt)
        if math.isnan(decl):
            bad += 1
            decl = 0.0
        if h == C[i, 0] and ias == C[i, 1]:  # level at a steady speed: same air data as before
            p_h, tas0, dtas0, d2tas0, v_per_cas = C[i, 2], C[i, 3], C[i, 4], C[i, 5], C[i, 6]
        else:
            p_h = _pressure(h)
            tas0, dtas0, d2tas0, v_per_cas = _cas_hold(ias, h, dti, paper, p_h)
            C[i, 0], C[i, 1], C[i, 2], C[i, 3] = h, ias, p_h, tas0
            C[i, 4], C[i, 5], C[i, 6] = dtas0, d2tas0, v_per_cas
        gs0 = max(gs, 1.0)
        bank_nom = P[i, P_BANKLOW] if (config == TO or config == LD) else P[i, P_BANK]
        # ---- lateral guidance (guidance.route_track, approach_geometry)
        flying_route = lat_mode == ROUTE and wp_next < wp_end
        passed = False
        r_track = 0.0
        wp_new = wp_next
        if flying_route:  # (the reference computes this for everyone and discards it)
            k = wp_next
            k = min(k, n_wp - 1)
            brg, dist = _bearing_dist(lat, lon, wp[k, 0], wp[k, 1])
            has_next = flying_route and k + 1 < wp_end
            k2 = min(k + 1, n_wp - 1)
            brg2 = _bearing_dist(wp[k, 0], wp[k, 1], wp[k2, 0], wp[k2, 1])[0]
            turn = abs(_wrap_pi(brg2 - brg)) if has_next else 0.0
            radius = gs0 * gs0 / (G * math.tan(bank_nom))
            lead = radius * math.tan(0.5 * min(turn, math.radians(120.0)))
            behind = abs(_wrap_pi(brg - track)) > 0.5 * math.pi and dist < 2.0 * radius
            passed = flying_route and (dist <= max(lead, 0.5 * gs0 * 1.0 + 1.0) or behind)
            if passed:
                wp_new = wp_next + 1
            r_track = (brg2 if has_next else track) if passed else brg
        rr = max(rwy, 0)
        to_go, xte, l_track, elev, crs_true, crs_mag = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        if n_rwy > 0:
            elev, crs_true, crs_mag = rwy_tab[rr, 2], rwy_tab[rr, 3], rwy_tab[rr, 4]
        if n_rwy > 0 and (lat_mode == LOC or phase == APPROACH):
            dn, de = _offset(rwy_tab[rr, 0], rwy_tab[rr, 1], lat, lon)
            along = de * math.sin(crs_true) + dn * math.cos(crs_true)
            xte = de * math.cos(crs_true) - dn * math.sin(crs_true)
            to_go = -along
            l_track = _mod(crs_true - math.atan(xte / INTERCEPT_LENGTH_M), TWO_PI)
        track_cmd = l_track if lat_mode == LOC else r_track
        steer = flying_route or lat_mode == LOC
        if steer:  # (guidance.wind_correction)
            cross = wind_e * math.cos(track_cmd) - wind_n * math.sin(track_cmd)
            hdg_true_cmd = _mod(
                track_cmd - math.asin(min(max(cross / max(tas0, 1.0), -1.0), 1.0)), TWO_PI)
            hdg_cmd = _mod(hdg_true_cmd - decl, TWO_PI)
        if lat_mode == ROUTE and wp_new >= wp_end:
            lat_mode = HDG
        if passed and wp_new < wp_end and n_wp > 0:
            kw = min(wp_new, n_wp - 1)
            if not math.isnan(wp[kw, 2]):
                alt_cmd = wp[kw, 2]
            if not math.isnan(wp[kw, 3]):
                spd_cmd, spd_mach = wp[kw, 3], 0
        # ---- speed (guidance.speed_target)
        h_ground = elev if phase == APPROACH else 0.0
        ph_s = DESCENT if phase == APPROACH else min(phase, 2)
        if h == C[i, 7] and ph_s == C[i, 8]:
            sched, held, sched_cas = C[i, 9], C[i, 10] != 0.0, C[i, 11]
        else:
            sched, held = _scheduled(ph_s, h, eng, vst, i, P, Gv)
            sched_cas = _tas_to_cas_p(sched * _sound(h, dti), h, dti, p_h) if held else sched
            C[i, 7], C[i, 8], C[i, 9], C[i, 10], C[i, 11] = h, ph_s, sched, held, sched_cas
        if phase == APPROACH:
            target = min(ias, _descent_cas(h - elev, eng, vst, i, P, Gv))
        else:
            target = sched_cas
        cmd = not math.isnan(spd_cmd)
        if cmd:
            target = _tas_to_cas_p(spd_cmd * _sound(h, dti), h, dti, p_h) if spd_mach else spd_cmd
        target = min(target, P[i, P_VMO])
        mach_target = held and not cmd
        acc = P[i, P_ACC]
        dcas = target - ias
        mach_held = mach_target and abs(dcas) <= acc * dt
        # ---- vertical
        if not math.isnan(alt_cmd):
            h_tgt = alt_cmd
        else:
            h_tgt = P[i, P_CEIL] if phase == CLIMB else DESCENT_FLOOR_M
        if phase == CRUISE:  # level at thrust = drag: no BADA vertical terms are used
            v_tas, v_dtas, v_d2tas, v_cas = tas0, dtas0, d2tas0, ias
        elif mach_held:  # the Mach of the current TAS, held: V = M a(h)
            v_tas, v_dtas, v_d2tas = _mach_hold(tas0 / _sound(h, dti), h, dti)
            v_cas = _tas_to_cas_p(v_tas, h, dti, p_h)
        else:
            v_tas, v_dtas, v_d2tas, v_cas = tas0, dtas0, d2tas0, ias
        if phase == CRUISE:
            v_vv, v_av, v_f = 0.0, 0.0, 1.0
        else:
            v_vv, v_av, _t, _d, _g, v_f = _vertical(
                min(phase, DESCENT), h, v_tas, v_dtas, v_d2tas, v_cas, p_h, bank, h_ground, dti,
                eng, vst, cd0, cd2, i, P, Gv)
        in_bada = phase == CLIMB or phase == DESCENT
        theta_f = _std_t(h) / _temp(h, dti) * v_f
        a_energy = v_vv / theta_f * G / (v_tas * v_per_cas)
        bada_now = in_bada and bada_vertical and vv_set == 0
        split = bada_now and not mach_held  # (a Mach hold's CAS change is in f_mach already)
        upper = min(SPEED_SHARE * abs(a_energy), acc) if split else acc  # (BADA ESF 0.3 / 1.7)
        a_cas = min(max(dcas / dt, -upper), upper)
        vv_bada = v_vv - theta_f * v_tas / G * v_per_cas * (a_cas if split else 0.0)
        if vv_set == 1:
            vv_free = vv_cmd
        elif bada_vertical:
            vv_free = vv_bada
        else:
            vv_free = KINEMATIC_CLIMB_VV if phase == CLIMB else KINEMATIC_DESCENT_VV
        dh = h_tgt - h
        toward = 1.0 if dh > 0 else (-1.0 if dh < 0 else 0.0)
        vv_in = vv_free if toward * vv_free > 0 else 0.0
        vv_cap, capturing = 0.0, False
        if in_bada:  # (only climb and descent capture)
            half = 0.5 * P[i, P_AVCMD] * dt
            left = max(abs(dh) - 0.5 * abs(vv) * dt, 0.0)
            vv_cap = toward * min(abs(vv_in), math.sqrt(half * half + 2.0 * P[i, P_AVCMD] * left)
                                  - half)
            capturing = abs(vv_cap) < abs(vv_free) - 1e-9
        use_bada = in_bada and bada_vertical and vv_set == 0 and not capturing
        vv_target = (vv_cap if capturing else vv_free) if in_bada else 0.0
        vv_app = 0.0
        if phase == APPROACH:  # (the reference computes this for everyone and discards it)
            gs_along = max(gs0 * (math.cos(track - crs_true) if n_rwy > 0 else 1.0), 1.0)
            t_to_go = max(math.hypot(to_go, xte), 1.0) / gs_along
            vv_app = -(h - elev) / t_to_go
            vv_target = vv_app
        av_mag = P[i, P_AVCMD]
        av_kin = min(max((vv_target - vv) / dt, -av_mag), av_mag)
        if use_bada:
            vv_now, av_now = vv_bada, v_av
        elif phase == APPROACH:
            vv_now, av_now = vv_app, 0.0
        else:
            vv_now, av_now = vv, av_kin
        vsrc = BADA if (use_bada or (phase == CRUISE and bada_vertical)) else KINEMATIC
        h_new = h + vv_now * dt + 0.5 * av_now * dt * dt
        vv_new = vv_now + av_now * dt
        crossed = in_bada and (h_new - h_tgt) * toward >= 0.0 and toward != 0
        near = in_bada and abs(vv_new) <= LEVEL_VV_MS and (
            abs(h_tgt - h_new) <= CAPTURE_TOL_M or abs(h_tgt - h) <= CAPTURE_TOL_M)
        reached = crossed or near
        if reached:
            h_new = h_tgt
        if reached or phase == CRUISE:
            vv_new = 0.0
        if phase == CRUISE:
            av_now = 0.0
        phase_new = CRUISE if reached else phase
        if reached:
            vv_set = 0
        vv_cmd = vv_bada if use_bada else vv_target
        # ---- roll, turn, position (kinematics.lateral, geodesy.advance)
        herr = _wrap_pi(hdg_cmd - hdg)
        roll = P[i, P_ROLL]
        if herr == 0.0 and bank == 0.0:  # straight and level: every term below is exactly zero
            bank_cmd, bank_new, hdg_new, hdg_mid = 0.0, 0.0, hdg_cmd, hdg
        else:
            vt = max(tas0, 1.0)
            sg = 1.0 if herr > 0 else (-1.0 if herr < 0 else 0.0)
            left = max(abs(herr) - max(sg * G * math.tan(bank) / vt, 0.0) * dt, 0.0)
            bank_cmd = sg * min(bank_nom, 2.0 * math.atan(math.sqrt(math.tanh(
                0.5 * left * roll * vt / G))))
            step_b = roll * dt
            bank_new = bank + min(max(bank_cmd - bank, -step_b), step_b)
            rate = G * math.tan(0.5 * (bank + bank_new)) / vt
            hdg_new = _mod(hdg + rate * dt, TWO_PI)
            hdg_mid = _mod(hdg + 0.5 * rate * dt, TWO_PI)
            e0, e1 = _wrap_pi(hdg_cmd - hdg), _wrap_pi(hdg_cmd - hdg_new)
            if (abs(e1) < 1e-4 and abs(bank_new) < 1e-4) or (
                    e0 * e1 <= 0.0 and abs(e0) < 0.5 * math.pi and abs(bank_new) <= roll * dt):
                hdg_new, bank_new = hdg_cmd, 0.0
        ias_new = ias + a_cas * dt
        # TAS at the end of the step, first order in the (small) CAS and altitude changes
        tas_mid = tas0 + 0.5 * (v_per_cas * (ias_new - ias) + dtas0 * (h_new - h))
        ht = hdg_mid + decl
        v_n = tas_mid * math.cos(ht) + wind_n
        v_e = tas_mid * math.sin(ht) + wind_e
        hm = 0.5 * (h + h_new)
        if lat == C[i, 12]:  # sin, cos of this latitude: the last step's, kept
            s0, c0 = C[i, 13], C[i, 14]
        else:
            s0, c0 = math.sin(lat), math.cos(lat)
        m0 = _radii_sin(s0)[0]
        lat_mid = lat + 0.5 * dt * v_n / (m0 + hm)
        s_mid, c_mid = _sin_cos_add(s0, c0, lat_mid - lat)  # (shared with the ECEF below)
        m_mid, n_mid = _radii_sin(s_mid)
        lat_new = lat + dt * v_n / (m_mid + hm)
        lon_new = _mod(lon + dt * v_e / ((n_mid + hm) * c_mid) + math.pi, TWO_PI) - math.pi
        # ---- touchdown
        touch = False
        if phase == APPROACH and n_rwy > 0:
            dn, de = _offset(rwy_tab[rr, 0], rwy_tab[rr, 1], lat_new, lon_new)
            to_go_new = -(de * math.sin(crs_true) + dn * math.cos(crs_true))
            if to_go_new <= 0.0:
                if abs(xte) <= LANDING_XTE_M:
                    touch = True
                    frac = min(max(to_go / max(to_go - to_go_new, 1e-9), 0.0), 1.0)
                    lat_new = lat + frac * (lat_new - lat)
                    lon_new = lon + frac * _wrap_pi(lon_new - lon)
                    h_new = elev
                    phase_new = LANDED
                else:  # go-around
                    phase_new = CLIMB
                    alt_cmd = elev + GO_AROUND_HEIGHT_M
                    lat_mode = HDG
                    hdg_cmd = crs_mag
                    IWo[i, 2] = -1
        ph_c = DESCENT if phase_new == APPROACH else min(phase_new, DESCENT)
        hg = elev if phase_new == APPROACH else h_ground
        cfg_new = _configuration(ph_c, h_new - hg, ias_new, vst, i, P, Gv)
        Fo[i, 0], Fo[i, 1], Fo[i, 2], Fo[i, 3] = lat_new, lon_new, h_new, hdg_new
        Fo[i, 4], Fo[i, 5], Fo[i, 6] = ias_new, bank_new, (bank_new - bank) / dt
        Fo[i, 7] = 0.0 if touch else vv_new
        Fo[i, 8] = 0.0 if touch else av_now
        Fo[i, 9], Fo[i, 10], Fo[i, 11], Fo[i, 12] = bank_cmd, hdg_cmd, vv_cmd, alt_cmd
        Fo[i, 13] = spd_cmd
        Fo[i, 14] = _mod(hdg_new + decl, TWO_PI)
        Fo[i, 15] = tas_mid
        if calm and tas_mid > 0.0:  # atan2(v_e, v_n) = ht and |(v_n, v_e)| = tas_mid (to rounding)
            Fo[i, 16], Fo[i, 17] = tas_mid, _mod(ht, TWO_PI)
        else:
            Fo[i, 16], Fo[i, 17] = math.sqrt(v_n * v_n + v_e * v_e), _mod(math.atan2(v_e, v_n), TWO_PI)
        IBo[i, 0], IBo[i, 1], IBo[i, 2] = phase_new, vsrc, cfg_new
        IBo[i, 4], IBo[i, 5], IBo[i, 6], IWo[i, 0] = vv_set, spd_mach, lat_mode, wp_new
        # the monitor's input, in this loop rather than a second pass over the new state
        if touch:
            _ground_ecef(lat_new, lon_new, Fo[i, 17], Fo[i, 16], E, i)
        else:  # sin, cos of lat_new from lat_mid's by angle addition (d ~ 1e-5 rad: the series
            # are exact to rounding), and the ground velocity is (v_n, v_e) itself, not gs, track
            s_new, c_new = _sin_cos_add(s_mid, c_mid, lat_new - lat_mid)
            d_lon = _wrap_pi(lon_new - lon)
            if lon == C[i, 15] and abs(d_lon) < 1e-3:  # (not so near a pole that d_lon is large)
                sl, cl = _sin_cos_add(C[i, 16], C[i, 17], d_lon)
            else:
                sl, cl = math.sin(lon_new), math.cos(lon_new)
            _ecef_sc(s_new, c_new, sl, cl, v_n, v_e, E, i)
            C[i, 12], C[i, 13], C[i, 14] = lat_new, s_new, c_new
            C[i, 15], C[i, 16], C[i, 17] = lon_new, sl, cl
    return bad


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _sin_cos_add(s, c, d):
    """sin, cos of (x + d) from s = sin x, c = cos x, for |d| < ~1e-3 rad (a step's change of
    latitude is ~1e-5 rad): the series are then exact to rounding."""
    d2 = d * d
    sin_d, cos_d = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0)), 1.0 - 0.5 * d2 * (1.0 - d2 / 12.0)
    return s * cos_d + c * sin_d, c * cos_d - s * sin_d


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _ground_ecef(lat, lon, track, gs, E, i):
    """monitor.ground_ecef for one aircraft."""
    _ecef_sc(math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon), gs * math.cos(track),
             gs * math.sin(track), E, i)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _ecef_sc(sp, cp, sl, cl, vn, ve, E, i):
    """monitor.ground_ecef for one aircraft, given sin and cos of its latitude and longitude and
    its ground velocity (v_n, v_e)."""
    nn = A_WGS / math.sqrt(1.0 - E2_WGS * sp * sp)
    E[i, 0], E[i, 1], E[i, 2] = nn * cp * cl, nn * cp * sl, nn * (1.0 - E2_WGS) * sp
    E[i, 3], E[i, 4], E[i, 5] = -sp * cl * vn - sl * ve, -sp * sl * vn + cl * ve, cp * vn


# ----------------------------------------------------------------------------- packing

STATE_F = ("lat", "lon", "h", "hdg_mag", "ias", "bank", "roll_rate", "vv", "av", "bank_cmd",
           "hdg_cmd", "vv_cmd", "alt_cmd", "spd_cmd", "hdg_true", "tas", "gs", "track_true")
#: int8 columns (the bool ones are viewed as bool) and int64 columns of the state
STATE_B = ("phase", "vsrc", "config", "spawned", "vv_cmd_set", "spd_cmd_mach", "lat_mode")
_BOOL = {"spawned", "vv_cmd_set", "spd_cmd_mach"}
STATE_W = ("wp_next", "wp_end", "rwy")
STATE_I = STATE_B + STATE_W


def pack_globals(glob) -> np.ndarray:
    g = np.zeros(G_N)
    g[G_HTO], g[G_HIC], g[G_HAPP], g[G_HLD] = (glob.h_max_to_m, glob.h_max_ic_m, glob.h_max_app_m,
                                               glob.h_max_ld_m)
    g[G_CVMIN], g[G_CVMINTO] = glob.c_v_min, glob.c_v_min_to
    g[G_VDCL:G_VDCL + 8] = glob.v_dcl_ms
    g[G_VDDES:G_VDDES + 7] = glob.v_ddes_ms
    return g


class CompiledStep:
    """Precomputed per-aircraft arrays for :func:`step_kernel`; call it like ``stepper.step``."""

    def __init__(self, setup, cfg):
        c = setup.coef
        n = len(setup)
        P = np.zeros((n, P_N))
        cols = {P_MASS: setup.mass, P_MREF: c.mass_ref, P_MMIN: c.mass_min, P_MMAX: c.mass_max,
                P_VMO: c.vmo, P_S: c.wing_area, P_CTC1: c.ctc1, P_CTC2: c.ctc2, P_CTC3: c.ctc3,
                P_CTC4: c.ctc4, P_CTC5: c.ctc5, P_CTDL: c.ctdes_low, P_CTDH: c.ctdes_high,
                P_HPDES: c.hp_des, P_CTDAPP: c.ctdes_app, P_CTDLD: c.ctdes_ld, P_VCL1: c.v_cl1,
                P_VCL2: c.v_cl2, P_MCL: c.m_cl, P_VCR1: c.v_cr1, P_VCR2: c.v_cr2, P_MCR: c.m_cr,
                P_MDES: c.m_des, P_VDES2: c.v_des2, P_VDES1: c.v_des1, P_CRED: c.c_red,
                P_CEIL: max_altitude(c, setup.mass, cfg.dt_isa),
                P_XCL: crossover_altitude(c.v_cl2, c.m_cl), P_XCR: crossover_altitude(c.v_cr2, c.m_cr),
                P_XDES: crossover_altitude(c.v_des2, c.m_des), P_BANK: setup.bank_nom,
                P_BANKLOW: setup.bank_nom_low, P_ROLL: setup.roll_rate, P_AVCMD: setup.av_cmd,
                P_ACC: setup.acc_long, P_SPAWN: setup.spawn_t}
        for k, v in cols.items():
            P[:, k] = v
        P[:, P_SQM] = np.sqrt(P[:, P_MASS] / P[:, P_MREF])
        P[:, P_DTI] = np.broadcast_to(np.asarray(cfg.dt_isa, dtype=float), (n,))  # K, per aircraft
        self.P = P
        # air data and scheduled speed of the last step, reused while h and CAS (h and phase)
        # are unchanged (most aircraft cruise level at a steady speed, and these cost powers), and
        # the sine and cosine of the new position, which the next step starts from
        self.C = np.full((n, CACHE_N), np.nan)
        self.engine = np.ascontiguousarray(c.engine, dtype=np.int64)
        self.vst, self.cd0, self.cd2 = (np.ascontiguousarray(a) for a in (c.vstall, c.cd0, c.cd2))
        self.G = pack_globals(cfg.glob)
        self.wp = np.ascontiguousarray(np.column_stack(
            [setup.wp_lat, setup.wp_lon, setup.wp_alt, setup.wp_ias]).reshape(-1, 4))
        self.rwy = np.ascontiguousarray(np.column_stack(
            [setup.rwy_lat, setup.rwy_lon, setup.rwy_elev, setup.rwy_course_true,
             setup.rwy_course_mag]).reshape(-1, 5))
        d = cfg.declination
        self.grid = np.array([d.lat0_deg, d.lon0_deg, d.step_deg, d.n_lat, d.n_lon,
                              1.0 / d.step_deg], float)
        self.gx = np.ascontiguousarray(d.x_nt, dtype=float)
        self.gy = np.ascontiguousarray(d.y_nt, dtype=float)
        self.alt = np.ascontiguousarray(d.alt_layers_m, dtype=float)
        self.cfg = cfg
        self.paper = cfg.tas_model == "paper"
        self._last = None
        self.ground_ecef = None  # (state, (x, y, z, vx, vy, vz)) of the last step

    def __call__(self, state: FleetState) -> FleetState:
        F, IB, IW = self._packed(state)
        Fo = np.empty(F.shape, order="F")  # column-major: each state field is a contiguous view
        IBo = np.empty(IB.shape, dtype=np.int8, order="F")
        IWo = np.empty(IW.shape, dtype=np.int64, order="F")
        E = np.empty((F.shape[0], 6), order="F")
        cfg = self.cfg
        bad = step_kernel(state.t, F, IB, IW, Fo, IBo, IWo, E, self.C, self.P, self.engine, self.vst,
                          self.cd0, self.cd2, self.G, self.wp, self.rwy, self.grid, self.gx, self.gy, self.alt, cfg.dt,
                          self.paper, cfg.bada_vertical, cfg.wind_n, cfg.wind_e)
        if bad:
            raise ValueError(f"{bad} aircraft left the declination grid")
        fields = {k: Fo[:, j] for j, k in enumerate(STATE_F)}
        fields.update({k: IBo[:, j].view(np.bool_) if k in _BOOL else IBo[:, j]
                       for j, k in enumerate(STATE_B)})  # (the kernel writes 0 or 1 to those)
        fields.update({k: IWo[:, j] for j, k in enumerate(STATE_W)})
        out = FleetState(t=state.t + cfg.dt, **fields)
        self._last = (out, Fo, IBo, IWo)
        self.ground_ecef = (out, tuple(E[:, j] for j in range(6)))
        return out

    def _packed(self, state):
        """The state as (F, IB, IW) matrices: reused from the last step when the state is what
        the kernel returned (no command changed it), packed afresh otherwise."""
        if self._last is not None:
            last, Fo, IBo, IWo = self._last
            if all(getattr(state, k) is getattr(last, k) for k in STATE_F + STATE_I):
                return Fo, IBo, IWo
        F = np.asfortranarray(np.column_stack([getattr(state, k) for k in STATE_F]), dtype=float)
        IB = np.asfortranarray(np.column_stack([getattr(state, k) for k in STATE_B]), dtype=np.int8)
        IW = np.asfortranarray(np.column_stack([getattr(state, k) for k in STATE_W]), dtype=np.int64)
        return F, IB, IW
