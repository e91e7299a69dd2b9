"""Compiled right-hand sides and integrators of the coupled motor-bearing model (numba).

Equations: induction machine in the supply-synchronous dq frame (paper Eqs 5-6, 22, 27 with the sign of
Eq. 6 for the rotor q flux, docs/model.md), torque balance Eq. (28) with the bearing friction of Eq. (45),
5-DOF bearing Eqs (35)-(39) with Hertz contacts Eqs (40)-(44) (no tension in a contact), spall depth
Eqs (46)-(49), inner-race spall turning with the shaft (Eq. 50 with the sign that gives BPFI, docs/model.md).

Two integrators of the same equations:
- ``run_chunk`` (the twin's): multirate. Per output sample the electrical and mechanical states take one
  RK4 step (the dq states vary on millisecond scales), the friction torque of the previous sample held;
  the bearing then takes ``n_sub`` exponential-integrator steps (ETD2RK, Cox & Matthews 2002) on the
  exactly integrated linear structure with the contact forces as a nonlinear input, the shaft angle
  interpolated across the sample, the slip of each ball sampled once per output sample.
- ``run_reference``: all states together, classic RK4 at a small fixed step, everything evaluated at
  every stage. Used to measure the fast integrator's error.
"""
import math

import numpy as np
from numba import njit

# --- layout of the parameter vector ``prm`` -------------------------------------------------------
P_POLES, P_RS, P_RR, P_LS, P_LR, P_LM, P_J, P_TLOSS, P_BLOSS, P_W0 = range(10)
P_VRATED, P_FRATED, P_VBOOST, P_RAMP = range(10, 14)
P_MS, P_KS, P_CS, P_MP, P_KP, P_CP, P_MR, P_KR, P_CR, P_G = range(14, 24)
P_NB, P_KRE, P_GAMMA, P_CLEAR, P_CAGE, P_SPIN, P_MU, P_RFRIC, P_SLIP, P_FEXTX, P_FEXTY = range(24, 35)
P_FS, P_NSUB, P_NOISE, P_UNBAL, P_ELEC, P_AA = range(35, 41)
P_XS0, P_YS0 = range(41, 43)
P_UNBALANCE = 43        # rotating unbalance of the shaft, kg m: force U omega^2 turning with the shaft
N_PRM = 44

# --- layout of the state vector ``st`` --------------------------------------------------------------
S_LSD, S_LSQ, S_LRD, S_LRQ, S_W, S_TH, S_FE, S_THE = range(8)
S_XS, S_YS, S_XP, S_YP, S_YR, S_VXS, S_VYS, S_VXP, S_VYP, S_VYR = range(8, 18)
S_FX, S_FY, S_FN, S_FNAVG, S_TGEO = range(18, 23)
S_FILT = 23            # 2 channels x 2 biquads x 2 delay states
N_STATE = 31
N_BEARING = 10          # xs, ys, xp, yp, yr and their velocities (offset 8 in the state)
N_ELECTROMECH = 6       # lsd, lsq, lrd, lrq, omega, theta: the states of the RK4 step
FLUXES = slice(S_LSD, S_LRQ + 1)
BEARING = slice(S_XS, S_XS + N_BEARING)
BEARING_DISPLACEMENTS = slice(S_XS, S_YR + 1)
X_BLOCK = (0, 2, 5, 7)              # xs, xp, vxs, vxp: bearing-state indices of the x motion
Y_BLOCK = (1, 3, 4, 6, 8, 9)        # ys, yp, yr, vys, vyp, vyr

# --- output columns ----------------------------------------------------------------------------------
OUT_NAMES = ('accel_x', 'accel_y', 'disp_x', 'disp_y', 'speed', 'torque_em', 'torque_load',
             'torque_friction', 'current_d', 'current_q', 'theta_e', 'power_in', 'power_out',
             'accel_raw_y', 'supply_hz')
