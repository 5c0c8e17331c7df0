#!/usr/bin/env python3
"""labgen.py - an independent lab-like data generator for build/calibrate.

It shares no code and no conventions with examples/gen_data.h: its own fold
law draw, its own numerics (every sample is relaxed to equilibrium by an
implicit, numerically damped iteration, so snaps run through dynamically),
its own protocols and its own file writers that imitate testing-machine
exports. Python 3 standard library only.

A CFT of n bistable folds in series, each fold the tri-linear law of SI
Table S1's family per unit length of a fold of length Lc = 2 pi R:

    f(w) = k1 w                         0  <= w <= l1   (closed branch)
         = k1 l1 + k2 (w - l1)          l1 <  w <= l2   (spinodal, k2 < 0)
         = f(l2) + k3 (w - l2)          l2 <  w         (open branch)

with contact at w = 0 (a closed fold under compression stays at w = 0).
Every law value of every specimen scatters (lognormal), the folds of one
specimen are identical.

Protocols (one drawn per data set, --protocol to choose):
  s10     the S10 protocol as the SI states it: extension trials under
          increasing force from F = 0 up to the first instability, and
          contraction trials from the open state under decreasing negative
          force down to the second instability; each trial ends at its
          instability (a few samples after the jump) or, sometimes, stops
          short of it; continuous ramps at two rates, holds, small reversals.
  cycles  force-controlled full cycles through both snaps, with holds and
          reversals, at two rates.
  disp    displacement-controlled (crosshead) load-unload cycles; the force
          is measured.

Undeclared effect (one, drawn): none, compliance (machine), friction
(Coulomb per fold), sensor_offset (displacement zero), drift (slow drift of
the displacement sensor, or of the load cell under displacement control:
outside the library), creep (a standard-linear-solid branch per fold; shows
under holds).

Noise: AR(1) in the measured channel (u under force control, F under
displacement control), correlation time drawn, plus a small white noise on
the controlled channel.

Output (one file per specimen) in a machine-export style drawn from a list,
plus truth.txt (key = value) and args.txt (the options a user who knows the
machine passes to build/calibrate: --columns for names outside the alias
list, --sign when the fixture reports compression positive and the file does
not say so).

    python3 tests/lab/labgen.py --seed 7 --out out/lab/draw7
"""
import argparse
import math
import os
import random

# ---------------------------------------------------------------- the law


class Law:
    def __init__(self, k1, k2, k3, l1, l2):
        self.k = (k1, k2, k3)
        self.l1, self.l2 = l1, l2
        self.f1 = k1 * l1
        self.f2 = self.f1 + k2 * (l2 - l1)

    def f(self, w):
        if w <= self.l1:
            return self.k[0] * w
        if w <= self.l2:
            return self.f1 + self.k[1] * (w - self.l1)
        return self.f2 + self.k[2] * (w - self.l2)

    def segments(self):
        """(lo, hi, slope, value at lo) of the three pieces"""
        return ((-1e30, self.l1, self.k[0], 0.0, 0.0),
                (self.l1, self.l2, self.k[1], self.l1, self.f1),
                (self.l2, 1e30, self.k[2], self.l2, self.f2))

    def w_open(self, fload):
        """opening on the open branch under fold force per length fload"""
        return self.l2 + (fload - self.f2) / self.k[2]

    def as_dict(self):
        return {"k1": self.k[0], "k2": self.k[1], "k3": self.k[2],
                "l1": self.l1, "l2": self.l2}


def draw_law(rng):
    """a bistable law of the Table S1 family: the open state exists at F=0"""
    while True:
        k1 = rng.uniform(0.6, 1.2)
        k2 = -rng.uniform(0.1, 0.3)
        k3 = rng.uniform(0.4, 0.9)
        l1 = rng.uniform(0.15, 0.3)
        l2 = rng.uniform(1.0, 1.6)
        law = Law(k1, k2, k3, l1, l2)
        if law.f2 < -0.2 * law.f1:
            return law


