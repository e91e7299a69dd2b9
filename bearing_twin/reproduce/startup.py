"""Fig. 17: shaft speed during a no-load start-up, healthy bearing vs parabolic outer-race spall.

The inverter ramps the supply at 50 Hz/s from standstill to the Table 1 set-point (300 rpm, 10 Hz).
The paper reports about 0.036 N m of average additional friction torque for this case; the model's
Eq. (45) friction with mu = 0.001 is far smaller (docs/model.md), so a third run imposes the paper's figure
(the spalled bearing with mu raised until its friction is 0.036 N m above the healthy one) to show the
lag that friction would cause, and to check it against the torque balance.
"""
import numpy as np

from bearing_twin.model.motor import steady_speed
from bearing_twin.reproduce import plotting
from bearing_twin.reproduce.runs import (HEALTHY, RPM_PER_RAD_S, Item, fault_override, simulate)

PAPER_EXTRA_FRICTION_N_M = 0.036
STEADY_AFTER_S = 0.5          # the 0.2 s ramp and the slip transient are over by then
START = 'operating.initial_speed_rpm=0'
SPALL = fault_override('outer_race', 'parabolic', 1.0)


def run(ctx):
    dur = ctx.durations.startup_s
    twin, healthy = simulate(ctx, [HEALTHY, START], dur, settle_s=0)
    _, faulty = simulate(ctx, [SPALL, START], dur, settle_s=0)
    steady = healthy['t'] >= STEADY_AFTER_S
    fric_h = float(np.mean(healthy['torque_friction'][steady]))
    fric_f = float(np.mean(faulty['torque_friction'][steady]))
    mu = twin.config_obj.friction_coefficient
    mu_paper = mu * (1 + PAPER_EXTRA_FRICTION_N_M / fric_f)
    _, paper = simulate(ctx, [SPALL, START, f'simulation.friction_coefficient={mu_paper:.6g}'], dur,
                        settle_s=0)
    fric_p = float(np.mean(paper['torque_friction'][steady]))
    motor = twin.config_obj.motor
    f_set = twin.config_obj.speed_setpoint_rad_s * motor.pole_pairs / (2 * np.pi)

    def lag(sig, fric):
        measured = float(np.mean(healthy['speed'][steady] - sig['speed'][steady])) * RPM_PER_RAD_S
        predicted = (steady_speed(motor, f_set, 0.0, fric_h) - steady_speed(motor, f_set, 0.0, fric)) \
            * RPM_PER_RAD_S
        after = healthy['t'] >= 0.05
        behind = float(np.mean(sig['speed'][after] < healthy['speed'][after]))
        return {'steady_lag_rpm': measured, 'predicted_lag_rpm': predicted, 'fraction_behind': behind,
                't95_s': _t95(sig, twin.config_obj.speed_setpoint_rad_s)}

    values = {
        'friction_healthy_n_m': fric_h, 'friction_spall_n_m': fric_f,
        'additional_friction_n_m': fric_f - fric_h,
        'additional_friction_whole_run_n_m': float(np.mean(faulty['torque_friction'])
                                                   - np.mean(healthy['torque_friction'])),
        'spall': lag(faulty, fric_f), 'paper_friction': lag(paper, fric_p),
        'paper_friction_mu': mu_paper, 'paper_friction_added_n_m': fric_p - fric_h,
        't95_healthy_s': _t95(healthy, twin.config_obj.speed_setpoint_rad_s),
    }
    s, pf = values['spall'], values['paper_friction']
    fig_name = _plot(ctx, healthy, faulty, paper, mu_paper)
    return Item(
        key='startup', title='Fig. 17: no-load start-up, healthy vs faulty bearing',
        paper='With the parabolic spall (Table 1) the shaft speed lags the healthy one during a no-load '
              'start-up; the average additional friction torque is about 0.036 N m.',
        model=f'Additional friction torque (spall - healthy, steady part): '
              f'{values["additional_friction_n_m"]:.3g} '
              f'N m (healthy {fric_h:.3g} N m, Eq. 45 with mu = {mu:g}). Steady speed lag '
              f'{s["steady_lag_rpm"]:.4f} rpm (torque balance predicts {s["predicted_lag_rpm"]:.4f} rpm); '
              f'95 % of the set-point reached at {s["t95_s"]:.4f} s vs {values["t95_healthy_s"]:.4f} s. '
              f'With the paper\'s 0.036 N m imposed (mu = {mu_paper:.3g}, measured '
              f'+{values["paper_friction_added_n_m"]:.4f} N m): lag '
              f'{pf["steady_lag_rpm"]:.2f} rpm '
              f'(predicted {pf["predicted_lag_rpm"]:.2f} rpm), behind the healthy run in '
              f'{100 * pf["fraction_behind"]:.1f} % of the samples after 50 ms, 95 % reached at '
              f'{pf["t95_s"]:.4f} s.',
        comment='The model does not reproduce the 0.036 N m. Eq. (45) gives mu r sum(F_N) = 0.001 x '
                '14.9 mm x (about 34 N, the shaft\'s weight shared by the loaded balls) = 5e-4 N m for the '
                'whole bearing, and a spall cannot add 70 times that: it changes how the weight is shared '
                'between the balls and the shaft support spring (in parallel with the balls, Sawalhi & '
                'Randall), not how much weight there is, so the mean contact force moves by a few per cent '
                'of the healthy value, either way. The model\'s faulty start-up is therefore '
                'indistinguishable from the healthy one (a lag of thousandths of an rpm, which the torque '
                'balance predicts from that tiny friction difference). The '
                'mechanism itself works: with the paper\'s figure imposed the start-up lags by what the '
                'torque balance predicts. The paper\'s value would need about 36 N m of mu-weighted '
                'contact load, i.e. a much larger load, friction radius or mu (docs/model.md).',
        agrees='no', figures=[fig_name], values=values)


def _t95(sig, setpoint):
    above = np.flatnonzero(sig['speed'] >= 0.95 * setpoint)
    return float(sig['t'][above[0]]) if above.size else float('nan')


def _plot(ctx, healthy, faulty, paper, mu_paper):
    fig, (a, b) = plotting.figure(2, 1, size=(8.0, 6.0), sharex=True)
    for sig, label, style in ((healthy, 'healthy bearing', '-'), (faulty, 'parabolic spall (model)', '--'),
                              (paper, f'spall + 0.036 N m (paper, mu = {mu_paper:.3g})', ':')):
        a.plot(*plotting.decimate_for_plot(sig['t'], sig['speed'] * RPM_PER_RAD_S), style, label=label)
    a.set_ylabel('shaft speed (rpm)')
    a.set_title('Fig. 17 (model): no-load start-up to 300 rpm, Table 1', fontsize=10)
    a.legend(fontsize=8)
    for sig, label, style in ((faulty, 'parabolic spall (model)', '--'),
                              (paper, 'spall + 0.036 N m (paper)', ':')):
        b.plot(*plotting.decimate_for_plot(sig['t'], (healthy['speed'] - sig['speed']) * RPM_PER_RAD_S),
               style, label=label)
    b.set_ylabel('healthy - faulty (rpm)')
    b.set_xlabel('time (s)')
    b.legend(fontsize=8)
    return plotting.save(fig, ctx, 'fig17_startup.png')