N_OUT = len(OUT_NAMES)
(O_ACCEL_X, O_ACCEL_Y, O_DISP_X, O_DISP_Y, O_SPEED, O_TORQUE_EM, O_TORQUE_LOAD, O_TORQUE_FRICTION,
 O_CURRENT_D, O_CURRENT_Q, O_THETA_E, O_POWER_IN, O_POWER_OUT, O_ACCEL_RAW_Y, O_SUPPLY_HZ) = range(N_OUT)

# --- fault table columns -----------------------------------------------------------------------------
F_LOC, F_SHAPE, F_ANGLE, F_WIDTH, F_DEPTH, F_ELEM, F_SCATTER = range(7)
N_FAULT_COLUMNS = 7
LOC_OUTER, LOC_INNER, LOC_ELEMENT = 0, 1, 2
SHAPE_RECT, SHAPE_TRI, SHAPE_PARAB = 0, 1, 2

TWO_PI = 2.0 * math.pi


@njit(cache=True, inline='always')
def _mix64(z):
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@njit(cache=True)
def hash_uniform(seed, a, b):
    """Uniform in [0, 1) from (seed, a, b), counter-based (SplitMix64 on the counter a within the stream
    keyed by seed and b), so any sample can be drawn alone, in any chunking."""
    golden = np.uint64(0x9E3779B97F4A7C15)
    key = _mix64(np.uint64(seed) * golden + np.uint64(b + (1 << 40)) * np.uint64(0xD1B54A32D192ED03))
    z = _mix64(key + np.uint64(a + (1 << 40)) * golden)
    return float(z >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True, inline='always')
def _profile(shape, u):
    if shape == SHAPE_RECT:
        return 1.0
    if shape == SHAPE_TRI:
        return 1.0 - abs(2.0 * u - 1.0)
    return 4.0 * u * (1.0 - u)


@njit(cache=True, inline='always')
def _profile_slope(shape, u):
    """d(profile)/du; a rectangular spall's edges are steps, whose work is not resolved."""
    if shape == SHAPE_RECT:
        return 0.0
    if shape == SHAPE_TRI:
        return 2.0 if u < 0.5 else -2.0
    return 4.0 - 8.0 * u


@njit(cache=True)
def ball_slip(prm, seed, cage_angle, i):
    """Slip of ball i (rad): a fresh random value per ball and per pass, linear in between (Eq. 33 drawn
    once per pass, so that a run converges with the step, docs/model.md); a pass is counted where the
    ball crosses the top of the bearing."""
    nb = int(prm[P_NB])
    rho = (cage_angle + TWO_PI * i / nb - 0.5 * math.pi) / TWO_PI
    k = math.floor(rho)
    frac = rho - k
    kk = np.int64(k)
    u0 = hash_uniform(seed, i, kk)
    u1 = hash_uniform(seed, i, kk + 1)
    return prm[P_SLIP] * ((0.5 - u0) * (1.0 - frac) + (0.5 - u1) * frac)


@njit(cache=True, inline='always')
def pass_depth_factor(seed, scatter, fault, ball, encounter):
    """Fraction of a spall's depth one ball reaches on one encounter with it: u^scatter, u uniform in
    (0, 1], drawn once per (fault, ball, encounter) so that it is constant through the encounter; 1 where
    scatter is 0 (every ball drops to the full depth, as in the paper)."""
    if scatter <= 0.0:
        return 1.0
    return (1.0 - hash_uniform(seed, (fault + 1) * 4096 + ball, encounter)) ** scatter