def scatter_law(rng, law, s):
    def m(x):
        return x * math.exp(s * rng.gauss(0.0, 1.0))
    while True:
        c = Law(m(law.k[0]), m(law.k[1]), m(law.k[2]), m(law.l1), m(law.l2))
        if c.f2 < -0.1 * c.f1 and c.l2 > c.l1 + 0.3:
            return c

# ------------------------------------------------------------ the physics


class Fold:
    """one fold; its state is the opening w and its creep force q"""

    def __init__(self, law, Lc, w=0.0):
        self.law, self.Lc, self.w, self.q = law, Lc, w, 0.0


class Chain:
    """n folds in series with the hidden effect's physics"""

    def __init__(self, law, n, R, eff):
        self.Lc = 2.0 * math.pi * R
        self.law = law
        # a fold-to-fold imperfection of 1e-6 in l1 (about 1e-6 N in the snap
        # force): identical folds would leave the chain on the symmetric,
        # unstable spinodal state under displacement control; small enough
        # that the folds snap together under force control, as in a model
        # of identical folds
        self.folds = [Fold(Law(law.k[0], law.k[1], law.k[2], law.l1 * (1.0 - 1e-6 * i), law.l2), self.Lc)
                      for i in range(n)]
        self.eff = eff
        # numerical viscosity: every relaxation step is a monotone root problem
        self.eta = 1.5 * self.Lc * abs(law.k[1]) + 0.05
        self.Ff = eff.get("friction_Ff", 0.0)
        self.kv = eff.get("creep_kv", 0.0)
        self.tau = eff.get("creep_tau", 1.0)
        self.C = eff.get("compliance_C", 0.0)

    def set_open(self, F):
        for fd in self.folds:
            fd.w = max(fd.law.w_open(F / self.Lc), fd.law.l2)
            fd.q = 0.0

    def set_closed(self, F):
        for fd in self.folds:
            fd.w = max(F / (self.Lc * fd.law.k[0]), 0.0)
            fd.q = 0.0

    # the fold force of one relaxation iteration, G(w) = Lc f(w) + creep +
    # eta (w - wo); returns the root of G(w) = T as (w, dw/dT), w >= 0
    def _solve(self, fd, T, wo, cq0, cq1, wphys):
        Lc, eta = self.Lc, self.eta
        # contact: G(0) >= T keeps the fold shut
        g0 = eta * (0.0 - wo) + cq0 + cq1 * (0.0 - wphys)
        if g0 >= T:
            return 0.0, 0.0
        for lo, hi, k, b, fb in fd.law.segments():
            a = eta + Lc * k + cq1
            rhs = T + eta * wo - Lc * (fb - k * b) - cq0 + cq1 * wphys
            w = rhs / a
            if lo - 1e-12 <= w <= hi + 1e-12:
                return max(w, 0.0), 1.0 / a
        raise RuntimeError("no root")

    def _fold_target(self, fd, F, wo, cq0, cq1, wphys):
        """(w, dw/dF) after one relaxation iteration under load F,
        Coulomb friction included (stick inside the band)"""
        if self.Ff <= 0.0:
            return self._solve(fd, F, wo, cq0, cq1, wphys)
        gstat = self.Lc * fd.law.f(wo) + cq0 + cq1 * (wo - wphys)
        if wo <= 0.0 and F <= gstat + self.Ff:
            return 0.0, 0.0
        if F > gstat + self.Ff:
            return self._solve(fd, F - self.Ff, wo, cq0, cq1, wphys)
        if F < gstat - self.Ff:
            return self._solve(fd, F + self.Ff, wo, cq0, cq1, wphys)
        return wo, 0.0

    def _creep_coef(self, fd, dt):
        """creep force (SLS) after the step as cq0 + cq1 (w - w_start)"""
        if self.kv <= 0.0:
            return 0.0, 0.0
        den = 1.0 + dt / self.tau
        return fd.q / den, self.Lc * self.kv / den

    def _commit(self, wstart, dt):
        if self.kv > 0.0:
            den = 1.0 + dt / self.tau
            for fd, ws in zip(self.folds, wstart):
                fd.q = (fd.q + self.Lc * self.kv * (fd.w - ws)) / den

    def step_force(self, F, dt):
        """relax every fold to equilibrium under the end force F"""
        wstart = [fd.w for fd in self.folds]
        coef = [self._creep_coef(fd, dt) for fd in self.folds]
        for _ in range(100000):
            move = 0.0
            for fd, ws, (c0, c1) in zip(self.folds, wstart, coef):
                w, _ = self._fold_target(fd, F, fd.w, c0, c1, ws)
                move = max(move, abs(w - fd.w))
                fd.w = w
            if move < 1e-12:
                break
        else:
            raise RuntimeError("force step did not settle")
        self._commit(wstart, dt)
        return sum(fd.w for fd in self.folds) + self.C * F

    def step_disp(self, x, dt, Fguess):
        """relax under the crosshead position x = sum w + C F; returns F"""
        wstart = [fd.w for fd in self.folds]
        coef = [self._creep_coef(fd, dt) for fd in self.folds]
        C = max(self.C, 1e-5)  # a very stiff frame when no compliance is hidden
        F = Fguess
        for _ in range(100000):
            wo = [fd.w for fd in self.folds]

            def resid(Fv):
                s, ds = C * Fv, C
                for fd, w0, ws, (c0, c1) in zip(self.folds, wo, wstart, coef):
                    w, dw = self._fold_target(fd, Fv, w0, c0, c1, ws)
                    s += w
                    ds += dw
                return s - x, ds
            F = solve_monotone(resid, F)
            move = 0.0
            for fd, w0, ws, (c0, c1) in zip(self.folds, wo, wstart, coef):
                w, _ = self._fold_target(fd, F, w0, c0, c1, ws)
                move = max(move, abs(w - fd.w))
                fd.w = w
            if move < 1e-12:
                break
        else:
            raise RuntimeError("displacement step did not settle")
        self._commit(wstart, dt)
        return F

    def disp_sample(self, xp, x, dt, F):
        """the crosshead from xp to x (linear) over one sample interval dt:
        substeps() implicit steps; returns F. With friction and no rate
        effect the stick and slip of the folds depend on the path, which one
        relaxation per sample does not follow: in the softening segment it
        lets every fold slide a while before all but one stick (the force
        then sits up to 0.3 N from the limit of small steps on seed 5), and
        after a jump of the crosshead a fold can slide past the force the
        chain settles at and stick inside its band. An interval in which a
        fold slides on its softening segment, one changes phase, or one that
        moved ends off its sliding line is redone in 256 steps (256 agree
        with 1024 to 0.0005 N through the first snap of seed 5)"""
        m = self.substeps()
        if self.Ff > 0.0 and m == 1:
            saved = [(fd.w, fd.q) for fd in self.folds]
            before = self.states()
            F1 = self.step_disp(x, dt, F)
            after = self.states()
            slid = any(a == "s" and fd.w != w for a, fd, (w, _) in zip(after, self.folds, saved))
            off = any(fd.w != w and fd.w > 0.0 and
                      abs(abs(F1 - self.Lc * fd.law.f(fd.w)) - self.Ff) > 1e-9 * (1.0 + abs(F1))
                      for fd, (w, _) in zip(self.folds, saved))
            if not slid and not off and before == after:
                return F1
            for fd, (w, q) in zip(self.folds, saved):
                fd.w, fd.q = w, q
            m = 256
        for k in range(1, m + 1):
            F = self.step_disp(xp + (x - xp) * k / m, dt / m, F)
        return F

    def substeps(self):
        """implicit steps per sample interval, the command ramped between
        samples: one without rate effects (the model is rate independent),
        16 with creep (LABGEN_SUBSTEPS in the environment to check the
        convergence: 8, 16 and 64 give the same files to well below the noise)"""
        return int(os.environ.get("LABGEN_SUBSTEPS", "16")) if self.kv > 0.0 else 1

    def states(self):
        return "".join("1" if fd.w > fd.law.l2 else ("s" if fd.w > fd.law.l1 else "0") for fd in self.folds)


