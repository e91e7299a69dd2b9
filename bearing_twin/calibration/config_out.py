"""The calibrated twin as a normal configuration file, with a comment block saying what it was fitted
on and how well; and the optional report (calibration.json, report.md, the fitted spectrum)."""
import json
import math
from pathlib import Path

import numpy as np
import yaml

from bearing_twin.errors import UserError

FIGURE_KEYS = ('rms_db_difference', 'kurtosis_recorded', 'kurtosis_twin', 'crest_factor_recorded',
               'crest_factor_twin', 'band_levels_within_3db_fraction', 'fault_line_db_difference',
               'envelope_spectrum_similarity', 'verdict_recorded', 'verdict_twin')


def _fmt(v):
    if isinstance(v, float):
        return f'{v:.4g}'
    if isinstance(v, dict):
        return '{' + ', '.join(f'{k}: {_fmt(x)}' for k, x in v.items()) + '}'
    return str(v)


def header(cal) -> str:
    lines = ['Twin configuration written by `bearing-twin calibrate`.', 'Fitted on:']
    for r in cal.records:
        lines.append(f'  {r["file"]}: {r["role"]} (analysis: {r["verdict"]}), {r["fs_hz"]:g} Hz, '
                     f'{r["shaft_rpm"]:.1f} rpm' + (f', fault {r["fault"]}' if r['fault'] else ''))
    modes = '' if cal.modes_residual_db is None else f' (the modes alone: {cal.modes_residual_db:.2f} dB)'
    lines.append(f'Spectral residual: {cal.residual_db:.2f} dB RMS over the fitted bins{modes}.')
    lines.append('Fitted parameters (+- factor, 1 sigma, from the Jacobian; fault size from the score):')
    for k, v in cal.parameters.items():
        u = cal.uncertainty.get(k)
        lines.append(f'  {k} = {_fmt(v)}' + (f'  (x/ {u:.3g})' if u and math.isfinite(u) else ''))
    lines.append('The twin driven at the recording\'s speed, against the record:')
    for k in FIGURE_KEYS:
        if k in cal.figures:
            lines.append(f'  {k}: {_fmt(cal.figures[k])}')
    for w in cal.warnings:
        lines.append(f'WARNING: {w}')
    return ''.join(f'# {line}\n' for line in lines)


def write_config(cal, out) -> Path:
    out = Path(out)
    if out.suffix.lower() not in ('.yaml', '.yml'):
        raise UserError(f'--out {out}: the configuration file name must end in .yaml')
    text = header(cal) + yaml.safe_dump(_plain(cal.data), sort_keys=False, width=110)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding='utf-8')
    return out


def _plain(v):
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, (np.floating, float)):
        return float(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    return v


def write_report(cal, out_dir) -> list:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = {'records': cal.records, 'parameters': cal.parameters, 'uncertainty': cal.uncertainty,
               'residual_db': cal.residual_db, 'modes_residual_db': cal.modes_residual_db,
               'warnings': cal.warnings, 'seconds': cal.seconds,
               'figures': {k: v for k, v in cal.figures.items() if k != 'bands'},
               'bands': cal.figures.get('bands')}
    (out / 'calibration.json').write_text(json.dumps(_plain(summary), indent=2), encoding='utf-8')
    files = [out / 'calibration.json']
    sp = cal.spectra
    if sp:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(9, 4))
        if 'bins_hz' in sp:
            ax.semilogx(sp['bins_hz'], sp['recorded_db'], label='recorded')
            ax.semilogx(sp['bins_hz'], sp['model_db'], label='twin through the fitted path + background')
        else:
            ax.semilogx(sp['f'][1:], 10 * np.log10(sp['recorded'][1:]), lw=0.6, label='recorded')
            ax.semilogx(sp['f'][1:], 10 * np.log10(sp['twin'][1:]), lw=0.6, label='calibrated twin')
        ax.set_xlabel('frequency (Hz)')
        ax.set_ylabel('PSD (dB re 1 (m/s$^2$)$^2$/Hz)')
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / 'fit_spectrum.png', dpi=100)
        plt.close(fig)
        files.append(out / 'fit_spectrum.png')
    md = ['# Calibration', '', '```', header(cal).replace('# ', '').rstrip(), '```', '']
    if len(files) > 1:
        md.append('![fitted spectrum](fit_spectrum.png)')
    (out / 'report.md').write_text('\n'.join(md) + '\n', encoding='utf-8')
    return [str(p) for p in [out / 'report.md'] + files]
