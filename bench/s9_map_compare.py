#!/usr/bin/env python3
"""Compare two runs of `s9_map DIR --compare --quiet > DIR/log.txt`:

  bench/s9_map_compare.py REF_DIR NEW_DIR

The map (s9_map.csv: the equilibria at the 33 displacements of the grid)
must be the same set: per C and uz the same number of equilibria, each
matched by label and stability to one with the same reaction (printed to 9
digits: equal, or apart by at most the rounding of the last digit, 1e-8
relative). s9_map_old.csv (the former map, independent of the
continuation) must be the same bytes; s9_map_missed.csv the same
equilibria (the first five columns); the printed former-map comparison
("... on the branches, ... not") the same line. The special points of
s9_branches.csv (limit points kind 2, branch points kind 3), each location
(C, uz, reaction) taken once, must match both ways within 1e-4 (mm, N):
the sampled path points between them may differ. Exit 0 when all hold.
"""
import csv
import sys
from collections import defaultdict


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def compare_map(a, b):
    ga, gb = defaultdict(list), defaultdict(list)
    for r in rows(a):
        ga[(r["C"], r["uz"])].append((r["label"], r["stable"], float(r["reaction"]), r["reaction"]))
    for r in rows(b):
        gb[(r["C"], r["uz"])].append((r["label"], r["stable"], float(r["reaction"]), r["reaction"]))
    bad, worst, ndiff, total = 0, 0.0, 0, 0
    for key in sorted(set(ga) | set(gb)):
        ea, eb = sorted(ga.get(key, [])), sorted(gb.get(key, []))
        total += len(ea)
        if len(ea) != len(eb):
            print("map: C=%s uz=%s: %d equilibria against %d" % (key[0], key[1], len(ea), len(eb)))
            bad += 1
            continue
        used = [False] * len(eb)
        for lab, st, v, s in ea:
            best, bj = None, -1
            for j, (lb, sb, vb, _) in enumerate(eb):
                if used[j] or lb != lab or sb != st:
                    continue
                d = abs(v - vb) / max(1.0, abs(v))
                if best is None or d < best:
                    best, bj = d, j
            if best is None or best > 1e-8:
                print("map: C=%s uz=%s: %s stable=%s reaction %s unmatched" % (key[0], key[1], lab, st, s))
                bad += 1
                continue
            used[bj] = True
            worst = max(worst, best)
            ndiff += eb[bj][3] != s
    print("map: %d equilibria, %d groups (C, uz); %d printed reactions differ in the last digit; largest relative "
          "difference %.3g; %d mismatches" % (total, len(ga), ndiff, worst, bad))
    return bad == 0


def special(path):
    pts = set()
    for r in rows(path):
        if r["kind"] in ("2", "3"):
            pts.add((r["C"], r["kind"], float(r["uz"]), float(r["reaction"])))
    return pts


def compare_special(a, b, tol=1e-4):
    pa, pb = special(a), special(b)
    ok = True
    for name, x, y in (("reference", pa, pb), ("new run", pb, pa)):
        by = defaultdict(list)
        for c, k, u, f in y:
            by[(c, k)].append((u, f))
        miss = [p for p in x if not any(abs(p[2] - u) <= tol and abs(p[3] - f) <= tol for u, f in by[(p[0], p[1])])]
        for p in sorted(miss)[:20]:
            print("special point of the %s not in the other: C=%s kind=%s uz=%.8g reaction=%.8g" % ((name,) + p))
        ok = ok and not miss
    nk = lambda s, k: len([p for p in s if p[1] == k])
    print("special points (distinct locations): limit %d / %d, branch %d / %d" %
          (nk(pa, "2"), nk(pb, "2"), nk(pa, "3"), nk(pb, "3")))
    return ok


def same_bytes(a, b):
    with open(a, "rb") as f, open(b, "rb") as g:
        return f.read() == g.read()


def missed(path):
    return sorted(tuple(r[k] for k in ("C", "uz", "label", "stable", "reaction")) for r in rows(path))


def log_line(path, word):
    with open(path) as f:
        return [l.split("; former map")[0] for l in f if l.startswith(word)]


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    a, b = sys.argv[1], sys.argv[2]
    ok = compare_map(a + "/s9_map.csv", b + "/s9_map.csv")
    ok &= compare_special(a + "/s9_branches.csv", b + "/s9_branches.csv")
    s = same_bytes(a + "/s9_map_old.csv", b + "/s9_map_old.csv")
    print("s9_map_old.csv: %s" % ("the same bytes" if s else "DIFFERS"))
    m = missed(a + "/s9_map_missed.csv") == missed(b + "/s9_map_missed.csv")
    print("s9_map_missed.csv: %s" % ("the same equilibria" if m else "DIFFERS"))
    la, lb = log_line(a + "/log.txt", "former map:"), log_line(b + "/log.txt", "former map:")
    print("log: %s" % ("the same former-map line: " + la[0] if la == lb and la else "DIFFERS: %s / %s" % (la, lb)))
    ok = ok and s and m and la == lb and bool(la)
    print("RESULT: %s" % ("same map" if ok else "DIFFERENT"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