@njit(cache=True)
def ball_geometry(prm, faults, seed, theta_shaft, offsets, cosb, sinb, depth, slope):
    """Angle (cos, sin) of each ball at shaft angle theta_shaft, the spall depth under it and that
    depth's rate of change with the shaft angle (m/rad)."""
    nb = int(prm[P_NB])
    cage = prm[P_CAGE] * theta_shaft
    cc = math.cos(cage)
    sc = math.sin(cage)
    spin = prm[P_SPIN] * theta_shaft
    for i in range(nb):
        co = offsets[0, i]
        so = offsets[1, i]
        cosb[i] = cc * co - sc * so
        sinb[i] = sc * co + cc * so
        depth[i] = 0.0
        slope[i] = 0.0
    for f in range(faults.shape[0]):
        loc = int(faults[f, F_LOC])
        shape = int(faults[f, F_SHAPE])
        width = faults[f, F_WIDTH]
        h0 = faults[f, F_DEPTH]
        scatter = faults[f, F_SCATTER]
        if loc == LOC_ELEMENT:
            i = int(faults[f, F_ELEM])
            psi = spin + faults[f, F_ANGLE]
            # the spall meets the outer race once and the inner race once per spin turn
            for side in range(2):
                a = psi - math.pi * side
                turns = math.floor(a / TWO_PI)
                r = a - TWO_PI * turns
                if r < width:
                    h = h0 * pass_depth_factor(seed, scatter, f, i, np.int64(2 * turns + side))
                    depth[i] += h * _profile(shape, r / width)
                    slope[i] += h * prm[P_SPIN] / width * _profile_slope(shape, r / width)
        else:
            ref = faults[f, F_ANGLE]
            rel_rate = prm[P_CAGE]
            if loc == LOC_INNER:
                ref += theta_shaft
                rel_rate = prm[P_CAGE] - 1.0
            for i in range(nb):
                a = cage + offsets[2, i] - ref
                turns = math.floor(a / TWO_PI)
                rel = a - TWO_PI * turns
                if rel < width:
                    h = h0 * pass_depth_factor(seed, scatter, f, i, np.int64(turns))
                    depth[i] += h * _profile(shape, rel / width)
                    slope[i] += h * rel_rate / width * _profile_slope(shape, rel / width)


@njit(cache=True, inline='always')
def contact_forces(prm, dx, dy, cosb, sinb, depth, slope):
    """Contact forces (Eqs 40-44): resultant on the outer ring (Fx, Fy), the sum of ball loads, and
    the torque the contacts exert against the shaft's rotation.

    That torque is -dU/dtheta of the contacts' elastic energy with the ball positions tied to the shaft
    angle: the load-zone term averages out for a healthy bearing; at spall edges it is the work of
    pushing balls out of the spall, which the structure's damping dissipates. Without it the vibration
    energy would come from nowhere.
    """
    nb = int(prm[P_NB])
    k = prm[P_KRE]
    c = prm[P_CLEAR]
    cage = prm[P_CAGE]
    ball = prm[P_GAMMA] == 1.5
    fx = 0.0
    fy = 0.0
    fn = 0.0
    torque = 0.0
    for i in range(nb):
        d = dx * cosb[i] + dy * sinb[i] - c - depth[i]
        if d > 0.0:
            f = k * d * math.sqrt(d) if ball else k * d ** prm[P_GAMMA]
            fx += f * cosb[i]
            fy += f * sinb[i]
            fn += f
            torque += f * (cage * (dy * cosb[i] - dx * sinb[i]) - slope[i])
    return fx, fy, fn, torque


@njit(cache=True, inline='always')
def _pedestal_rows(prm, x, o, fx, fy):
    """Outer-ring (pedestal) acceleration, Eqs (35)-(36); the bearing states are x[o:o + 10]."""
    ax = (fx - prm[P_CP] * x[o + 7] - prm[P_KP] * x[o + 2]) / prm[P_MP]
    ay = (fy - (prm[P_CP] + prm[P_CR]) * x[o + 8] - (prm[P_KP] + prm[P_KR]) * x[o + 3]
          + prm[P_KR] * x[o + 4] + prm[P_CR] * x[o + 9]) / prm[P_MP]
    return ax, ay


@njit(cache=True, inline='always')
def pedestal_accel(prm, st, fx, fy):
    """Outer-ring acceleration from Eqs (35)-(36), forces at the current state."""
    return _pedestal_rows(prm, st, S_XS, fx, fy)


@njit(cache=True, inline='always')
def _voltage_peak(prm, fe):
    v = prm[P_VBOOST] + (prm[P_VRATED] - prm[P_VBOOST]) * abs(fe) / prm[P_FRATED]
    return min(v, prm[P_VRATED])


