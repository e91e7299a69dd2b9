"""The streaming twin: ``Twin(config).advance(n)`` returns the next n samples of every signal.

Chunking does not change the numbers (all state lives in one vector, randomness is drawn by sample
index), and the same configuration and seed give bit-identical output.
"""
import math

import numpy as np
from scipy.linalg import expm
from scipy.optimize import fsolve
from scipy.signal import butter

from bearing_twin.errors import UserError
from bearing_twin.model import kernels as K
from bearing_twin.model.bearing_geometry import fault_frequencies
from bearing_twin.model.faults import LOCATIONS, SHAPES, Fault
from bearing_twin.model.motor import abc_currents, dq_steady_state, steady_speed
from bearing_twin.model.transmission import SensorPath
from bearing_twin.model.validation import check_number

GRAVITY_M_S2 = 9.80665
MAX_SPEED_RAD_S = 6000 * 2 * math.pi / 60
MAX_SANE_SPEED = 10 * MAX_SPEED_RAD_S
MAX_SANE_DISPLACEMENT_M = 1e-2      # a bearing moving a centimetre has diverged
STATIC_TOLERANCE_M_S2 = 1e-6         # residual acceleration of an accepted static equilibrium
# what Twin.advance returns, in this order (the order of the arrays in `simulate`'s .npz): the kernel's
# outputs (kernels.OUT_NAMES) with the dq currents and the supply angle turned into phase currents
SIGNAL_NAMES = ('t', 'accel_x', 'accel_y', 'disp_x', 'disp_y', 'speed', 'speed_setpoint', 'torque_em',
                'torque_load', 'torque_friction', 'current_a', 'current_b', 'current_c', 'power_in',
                'power_out', 'accel_raw_y', 'supply_hz')


def parameter_vector(cfg):
    m, g, s, sen = cfg.motor, cfg.geometry, cfg.structure, cfg.sensor
    p = np.zeros(K.N_PRM)
    p[K.P_POLES] = m.pole_pairs
    p[K.P_RS], p[K.P_RR] = m.stator_resistance_ohm, m.rotor_resistance_ohm
    p[K.P_LS] = m.stator_leakage_h + m.magnetizing_inductance_h
    p[K.P_LR] = m.rotor_leakage_h + m.magnetizing_inductance_h
    p[K.P_LM] = m.magnetizing_inductance_h
    p[K.P_J], p[K.P_TLOSS], p[K.P_BLOSS] = m.inertia_kg_m2, m.loss_torque_n_m, m.viscous_loss_n_m_s
    p[K.P_W0] = m.standstill_speed_rad_s
    v_rated = math.sqrt(2.0 / 3.0) * m.rated_line_voltage_v
    p[K.P_VRATED], p[K.P_FRATED] = v_rated, m.rated_frequency_hz
    p[K.P_VBOOST], p[K.P_RAMP] = m.vf_boost_fraction * v_rated, m.ramp_rate_hz_per_s
    p[K.P_MS], p[K.P_KS], p[K.P_CS] = (s.shaft_mass_kg, s.shaft_stiffness_n_per_m,
                                       s.shaft_damping_n_s_per_m)
    p[K.P_MP], p[K.P_KP], p[K.P_CP] = (s.pedestal_mass_kg, s.pedestal_stiffness_n_per_m,
                                       s.pedestal_damping_n_s_per_m)
    p[K.P_MR], p[K.P_KR], p[K.P_CR] = (s.resonator_mass_kg, s.resonator_stiffness_n_per_m,
                                       s.resonator_damping_n_s_per_m)
    p[K.P_G] = GRAVITY_M_S2
    p[K.P_NB], p[K.P_KRE], p[K.P_GAMMA] = g.n_elements, g.contact_stiffness_n_per_m_pow, g.contact_exponent
    p[K.P_CLEAR], p[K.P_CAGE], p[K.P_SPIN] = g.radial_clearance_m, g.cage_ratio, g.spin_ratio
    p[K.P_MU], p[K.P_RFRIC], p[K.P_SLIP] = cfg.friction_coefficient, cfg.friction_radius_m, cfg.slip_rad
    p[K.P_FEXTX], p[K.P_FEXTY] = cfg.external_load_n
    p[K.P_UNBALANCE] = cfg.unbalance_kg_m
    p[K.P_FS], p[K.P_NSUB] = cfg.sample_rate_hz, cfg.bearing_substeps
    p[K.P_NOISE] = sen.noise_density_m_s2_per_sqrt_hz
    p[K.P_UNBAL], p[K.P_ELEC] = sen.unbalance_m_s2, sen.electrical_m_s2
    p[K.P_AA] = 1.0 if sen.antialias else 0.0
    return p


