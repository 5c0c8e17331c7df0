"""Tests of the Python binding (run by `make test` when python3 exists).

Each test checks numbers the C library computes against an independent
expectation: a hand-derived snap force, the dynamic and quasi-static ends of
the same ramp, the reduced-Hessian test of the sweep's states, a law
recovered from data simulated with a known law. Prints the runner's final
line "N passed, N failed".
"""
import math
import os
import random
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mft  # noqa: E402

CIRC = ([0.9, -0.2, 0.6], [0.2, 1.3])  # Table S1 circular law


class ModelTest(unittest.TestCase):
    def test_defaults_are_table_s1(self):
        m = mft.Model()
        self.assertEqual(m.N, 6)
        self.assertAlmostEqual(m.R, 2.0)
        self.assertAlmostEqual(m.H, 2.0 * math.pi * 2.0, places=12)  # full development H = 2 pi R (docs/MODEL.md §7)
        self.assertAlmostEqual(m.H2, 3.6 * math.tan(math.radians(60)), places=12)
        self.assertEqual(m.connectors, ["SPC", "TPC", "SPC", "TPC", "SPC"])
        self.assertEqual(m.nx(mft.DISPLACEMENT), m.nx(mft.FORCE) + 1)

    def test_bad_config_raises_with_the_field(self):
        with self.assertRaises(mft.MftError) as c:
            mft.Model(beta_deg=95.0)
        self.assertLess(c.exception.code, 0)
        self.assertIn("beta", str(c.exception))
        with self.assertRaises(mft.MftError) as c:
            mft.Model(circ_law=([0.9, -0.2, 0.6], [1.3, 0.2]))  # breakpoints not increasing
        self.assertIn("circ", str(c.exception))
        with self.assertRaises(mft.MftError):
            mft.Model(connector=["XYZ"])
        with self.assertRaises(mft.MftError):
            mft.Model(no_such_field=1)


class RampTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        # Eq. 15 as written (the hand derivation below needs its uniform SPC;
        # the face gaps, the default, are checked in tests/test_quasistatic.c):
        # every connector carries F = f(gamma) H; the closed branch ends at
        # f(l1) = 0.9 * 0.2 N/mm, so the snap force is 0.18 H: ramp past it
        cls.m = mft.Model(connector_form="eq15")
        cls.F_hand = 0.18 * cls.m.H
        cls.F_end = 1.4 * cls.F_hand
        cls.h = cls.m.quasistatic(F=cls.F_end, steps=64, stability=True)

    def test_snap_at_the_hand_force(self):
        # An SPC stays uniform (w = gamma - x tan phi1 of a module whose phi1
        # stays 0 under an end force at mid-face): it snaps at the first step
        # past 0.18 H. A TPC pair's slope is tan phi(n) - tan phi(k), nonzero
        # when the neighbours rotate differently, so its largest end reaches
        # l1 first: the TPCs open at or before 0.18 H (docs/MODEL.md §7).
        F, uz = list(self.h["Fz"]), list(self.h["uz"])
        N = self.m.N
        nb = 2 * N - 1
        spc = [nb - 2 - 2 * j for j in range(N - 1) if self.m.connectors[j] == "SPC"]
        tpc = [nb - 2 - 2 * j for j in range(N - 1) if self.m.connectors[j] == "TPC"]
        jumps = [i for i in range(1, len(F)) if uz[i] - uz[i - 1] > 1.0]
        self.assertGreaterEqual(len(jumps), 1)
        circ = range(1, 2 * N - 1, 2)  # circular folds in S11 order
        for i in jumps:  # every jump of u_z is a snap: more circular folds open after it
            n0 = sum(self.m.fold_states(self.h.x(i - 1))[0][k] for k in circ)
            n1 = sum(self.m.fold_states(self.h.x(i))[0][k] for k in circ)
            self.assertGreater(n1, n0)
        first_spc = min(i for i in range(len(F)) if all(self.m.fold_states(self.h.x(i))[0][k] for k in spc))
        self.assertLess(F[first_spc - 1], self.F_hand)
        self.assertGreaterEqual(F[first_spc], self.F_hand)
        first_tpc = min(i for i in range(len(F)) if all(self.m.fold_states(self.h.x(i))[0][k] for k in tpc))
        self.assertLessEqual(F[first_tpc - 1], self.F_hand)
        first_any = min(i for i in range(len(F)) if any(self.m.fold_states(self.h.x(i))[0][k] for k in circ))
        self.assertLessEqual(F[first_any - 1], self.F_hand)
        bits0, _ = self.m.fold_states(self.h.x(first_any - 1))
        bits1, _ = self.m.fold_states(self.h.x(-1))
        self.assertEqual([bits0[k] for k in circ], [0] * (N - 1))
        self.assertEqual([bits1[k] for k in circ], [1] * (N - 1))  # all circular folds open
        self.assertTrue(all(s == 1.0 for s in self.h["stable"]))

    def test_open_branch_gamma_by_hand(self):
        # on the open branch gamma = l2 + (F/H - f(l2)) / k3 in every connector
        x = self.h.x(-1)
        N = self.m.N
        f_l2 = 0.9 * 0.2 - 0.2 * (1.3 - 0.2)
        g_hand = 1.3 + (self.F_end / self.m.H - f_l2) / 0.6
        for j in range(N - 1):
            self.assertAlmostEqual(x[3 * N + j], g_hand, delta=2e-3)

    def test_displacement_control_reaction(self):
        uz_end = self.h["uz"][10]
        d = self.m.quasistatic(uz=uz_end, steps=10)
        self.assertAlmostEqual(d["reaction"][-1], self.h["Fz"][10], delta=1e-6)

    def test_dynamic_ends_where_the_quasistatic_ramp_ends(self):
        d = self.m.dynamic(2.0, self.F_end, n_out=40, dq_max=1.0)
        self.assertEqual(len(d), 41)
        self.assertAlmostEqual(d["t"][-1], 2.0, places=12)
        self.assertAlmostEqual(d["uz"][-1], self.h["uz"][-1], delta=1e-5)
        self.assertAlmostEqual(d["us"][-1], self.h["us"][-1], delta=1e-5)

    def test_failure_keeps_the_records(self):
        with self.assertRaises(mft.MftError) as c:
            self.m.quasistatic(uz=30.0, steps=2, max_iter=3)
        e = c.exception
        self.assertLess(e.code, 0)
        self.assertIn("step 1 of 2", str(e))  # the library's own sentence: where it stopped
        self.assertIn("max_iter", str(e))     # ... and the bound to raise
        self.assertGreaterEqual(len(e.history), 1)
        self.assertAlmostEqual(e.history["uz"][0], self.h["uz"][0], delta=1e-6)

    def test_nodes_of_the_reference(self):
        X = self.h.nodes(0)
        self.assertAlmostEqual(X[0][1][0], 3.6, delta=1e-3)  # node B of module 0 at z = l