def solve_monotone(r, x0):
    """root of an increasing piecewise-linear r (safeguarded Newton)"""
    f0, d0 = r(x0)
    if f0 == 0.0:
        return x0
    step = 1.0
    lo = hi = x0
    flo = fhi = f0
    if f0 < 0:
        while fhi < 0:
            hi = hi + step
            step *= 2
            fhi, _ = r(hi)
    else:
        while flo > 0:
            lo = lo - step
            step *= 2
            flo, _ = r(lo)
    x, fx, dx = x0, f0, d0
    for _ in range(200):
        xn = x - fx / dx if dx > 0 else 0.5 * (lo + hi)
        if not (lo < xn < hi):
            xn = 0.5 * (lo + hi)
        fx, dx = r(xn)
        x = xn
        if abs(fx) < 1e-13:
            return x
        if fx < 0:
            lo = x
        else:
            hi = x
        if hi - lo < 1e-13:
            return x
    return x

# -------------------------------------------------------------- protocols


def ramp_program(rng, start, end, rate, hold_p=0.3, rev_p=0.3):
    """list of (target, rate or None for a hold of `duration`) legs from
    start to end: a continuous ramp, maybe a hold and a small reversal"""
    legs = []
    span = end - start
    # a small reversal somewhere along the way
    pts = [start, end]
    if rng.random() < rev_p:
        a = start + span * rng.uniform(0.3, 0.7)
        back = a - span * rng.uniform(0.03, 0.1)
        legs.append(("ramp", a, rate))
        legs.append(("ramp", back, rate))
        pts = [back, end]
    if rng.random() < hold_p:
        h = pts[0] + (pts[1] - pts[0]) * rng.uniform(0.2, 0.8)
        legs.append(("ramp", h, rate))
        legs.append(("hold", h, rng.uniform(1.0, 6.0)))
    legs.append(("ramp", end, rate))
    return legs


