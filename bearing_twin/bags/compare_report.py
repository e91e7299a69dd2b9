"""The Markdown report and PNG plots of `bearing-twin compare`."""
import json
from pathlib import Path

import numpy as np

PLOT_REVOLUTIONS = 3
FAMILY_KEYS = {'outer_race': 'bpfo', 'inner_race': 'bpfi', 'rolling_element': 'bsf'}


def _plots(out, sides, ff):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    for ax, s in zip(axes, sides):
        n = min(s.signal.size, int(PLOT_REVOLUTIONS / s.shaft_hz * s.fs_hz))
        ax.plot(np.arange(n) / s.fs_hz, s.signal[:n], lw=0.5)
        ax.set_ylabel(f'{s.name}\naccel (m/s$^2$)')
    axes[-1].set_xlabel('time (s)')
    fig.tight_layout()
    fig.savefig(out / 'signals.png', dpi=100)
    plt.close(fig)
    from bearing_twin.calibration.features import psd
    fig, ax = plt.subplots(figsize=(9, 4))
    for s in sides:
        f, p = psd(s.signal, s.fs_hz)
        m = f > 0
        ax.semilogy(f[m], p[m], lw=0.5, label=s.name)
    ax.set_xlim(0, 0.5 * min(s.fs_hz for s in sides))
    ax.set_xlabel('frequency (Hz)')
    ax.set_ylabel('PSD ((m/s$^2$)$^2$/Hz)')
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / 'spectra.png', dpi=100)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(9, 4))
    top = min(10 * ff['bpfi'], min(s.diagnosis.spectrum[0][-1] for s in sides))
    for s in sides:
        f, a = s.diagnosis.spectrum
        m = f <= top
        ax.plot(f[m], a[m] / max(a[m].max(), 1e-30), lw=0.6, label=s.name)
    ax.set_xlabel('frequency (Hz)')
    ax.set_ylabel('SES (normalised)')
    ax.legend(loc='upper right', fontsize=7)
    fig.tight_layout()
    fig.savefig(out / 'envelope_spectra_overlaid.png', dpi=100)
    plt.close(fig)
    fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    for ax, s in zip(axes, sides):
        f, a = s.diagnosis.spectrum
        m = f <= top
        ax.plot(f[m], a[m], lw=0.6)
        for name, color in (('bpfo', 'C1'), ('bpfi', 'C2')):
            for k in range(1, 4):
                ax.axvline(k * ff[name], color=color, ls='--', lw=0.6, label=name.upper() if k == 1 else None)
        ax.axvline(2 * ff['bsf'], color='C3', ls='--', lw=0.6, label='2 BSF')
        ax.set_ylabel(f'{s.name}\nSES')
        ax.legend(loc='upper right', fontsize=7)
    axes[-1].set_xlabel('frequency (Hz)')
    fig.tight_layout()
    fig.savefig(out / 'envelope_spectra.png', dpi=100)
    plt.close(fig)


def write_report(out: Path, result: dict, sides) -> list:
    out.mkdir(parents=True, exist_ok=True)
    _plots(out, sides, result['fault_frequencies_hz'])
    r, t = result['recorded'], result['twin']
    rows = [('verdict', r['verdict'], t['verdict']),
            ('shaft speed (rpm)', f'{r["shaft_hz"] * 60:.1f}', f'{t["shaft_hz"] * 60:.1f}'),
            ('RMS (m/s^2)', f'{r["rms_m_s2"]:.4g}', f'{t["rms_m_s2"]:.4g}'),
            ('kurtosis', f'{r["kurtosis"]:.3g}', f'{t["kurtosis"]:.3g}'),
            ('crest factor', f'{r["crest_factor"]:.3g}', f'{t["crest_factor"]:.3g}')]
    for fam in FAMILY_KEYS:
        hr, ht = result['fault_line_db_recorded'].get(fam), result['fault_line_db_twin'].get(fam)
        rows.append((f'{fam} line over floor (dB)', '-' if hr is None else f'{hr:.1f}',
                     '-' if ht is None else f'{ht:.1f}'))
    for fam in FAMILY_KEYS:
        rows.append((f'{fam} line (Hz)', f'{r["lines_hz"][fam]:.2f}' if fam in r['lines_hz'] else '-',
                     f'{t["lines_hz"][fam]:.2f}' if fam in t['lines_hz'] else '-'))
    md = [f'# Recorded vs twin: {Path(r["file"]).name}', '',
          f'Twin driven at {t["drive"]["speed"]}'
          + (f', load {t["drive"]["load_torque_n_m"]:.3g} N m' if 'load_torque_n_m' in t['drive'] else '')
          + f'; {r["duration_s"]:.2f} s recorded at {r["fs_hz"]:g} Hz, {t["duration_s"]:.2f} s twin at '
          f'{t["fs_hz"]:g} Hz.', '', '| | recorded | twin |', '|---|---|---|']
    md += [f'| {a} | {b} | {c} |' for a, b, c in rows]
    lines = result['line_frequency_difference_percent']
    md += ['', 'Line frequency difference: ' + (', '.join(
        f'{k} {v:.2f} %' for k, v in lines.items()) or 'no line in both'),
        'Envelope-spectrum similarity (cosine, 1 = same shape): '
        f'{result["envelope_spectrum_similarity"]:.3f}',
        f'RMS difference (twin - recorded): {result["rms_db_difference"]:+.2f} dB; 1/3-octave bands within '
        f'+-3 dB: {result["band_levels_within_3db_fraction"] * 100:.0f} %', '',
        '| band (Hz) | recorded (dB) | twin (dB) |', '|---|---|---|']
    b = result['band_levels']
    md += [f'| {c:g} | {lr:.1f} | {lt:.1f} |' for c, lr, lt in
           zip(b['band_centres_hz'], b['band_levels_recorded_db'], b['band_levels_twin_db'])]
    md += ['', '![signals](signals.png)', '', '![spectra](spectra.png)', '',
           '![envelope spectra](envelope_spectra.png)', '',
           '![envelope spectra overlaid](envelope_spectra_overlaid.png)', '']
    (out / 'report.md').write_text('\n'.join(md), encoding='utf-8')
    (out / 'compare.json').write_text(json.dumps(result, indent=2, default=float), encoding='utf-8')
    return [str(out / n) for n in ('report.md', 'compare.json', 'signals.png', 'spectra.png',
                                   'envelope_spectra.png', 'envelope_spectra_overlaid.png')]