def fault_table(faults, geometry):
    t = np.zeros((len(faults), K.N_FAULT_COLUMNS))
    for i, f in enumerate(faults):
        f.validate_for(geometry)
        t[i] = (LOCATIONS.index(f.location), SHAPES.index(f.shape), f.angle_rad,
                f.angular_width(geometry), f.depth(geometry), f.element_index, f.depth_scatter)
    return t


def structure_matrices(p):
    """Linear part of Eqs (35)-(39): x' = A x + B (Fx, Fy, Ux, Uy) + g, x = [xs ys xp yp yr, velocities],
    (Fx, Fy) the contact forces, (Ux, Uy) the shaft's rotating unbalance force.

    Two readings of the printed equations, needed for the bearing to carry load at all with the
    Sawalhi & Randall stiffnesses: the weight of pedestal and resonator sags their own supports, not the
    balls (their coordinates count from that sag); the shaft support ks acts about the shaft's static
    position (P_XS0, P_YS0), so that the static radial load (shaft weight + external load) passes
    through this bearing, as on the paper's rig where the shaft is carried by the examined bearing.
    Without them the pedestal sags 4.9 um, the shaft 0.4 um, and the clearance is never closed.

    The matrices are read off kernels.bearing_rhs, where the equations are written once: A's columns
    are its response to unit states, B's to unit forces, with the constant terms (shaft rest position,
    external load, gravity) set to zero; g is its response to the zero state. Each coefficient is a
    single product or quotient there, so these are the exact coefficients, bit for bit.
    """
    n = K.N_BEARING
    linear = p.copy()
    linear[[K.P_XS0, K.P_YS0, K.P_FEXTX, K.P_FEXTY, K.P_G]] = 0.0
    a, b, g = np.zeros((n, n)), np.zeros((n, 4)), np.zeros(n)
    zero, unit = np.zeros(n), np.zeros(n)
    for j in range(n):
        unit[:] = 0.0
        unit[j] = 1.0
        K.bearing_rhs(linear, unit, 0.0, 0.0, 0.0, 0.0, a[:, j])
    for j in range(4):
        forces = np.zeros(4)
        forces[j] = 1.0
        K.bearing_rhs(linear, zero, *forces, b[:, j])
    K.bearing_rhs(p, zero, 0.0, 0.0, 0.0, 0.0, g)
    for m in (a, b, g):
        m += 0.0                    # -0.0 where a zero state met a negative coefficient: make it 0.0
    return a, b, g


def etd_matrices(p):
    """e^{hA}, h phi1(hA) B, h phi1(hA) g and h phi2(hA) B for ETD2RK (augmented exponential)."""
    a, b, g = structure_matrices(p)
    h = 1.0 / (p[K.P_FS] * p[K.P_NSUB])
    n = a.shape[0]
    m = np.zeros((3 * n, 3 * n))
    m[:n, :n] = a * h
    m[:n, n:2 * n] = np.eye(n)
    m[n:2 * n, 2 * n:] = np.eye(n)
    em = expm(m)
    e, phi1, phi2 = em[:n, :n], em[:n, n:2 * n], em[:n, 2 * n:]
    xs, ys = list(K.X_BLOCK), list(K.Y_BLOCK)
    # the kernel uses only the x-x and y-y blocks: the structure couples nothing across them
    assert np.all(a[np.ix_(xs, ys)] == 0) and np.all(a[np.ix_(ys, xs)] == 0) \
        and np.all(b[np.ix_(xs, [1, 3])] == 0) and np.all(b[np.ix_(ys, [0, 2])] == 0)
    return (np.ascontiguousarray(e), np.ascontiguousarray(h * phi1 @ b), h * phi1 @ g,
            np.ascontiguousarray(h * phi2 @ b))


