"""The screen a first-time user sees: time series on top, envelope spectrum below, verdicts beside.

Vibration and phase currents show the last 0.2 s before the time cursor (a few fault impacts, ten
supply cycles), speed and torques the last 10 s. The fast plots show the full-rate series and, paler,
the decimated one of the whole run (bearing_twin.viz.rates); the slow ones only the decimated one. The
electromagnetic torque, the load and the bearing's friction (a hundred times smaller) have a plot each.
The spectrum view shows the latest spectrum at the cursor, in multiples of its median, with the
fault-frequency markers (legend: BPFO, BPFI, 2xBSF, FTF; harmonics in the same colour).
The verdict log takes a third of the width and shows the level and the line itself, which
verdicts.verdict_text keeps short enough to be read whole there (about 60 characters at 1920 px).
"""
import rerun.blueprint as rrb

from bearing_twin.viz import entities as E

FAST_WINDOW_S = 0.2
SLOW_WINDOW_S = 10.0
# screen shares: signals and spectrum | verdicts, and the verdict log over the confidence trace
COLUMN_SHARES = [2, 1]
LOG_ROW_SHARES = [3, 1]
# level and line only: no entity path (the line says what it is) and no time column (the viewer sizes
# it from the first rows and cut wall-clock stamps to '21:11:4...'; the row at the time cursor is
# highlighted, and the confidence trace below has the time axis)
VERDICT_COLUMNS = ['loglevel', 'body']
# the longest verdict line (verdicts.verdict_text) the verdict panel shows whole at 1920 x 1080
# (docs/figures/rerun_first_screen.png: 'outer_race fault, confidence 0.99, 1499 rpm' uses about half of it)
VERDICT_LINE_CHARS = 60


def _window(seconds):
    return rrb.VisibleTimeRange(E.TIMELINE,
                                start=rrb.TimeRangeBoundary.cursor_relative(seconds=-seconds),
                                end=rrb.TimeRangeBoundary.cursor_relative())


def title(series, what) -> str:
    return f'{what} ({series.unit})'


def _series_view(series, what, seconds, extra=()):
    paths = []
    for s in (series, *extra):
        paths += [s.decimated_path] if s.decimated_hz else []
        paths += [s.path] if s.full_rate or not s.decimated_hz else []
    return rrb.TimeSeriesView(origin='/', contents=paths, name=title(series, what),
                              time_ranges=_window(seconds))


def blueprint() -> rrb.Blueprint:
    signals = rrb.Vertical(
        rrb.Horizontal(_series_view(E.ACCEL, 'outer-ring acceleration', FAST_WINDOW_S),
                       _series_view(E.DISP, 'outer-ring displacement', FAST_WINDOW_S)),
        rrb.Horizontal(_series_view(E.SPEED, 'shaft speed', SLOW_WINDOW_S, extra=(E.SPEED_MEAN,)),
                       _series_view(E.TORQUE, 'motor torque', SLOW_WINDOW_S),
                       _series_view(E.LOAD, 'load', SLOW_WINDOW_S),
                       _series_view(E.FRICTION, 'bearing friction', SLOW_WINDOW_S),
                       _series_view(E.CURRENT, 'phase currents', FAST_WINDOW_S)),
        row_shares=[3, 2])
    spectrum = rrb.BarChartView(origin='/', contents=[E.SPECTRUM, *E.MARKER_PATHS],
                                name=f'envelope spectrum ({E.SPECTRUM_UNIT}) over frequency (Hz), '
                                     'fault frequencies f, 2f, 3f',
                                plot_legend=rrb.Corner2D.RightTop)
    log = rrb.Vertical(
        rrb.TextLogView(origin='/', contents=[E.VERDICTS, E.HEALTH], name='verdicts',
                        columns=rrb.TextLogColumns(
                            # an empty list means the default (the active timeline): hidden explicitly
                            timeline_columns=[rrb.encodings.TimelineColumn(E.TIMELINE, visible=False)],
                            text_log_columns=VERDICT_COLUMNS)),
        rrb.TimeSeriesView(origin='/', contents=[E.CONFIDENCE], name='verdict confidence (0 to 1)',
                           axis_y=rrb.ScalarAxis(range=(0.0, 1.05))),
        row_shares=LOG_ROW_SHARES)
    return rrb.Blueprint(
        rrb.Horizontal(rrb.Vertical(signals, spectrum, row_shares=[3, 2]), log, column_shares=COLUMN_SHARES),
        # the time panel stays open: it is how one scrubs back to an impact or a verdict
        rrb.BlueprintPanel(state='collapsed'), rrb.SelectionPanel(state='collapsed'),
        rrb.TimePanel(state='expanded'))
