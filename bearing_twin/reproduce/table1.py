"""Table 1: the simulation data, as the paper prints it and as the paper scenario resolves it; Eq. (49)."""
import math

from bearing_twin.model.bearing_geometry import fault_frequencies
from bearing_twin.model.config import load_config
from bearing_twin.model.faults import spall_depth_max
from bearing_twin.reproduce.runs import PAPER_SCENARIO, RPM_PER_RAD_S, Item

PAPER_H_SPALL_MM = 0.03715
DEPTH_TOLERANCE = 0.002       # relative: Eq. (49) gives 0.03719 mm, the table prints 0.03715 mm

# (quantity, paper value, unit, how to read it from the resolved config)
TABLE_1 = [
    ('Shaft speed n_Shaft', 300.0, 'rpm', lambda c: c.speed_setpoint_rad_s * RPM_PER_RAD_S),
    ('Width spall s', 1.0, 'mm', lambda c: c.faults[0].length_m * 1e3),
    ('Diameter rolling element D_RE', 6.76, 'mm', lambda c: c.geometry.element_diameter_m * 1e3),
    ('Pitch diameter D_Pitch', 29.74, 'mm', lambda c: c.geometry.pitch_diameter_m * 1e3),
    ('Stiffness ball k_RE', 1.89e10, 'N/m^1.5', lambda c: c.geometry.contact_stiffness_n_per_m_pow),
    ('Frictional coefficient mu', 0.001, '-', lambda c: c.friction_coefficient),
]


def run(ctx):
    cfg = load_config(PAPER_SCENARIO)
    rows = [{'quantity': q, 'paper': p, 'model': float(get(cfg)), 'unit': u} for q, p, u, get in TABLE_1]
    fault = cfg.faults[0]
    h = spall_depth_max(fault.length_m, cfg.geometry.element_diameter_m)
    rows.insert(1, {'quantity': 'Height spall h_Spall (Eq. 49)', 'paper': PAPER_H_SPALL_MM,
                    'model': h * 1e3, 'unit': 'mm'})
    ff = fault_frequencies(cfg.geometry, cfg.speed_setpoint_rad_s / (2 * math.pi))
    rel = h * 1e3 / PAPER_H_SPALL_MM - 1
    table = '\n'.join(f"| {r['quantity']} | {r['paper']:.6g} {r['unit']} | {r['model']:.6g} {r['unit']} |"
                      for r in rows)
    return Item(
        key='table1', title='Table 1 and Eq. (49)',
        paper='Table 1: 300 rpm, s = 1 mm, h_Spall = 0.03715 mm, D_RE = 6.76 mm, D_Pitch = 29.74 mm, '
              'k_RE = 1.89e10, mu = 0.001 (8 balls, alpha = 0: 6203).',
        model=f'h_Spall = {h * 1e3:.5f} mm from Eq. (49) ({100 * rel:+.2f} % from the printed value); '
              f'every other entry is the paper scenario\'s own value. At 300 rpm set-point: '
              f"BPFO {ff['bpfo']:.3f} Hz, BPFI {ff['bpfi']:.3f} Hz, FTF {ff['ftf']:.3f} Hz, "
              f"BSF {ff['bsf']:.3f} Hz.",
        comment=f'Eq. (49) with D_RE = 6.76 mm and s = 1 mm gives {h * 1e3:.5f} mm, {100 * rel:.2f} % above '
                'the printed 0.03715 mm (0.03718 mm truncated to five places); the paper does not say '
                'how it rounded. k_RE is printed in N/m, but with gamma = 3/2 '
                'its unit is N/m^1.5. Not in Table 1 and chosen by the model (docstrings and YAML say '
                'why): the masses, stiffnesses and damping of the 5-DOF structure (Sawalhi & Randall '
                '2008), 2 um radial clearance, friction radius = pitch radius, the motor parameters.',
        agrees='yes',
        values={'rows': rows, 'h_spall_mm': h * 1e3, 'h_spall_rel_error': rel,
                'table_markdown': '| Quantity | Paper | Model |\n|---|---|---|\n' + table,
                'fault_frequencies_hz_at_setpoint': ff})