def expand(legs, start, fs, t0=0.0):
    """sample the legs at fs: list of (t, value), the start at rest first
    (the machine records from t0)"""
    out = [(t0, start)]
    t, v = t0, start
    dt = 1.0 / fs
    for kind, target, p in legs:
        if kind == "hold":
            nsamp = max(1, int(round(p * fs)))
            for _ in range(nsamp):
                t += dt
                out.append((t, v))
        else:
            dur = abs(target - v) / p
            nsamp = max(1, int(math.ceil(dur * fs)))
            dv = (target - v) / nsamp
            for i in range(nsamp):
                t += dt
                out.append((t, v + dv * (i + 1)))
            v = target
    return out

# ------------------------------------------------------------------ a run


def simulate_force_trial(rng, chain, prog, start_open, F0, stop_at_snap, after_s, fs):
    if start_open:
        chain.set_open(F0)
    else:
        chain.set_closed(F0)
    before = chain.states()
    rows = []
    dt = 1.0 / fs
    snapped_at = None
    m = chain.substeps()
    Fp = F0
    for i, (t, F) in enumerate(prog):
        for k in range(1, m + 1):  # the command is a ramp between samples
            u = chain.step_force(Fp + (F - Fp) * k / m, dt / m)
        Fp = F
        rows.append((t, F, u))
        st = chain.states()
        if snapped_at is None and st != before:
            if (start_open and "0" in st) or (not start_open and "1" in st):
                snapped_at = i
        if stop_at_snap and snapped_at is not None and i >= snapped_at + after_s:
            break
    return rows, snapped_at


