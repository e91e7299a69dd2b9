"""Section 5: a rectangular inner-race spall gives amplitudes 3-4 times those of a parabolic one.

The paper's Fig. 27 compares its rectangular-spall simulation (s = 1.1 mm, 510 rpm) with the measured
signal and finds the simulated amplitudes three to four times greater, while the parabolic simulation
matched its measurement (Fig. 26). In model form: the ratio of the amplitudes of a rectangular and a
parabolic inner-race spall of the same length, at the same speed, plus the paper's own pair (the
parabolic spall of its Fig. 23 was 3.4 mm long).
"""
import numpy as np

from bearing_twin.model.faults import spall_depth_max

from bearing_twin.reproduce import plotting
from bearing_twin.reproduce.runs import Item, fault_override, mean_shaft_hz, per_period_peaks, simulate

SPEED_RPM = 510.0
CASES = (('rectangular', 1.1), ('parabolic', 1.1), ('parabolic', 3.4))
PAPER_RATIO = (3.0, 4.0)


def run(ctx):
    runs, values = {}, {}
    for shape, length in CASES:
        twin, sig = simulate(ctx, [fault_override('inner_race', shape, length),
                                   f'operating.speed_setpoint_rpm={SPEED_RPM}'], ctx.durations.ratio_s)
        fs = twin.sample_rate_hz
        name = f'{shape} {length:g} mm'
        runs[name] = sig
        # the inner-race spall meets the load zone once per revolution: one impact train per revolution
        shaft = mean_shaft_hz(sig)
        values[name] = {
            'peak_median_m_s2': float(np.median(per_period_peaks(sig['accel_raw_y'], fs, shaft))),
            'sensor_peak_median_m_s2': float(np.median(per_period_peaks(sig['accel_y'], fs, shaft))),
            'rms_m_s2': float(np.std(sig['accel_raw_y'])),
        }
    rect, par, par_paper = (values[f'{s} {length:g} mm']['peak_median_m_s2'] for s, length in CASES)
    values['ratio_same_length'] = rect / par
    values['ratio_paper_pair'] = rect / par_paper
    values['ratio_same_length_sensor'] = (values['rectangular 1.1 mm']['sensor_peak_median_m_s2']
                                          / values['parabolic 1.1 mm']['sensor_peak_median_m_s2'])
    values['ratio_same_length_rms'] = (values['rectangular 1.1 mm']['rms_m_s2']
                                       / values['parabolic 1.1 mm']['rms_m_s2'])
    depth = spall_depth_max(CASES[0][1] * 1e-3, twin.geometry.element_diameter_m)
    values['depth_um'] = depth * 1e6
    values['parabolic_edge_slope'] = 4 * depth / (CASES[0][1] * 1e-3)
    fig_name = _plot(ctx, runs, fs, mean_shaft_hz(runs['rectangular 1.1 mm']))
    return Item(
        key='inner_race_ratio', title='Section 5: rectangular vs parabolic inner-race spall amplitude',
        paper='The rectangular inner-race spall (s = 1.1 mm, 510 rpm) gives simulated amplitudes three to '
              'four times those measured; the parabolic spall\'s simulation matched its measurement. Read '
              'as a model ratio: rectangular / parabolic = 3-4.',
        model=f'Median peak outer-ring acceleration per revolution, 510 rpm, '
              f'{ctx.durations.ratio_s:g} s each: '
              f'rectangular 1.1 mm {rect:.3f} m/s^2, parabolic 1.1 mm {par:.3f} m/s^2, parabolic 3.4 mm '
              f'{par_paper:.3f} m/s^2. Ratio rectangular / parabolic, same length: '
              f'{values["ratio_same_length"]:.3f} (sensor signal {values["ratio_same_length_sensor"]:.3f}, '
              f'RMS {values["ratio_same_length_rms"]:.3f}); against the paper\'s 3.4 mm parabolic spall: '
              f'{values["ratio_paper_pair"]:.3f}.',
        comment='The model does not give 3-4x; its rectangular spall is only slightly stronger. The paper\'s '
                'factor compares a simulation with a measurement, not two simulations, and its rectangular '
                'model let the ball fall to the full depth at once. Here, as for the outer race (Figs '
                '12-14), the Eq. (49) depth unloads the ball within the first few per cent of its length '
                f'for any profile (h = {depth * 1e6:.0f} um against about 1 um of contact compression), so '
                'the shapes differ only at the edges: the rectangular edge is a step, the parabolic edge '
                f'a slope of 4h/s = {values["parabolic_edge_slope"]:.2f}. That the measured '
                'rectangular spall rang 3-4x '
                'less than its simulation suggests the real ball does not follow the sharp edge; a ball '
                'of finite size rolling over the edge (not modelled) would make the shapes closer still.',
        agrees='no', figures=[fig_name], values=values)


def _plot(ctx, runs, fs, shaft_hz):
    n = int(round(2 * fs / shaft_hz))          # two revolutions, as in the paper's Figs 26-27
    fig, (a, b) = plotting.figure(2, 1, size=(8.0, 6.0))
    styles = {'rectangular 1.1 mm': ('C3', '-'), 'parabolic 1.1 mm': ('C0', '--'),
              'parabolic 3.4 mm': ('C2', ':')}
    first = runs['rectangular 1.1 mm']
    t0 = first['t'][0]
    for name in ('rectangular 1.1 mm', 'parabolic 1.1 mm'):
        color, style = styles[name]
        a.plot(runs[name]['t'][:n] - t0, runs[name]['accel_raw_y'][:n], style, color=color, lw=0.7,
               label=name)
    a.set_title('Section 5 (model): inner-race spalls at 510 rpm, two revolutions', fontsize=10)
    a.set_xlabel('time (s)')
    i0 = int(np.argmax(np.abs(first['accel_raw_y'][:n])))
    sl = slice(max(0, i0 - int(0.004 * fs)), i0 + int(0.012 * fs))
    for name, sig in runs.items():
        color, style = styles[name]
        b.plot((sig['t'][sl] - t0) * 1e3, sig['accel_raw_y'][sl], style, color=color, lw=1, label=name)
    b.set_title('the strongest impact of the rectangular spall, zoomed', fontsize=10)
    b.set_xlabel('time (ms)')
    for ax in (a, b):
        ax.set_ylabel('ring y accel. (m/s^2)')
        ax.legend(fontsize=8)
    return plotting.save(fig, ctx, 'sec5_inner_race_shapes.png')
