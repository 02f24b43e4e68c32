"""persuade from Python: recording stores, gaze files, fixations, ROI measures,
statistics and meshes (docs/python.md).

Every function is the C++ routine the command line runs, with the same
parameters and defaults; bad input raises persuade.InputError (also a
ValueError) and run failures persuade.RunError (also a RuntimeError), each
carrying the one-line message the CLI prints after "persuade: ".
"""

from . import _persuade
from ._persuade import (
    Error,
    InputError,
    RunError,
    __version__,
    estimate_sample_interval_us,
    one_sample_t_test,
    paired_t_test,
    read_mesh,
    saliency,
    two_sample_t_test,
    write_mesh,
)

__all__ = [
    "Columns", "Error", "InputError", "RunError", "Store", "__version__", "anova",
    "detect_fixations", "estimate_sample_interval_us", "filter_mesh", "gaussian_filter",
    "one_sample_t_test", "paired_t_test", "parse_gaze", "persuasion_filter", "read_gaze",
    "read_mesh", "saliency", "store_trial_metrics", "trial_metrics", "two_sample_t_test",
    "write_mesh",
]


def _pandas():
    try:
        import pandas
    except ImportError as error:  # pragma: no cover - depends on the machine
        raise ImportError("to_pandas() needs pandas (Debian: apt-get install python3-pandas)") from error
    return pandas


class Columns(dict):
    """Named columns of equal length (NumPy arrays) plus scalar details.

    Columns are reached as items or attributes (``gaze["x"]``, ``gaze.x``);
    ``to_pandas()`` gives a DataFrame of the array columns.
    """

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def arrays(self):
        """The entries that are per-row arrays (what to_pandas() keeps)."""
        import numpy
        columns = [v for v in self.values() if isinstance(v, numpy.ndarray) and v.ndim == 1]
        n = len(columns[0]) if columns else 0  # the first column sets the row count
        return {k: v for k, v in self.items()
                if isinstance(v, numpy.ndarray) and v.ndim == 1 and len(v) == n}

    def to_pandas(self):
        return _pandas().DataFrame(self.arrays())


class Records(list):
    """A list of dicts (one per row) with ``to_pandas()``."""

    def to_pandas(self):
        return _pandas().DataFrame(list(self))


def _gaze_arrays(gaze):
    """time_us, x, y, valid and the declared interval of a gaze mapping."""
    if not hasattr(gaze, "__getitem__") or isinstance(gaze, (str, bytes)):
        raise InputError("gaze: expected the columns read_gaze or Store.gaze returns "
                         "(time_us, x, y[, valid])")
    try:
        time_us, x, y = gaze["time_us"], gaze["x"], gaze["y"]
    except (KeyError, IndexError, TypeError):
        raise InputError("gaze: needs columns time_us, x and y") from None
    valid = gaze["valid"] if "valid" in gaze else None
    declared = gaze["declared_interval_us"] if "declared_interval_us" in gaze else 0.0
    return time_us, x, y, valid, declared


def read_gaze(path, format="auto", columns="", eye="auto"):
    """Reads a gaze file as `persuade fixations` does (tsv, csv, EyeLink asc).

    Returns Columns time_us, x, y, pupil, valid, and declared_interval_us,
    format, eye, screen ((width, height) or None), messages [(time_us,
    text)], events [(kind, eye, start_us, end_us)] (EyeLink's own events).
    """
    return Columns(_persuade.read_gaze(str(path), format, columns, eye))


def parse_gaze(text, name="<text>", format="tsv", columns="", eye="auto"):
    """read_gaze on text in memory; `name` stands for the file in messages."""
    return Columns(_persuade.parse_gaze(text, name, format, columns, eye))


def detect_fixations(gaze, display="", detector="paper", velocity=15.0, merge_px=15.0,
                     min_ms=133.0, max_gap_factor=1.5, smooth_ms=20.0, dispersion_deg=1.0,
                     first_sample_merge=False, spike_ms=20.0, labels=False):
    """Fixations of a gaze recording, with `persuade fixations`' options.

    display is a DisplayGeometry spec as --display (empty: the paper's
    display). Returns Columns onset_us, offset_us, duration_ms, x, y,
    first_sample, sample_count and sample_interval_us; with labels=True also
    sample_class and sample_fixation (one per input sample).
    """
    time_us, x, y, valid, declared = _gaze_arrays(gaze)
    return Columns(_persuade.detect_fixations(
        time_us, x, y, valid, declared, display, detector, velocity, merge_px, min_ms,
        max_gap_factor, smooth_ms, dispersion_deg, first_sample_merge, spike_ms, labels))


def trial_metrics(gaze, fixations, onset_us, offset_us, roi, placement, max_track_loss=25.0):
    """ROI measures of one trial (docs/fixations.md, "Trial metrics").

    roi: "mask:FILE.png", "rect:u0,v0,u1,v1", "polygon:...", "circle:u,v,r"
    in stimulus-image px; placement: "LEFT,TOP,WIDTHxHEIGHT[@IMAGE_WxIMAGE_H]"
    in screen px.
    """
    time_us, x, y, valid, _ = _gaze_arrays(gaze)
    if valid is None:
        import numpy
        valid = numpy.isfinite(numpy.asarray(x, dtype=float)) & numpy.isfinite(
            numpy.asarray(y, dtype=float))
    if not isinstance(fixations, dict):
        raise InputError("fixations: expected what detect_fixations returned")
    return _persuade.trial_metrics(time_us, x, y, valid, dict(fixations), onset_us, offset_us,
                                   roi, placement, max_track_loss)