@njit(cache=True, inline='always')
def _currents(prm, lsd, lsq, lrd, lrq):
    ls = prm[P_LS]
    lr = prm[P_LR]
    lm = prm[P_LM]
    den = ls * lr - lm * lm
    isd = (lr * lsd - lm * lrd) / den
    isq = (lr * lsq - lm * lrq) / den
    ird = (ls * lrd - lm * lsd) / den
    irq = (ls * lrq - lm * lsq) / den
    return isd, isq, ird, irq


@njit(cache=True, inline='always')
def _smooth_sign(prm, w):
    return math.tanh(w / prm[P_W0])


@njit(cache=True)
def electromech_rhs(prm, y, fe, t_load, fn_sum, t_contact, dy):
    """d/dt of [lsd, lsq, lrd, lrq, omega_mech, theta_shaft] (Eqs 5-6, 22, 27, 28, 45); t_contact is
    the contacts' torque against the rotation (see contact_forces)."""
    we = TWO_PI * fe
    wr = prm[P_POLES] * y[4]
    isd, isq, ird, irq = _currents(prm, y[0], y[1], y[2], y[3])
    usd = _voltage_peak(prm, fe)
    dy[0] = usd - prm[P_RS] * isd + we * y[1]
    dy[1] = -prm[P_RS] * isq - we * y[0]
    dy[2] = -prm[P_RR] * ird + (we - wr) * y[3]
    dy[3] = -prm[P_RR] * irq - (we - wr) * y[2]
    tem = 1.5 * prm[P_POLES] * prm[P_LM] * (isq * ird - isd * irq)
    sgn = _smooth_sign(prm, y[4])
    t_fric = prm[P_MU] * prm[P_RFRIC] * fn_sum * sgn
    t_loss = prm[P_TLOSS] * sgn + prm[P_BLOSS] * y[4]
    dy[4] = (tem - t_load * sgn - t_fric - t_contact - t_loss) / prm[P_J]
    dy[5] = y[4]
    return tem


@njit(cache=True)
def bearing_rhs(prm, y, fx, fy, ux, uy, dy):
    """d/dt of the 10 bearing states (Eqs 35-39), contact forces (fx, fy) and the force on the shaft
    that turns with it (ux, uy: the unbalance, see unbalance_force) given: the one statement of the linear
    structure. The reference integrator calls it; twin.structure_matrices reads the matrices of the
    twin's exponential integrator off it; the outer-ring rows are _pedestal_rows."""
    ms, mr = prm[P_MS], prm[P_MR]
    g = prm[P_G]
    # Gravity of the pedestal and resonator goes into their foundation, not through the balls: their
    # coordinates are measured from their own static sag (see twin.structure_matrices).
    for j in range(5):
        dy[j] = y[5 + j]
    dy[5] = (-fx - prm[P_CS] * y[5] - prm[P_KS] * (y[0] - prm[P_XS0]) + prm[P_FEXTX] + ux) / ms
    dy[6] = (-fy - prm[P_CS] * y[6] - prm[P_KS] * (y[1] - prm[P_YS0]) + prm[P_FEXTY] + uy) / ms - g
    dy[7], dy[8] = _pedestal_rows(prm, y, 0, fx, fy)
    dy[9] = (-prm[P_CR] * (y[9] - y[8]) - prm[P_KR] * (y[4] - y[3])) / mr


@njit(cache=True, inline='always')
def unbalance_force(prm, omega, theta):
    """The rotating force of the shaft's unbalance U (kg m) at speed omega and shaft angle theta:
    U omega^2 along the shaft's angle (at theta = 0 along +x)."""
    u = prm[P_UNBALANCE]
    if u == 0.0:
        return 0.0, 0.0
    f = u * omega * omega
    return f * math.cos(theta), f * math.sin(theta)


@njit(cache=True)
def _supply_step(prm, fe, f_set, dt):
    step = prm[P_RAMP] * dt
    d = f_set - fe
    if d > step:
        d = step
    elif d < -step:
        d = -step
    return fe + d