def build_run(seed, args):
    rng = random.Random(seed)
    P = {}
    P["seed"] = seed
    P["protocol"] = args.protocol or rng.choice(["s10", "s10", "cycles", "disp", "disp"])
    P["control"] = "displacement" if P["protocol"] == "disp" else "force"
    P["effect"] = args.effect or rng.choice(["none", "compliance", "friction", "sensor_offset", "drift", "creep"])
    P["specimens"] = args.specimens or rng.randint(1, 10)
    P["folds"] = args.folds or rng.randint(1, 5)
    P["R_mm"] = round(rng.uniform(1.5, 3.0), 2)
    law = draw_law(rng)
    P["scatter"] = rng.uniform(0.0, 0.06)
    if args.scatter is not None:
        P["scatter"] = args.scatter
    fs = args.fs or math.exp(rng.uniform(math.log(5.0), math.log(500.0)))
    P["fs_drawn"] = fs
    eff = {}
    e = P["effect"]
    if e == "compliance":
        eff["compliance_C"] = rng.uniform(0.05, 0.3)
    elif e == "friction":
        eff["friction_Ff"] = rng.uniform(0.08, 0.4)
    elif e == "sensor_offset":
        eff["sensor_offset_d0"] = rng.choice([-1, 1]) * rng.uniform(0.05, 0.3)
    elif e == "drift":
        # mm/s (or N/s under displacement control); the sensor is zeroed at
        # the start of every trial, so the drift restarts with each trial
        eff["drift_rate"] = rng.choice([-1, 1]) * rng.uniform(0.0005, 0.003)
    elif e == "creep":
        eff["creep_kv"] = rng.uniform(0.2, 0.6)
        eff["creep_tau"] = rng.uniform(1.0, 6.0)
    P["eff"] = eff
    disp = P["control"] == "displacement"
    sd = rng.uniform(0.005, 0.03) if disp else rng.uniform(0.002, 0.015)
    P["noise_sd"] = sd
    P["noise_tau_s"] = rng.choice([0.0, rng.uniform(0.005, 0.1)])
    n = P["folds"]
    Lc = 2 * math.pi * P["R_mm"]
    specs = [scatter_law(rng, law, P["scatter"]) for _ in range(P["specimens"])]
    r1 = rng.uniform(0.05, 0.4)   # N/s (force) ; scaled to mm/s below
    r2 = r1 * rng.uniform(3.0, 8.0)
    trials_per = args.trials or rng.randint(1, 3)
    P["trials_per_kind"] = trials_per
    # the sampling budget: a lower rate when the draw would be too long
    plans = []
    for j, lw in enumerate(specs):
        F1 = Lc * lw.f1
        F2 = Lc * lw.f2
        tr = []
        for k in range(trials_per):
            rate = (r1, r2)[k % 2]
            if P["protocol"] == "s10":
                short = rng.random() < 0.15
                top = F1 * (rng.uniform(0.9, 0.98) if short else 1.15)
                tr.append(("ext", ramp_program(rng, 0.0, top, rate), 0.0, not short))
                short = rng.random() < 0.15
                bot = F2 * (rng.uniform(0.9, 0.98) if short else 1.3)
                tr.append(("con", ramp_program(rng, 0.0, bot, rate), 0.0, not short))
            elif P["protocol"] == "cycles":
                top = F1 * rng.uniform(1.05, 1.3)
                bot = F2 * rng.uniform(1.1, 2.0)
                legs = ramp_program(rng, 0.0, top, rate) + ramp_program(rng, top, bot, rate) + \
                    ramp_program(rng, bot, 0.0, rate, 0.0, 0.0)
                tr.append(("cyc", legs, 0.0, False))
            else:
                wopen0 = lw.w_open(0.0)
                v = rate * 2.0  # mm/s: 0.1-0.8 and 3-8 times that
                legs = []
                x = 0.0
                for c in range(rng.randint(1, 2)):
                    xmax = n * wopen0 * rng.uniform(1.02, 1.2)
                    xmin = rng.uniform(0.0, 0.05)
                    legs += ramp_program(rng, x, xmax, v, 0.0, 0.3)
                    if rng.random() < 0.6:
                        legs.append(("hold", xmax, rng.uniform(2.0, 8.0)))
                    legs += ramp_program(rng, xmax, xmin, v, 0.0, 0.3)
                    x = xmin
                legs.append(("ramp", 0.0, v))
                tr.append(("disp", legs, 0.0, False))
        plans.append(tr)
    dur = 0.0
    for tr in plans:
        for kind, legs, st, _ in tr:
            v = 0.0
            for lg in legs:
                dur += lg[2] if lg[0] == "hold" else abs(lg[1] - v) / lg[2]
                if lg[0] != "hold":
                    v = lg[1]
    fs = min(fs, args.max_samples / max(dur, 1e-9))
    fs = max(fs, 5.0)
    P["fs"] = fs
    P["duration_s"] = dur
    # simulate
    data = []  # per specimen: list of trials, each list of (t, F, u)
    phi = math.exp(-1.0 / (fs * P["noise_tau_s"])) if P["noise_tau_s"] > 0 else 0.0
    P["noise_phi"] = phi
    snaps = []
    for j, (lw, tr) in enumerate(zip(specs, plans)):
        ch = Chain(lw, n, P["R_mm"], eff)
        strial = []
        for kind, legs, start, stop in tr:
            prog = expand(legs, 0.0, fs)
            if kind in ("ext", "con", "cyc"):
                rows, sn = simulate_force_trial(rng, ch, prog, kind == "con", 0.0, stop,
                                                int(rng.uniform(0.05, 0.5) * fs) + 1, fs)
                snaps.append((j, kind, sn is not None))
            else:
                ch.set_closed(0.0)
                rows = []
                F = 0.0
                xp = 0.0
                for t, x in prog:  # the crosshead moves linearly between samples
                    F = ch.disp_sample(xp, x, 1.0 / fs, F)
                    xp = x
                    rows.append((t, F, x))
            # noise and the hidden measurement effects
            e_ar = 0.0
            out = []
            for i, (t, F, u) in enumerate(rows):
                xi = rng.gauss(0.0, 1.0)
                e_ar = phi * e_ar + math.sqrt(1 - phi * phi) * sd * xi if i else sd * xi
                tt = t
                if disp:
                    Fm = F + e_ar + eff.get("drift_rate", 0.0) * tt
                    um = u + eff.get("sensor_offset_d0", 0.0) + rng.gauss(0.0, 0.0005)
                else:
                    Fm = F + rng.gauss(0.0, 0.001)
                    um = u + e_ar + eff.get("sensor_offset_d0", 0.0) + eff.get("drift_rate", 0.0) * tt
                out.append((t, Fm, um))
            strial.append(out)
        data.append(strial)
    P["snaps_seen"] = sum(1 for s in snaps if s[2])
    P["snap_trials"] = len(snaps)
    return P, law, specs, data

