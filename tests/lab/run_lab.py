#!/usr/bin/env python3
"""run_lab.py - draw N lab-like data sets with labgen.py, run build/calibrate
on each as README tells a user to, and print a summary table.

    python3 tests/lab/run_lab.py --n 20 [--first-seed 1] [--calibrate build/calibrate]
            [--timeout 300] [--out out/lab]

Every file it writes is under --out (default out/lab): one folder per draw
with the data files, truth.txt, args.txt, the JSON report and the
calibrate log; out/lab/summary.md is the table printed at the end.

Per draw: refused (calibrate exited with an error and no fit), crashed
(a signal, or the timeout), verdict right (a library effect named in
effects_added or inside an indistinguishable group with it; clean data with
nothing added and not unexplained; the outside effect `drift` reported
unexplained), rms_after / true noise SD (measured channel), and the worst
relative error of the five law values (specimen medians) against the truth.
With --truth-rms (build/lab_truth_rms, tests/lab/truth_rms.c) it also runs
the library's forward model with the TRUE laws and effect on each draw:
its robust residual scale over the noise (about 1: the model describes the
draw, so a worse rms_after is the fit's doing).
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
LIBRARY_EFFECTS = ("compliance", "friction", "sensor_offset", "creep")


def read_truth(path):
    t = {}
    with open(path) as fp:
        for line in fp:
            if " = " in line:
                k, v = line.rstrip("\n").split(" = ", 1)
                t[k] = v
    return t


def group_effects(g):
    """effect names of one indistinguishable group: the report writes
    {"effects": [...], "experiment": "..."}; a bare list or name is read too"""
    if isinstance(g, dict):
        return list(g.get("effects") or [])
    return g if isinstance(g, list) else [g]


def verdict_right(truth, rep):
    eff = truth["effect"]
    added = rep.get("effects_added") or []
    ties = [e for g in (rep.get("indistinguishable") or []) for e in group_effects(g)]
    unexpl = bool(rep.get("unexplained"))
    if eff in LIBRARY_EFFECTS:
        return (eff in added or eff in ties) and not unexpl
    if eff == "none":
        return not added and not unexpl
    return unexpl  # drift: outside the library


def law_error(truth, rep):
    """worst relative error of the specimen medians (else the law) vs truth"""
    names = ("k1", "k2", "k3", "l1", "l2")
    sp = rep.get("specimens") or {}
    med = sp.get("median") if isinstance(sp, dict) else None
    if not med or None in med:  # no specimen summary: the law itself
        law = rep.get("law") or {}
        k, b = law.get("k") or [], law.get("brk") or []
        if len(k) != 3 or len(b) != 2:
            return None
        med = list(k) + list(b)
    worst = 0.0
    for n, v in zip(names, med):
        if v is None:  # null in the JSON: a value the fit did not give
            return None
        tv = float(truth["law_median_" + n])
        worst = max(worst, abs(v - tv) / abs(tv))
    return worst


def run_one(seed, a):
    d = os.path.join(a.out, "seed_%d" % seed)
    gen = subprocess.run([sys.executable, os.path.join(HERE, "labgen.py"), "--seed", str(seed), "--out", d,
                          "--max-samples", str(a.max_samples)] +
                         (["--effect", a.effect] if a.effect else []) + (["--protocol", a.protocol] if a.protocol else []),
                         capture_output=True, text=True)
    if gen.returncode:
        return {"seed": seed, "status": "gen-failed", "msg": gen.stderr.strip().splitlines()[-1:]}
    truth = read_truth(os.path.join(d, "truth.txt"))
    with open(os.path.join(d, "args.txt")) as fp:
        args = [ln.rstrip("\n") for ln in fp if ln.strip()]
    js = os.path.join(d, "report.json")
    if os.path.exists(js):
        os.remove(js)
    cmd = [a.calibrate] + args + ["--json", js, "--quiet"]
    t0 = time.time()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=a.timeout)
        rc, out, err = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:
        rc, out, err = 124, "", "timeout after %d s" % a.timeout
    wall = time.time() - t0
    with open(os.path.join(d, "calibrate.log"), "w") as fp:
        fp.write(" ".join(cmd) + "\n--- stdout\n" + out + "\n--- stderr\n" + err)
    r = {"seed": seed, "truth": truth, "rc": rc, "wall": wall, "cmd": " ".join(cmd)}
    if rc < 0 or rc == 124:
        r["status"] = "crashed"
        r["msg"] = err.strip()[-200:] or "signal %d" % -rc
        return r
    rep = None
    if os.path.exists(js):
        try:
            with open(js) as fp:
                rep = json.load(fp)
        except ValueError as e:
            r["status"] = "bad-json"
            r["msg"] = str(e)
            return r
    if rc != 0 or rep is None or not rep.get("ok", False):
        r["status"] = "refused"
        lines = [ln for ln in err.strip().splitlines() if ln.strip()]
        r["msg"] = lines[-1] if lines else (rep or {}).get("error") or "exit %d" % rc
        return r
    r["status"] = "ran"
    r["right"] = verdict_right(truth, rep)
    sd = float(truth["noise_sd"])
    r["ratio"] = rep["rms_after"] / sd if rep.get("rms_after") is not None else None
    r["unit_ok"] = rep.get("rms_unit") == truth["noise_unit"]
    r["law_err"] = law_error(truth, rep)
    r["added"] = rep.get("effects_added") or []
    r["ties"] = rep.get("indistinguishable") or []
    r["unexplained"] = rep.get("unexplained")
    r["noise_floor_ratio"] = rep["noise_floor"] / sd if rep.get("noise_floor") else None
    r["truth_rms"], r["truth_robust"] = truth_model(a, d, args)
    return r


def truth_model(a, d, args):
    """(RMS, robust scale) / noise of the true model's residual (None if not run)"""
    if not a.truth_rms or not os.path.exists(a.truth_rms):
        return None, None
    p = subprocess.run([a.truth_rms, os.path.join(d, "truth.txt")] + args, capture_output=True, text=True,
                       timeout=a.timeout)
    w = p.stdout.split()
    return (float(w[1]), float(w[3])) if len(w) >= 4 and w[2] == "robust" else (None, None)