class SweepTest(unittest.TestCase):
    def test_sweep_states_are_stable_and_distinct(self):
        m = mft.Model(n_modules=4, helic_law=([1.3, -1.0, 1.3], [0.2, 1.3]))
        states, info = m.sweep()
        self.assertEqual(info["combos"], 2 ** 7)
        self.assertGreater(len(states), 8)
        keys = set()
        for s in states:
            st = m.stability(s.x)
            self.assertTrue(st["stable"], s.label)
            self.assertGreater(st["min_eig"], 0.0)
            bits, label = m.fold_states(s.x)
            self.assertEqual(bits, s.bits)
            keys.add((label, round(s.uz, 6), round(s.theta, 6)))
        self.assertEqual(len(keys), len(states))
        for a, b in info["edges"]:
            self.assertEqual(sum(x != y for x, y in zip(states[a].bits, states[b].bits)), 1)


class CalibrationTest(unittest.TestCase):
    def test_law_recovered_from_simulated_data(self):
        rnd = random.Random(7)
        up = [0.06 * i for i in range(50)]
        F = up + [3.0 - 0.06 * i for i in range(1, 70)] + [-1.14 + 0.06 * i for i in range(1, 20)]
        rows = []
        for trial in range(1, 5):
            spec = 1 + (trial - 1) // 2
            scale = 1.0 + (0.02 if spec == 1 else -0.02)
            Fs = [f / scale for f in F]  # u(F; a) = u(F/a; 1)
            u = mft.cft_simulate(CIRC, Fs, folds=3, R=2.0)
            for k, (f, v) in enumerate(zip(F, u)):
                rows.append("%d,%d,%.3f,%.5f,%.6f" % (trial, spec, 0.2 * (k + 1), f, v + rnd.gauss(0, 0.005)))
        text = "# structure: cft\n# folds: 3\n# R: 2\n# control: force\ntrial,specimen,t,F,u\n" + "\n".join(rows) + "\n"
        d = mft.CalData(text=text)
        self.assertEqual(len(d), len(rows))
        r = mft.calibrate(d, max_rounds=1, bootstrap=20, seed=3)
        k1, k2, k3, l1, l2 = r.s10
        self.assertAlmostEqual(k1, 0.9, delta=0.05)  # bootstrap SD ~0.015
        self.assertAlmostEqual(k2, -0.2, delta=0.02)
        self.assertAlmostEqual(k3, 0.6, delta=0.04)
        self.assertAlmostEqual(l1, 0.2, delta=0.01)
        self.assertAlmostEqual(l2, 1.3, delta=0.02)
        self.assertIn("stages", r.report)
        u = r.predict(1)
        self.assertEqual(len(u), len(rows))
        self.assertTrue(len(r.text) > 100)
        # a file on disk, and a malformed one
        with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
            f.write(text.replace("trial,specimen,t,F,u\n1,1,0.200", "trial,specimen,t,F,u\n1,1,abc"))
            bad = f.name
        try:
            with self.assertRaises(mft.MftError) as c:
                mft.CalData(path=bad)
            self.assertIn(":6:", str(c.exception))  # the line of the bad sample
        finally:
            os.unlink(bad)


class SvgTest(unittest.TestCase):
    def test_svg_plot_writes_a_picture(self):
        path = os.path.join(tempfile.mkdtemp(), "p.svg")
        mft.svg_plot(path, [([0, 1, 2], [0, -1, 4], "c", "#1f5fbf")], "x [mm]", "y [N]", "t")
        s = open(path).read()
        self.assertTrue(s.startswith("<svg") and "x [mm]" in s and "polyline" in s)


if __name__ == "__main__":
    res = unittest.TextTestRunner(verbosity=1).run(unittest.defaultTestLoader.loadTestsFromModule(sys.modules[__name__]))
    bad = len(res.failures) + len(res.errors)
    print("%d passed, %d failed" % (res.testsRun - bad, bad))
    sys.exit(1 if bad else 0)