# ---------------------------------------------------------------- writers

STYLES = ["zwick", "instron", "tabbed", "mts", "plainish", "series", "blocks"]


def fmt(x, nd, comma):
    s = "%.*f" % (nd, x)
    if s.startswith("-") and float(s) == 0.0:
        s = s[1:]
    return s.replace(".", ",") if comma else s


def style_of(style, rng):
    """separator, decimal comma, column names (trial, t, u, F), units, a units
    row, quoting, extra calibrate options"""
    S = {"trial": True, "spec_col": False, "one_file": False, "blocks": False, "latin1": False, "args": []}
    if style == "zwick":
        S.update(sep=";", comma=rng.random() < 0.8, quote=True, unitrow=True,
                 names=["Test no", "Time", "Standard travel", "Standard force"],
                 units=["", "s", "mm", "kN" if rng.random() < 0.5 else "N"])
        S["trial"] = rng.random() < 0.5  # without it, time restarts at each trial
    elif style == "instron":
        S.update(sep=",", comma=False, quote=True, unitrow=True, names=["Cycle", "Time", "Extension", "Load"],
                 units=["", "(s)", "(mm)", "(N)"])
    elif style == "tabbed":
        S.update(sep="\t", comma=rng.random() < 0.5, quote=False, unitrow=False,
                 names=["Run", "Time [s]", "Crosshead [\xb5m]" if rng.random() < 0.5 else "Crosshead [mm]",
                        "Force [N]"], units=None)
        S["latin1"] = True
    elif style == "mts":
        S.update(sep=rng.choice([",", ";", "\t"]), comma=False, quote=rng.random() < 0.5, unitrow=True,
                 names=["Segment", "Running Time", "Axial Displacement", "Axial Force"],
                 units=["", "ms" if rng.random() < 0.5 else "sec", "mm", "N"])
        S["args"] = ["--columns", "trial=Segment,t=Running Time,u=Axial Displacement,F=Axial Force"]
    elif style == "series":  # one file: specimen and cycle columns, cycles restart per specimen
        S.update(sep=";", comma=True, quote=False, unitrow=True, names=["Cycle", "Time", "Elongation", "Force"],
                 units=["", "s", "mm", "N"], spec_col=True, one_file=True)
    elif style == "blocks":  # one file: a block per specimen, each with its preamble and header
        S.update(sep="\t", comma=rng.random() < 0.5, quote=True, unitrow=True,
                 names=["Test no", "Time", "Extension", "Load"], units=["", "s", "mm", "N"], one_file=True, blocks=True)
    else:
        S.update(sep=",", comma=False, quote=False, unitrow=False, units=None,
                 names=["trial", "time", "displacement", "force"])
    if S["sep"] == ",":
        S["comma"] = False
    return S


