"""mft - Mixed Folded Tubes (mft.h) from Python.

A ctypes binding over the shared library that ``make python`` builds from
mft.h and python/mft_py.c (build/libmft.so). Standard library only; results
come back as NumPy arrays when NumPy is installed, as lists otherwise.
Units: mm, N, s; angles in radians (``beta_deg`` in degrees).

    import mft
    model = mft.Model()                      # Table S1 MFT (6 modules)
    h = model.quasistatic(F=1.6, steps=64)   # force ramp 0 -> 1.6 N
    print(h["uz"][-1])                       # end displacement [mm]

Every failure raises :class:`MftError` carrying the library's message and
code; a ramp that stops early keeps its converged records in
``err.history``.
"""

import ctypes
import json
import os
import sys

try:  # optional
    import numpy as _np
except ImportError:  # pragma: no cover - depends on the machine
    _np = None

__all__ = ["MftError", "Model", "History", "State", "CalData", "CalReport", "calibrate", "cft_simulate",
           "load_library", "svg_plot", "FORCE", "DISPLACEMENT", "SPC", "TPC"]

FORCE, DISPLACEMENT = 0, 1
SPC, TPC = 1, 2
_HAND = {"default": 0, "standard": 1, "mirrored": 2, "mirrored_z": 3}
_KIN = {"default": 0, "literal": 1, "free_ends": 2}
_CONTACT_DE = {"default": 0, "off": 1, "on": 2}
_CONFORM = {"default": 0, "faces": 1, "eq15": 2}
_MSG = 512


class MftError(RuntimeError):
    """An mft.h call failed. ``code`` is the library's negative status,
    ``args[0]`` its message; ``history`` holds the records a driver kept
    before it stopped (or None)."""

    def __init__(self, message, code=-1, history=None):
        RuntimeError.__init__(self, message)
        self.code = code
        self.history = history


_lib = None


def load_library(path=None):
    """Load the shared library (once). Looks at ``path``, then $MFT_LIB, then
    build/libmft.so next to this file's parent folder, then this folder."""
    global _lib
    if _lib is not None and path is None:
        return _lib
    here = os.path.dirname(os.path.abspath(__file__))
    name = "mft.dll" if sys.platform == "win32" else ("libmft.dylib" if sys.platform == "darwin" else "libmft.so")
    cands = [path, os.environ.get("MFT_LIB"), os.path.join(here, "..", "build", name), os.path.join(here, name)]
    for c in cands:
        if c and os.path.exists(c):
            _lib = _declare(ctypes.CDLL(os.path.abspath(c)))
            return _lib
    raise MftError("libmft not found: run `make python` (looked in %s)" % ", ".join(c for c in cands if c))


def _declare(L):
    P, I, D, S, Z = ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_char_p, ctypes.c_size_t
    DP, IP = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)
    sig = {
        "mftpy_version": (S, []), "mftpy_result_string": (S, [I]), "mftpy_free": (None, [P]),
        "mftpy_config_new": (P, []), "mftpy_config_set": (I, [P, S, I, D, S, Z]),
        "mftpy_config_set_law": (I, [P, S, I, I, DP, DP, S, Z]),
        "mftpy_model_new": (P, [P, IP, S, Z]), "mftpy_model_get": (D, [P, S]), "mftpy_model_nx": (I, [P, I]),
        "mftpy_model_connector": (I, [P, I]),
        "mftpy_quasistatic": (P, [P, I, I, DP, DP, I, I, D, IP, S, Z]),
        "mftpy_dynamic": (P, [P, D, I, DP, D, D, D, IP, S, Z]),
        "mftpy_hist_columns": (S, [P]), "mftpy_hist_count": (I, [P]), "mftpy_hist_nx": (I, [P]),
        "mftpy_hist_failed_step": (I, [P]), "mftpy_hist_table": (I, [P, DP]), "mftpy_hist_x": (I, [P, I, DP]),
        "mftpy_hist_nodes": (I, [P, P, I, DP]), "mftpy_hist_free": (None, [P]),
        "mftpy_fold_states": (I, [P, DP, IP, S]), "mftpy_stability": (I, [P, I, DP, DP, IP, DP, S, Z]),
        "mftpy_sweep": (P, [P, I, IP, S, Z]), "mftpy_states_count": (I, [P]), "mftpy_states_info": (None, [P, IP]),
        "mftpy_state_get": (I, [P, I, S, IP, DP, DP]), "mftpy_states_hamming": (I, [P, IP, I, IP, S, Z]),
        "mftpy_states_free": (None, [P]),
        "mftpy_cal_parse": (P, [S, Z, IP, S, Z]), "mftpy_cal_load": (P, [S, IP, S, Z]),
        "mftpy_cal_samples": (I, [P]), "mftpy_cal_data_free": (None, [P]),
        "mftpy_cal_run": (P, [P, I, I, I, ctypes.c_uint, I, DP, DP, IP, S, Z]),
        "mftpy_cal_json": (Z, [P, S, Z]), "mftpy_cal_text": (Z, [P, P, S, Z]), "mftpy_cal_s10": (I, [P, DP]),
        "mftpy_cal_predict": (I, [P, P, I, DP, IP]), "mftpy_cal_free": (None, [P]),
        "mftpy_cft_simulate": (I, [I, DP, DP, I, D, I, DP, DP, DP, S, Z]),
    }
    for name, (res, args) in sig.items():
        f = getattr(L, name)
        f.restype, f.argtypes = res, args
    return L