@njit(cache=True)
def _ball_offsets(prm, seed, theta_shaft, offsets):
    """Per-ball angular offset (position in the cage + slip), its cos and sin."""
    nb = int(prm[P_NB])
    cage = prm[P_CAGE] * theta_shaft
    for i in range(nb):
        o = TWO_PI * i / nb + ball_slip(prm, seed, cage, i)
        offsets[0, i] = math.cos(o)
        offsets[1, i] = math.sin(o)
        offsets[2, i] = o


@njit(cache=True)
def _ball_offsets_cached(prm, seed, theta_shaft, offsets, draws):
    """As _ball_offsets, with the two random draws of each ball's current pass kept in ``draws``
    (rows: pass index, u0, u1) and the slip rotated onto the cage positions by a series that is exact
    in double precision for |slip| <= 0.05 rad: no hashing and no trigonometry per sample."""
    nb = int(prm[P_NB])
    cage = prm[P_CAGE] * theta_shaft
    for i in range(nb):
        base = TWO_PI * i / nb
        rho = (cage + base - 0.5 * math.pi) / TWO_PI
        k = math.floor(rho)
        frac = rho - k
        kk = np.int64(k)
        if draws[0, i] != k:
            draws[0, i] = k
            draws[1, i] = hash_uniform(seed, i, kk)
            draws[2, i] = hash_uniform(seed, i, kk + 1)
        slip = prm[P_SLIP] * ((0.5 - draws[1, i]) * (1.0 - frac) + (0.5 - draws[2, i]) * frac)
        s2 = slip * slip
        cs = 1.0 - s2 * (0.5 - s2 * (1.0 / 24.0 - s2 * (1.0 / 720.0 - s2 / 40320.0)))
        ss = slip * (1.0 - s2 * (1.0 / 6.0 - s2 * (1.0 / 120.0 - s2 * (1.0 / 5040.0 - s2 / 362880.0))))
        cb = offsets[3, i]
        sb = offsets[4, i]
        offsets[0, i] = cb * cs - sb * ss
        offsets[1, i] = sb * cs + cb * ss
        offsets[2, i] = base + slip


@njit(cache=True)
def _biquads(sos, zst, base, x):
    """Two cascaded second-order sections (transposed direct form II), delay states in zst[base:base+4]."""
    for s in range(sos.shape[0]):
        b0, b1, b2, a1, a2 = sos[s, 0], sos[s, 1], sos[s, 2], sos[s, 4], sos[s, 5]
        z1 = zst[base + 2 * s]
        z2 = zst[base + 2 * s + 1]
        y = b0 * x + z1
        zst[base + 2 * s] = b1 * x - a1 * y + z2
        zst[base + 2 * s + 1] = b2 * x - a2 * y
        x = y
    return x


@njit(cache=True, inline='always')
def _etd_linear(etd_e, etd_b1, etd_g1, xb, fx0, fy0, ux0, uy0, xa):
    """xa = e^{hA} xb + h phi1(hA) (B f0 + g): the linear structure over one sub-step with the forces
    of its start (contact forces in B's columns 0-1, the shaft's unbalance in 2-3). The x and y motions
    are uncoupled in the structure: e^{hA} is two blocks."""
    for jj in range(4):
        j = X_BLOCK[jj]
        acc = etd_g1[j] + etd_b1[j, 0] * fx0 + etd_b1[j, 2] * ux0
        for ii in range(4):
            acc += etd_e[j, X_BLOCK[ii]] * xb[X_BLOCK[ii]]
        xa[j] = acc
    for jj in range(6):
        j = Y_BLOCK[jj]
        acc = etd_g1[j] + etd_b1[j, 1] * fy0 + etd_b1[j, 3] * uy0
        for ii in range(6):
            acc += etd_e[j, Y_BLOCK[ii]] * xb[Y_BLOCK[ii]]
        xa[j] = acc