def store_trial_metrics(store, stimuli="", display="", detector="paper", velocity=15.0,
                        merge_px=15.0, min_ms=133.0, max_gap_factor=1.5, smooth_ms=20.0,
                        dispersion_deg=1.0, first_sample_merge=False, spike_ms=20.0,
                        max_track_loss=25.0):
    """Per-trial ROI measures of a store's study, as `persuade analyze STORE`
    computes them for trial_metrics.csv (stimuli: the stimulus folder,
    default 'stimuli' beside the store). Returns Records (to_pandas())."""
    path = store.path if isinstance(store, Store) else str(store)
    return Records(_persuade.store_trial_metrics(
        path, str(stimuli), display, detector, velocity, merge_px, min_ms, max_gap_factor,
        smooth_ms, dispersion_deg, first_sample_merge, spike_ms, max_track_loss))


def _column(data, name, role):
    if not isinstance(name, str):
        raise InputError(f"{role}: expected a column name, got {type(name).__name__}")
    try:
        return data[name]
    except (KeyError, IndexError, TypeError, ValueError):
        columns = list(data.keys()) if hasattr(data, "keys") else []
        raise InputError(f"no column '{name}' (columns: {', '.join(map(str, columns))})") from None


def _names(names, role):
    if names is None:
        return []
    if isinstance(names, str):
        return [n.strip() for n in names.split(",") if n.strip()]
    return list(names)


def anova(data, dv, between=None, within=None, subject=None, ss_type=3):
    """ANOVA of column `dv` of `data` (a pandas DataFrame or a dict of
    columns), as `persuade stats anova --dv DV --between A,B --within C
    --subject S --ss-type N`: between-subjects (Type I, II or III sums of
    squares), repeated-measures or mixed. Returns a dict with the effects
    (source, df, df_error, ss, ms, F, p, partial_eta_sq, generalized_eta_sq
    and, within subjects, gg/hf epsilon and p) like the CLI's --json."""
    between, within = _names(between, "between"), _names(within, "within")
    y = _column(data, dv, "dv")
    factors = lambda names: {n: [str(v) for v in _column(data, n, "factor")] for n in names}
    subjects = None
    if within:
        if subject is None:
            raise InputError("within needs subject (the column identifying subjects)")
        subjects = [str(v) for v in _column(data, subject, "subject")]
    result = _persuade.anova(y, factors(between) or None, factors(within) or None, subjects,
                             ss_type)
    result["dv"] = dv
    result["design"] = ("between" if not within else ("repeated" if not between else "mixed"))
    return result


class Store:
    """A recording store opened read-only (docs/store.md).

    check: "quick" (default, PRAGMA quick_check), "full" or "none".
    """

    def __init__(self, path, check="quick"):
        self._reader = _persuade.StoreReader(str(path), check)

    @property
    def path(self):
        return self._reader.path

    def study(self):
        return self._reader.study()

    def counts(self):
        return self._reader.counts()

    def subjects(self):
        return Records(self._reader.subjects())

    def sessions(self, subject=""):
        return Records(self._reader.sessions(subject))

    def trials(self, all_attempts=False, include_excluded_subjects=False):
        """The complete study trials (one attempt per position, included
        subjects), or every attempt with all_attempts=True."""
        return Records(self._reader.trials(all_attempts, include_excluded_subjects))

    def trial(self, trial_id):
        return self._reader.trial(trial_id)

    def messages(self, session, trial=None):
        return Records(self._reader.messages(session, trial))

    def calibrations(self, session):
        return Records(self._reader.calibrations(session))

    def validations(self, session):
        return Records(self._reader.validations(session))

    def samples(self, session, from_us=None, to_us=None):
        """Every stored field of a session's samples with from_us <= device
        time < to_us: time_us (device), x, y, pupil, flags, index,
        host_time_us, raw_x, raw_y, confidence (the tracker's, 0..1; NaN
        for trackers that report none)."""
        return Columns(self._reader.samples(session, from_us, to_us))

    def gaze(self, session):
        """A session's calibrated gaze (time_us, x, y, pupil, valid) as the
        analysis reads it."""
        return Columns(self._reader.gaze(session))

    def trial_gaze(self, trial_id):
        """The gaze of one trial attempt: its session, onset <= t < offset."""
        return Columns(self._reader.trial_gaze(trial_id))

    def trial_metrics(self, **options):
        """store_trial_metrics(self, **options)."""
        return store_trial_metrics(self, **options)


def filter_mesh(V, F, roi, method="persuasion", map="approx", lambda_plus=0.2, lambda_minus=0.2,
                iterations=5, sigma_c=0.0, sigma_f=0.0, closeness="support",
                gaussian_area="absolute", camera="", force=False, prevent_degenerate=False):
    """`persuade filter` on (V, F): roi is one spec or a list ("sphere:x,y,z,r",
    "vertices:FILE", "circle:u,v,r" / "rect:..." with camera, "@REGION.toml").
    Returns a dict: V (filtered), delta_c, dist (-1 beyond the band),
    involved, region_radius, gaussian_sigma, closeness_scales,
    degenerate_triangles."""
    return _persuade.filter(V, F, roi, method, map, lambda_plus, lambda_minus, iterations,
                            sigma_c, sigma_f, closeness, gaussian_area, camera, force,
                            prevent_degenerate)


def persuasion_filter(V, F, roi, **options):
    """filter_mesh with method="persuasion" (paper eq. 3)."""
    return filter_mesh(V, F, roi, method="persuasion", **options)


def gaussian_filter(V, F, roi, **options):
    """filter_mesh with method="gaussian" (the paper's baseline)."""
    return filter_mesh(V, F, roi, method="gaussian", **options)
