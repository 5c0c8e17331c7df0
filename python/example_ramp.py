"""The README's Python example: the Table S1 MFT under a 0 -> 3 N force
ramp, plotted as end force against end displacement.

    make python && python3 python/example_ramp.py      # writes out/ramp_python.svg

matplotlib draws the picture when it is installed (out/ramp_python.png),
otherwise the module's dependency-free SVG writer does.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mft  # noqa: E402

model = mft.Model()                                  # Table S1, 6 modules
h = model.quasistatic(F=3.0, steps=120, stability=True)
uz, F = h["uz"], h["Fz"]
snap = max(range(1, len(h)), key=lambda i: uz[i] - uz[i - 1])
print("mft.h %s: %d records; snap between F = %.4f and %.4f N (hand: 0.18 H = %.4f N); state %s -> %s"
      % (mft.load_library().mftpy_version().decode(), len(h), F[snap - 1], F[snap], 0.18 * model.H,
         h.label(snap - 1), h.label(snap)))

os.makedirs("out", exist_ok=True)
closed = (list(uz[:snap]), list(F[:snap]), "all circular folds closed", "#1f5fbf")
jump = ([uz[snap - 1], uz[snap]], [F[snap - 1], F[snap]], "snap-through (jump)", "#555555", True)
opened = (list(uz[snap:]), list(F[snap:]), "circular folds open", "#d62728")
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    for x, y, label, colour, *dashed in (closed, jump, opened):
        plt.plot(x, y, "--" if dashed else "-", color=colour, label=label)
    plt.xlabel("axial end displacement u_z [mm]")
    plt.ylabel("axial end force F [N]")
    plt.title("Table S1 MFT, quasi-static force ramp")
    plt.legend()
    plt.savefig("out/ramp_python.png", dpi=120)
    print("wrote out/ramp_python.png")
except ImportError:
    mft.svg_plot("out/ramp_python.svg", [closed, jump, opened], "axial end displacement u_z [mm]",
                 "axial end force F [N]", "Table S1 MFT, quasi-static force ramp")
    print("wrote out/ramp_python.svg")