def static_bearing_state(p, faults, theta_shaft, seed, shaft_support=True):
    """Bearing positions where springs, contacts and gravity balance (velocities zero); without the
    shaft support the whole static load passes through the balls."""
    if not shaft_support:
        p = p.copy()
        p[K.P_KS] = 0.0
    nb = int(p[K.P_NB])
    offsets = np.empty((3, nb))
    cosb, sinb, depth, slope = np.empty(nb), np.empty(nb), np.empty(nb), np.empty(nb)
    K._ball_offsets(p, seed, theta_shaft, offsets)
    K.ball_geometry(p, faults, seed, theta_shaft, offsets, cosb, sinb, depth, slope)
    a, b, g = structure_matrices(p)

    def residual(x5):
        x = np.concatenate([x5, np.zeros(5)])
        fx, fy, _, _ = K.contact_forces(p, x[0] - x[2], x[1] - x[3], cosb, sinb, depth, slope)
        return (a @ x + b[:, :2] @ np.array([fx, fy]) + g)[5:] * 1e3

    guess = np.array([0.0, -2e-6 - p[K.P_CLEAR], 0.0, -1e-7, -1e-7])
    x5, _, ok, message = fsolve(residual, guess, xtol=1e-14, full_output=True)
    # fsolve often stops on its (unreachable) xtol with the residual at rounding level, 1e-13 m/s^2:
    # converged. A residual acceleration above STATIC_TOLERANCE_M_S2 is a failed solve.
    if ok != 1 and not np.max(np.abs(residual(x5))) * 1e-3 < STATIC_TOLERANCE_M_S2:
        raise UserError(f'the bearing finds no static equilibrium with this configuration (fsolve: '
                        f'{" ".join(str(message).split())}); check the structure, clearance and loads')
    x = np.concatenate([x5, np.zeros(5)])
    fx, fy, fn, _ = K.contact_forces(p, x[0] - x[2], x[1] - x[3], cosb, sinb, depth, slope)
    return x, (fx, fy, fn)


def shaft_rest_position(p, seed, n_angles=8):
    """Where the healthy bearing holds the shaft at rest, averaged over the positions of the balls
    within one ball spacing: the point about which the shaft support ks acts. A property of the
    mounting, so it depends neither on the faults nor on where the balls happen to stand."""
    no_faults = np.zeros((0, K.N_FAULT_COLUMNS))
    spacing = 2 * math.pi / p[K.P_NB] / p[K.P_CAGE]      # shaft angle that advances the cage one ball
    xs = [static_bearing_state(p, no_faults, spacing * k / n_angles, seed, shaft_support=False)[0][:2]
          for k in range(n_angles)]
    return tuple(np.mean(xs, axis=0))