@njit(cache=True, inline='always')
def _etd_correct(etd_b2, xa, dfx, dfy, dux, duy, xb):
    """xb = xa + h phi2(hA) B (f_a - f0): ETD2RK's correction for the forces' change across the step."""
    for jj in range(4):
        j = X_BLOCK[jj]
        xb[j] = xa[j] + etd_b2[j, 0] * dfx + etd_b2[j, 2] * dux
    for jj in range(6):
        j = Y_BLOCK[jj]
        xb[j] = xa[j] + etd_b2[j, 1] * dfy + etd_b2[j, 3] * duy


@njit(cache=True, inline='always')
def _sensor_noise(seed, idx, sigma):
    """The seeded white noise of sample idx on x and y (Box-Muller: one pair of uniforms gives both)."""
    if sigma > 0.0:
        r = sigma * math.sqrt(-2.0 * math.log(1.0 - hash_uniform(seed + 7, idx, 0)))
        a = TWO_PI * hash_uniform(seed + 7, idx, 1)
        return r * math.cos(a), r * math.sin(a)
    return 0.0, 0.0


@njit(cache=True, inline='always')
def _write_outputs(prm, st, out, k, ax, ay, nx, ny, th1, fe1, t_load, fx1, fy1):
    """Row k of the outputs: the sensor's acceleration (band-limited ring acceleration, background
    lines, noise) and the machine's signals."""
    bg = prm[P_UNBAL]
    el = prm[P_ELEC]
    ph = 2.0 * st[S_THE] + 0.7
    out[k, O_ACCEL_X] = ax + bg * math.cos(th1) + el * math.cos(ph) + nx
    out[k, O_ACCEL_Y] = ay + bg * math.sin(th1) + el * math.sin(ph) + ny
    out[k, O_DISP_X] = st[S_XP]
    out[k, O_DISP_Y] = st[S_YP]
    out[k, O_SPEED] = st[S_W]
    isd, isq, ird, irq = _currents(prm, st[S_LSD], st[S_LSQ], st[S_LRD], st[S_LRQ])
    out[k, O_TORQUE_EM] = 1.5 * prm[P_POLES] * prm[P_LM] * (isq * ird - isd * irq)
    sgn = _smooth_sign(prm, st[S_W])
    out[k, O_TORQUE_LOAD] = t_load * sgn
    out[k, O_TORQUE_FRICTION] = prm[P_MU] * prm[P_RFRIC] * st[S_FNAVG] * sgn + st[S_TGEO]
    out[k, O_CURRENT_D] = isd
    out[k, O_CURRENT_Q] = isq
    out[k, O_THETA_E] = st[S_THE]
    out[k, O_POWER_IN] = 1.5 * _voltage_peak(prm, fe1) * isd
    out[k, O_POWER_OUT] = t_load * sgn * st[S_W]
    out[k, O_ACCEL_RAW_Y] = pedestal_accel(prm, st, fx1, fy1)[1]
    out[k, O_SUPPLY_HZ] = fe1


