"""The rerun layout of a twin recording: one place for entity paths, series names, units and colours.

The bridge (live) and `bearing-twin view` (bags) write the same paths, so a blueprint, a test or a user's
own script finds the same data whichever produced the .rrd. Every multi-series entity holds one row per
sample with one scalar per series (rerun draws them as separate lines with these names).
"""
from dataclasses import dataclass

APPLICATION_ID = 'bearing_twin'
TIMELINE = 'twin_time'          # header stamps of the twin's messages (data time, not arrival time)
# Stamps from a wall clock (a live twin) are logged as timestamps; stamps counted from zero (a bag from
# `simulate` or `import`) as durations, so the time panel reads 12.3 s instead of 1970-01-01.
WALL_CLOCK_FROM_NS = 10 ** 18   # 2001-09-09: earlier stamps are taken as counted from the start


@dataclass(frozen=True)
class Series:
    path: str
    fields: tuple        # message fields, one scalar per row each
    names: tuple         # legend names
    unit: str            # the unit shown: the SI value times ``scale``
    colors: tuple
    scale: float = 1.0
    decimated_hz: float = None   # rate of the whole-run series (rates.py); None: full rate only
    full_rate: bool = True       # with decimated_hz: also the full rate in bursts and the recent window

    @property
    def decimated_path(self) -> str:
        return self.path + DECIMATED_SUFFIX


DECIMATED_SUFFIX = '_decimated'   # the whole run, anti-alias filtered and decimated (rates.py)

_BLUE, _ORANGE, _GREEN = (31, 119, 180), (255, 127, 14), (44, 160, 44)
_RED, _PURPLE = (214, 39, 40), (148, 103, 189)

# vibration: 50 kHz in full for the recent window and in bursts; for the whole run 5 kHz for the
# acceleration (97 % of the twin's acceleration power lies below its 2 kHz pass band) and 2.5 kHz for
# the displacement (99.8 % below 1 kHz), shown in um (a few um peak)
ACCEL = Series('twin/accel', ('accel_x', 'accel_y'), ('x', 'y'), 'm/s²', (_BLUE, _ORANGE),
               decimated_hz=5000.0)
DISP = Series('twin/disp', ('disp_x', 'disp_y'), ('x', 'y'), 'µm', (_BLUE, _ORANGE), scale=1e6,
              decimated_hz=2500.0)
# speed and torques are looked at over 10 s: 500 Hz is 5000 points there, the full rate is not kept
SPEED = Series('twin/speed', ('speed',), ('shaft speed',), 'rad/s', (_BLUE,), decimated_hz=500.0,
               full_rate=False)
SPEED_MEAN = Series('twin/speed_mean', ('speed_mean',), ('shaft speed, chunk mean',), 'rad/s', (_PURPLE,))
# the motor's torque (tens of mN m), the load and the bearing's friction (about 0.5 mN m): own axes each
TORQUE = Series('twin/torque_em', ('torque_em',), ('electromagnetic',), 'N m', (_BLUE,), decimated_hz=500.0,
                full_rate=False)
LOAD = Series('twin/torque_load', ('torque_load',), ('load',), 'N m', (_ORANGE,), decimated_hz=500.0,
              full_rate=False)
FRICTION = Series('twin/friction_torque', ('torque_friction',), ('bearing friction',), 'mN m', (_GREEN,),
                  scale=1e3, decimated_hz=500.0, full_rate=False)
# phase currents are looked at over 0.2 s (ten supply cycles): 1 kHz keeps the 7th harmonic (350 Hz)
CURRENT = Series('twin/current', ('current_a', 'current_b', 'current_c'), ('a', 'b', 'c'), 'A',
                 (_RED, _GREEN, _BLUE), decimated_hz=1000.0)
VIBRATION_SERIES = (ACCEL, DISP)
SIGNALS_SERIES = (SPEED, TORQUE, LOAD, FRICTION, CURRENT)
ALL_SERIES = (ACCEL, DISP, SPEED, SPEED_MEAN, TORQUE, LOAD, FRICTION, CURRENT)

# The bar chart's legend names each entity by its full path: the spectrum and the markers sit at the
# root, so the legend reads /spectrum, /BPFO, /BPFI, /2xBSF, /FTF.
SPECTRUM = 'spectrum'                     # BarChart: amplitude over its median, over frequency (Hz)
SPECTRUM_UNIT = '× median'                # the shown amplitude: squared-envelope amplitude / its median
VERDICTS = 'analysis/verdicts'            # TextLog, level from the DiagnosticStatus level
CONFIDENCE = 'analysis/confidence'        # Scalars, 0..1, one row per verdict
HEALTH = 'twin/health'                    # TextLog: the twin's own status when it is not OK

# family -> (label, colour); harmonics of each are drawn in the family's colour
MARKER_FAMILIES = {
    'bpfo': ('BPFO', (255, 127, 14)),
    'bpfi': ('BPFI', (44, 160, 44)),
    '2bsf': ('2xBSF', (214, 39, 40)),
    'ftf': ('FTF', (148, 103, 189)),
}


def marker_path(family: str) -> str:
    return MARKER_FAMILIES[family][0]


MARKER_PATHS = tuple(marker_path(f) for f in MARKER_FAMILIES)