def preamble(style, P, j, comma, disp, first):
    """the set-up lines of specimen j, worded as each machine words them"""
    R = fmt(P["R_mm"], 2, comma) + " mm"
    n = P["folds"]
    if style == "zwick":
        return ["Test report", "Machine: UTM Z005", "Customer: lab", "Sample name: CFT-%d" % (j + 1),
                "Specimen: CFT-%d" % (j + 1), "R: " + R, "Folds: %d" % n,
                "Control: %s" % ("displacement" if disp else "force"), "Test speed: %s mm/min" % fmt(5.0, 1, comma)]
    if style == "instron":
        return ['"Sample: %d"' % (j + 1), '"R:","%s mm"' % fmt(P["R_mm"], 2, False), '"Folds:","%d"' % n,
                '"Control:","%s"' % ("displacement" if disp else "force"), '"Operator:","N.N."', ""]
    if style == "tabbed":
        return ["Lab export v2", "Diameter:\t%s mm" % fmt(2 * P["R_mm"], 2, comma), "Number of folds:\t%d" % n,
                "Control mode:\t%s" % ("Position" if disp else "Load"), "Date:\t2026-12-21 10:00"]
    if style == "mts":
        return ["MTS TestSuite export", "Specimen: %d" % (j + 1), "R: " + R, "Folds: %d" % n,
                "Control: %s" % ("displacement" if disp else "force")]
    if style == "series":
        return ["Series export", "R: " + R, "Folds: %d" % n, "Control: %s" % ("crosshead" if disp else "force")]
    if style == "blocks":
        return (["Series report"] if first else [""]) + ["Specimen: %d" % (j + 1), "R: " + R, "Folds: %d" % n,
                                                          "Control: %s" % ("displacement" if disp else "force")]
    return ["# R: %s mm" % fmt(P["R_mm"], 2, False), "# folds: %d" % n,
            "# control: %s" % ("displacement" if disp else "force")]


def write_files(P, data, outdir, rng, style=None):
    os.makedirs(outdir, exist_ok=True)
    style = style or rng.choice(STYLES)
    P["style"] = style
    disp = P["control"] == "displacement"
    S = style_of(style, rng)
    sep, comma, quote = S["sep"], S["comma"], S["quote"]
    compress_pos = rng.random() < 0.35
    declare_sign = compress_pos and rng.random() < 0.5
    P["compression_positive"] = compress_pos
    P["sign_declared"] = declare_sign
    P["sep"] = {",": "comma", ";": "semicolon", "\t": "tab"}[sep]
    P["decimal_comma"] = comma
    P["trial_column"] = S["trial"]
    args = list(S["args"])
    if compress_pos and not declare_sign:
        args += ["--sign", "compression-positive"]
    units = S["units"]
    names = list(S["names"]) if S["trial"] else list(S["names"][1:])
    if units is not None and not S["trial"]:
        units = units[1:]
    if S["spec_col"]:
        names = ["Specimen"] + names
        units = [""] + units
    fU = 1000.0 if "\xb5m" in names[-2] else 1.0
    kN = units is not None and units[-1] == "kN"
    tscale = 1000.0 if units is not None and "ms" in units else 1.0
    sgn = -1.0 if compress_pos else 1.0

    def q(x):
        return '"' + x.replace('"', '""') + '"' if quote else x

    def header():
        h = [sep.join(q(x) for x in names)]
        if S["unitrow"]:
            h.append(sep.join(q(x) for x in units))
        return h

    def rows(j, trials):
        out = []
        for k, trial in enumerate(trials):
            for t, F, u in trial:
                f = ([str(j + 1)] if S["spec_col"] else []) + ([str(k + 1)] if S["trial"] else [])
                f += [fmt(t * tscale, 3 if tscale == 1 else 1, comma), fmt(sgn * u * fU, 5 if fU == 1 else 2, comma),
                      fmt(sgn * F / (1000.0 if kN else 1.0), 8 if kN else 5, comma)]
                out.append(sep.join(f))
        return out

    sign_line = [("# " if style == "plainish" else "") + "Sign: compression positive"] if declare_sign else []
    files = []
    if S["one_file"]:
        lines = []
        for j, trials in enumerate(data):
            if S["blocks"] or j == 0:
                lines += preamble(style, P, j, comma, disp, j == 0) + (sign_line if j == 0 else []) + header()
            lines += rows(j, trials)
        files.append(("series", lines))
    else:
        for j, trials in enumerate(data):
            files.append(("specimen_%02d" % (j + 1), preamble(style, P, j, comma, disp, True) + sign_line +
                          header() + rows(j, trials)))
    paths = []
    eol = "\r\n" if style in ("zwick", "mts", "blocks") else "\n"
    for name, lines in files:
        path = os.path.join(outdir, name + (".csv" if sep == "," else ".txt"))
        with open(path, "wb") as fp:  # Latin-1, as Windows machine software writes it
            fp.write((eol.join(lines) + eol).encode("latin-1"))
        paths.append(path)
    return paths, args