@njit(cache=True)
def run_chunk(prm, faults, etd_e, etd_b1, etd_g1, etd_b2, sos, st, n, sample0, seed, f_set, t_load, out):
    """Advance the twin by n output samples (multirate ETD2/RK4). Writes out[n, N_OUT]; updates st."""
    fs = prm[P_FS]
    dt = 1.0 / fs
    n_sub = int(prm[P_NSUB])
    nb = int(prm[P_NB])
    offsets = np.empty((5, nb))
    draws = np.full((3, nb), np.nan)
    for i in range(nb):
        offsets[3, i] = math.cos(TWO_PI * i / nb)
        offsets[4, i] = math.sin(TWO_PI * i / nb)
    cosb = np.empty(nb)
    sinb = np.empty(nb)
    depth = np.empty(nb)
    slope = np.empty(nb)
    y = np.empty(N_ELECTROMECH)
    k1 = np.empty(N_ELECTROMECH)
    k2 = np.empty(N_ELECTROMECH)
    k3 = np.empty(N_ELECTROMECH)
    k4 = np.empty(N_ELECTROMECH)
    tmp = np.empty(N_ELECTROMECH)
    xb = np.empty(N_BEARING)
    xa = np.empty(N_BEARING)
    sigma = prm[P_NOISE] * math.sqrt(fs / 2.0)
    for k in range(n):
        # --- electrical and mechanical: one RK4 step with the bearing friction of the last sample held
        fe0 = st[S_FE]
        fe1 = _supply_step(prm, fe0, f_set, dt)
        fem = 0.5 * (fe0 + fe1)
        fn = st[S_FNAVG]
        tc = st[S_TGEO]
        for j in range(N_ELECTROMECH):
            y[j] = st[j]
        electromech_rhs(prm, y, fe0, t_load, fn, tc, k1)
        for j in range(N_ELECTROMECH):
            tmp[j] = y[j] + 0.5 * dt * k1[j]
        electromech_rhs(prm, tmp, fem, t_load, fn, tc, k2)
        for j in range(N_ELECTROMECH):
            tmp[j] = y[j] + 0.5 * dt * k2[j]
        electromech_rhs(prm, tmp, fem, t_load, fn, tc, k3)
        for j in range(N_ELECTROMECH):
            tmp[j] = y[j] + dt * k3[j]
        electromech_rhs(prm, tmp, fe1, t_load, fn, tc, k4)
        th0 = st[S_TH]
        for j in range(N_ELECTROMECH):
            st[j] = y[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        th1 = st[S_TH]
        st[S_FE] = fe1
        st[S_THE] += TWO_PI * fem * dt
        # --- bearing: n_sub ETD2RK steps, shaft angle interpolated across the sample. This loop and the
        # RK4 step above stay in this body: moved into functions of their own (inlined or not) they
        # measured 7-15 % slower with numba 0.68, on the twin's hot path.
        _ball_offsets_cached(prm, seed, th0, offsets, draws)
        for j in range(N_BEARING):
            xb[j] = st[S_XS + j]
        fx0 = st[S_FX]
        fy0 = st[S_FY]
        fn_acc = 0.0
        tc_acc = 0.0
        ax = 0.0
        ay = 0.0
        fx1 = fx0
        fy1 = fy0
        fn1 = st[S_FN]
        ux0, uy0 = unbalance_force(prm, st[S_W], th0)
        for m in range(n_sub):
            th = th0 + (th1 - th0) * (m + 1) / n_sub
            ball_geometry(prm, faults, seed, th, offsets, cosb, sinb, depth, slope)
            ux1, uy1 = unbalance_force(prm, st[S_W], th)
            _etd_linear(etd_e, etd_b1, etd_g1, xb, fx0, fy0, ux0, uy0, xa)
            fxa, fya, fna, tca = contact_forces(prm, xa[0] - xa[2], xa[1] - xa[3], cosb, sinb, depth, slope)
            _etd_correct(etd_b2, xa, fxa - fx0, fya - fy0, ux1 - ux0, uy1 - uy0, xb)
            fx1, fy1, fn1, tc1 = contact_forces(prm, xb[0] - xb[2], xb[1] - xb[3], cosb, sinb, depth,
                                                slope)
            fn_acc += fn1
            tc_acc += tc1
            for j in range(N_BEARING):
                st[S_XS + j] = xb[j]
            ax, ay = pedestal_accel(prm, st, fx1, fy1)
            if prm[P_AA] > 0.0:
                ax = _biquads(sos, st, S_FILT, ax)
                ay = _biquads(sos, st, S_FILT + 4, ay)
            fx0 = fx1
            fy0 = fy1
            ux0 = ux1
            uy0 = uy1
        st[S_FX] = fx1
        st[S_FY] = fy1
        st[S_FN] = fn1
        st[S_FNAVG] = fn_acc / n_sub
        st[S_TGEO] = tc_acc / n_sub
        # --- sensor: band-limited ring acceleration, background lines, seeded noise by sample index
        nx, ny = _sensor_noise(seed, sample0 + k, sigma)
        _write_outputs(prm, st, out, k, ax, ay, nx, ny, th1, fe1, t_load, fx1, fy1)


@njit(cache=True)
def _full_rhs(prm, faults, seed, y, fe, t_load, offsets, cosb, sinb, depth, slope, dy, em, bdy):
    """All 16 states [electrical 4, omega, theta, bearing 10] together (reference integrator)."""
    nb = int(prm[P_NB])
    cage = prm[P_CAGE] * y[5]
    for i in range(nb):
        o = TWO_PI * i / nb + ball_slip(prm, seed, cage, i)
        offsets[0, i] = math.cos(o)
        offsets[1, i] = math.sin(o)
        offsets[2, i] = o
    ball_geometry(prm, faults, seed, y[5], offsets, cosb, sinb, depth, slope)
    fx, fy, fn, tc = contact_forces(prm, y[6] - y[8], y[7] - y[9], cosb, sinb, depth, slope)
    electromech_rhs(prm, y[:6], fe, t_load, fn, tc, em)
    ux, uy = unbalance_force(prm, y[4], y[5])
    bearing_rhs(prm, y[6:], fx, fy, ux, uy, bdy)
    for j in range(6):
        dy[j] = em[j]
    for j in range(10):
        dy[6 + j] = bdy[j]
    return fx, fy, fn, tc


@njit(cache=True)
def run_reference(prm, faults, st, n, n_ref, seed, f_set, t_load, out):
    """Classic RK4 on all states at step 1/(fs n_ref); out[k] = [raw accel_y, accel_x, speed, friction]."""
    dt = 1.0 / prm[P_FS]
    h = dt / n_ref
    nb = int(prm[P_NB])
    offsets = np.empty((3, nb))
    cosb = np.empty(nb)
    sinb = np.empty(nb)
    depth = np.empty(nb)
    slope = np.empty(nb)
    em = np.empty(6)
    bdy = np.empty(10)
    y = np.empty(16)
    tmp = np.empty(16)
    k1 = np.empty(16)
    k2 = np.empty(16)
    k3 = np.empty(16)
    k4 = np.empty(16)
    for j in range(N_ELECTROMECH):
        y[j] = st[j]
    for j in range(N_BEARING):
        y[N_ELECTROMECH + j] = st[S_XS + j]
    fe = st[S_FE]
    for k in range(n):
        fn_acc = 0.0
        tc_acc = 0.0
        for _ in range(n_ref):
            fe1 = _supply_step(prm, fe, f_set, h)
            fem = 0.5 * (fe + fe1)
            _full_rhs(prm, faults, seed, y, fe, t_load, offsets, cosb, sinb, depth, slope, k1, em, bdy)
            for j in range(16):
                tmp[j] = y[j] + 0.5 * h * k1[j]
            _full_rhs(prm, faults, seed, tmp, fem, t_load, offsets, cosb, sinb, depth, slope, k2, em, bdy)
            for j in range(16):
                tmp[j] = y[j] + 0.5 * h * k2[j]
            _full_rhs(prm, faults, seed, tmp, fem, t_load, offsets, cosb, sinb, depth, slope, k3, em, bdy)
            for j in range(16):
                tmp[j] = y[j] + h * k3[j]
            _full_rhs(prm, faults, seed, tmp, fe1, t_load, offsets, cosb, sinb, depth, slope, k4, em, bdy)
            for j in range(16):
                y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            fe = fe1
            fx, fy, fn, tc = _full_rhs(prm, faults, seed, y, fe, t_load, offsets, cosb, sinb, depth, slope,
                                       tmp, em, bdy)
            fn_acc += fn
            tc_acc += tc
        out[k, 0] = tmp[6 + 8]
        out[k, 1] = tmp[6 + 7]
        out[k, 2] = y[4]
        out[k, 3] = prm[P_MU] * prm[P_RFRIC] * fn_acc / n_ref * _smooth_sign(prm, y[4]) + tc_acc / n_ref
    for j in range(N_ELECTROMECH):
        st[j] = y[j]
    for j in range(N_BEARING):
        st[S_XS + j] = y[N_ELECTROMECH + j]
    st[S_FE] = fe