def fmtf(x, nd=2):
    return "-" if x is None else "%.*f" % (nd, x)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--calibrate", default="build/calibrate")
    ap.add_argument("--timeout", type=int, default=300)
    ap.add_argument("--out", default="out/lab")
    ap.add_argument("--effect", help="hide this effect in every draw (labgen --effect)")
    ap.add_argument("--protocol", help="this protocol in every draw (labgen --protocol)")
    ap.add_argument("--resume", action="store_true", help="keep the draws that have a result.json")
    ap.add_argument("--max-samples", type=int, default=12000, help="labgen's sample budget per draw")
    ap.add_argument("--truth-rms", default="", help="build/lab_truth_rms: the true model's residual on each draw")
    a = ap.parse_args()
    if not os.path.abspath(a.out).startswith(os.path.abspath("out")):
        sys.exit("run_lab.py: --out must be under out/")
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for s in range(a.first_seed, a.first_seed + a.n):
        done = os.path.join(a.out, "seed_%d" % s, "result.json")
        if a.resume and os.path.exists(done):
            with open(done) as fp:
                r = json.load(fp)
        else:
            r = run_one(s, a)
        rows.append(r)
        os.makedirs(os.path.join(a.out, "seed_%d" % s), exist_ok=True)
        with open(os.path.join(a.out, "seed_%d" % s, "result.json"), "w") as fp:
            json.dump(r, fp, indent=1)
        t = r.get("truth", {})
        print("seed %d: %s %s %s fx=%s spec=%s folds=%s fs=%.0f: %s%s" % (
            s, t.get("protocol"), t.get("control"), t.get("effect"), t.get("style"), t.get("specimens"),
            t.get("folds"), float(t.get("fs", 0)), r["status"],
            (" right=%s rms/noise=%s floor/noise=%s law_err=%s added=%s unexpl=%s truth=%s/%s (%.0f s)" % (
                r["right"], fmtf(r["ratio"]), fmtf(r["noise_floor_ratio"]), fmtf(r["law_err"], 3), ",".join(r["added"]) or "-",
                r["unexplained"], fmtf(r["truth_rms"]), fmtf(r["truth_robust"]), r["wall"])) if r["status"] == "ran" else ": " + str(r.get("msg"))),
            flush=True)
    # summary per effect x control
    keys = sorted({(r.get("truth", {}).get("effect", "?"), r.get("truth", {}).get("control", "?")) for r in rows})
    lines = ["| hidden effect | control | draws | refused | crashed | verdict right | rms_after <= 1.2x noise | "
             "rms_after / noise, median | law error, median | true model: rms / noise, robust / noise (medians) |",
             "|---|---|---|---|---|---|---|---|---|---|"]

    def med(v):
        v = sorted(x for x in v if x is not None)
        if not v:
            return None
        return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])
    tot = [0, 0, 0, 0, 0]
    for e, c in keys + [("all", "all")]:
        rs = [r for r in rows if (e == "all" or (r.get("truth", {}).get("effect") == e and
                                                  r.get("truth", {}).get("control") == c))]
        ran = [r for r in rs if r["status"] == "ran"]
        ref = sum(1 for r in rs if r["status"] == "refused")
        cr = sum(1 for r in rs if r["status"] in ("crashed", "bad-json", "gen-failed"))
        ok = sum(1 for r in ran if r["right"])
        within = sum(1 for r in ran if r["ratio"] is not None and r["ratio"] <= 1.2)
        lines.append("| %s | %s | %d | %d | %d | %d | %d | %s | %s | %s |" % (
            e, c, len(rs), ref, cr, ok, within, fmtf(med(r["ratio"] for r in ran)),
            fmtf(med(r["law_err"] for r in ran), 3), "%s, %s" % (fmtf(med(r.get("truth_rms") for r in ran)),
                                                                 fmtf(med(r.get("truth_robust") for r in ran)))))
    refusals = ["- seed %d: %s" % (r["seed"], r.get("msg")) for r in rows if r["status"] != "ran"]
    text = "\n".join(lines) + ("\n\nrefused / crashed:\n" + "\n".join(refusals) if refusals else "") + "\n"
    print("\n" + text)
    with open(os.path.join(a.out, "summary.md"), "w") as fp:
        fp.write(text)


if __name__ == "__main__":
    main()