def write_truth(P, law, specs, outdir):
    with open(os.path.join(outdir, "truth.txt"), "w") as fp:
        for k in ("seed", "protocol", "control", "effect", "specimens", "folds", "R_mm", "scatter",
                  "fs", "fs_drawn", "duration_s", "noise_sd", "noise_tau_s", "noise_phi", "trials_per_kind",
                  "snaps_seen", "snap_trials", "style", "sep", "decimal_comma", "compression_positive",
                  "sign_declared", "trial_column"):
            fp.write("%s = %s\n" % (k, P[k]))
        fp.write("noise_unit = %s\n" % ("N" if P["control"] == "displacement" else "mm"))
        for k, v in P["eff"].items():
            fp.write("%s = %.6g\n" % (k, v))
        for k, v in law.as_dict().items():
            fp.write("law_nominal_%s = %.6g\n" % (k, v))
        for name in ("k1", "k2", "k3", "l1", "l2"):
            vals = sorted(s.as_dict()[name] for s in specs)
            med = vals[len(vals) // 2] if len(vals) % 2 else 0.5 * (vals[len(vals) // 2 - 1] + vals[len(vals) // 2])
            fp.write("law_median_%s = %.6g\n" % (name, med))
        for j, s in enumerate(specs):
            fp.write("specimen_%d_law = %s\n" % (j + 1, " ".join("%.6g" % v for v in s.as_dict().values())))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", required=True, help="folder for the files (under out/)")
    ap.add_argument("--protocol", choices=["s10", "cycles", "disp"])
    ap.add_argument("--effect", choices=["none", "compliance", "friction", "sensor_offset", "drift", "creep"])
    ap.add_argument("--specimens", type=int)
    ap.add_argument("--folds", type=int)
    ap.add_argument("--trials", type=int, help="trials of each kind per specimen")
    ap.add_argument("--fs", type=float, help="sampling rate, Hz (5-500 drawn)")
    ap.add_argument("--style", choices=STYLES)
    ap.add_argument("--scatter", type=float, help="lognormal SD of every law value over specimens (0-0.06 drawn)")
    ap.add_argument("--max-samples", type=float, default=12000.0)
    a = ap.parse_args()
    P, law, specs, data = build_run(a.seed, a)
    rng = random.Random(a.seed * 7919 + 1)
    paths, args = write_files(P, data, a.out, rng, a.style)
    write_truth(P, law, specs, a.out)
    with open(os.path.join(a.out, "args.txt"), "w") as fp:
        fp.write("\n".join(paths + args) + "\n")
    print("%s: %d files, %s, %s control, effect %s, %d folds, fs %.1f Hz, %d samples" %
          (a.out, len(paths), P["protocol"], P["control"], P["effect"], P["folds"], P["fs"],
           sum(len(r) for tr in data for r in tr)))


if __name__ == "__main__":
    main()