def _dbl(values):
    values = [float(v) for v in values]
    return (ctypes.c_double * max(1, len(values)))(*values)


def _out(a, shape=None):
    """ctypes array -> NumPy array (when available) or list."""
    if _np is not None:
        r = _np.ctypeslib.as_array(a).copy()
        return r.reshape(shape) if shape else r
    r = list(a)
    if shape:
        rows, cols = shape
        return [r[i * cols:(i + 1) * cols] for i in range(rows)]
    return r


def _check(code, msg):
    if code != 0:
        text = msg.value.decode(errors="replace") if msg.value else load_library().mftpy_result_string(code).decode()
        raise MftError(text, code)


def _law(spec):
    """(k, brk) or a single slope -> (nseg, k array, brk array)."""
    if isinstance(spec, (int, float)):
        spec = ([spec], [])
    k, brk = spec
    return len(k), _dbl(k), _dbl(brk)


class Model(object):
    """A structure: ``Model(**config)`` validates the configuration and builds
    the model (mft_model_init). Without arguments: the Table S1 semi-bistable
    MFT with the documented choices.

    Keywords: n_modules, R, l, beta_deg, H, H_factor, eps, end_s (scalars);
    kinematics ('literal' or 'free_ends'), contact_de ('off' or 'on'),
    connector_form ('faces', the default, or 'eq15': Eq. 15 as written);
    connector (list of 'SPC'/'TPC' per interface), hand (list of 'standard',
    'mirrored', 'mirrored_z' per module); circ_law, helic_law (default laws
    for every fold: a slope, or (slopes, breakpoints)); circ, helic (lists of
    laws per fold, None for the default)."""

    def __init__(self, **cfg):
        L = load_library()
        self._lib = L
        msg = ctypes.create_string_buffer(_MSG)
        c = L.mftpy_config_new()
        if not c:
            raise MftError("out of memory", -6)
        try:
            for key, val in cfg.items():
                if key in ("connector", "hand"):
                    for i, v in enumerate(val):
                        if isinstance(v, str):
                            v = {"SPC": SPC, "TPC": TPC}.get(v.upper()) if key == "connector" else _HAND.get(v)
                            if v is None:
                                raise MftError("%s[%d]: unknown value %r" % (key, i, val[i]), -1)
                        _check(L.mftpy_config_set(c, key.encode(), i, float(v), msg, _MSG), msg)
                elif key in ("circ_law", "helic_law"):
                    n, k, b = _law(val)
                    _check(L.mftpy_config_set_law(c, (key[:-4] + "_default").encode(), 0, n, k, b, msg, _MSG), msg)
                elif key in ("circ", "helic"):
                    for i, spec in enumerate(val):
                        if spec is not None:
                            n, k, b = _law(spec)
                            _check(L.mftpy_config_set_law(c, key.encode(), i, n, k, b, msg, _MSG), msg)
                else:
                    if key == "kinematics" and isinstance(val, str):
                        val = _KIN[val]
                    if key == "contact_de" and isinstance(val, str):
                        val = _CONTACT_DE[val]
                    if key == "connector_form" and isinstance(val, str):
                        val = _CONFORM[val]
                    _check(L.mftpy_config_set(c, key.encode(), 0, float(val), msg, _MSG), msg)
            st = ctypes.c_int(0)
            self._h = L.mftpy_model_new(c, ctypes.byref(st), msg, _MSG)
            _check(st.value, msg)
        finally:
            L.mftpy_free(c)

    def __del__(self):
        if getattr(self, "_h", None):
            self._lib.mftpy_free(self._h)
            self._h = None

    def _get(self, key):
        return self._lib.mftpy_model_get(self._h, key.encode())

    N = property(lambda s: int(s._get("N")), doc="number of modules")
    R = property(lambda s: s._get("R"), doc="tube radius [mm]")
    l = property(lambda s: s._get("l"), doc="module length [mm]")
    beta = property(lambda s: s._get("beta"), doc="helical fold inclination [rad]")
    H = property(lambda s: s._get("H"), doc="development height [mm]")
    H1 = property(lambda s: s._get("H1"), doc="element 1 face height [mm]")
    H2 = property(lambda s: s._get("H2"), doc="element 2 face height [mm]")

    @property
    def connectors(self):
        """Connector type of each interface ('SPC' or 'TPC')."""
        return ["SPC" if self._lib.mftpy_model_connector(self._h, j) == SPC else "TPC" for j in range(self.N - 1)]

    def nx(self, control=FORCE):
        """Size of the unknown vector x under force or displacement control."""
        return self._lib.mftpy_model_nx(self._h, control)

    def quasistatic(self, F=None, uz=None, steps=40, Fs=0.0, M=0.0, start=None, stability=False, max_iter=0,
                    tol_res=0.0):
        """Incremental quasi-static ramp (mft_quasistatic) from ``start`` (a
        dict with Fz, Fs, M, uz; default unloaded) to the end load: axial
        force ``F`` [N] (force control) or axial end displacement ``uz``
        [mm] (displacement control), with transverse force Fs [N] and end
        moment M [N mm]. ``stability=True`` classifies every step.
        Returns a :class:`History`; raises MftError if a step fails (the
        converged records are in ``err.history``)."""
        if (F is None) == (uz is None):
            raise MftError("quasistatic: give exactly one of F (force control) or uz (displacement control)", -1)
        control = FORCE if uz is None else DISPLACEMENT
        end = _dbl([F or 0.0, Fs, M, uz or 0.0])
        s = start or {}
        begin = _dbl([s.get("Fz", 0.0), s.get("Fs", 0.0), s.get("M", 0.0), s.get("uz", 0.0)])
        return self._run(lambda st, msg: self._lib.mftpy_quasistatic(
            self._h, control, int(steps), begin, end, 1 if stability else 0, int(max_iter), float(tol_res), st, msg,
            _MSG))

    def dynamic(self, t_end, F, n_out=100, rho_inf=-1.0, mu=0.0, dq_max=0.0, Fs=0.0, M=0.0):
        """Dynamic force ramp from rest (mft_dynamic, generalized-alpha):
        the end load grows linearly to (F, Fs, M) at ``t_end`` [s]; n_out
        equally spaced outputs. rho_inf < 0, mu <= 0, dq_max <= 0 keep the
        library's defaults. Returns a :class:`History`."""
        end = _dbl([F, Fs, M, 0.0])
        return self._run(lambda st, msg: self._lib.mftpy_dynamic(
            self._h, float(t_end), int(n_out), end, float(rho_inf), float(mu), float(dq_max), st, msg, _MSG))

    def _run(self, call):
        st = ctypes.c_int(0)
        msg = ctypes.create_string_buffer(_MSG)
        h = call(ctypes.byref(st), msg)
        if not h:
            _check(st.value or -1, msg)
        hist = History(self, h)
        if st.value != 0:
            raise MftError(msg.value.decode(errors="replace"), st.value, hist)
        return hist

    def fold_states(self, x):
        """Fold states of the state vector x: (bits, label), bits in S11
        order (free end first), 1 = open."""
        bits = (ctypes.c_int * (2 * self.N))()
        lab = ctypes.create_string_buffer(2 * self.N // 4 + 8)
        n = self._lib.mftpy_fold_states(self._h, _dbl(x), bits, lab)
        return list(bits[:n]), lab.value.decode()

    def stability(self, x, F=0.0, uz=None, Fs=0.0, M=0.0):
        """Constrained reduced-Hessian test of the equilibrium x under the
        given load: dict(stable, min_eig, ndof, nactive)."""
        control = FORCE if uz is None else DISPLACEMENT
        out, me = (ctypes.c_int * 3)(), ctypes.c_double(0.0)
        msg = ctypes.create_string_buffer(_MSG)
        _check(self._lib.mftpy_stability(self._h, control, _dbl([F, Fs, M, uz or 0.0]), _dbl(x), out,
                                         ctypes.byref(me), msg, _MSG), msg)
        return {"stable": bool(out[0]), "min_eig": me.value, "ndof": out[1], "nactive": out[2]}

    def sweep(self, cap=1024):
        """All 2^(2N-1) fold-state combinations seeded, relaxed and merged
        (mft_sweep, S11). Returns (states, info): a list of :class:`State`
        and a dict of counts (combos, converged, saddles, rescued, failed,
        twins, inadmissible)."""
        st = ctypes.c_int(0)
        msg = ctypes.create_string_buffer(_MSG)
        S = self._lib.mftpy_sweep(self._h, int(cap), ctypes.byref(st), msg, _MSG)
        _check(st.value if S else (st.value or -1), msg)
        try:
            n = self._lib.mftpy_states_count(S)
            info = (ctypes.c_int * 7)()
            self._lib.mftpy_states_info(S, info)
            keys = ("combos", "converged", "saddles", "rescued", "failed", "twins", "inadmissible")
            states = []
            nx = self.nx(FORCE)
            for k in range(n):
                lab, bits, num, x = ctypes.create_string_buffer(2 * self.N // 4 + 8), (ctypes.c_int * (2 * self.N))(), \
                    (ctypes.c_double * 7)(), (ctypes.c_double * nx)()
                nb = self._lib.mftpy_state_get(S, k, lab, bits, num, x)
                states.append(State(lab.value.decode(), list(bits[:nb]), num[0], num[1], num[2], num[3], num[4],
                                    int(num[5]), bool(num[6]), _out(x)))
            edges, ne = (ctypes.c_int * (2 * 8192))(), ctypes.c_int(0)
            _check(self._lib.mftpy_states_hamming(S, edges, 8192, ctypes.byref(ne), msg, _MSG), msg)
            d = dict(zip(keys, info))
            d["edges"] = [(edges[2 * e], edges[2 * e + 1]) for e in range(ne.value)]
            return states, d
        finally:
            self._lib.mftpy_states_free(S)


class State(object):
    """A stable state of the sweep: label (S11 hex code), bits, end outputs
    uz, us [mm], theta [rad] at zero load, energy [N mm], min_eig (smallest
    reduced eigenvalue), seeds (combinations that relaxed here), twin, x."""

    __slots__ = ("label", "bits", "uz", "us", "theta", "energy", "min_eig", "seeds", "twin", "x")

    def __init__(self, *a):
        for k, v in zip(self.__slots__, a):
            setattr(self, k, v)

    def __repr__(self):
        return "State(%s, uz=%.4f, us=%.4f, theta=%.5f)" % (self.label, self.uz, self.us, self.theta)


class History(object):
    """Records of a quasi-static or dynamic run. ``h["uz"]`` is a column (see
    ``h.columns``), ``h.table`` the whole table (rows = records), ``h.x(i)``
    the state vector of record i, ``h.nodes(i)`` its global nodes (N x 7 x 2:
    z, s), ``h.label(i)`` its fold-state label, ``len(h)`` the record count,
    ``h.failed_step`` the step that did not converge (-1: none)."""

    def __init__(self, model, handle):
        self._m, self._lib, self._h = model, model._lib, handle
        self.columns = self._lib.mftpy_hist_columns(handle).decode().split(",")
        n, nc = self._lib.mftpy_hist_count(handle), len(self.columns)
        buf = (ctypes.c_double * max(1, n * nc))()
        self._lib.mftpy_hist_table(handle, buf)
        self.table = _out(buf, (n, nc)) if n else ([] if _np is None else _np.zeros((0, nc)))
        self.failed_step = self._lib.mftpy_hist_failed_step(handle)
        self._n = n

    def __del__(self):
        if getattr(self, "_h", None):
            self._lib.mftpy_hist_free(self._h)
            self._h = None

    def __len__(self):
        return self._n

    def __getitem__(self, name):
        j = self.columns.index(name)
        if _np is not None:
            return self.table[:, j]
        return [row[j] for row in self.table]

    def x(self, i):
        """State vector (coordinates and multipliers) of record i."""
        if i < 0:
            i += self._n
        buf = (ctypes.c_double * self._lib.mftpy_hist_nx(self._h))()
        if self._lib.mftpy_hist_x(self._h, i, buf) != 0:
            raise MftError("record %d out of range 0..%d" % (i, self._n - 1), -1)
        return _out(buf)

    def nodes(self, i):
        """Global nodes of record i as N x 7 x [z, s] (mm)."""
        if i < 0:
            i += self._n
        N = self._m.N
        buf = (ctypes.c_double * (N * 14))()
        if self._lib.mftpy_hist_nodes(self._h, self._m._h, i, buf) != 0:
            raise MftError("record %d out of range 0..%d" % (i, self._n - 1), -1)
        flat = list(buf)
        nodes = [[flat[(m * 7 + k) * 2:(m * 7 + k) * 2 + 2] for k in range(7)] for m in range(N)]
        return _np.array(nodes) if _np is not None else nodes

    def label(self, i):
        """Fold-state label (S11 hex code) of record i."""
        return self._m.fold_states(self.x(i))[1]


# ---- calibration ----------------------------------------------------------
class CalData(object):
    """A measured data set (the CSV format of docs/CALIBRATION.md):
    ``CalData(text=...)`` or ``CalData(path=...)``. A malformed file raises
    MftError naming the line and the reason."""

    def __init__(self, text=None, path=None):
        L = self._lib = load_library()
        st = ctypes.c_int(0)
        msg = ctypes.create_string_buffer(_MSG)
        if (text is None) == (path is None):
            raise MftError("CalData: give exactly one of text or path", -1)
        if text is not None:
            raw = text.encode()
            self._h = L.mftpy_cal_parse(raw, len(raw), ctypes.byref(st), msg, _MSG)
        else:
            self._h = L.mftpy_cal_load(path.encode(), ctypes.byref(st), msg, _MSG)
        _check(st.value if self._h else (st.value or -1), msg)

    def __len__(self):
        return self._lib.mftpy_cal_samples(self._h)

    def __del__(self):
        if getattr(self, "_h", None):
            self._lib.mftpy_cal_data_free(self._h)
            self._h = None


class CalReport(object):
    """Result of :func:`calibrate`: ``report`` (the library's JSON report
    as a dict), ``text`` (its text report), ``s10`` (fitted k1, k2, k3 [N/mm^2],
    l1, l2 [mm]) and ``s10_sd`` (their SDs), ``predict(which)`` (u of every
    sample: 0 baseline, 1 final model)."""

    def __init__(self, data, handle):
        L = self._lib = data._lib
        self._data, self._h = data, handle
        n = L.mftpy_cal_json(handle, None, 0)
        buf = ctypes.create_string_buffer(n + 1)
        L.mftpy_cal_json(handle, buf, n + 1)
        self.report = json.loads(buf.value.decode())
        n = L.mftpy_cal_text(handle, data._h, None, 0)
        buf = ctypes.create_string_buffer(n + 1)
        L.mftpy_cal_text(handle, data._h, buf, n + 1)
        self.text = buf.value.decode()
        p = (ctypes.c_double * 10)()
        L.mftpy_cal_s10(handle, p)
        self.s10, self.s10_sd = list(p[:5]), list(p[5:])

    def predict(self, which=1):
        """Model displacement of every sample [mm]: which = 0 the baseline,
        1 the final model."""
        n = len(self._data)
        u, ho = (ctypes.c_double * n)(), (ctypes.c_int * n)()
        st = self._lib.mftpy_cal_predict(self._h, self._data._h, int(which), u, ho)
        if st != 0:
            raise MftError("predict: " + self._lib.mftpy_result_string(st).decode(), st)
        return _out(u)

    def __del__(self):
        if getattr(self, "_h", None):
            self._lib.mftpy_cal_free(self._h)
            self._h = None


def calibrate(data, max_rounds=0, bootstrap=0, screen=0, seed=0, mft_circ_law=None):
    """S10 calibration and the residual loop (mft_cal_run) on a
    :class:`CalData`; zero arguments keep the library's defaults.
    mft_circ_law: the circular law (k, brk) held fixed for MFT data.
    Returns a :class:`CalReport`."""
    L = data._lib
    st = ctypes.c_int(0)
    msg = ctypes.create_string_buffer(_MSG)
    n, k, b = _law(mft_circ_law) if mft_circ_law is not None else (0, None, None)
    h = L.mftpy_cal_run(data._h, int(max_rounds), int(bootstrap), int(screen), int(seed), n, k, b, ctypes.byref(st), msg,
                        _MSG)
    _check(st.value if h else (st.value or -1), msg)
    return CalReport(data, h)


def cft_simulate(law, F, folds=1, R=2.0, t=None):
    """Circular Folded Tube forward model (mft_cft_simulate): ``folds`` folds
    of length 2 pi R [mm] with ``law`` (a slope or (slopes, breakpoints))
    under the force history F [N] (times t [s] optional). Returns u [mm]."""
    L = load_library()
    n, k, b = _law(law)
    m = len(F)
    u = (ctypes.c_double * m)()
    msg = ctypes.create_string_buffer(_MSG)
    _check(L.mftpy_cft_simulate(n, k, b, int(folds), float(R), m, _dbl(t) if t is not None else None, _dbl(F), u, msg,
                                _MSG), msg)
    return _out(u)


# ---- a picture without dependencies ----------------------------------------
def _ticks(lo, hi, want=6):
    import math
    span = hi - lo
    d = 10 ** math.floor(math.log10(span / want))
    m = span / (want * d)
    d *= 10 if m > 7.07 else 5 if m > 3.16 else 2 if m > 1.41 else 1
    v, out = math.ceil(lo / d - 1e-9) * d, []
    while v <= hi + 1e-9 * d:
        out.append(0.0 if abs(v) < 1e-12 * d else v)
        v += d
    return out, d


def svg_plot(path, curves, xlabel, ylabel, title=""):
    """Write a line plot as SVG with the standard library only. curves: list
    of (x, y, label, colour) or (x, y, label, colour, dashed). Axes with
    tick marks, labels (give the units) and a legend."""
    xs = [float(v) for c in curves for v in c[0]]
    ys = [float(v) for c in curves for v in c[1]]
    x0, x1 = min(xs + [0.0]), max(xs)
    y0, y1 = min(ys + [0.0]), max(ys)
    tx, dx = _ticks(x0, x1)
    ty, dy = _ticks(y0, y1, 5)
    x0, x1 = min(x0, tx[0]), max(x1, tx[-1] + (dx if tx[-1] < x1 else 0))
    y0, y1 = min(y0, ty[0]), max(y1, ty[-1] + (dy if ty[-1] < y1 else 0))
    W, H, L, T, PW, PH = 640, 440, 80, 50, 520, 320
    X = lambda v: L + PW * (v - x0) / (x1 - x0)
    Y = lambda v: T + PH * (y1 - v) / (y1 - y0)
    o = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="DejaVu Sans, Arial">' % (W, H),
         '<rect width="100%" height="100%" fill="white"/>',
         '<text x="%d" y="24" font-size="15" text-anchor="middle">%s</text>' % (W / 2, title)]
    for v in _ticks(x0, x1)[0]:
        o.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#e6e6e6"/>' % (X(v), T, X(v), T + PH))
        o.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#333"/>' % (X(v), T + PH, X(v), T + PH + 5))
        o.append('<text x="%.1f" y="%d" font-size="11" text-anchor="middle">%g</text>' % (X(v), T + PH + 18, v))
    for v in _ticks(y0, y1, 5)[0]:
        o.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#e6e6e6"/>' % (L, Y(v), L + PW, Y(v)))
        o.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#333"/>' % (L - 5, Y(v), L, Y(v)))
        o.append('<text x="%d" y="%.1f" font-size="11" text-anchor="end">%g</text>' % (L - 8, Y(v) + 4, v))
    o.append('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="#555"/>' % (L, T, PW, PH))
    if y0 < 0 < y1:
        o.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#444"/>' % (L, Y(0), L + PW, Y(0)))
    o.append('<text x="%d" y="%d" font-size="12" text-anchor="middle">%s</text>' % (L + PW / 2, T + PH + 36, xlabel))
    o.append('<text x="22" y="%d" font-size="12" text-anchor="middle" transform="rotate(-90 22 %d)">%s</text>'
             % (T + PH / 2, T + PH / 2, ylabel))
    for i, c in enumerate(curves):
        pts = " ".join("%.2f,%.2f" % (X(float(a)), Y(float(b))) for a, b in zip(c[0], c[1]))
        dash = ' stroke-dasharray="6,4"' if len(c) > 4 and c[4] else ""
        o.append('<polyline points="%s" fill="none" stroke="%s" stroke-width="2"%s/>' % (pts, c[3], dash))
        ly = T + 18 + 17 * i
        o.append('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="%s" stroke-width="2"%s/>' % (L + 12, ly - 4, L + 34, ly - 4,
                                                                                           c[3], dash))
        o.append('<text x="%d" y="%d" font-size="11">%s</text>' % (L + 40, ly, c[2]))
    o.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(o) + "\n")