class Twin:
    """Induction machine + 5-DOF bearing, stepped in chunks of output samples."""

    def __init__(self, config, seed=None):
        self.config_obj = config
        self._prm = parameter_vector(config)
        self._seed = int(config.seed if seed is None else seed)
        self._faults = fault_table(config.faults, config.geometry)
        self._fault_list = tuple(config.faults)
        fs_int = config.sample_rate_hz * config.bearing_substeps
        self._sos = np.ascontiguousarray(butter(
            4, config.sensor.antialias_cutoff_fraction * config.sample_rate_hz, fs=fs_int, output='sos'))
        self._setpoint = config.speed_setpoint_rad_s
        self._load = config.load_torque_n_m
        self._sample = 0
        self.healthy_numerics = True
        self.numerical_resets = 0
        self._state = self._initial_state(config)
        self._good_state = self._state.copy()
        self._sensor_path = SensorPath.from_config(config, self._seed)

    # ---- set-up -----------------------------------------------------------------------------------
    def _initial_state(self, cfg):
        p, motor = self._prm, cfg.motor
        st = np.zeros(K.N_STATE)
        f_set = self._supply_hz(self._setpoint)
        p[K.P_XS0], p[K.P_YS0] = shaft_rest_position(p, self._seed)
        self._etd = etd_matrices(p)
        x, (fx, fy, fn) = static_bearing_state(p, self._faults, 0.0, self._seed)
        if cfg.initial_speed_rad_s is None:
            friction = cfg.friction_coefficient * cfg.friction_radius_m * fn
            omega = steady_speed(motor, f_set, self._load, friction) if f_set > 0 else 0.0
            fe = f_set
        else:
            omega = cfg.initial_speed_rad_s
            fe = motor.pole_pairs * omega / (2 * math.pi)
        if fe > 0:
            st[K.FLUXES] = dq_steady_state(motor, fe, omega)
        st[K.S_W], st[K.S_FE] = omega, fe
        st[K.BEARING] = x
        st[K.S_FX], st[K.S_FY], st[K.S_FN], st[K.S_FNAVG] = fx, fy, fn, fn
        return st

    def _supply_hz(self, omega_set):
        return self._prm[K.P_POLES] * omega_set / (2 * math.pi)

    # ---- run-time inputs ----------------------------------------------------------------------------
    def set_speed_setpoint(self, rad_s):
        self._setpoint = check_number('speed_setpoint (rad/s)', rad_s, 0.0, MAX_SPEED_RAD_S)

    def set_load_torque(self, n_m):
        self._load = check_number('load_torque (N m)', n_m, -1e3, 1e3)

    def set_faults(self, faults):
        faults = tuple(faults)
        for f in faults:
            if not isinstance(f, Fault):
                raise UserError(f'faults: expected Fault objects, got {f!r}')
        self._faults = fault_table(faults, self.config_obj.geometry)
        self._fault_list = faults

    # ---- stepping -----------------------------------------------------------------------------------
    def advance(self, n_samples):
        n = int(n_samples)
        if n < 0:
            raise UserError(f'n_samples={n_samples}: must be >= 0')
        out = np.empty((n, K.N_OUT))
        self._good_state[:] = self._state
        self._run(n, out)
        if not self._sane(out):
            self._recover(n, out)
        else:
            self.healthy_numerics = True
        return self._named(out, n)

    def _run(self, n, out):
        e, b1, g1, b2 = self._etd
        K.run_chunk(self._prm, self._faults, e, b1, g1, b2, self._sos, self._state, n, self._sample,
                    self._seed, self._supply_hz(self._setpoint), self._load, out)

    def _sane(self, out):
        """Finite, and physically possible: a diverging integration can stay finite for a while."""
        st = self._state
        return (np.all(np.isfinite(st)) and np.all(np.isfinite(out)) and abs(st[K.S_W]) < MAX_SANE_SPEED
                and np.all(np.abs(st[K.BEARING_DISPLACEMENTS]) < MAX_SANE_DISPLACEMENT_M))

    def _recover(self, n, out):
        """A failed chunk: go back to the last good state with the bearing re-seated statically and run
        it again; if that fails too, start over from the initial state (at the current set-point and
        load); as a last resort report zeros. Either way the twin goes on."""
        self.healthy_numerics = False
        self.numerical_resets += 1
        for attempt in ('last good state', 'initial state'):
            if attempt == 'last good state' and np.all(np.isfinite(self._good_state)):
                self._state[:] = self._good_state
            else:
                self._state[:] = self._initial_state(self.config_obj)
            x, (fx, fy, fn) = static_bearing_state(self._prm, self._faults, self._state[K.S_TH], self._seed)
            self._state[K.BEARING] = x
            self._state[K.S_FX:K.S_TGEO + 1] = fx, fy, fn, fn, 0.0
            self._state[K.S_FILT:] = 0.0
            self._run(n, out)
            if self._sane(out):
                return
        self._state[:] = self._initial_state(self.config_obj)
        out[:] = 0.0

    def _named(self, out, n):
        t = (self._sample + 1 + np.arange(n)) / self._prm[K.P_FS]
        sample0 = self._sample
        self._sample += n
        cols = dict(zip(K.OUT_NAMES, out.T))
        ia, ib, ic = abc_currents(cols['current_d'], cols['current_q'], cols['theta_e'])
        derived = {'t': t, 'speed_setpoint': np.full(n, self._setpoint),
                   'current_a': ia, 'current_b': ib, 'current_c': ic}
        sig = {k: derived[k] if k in derived else cols[k].copy() for k in SIGNAL_NAMES}
        return self._sensor_path.apply(sig, sample0) if self._sensor_path else sig

    # ---- read-only views --------------------------------------------------------------------------------
    @property
    def sample_rate_hz(self):
        return float(self._prm[K.P_FS])

    @property
    def time_s(self):
        return (self._sample + 1) / self._prm[K.P_FS]

    @property
    def geometry(self):
        return self.config_obj.geometry

    @property
    def faults(self):
        return self._fault_list

    @property
    def config(self):
        data = dict(self.config_obj.data)
        data['faults'] = [f.to_config() for f in self._fault_list]
        return data

    @property
    def seed(self):
        return self._seed

    @property
    def speed_setpoint(self):
        return self._setpoint

    @property
    def load_torque(self):
        return self._load

    @property
    def shaft_hz(self):
        return float(self._state[K.S_W]) / (2 * math.pi)

    def fault_frequencies(self):
        return fault_frequencies(self.geometry, self.shaft_hz)
