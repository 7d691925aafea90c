"""Notebook-style study from Python: sweep the TR06 cabin (secondary) damping ratio and see
how the peak cabin acceleration and the ride comfort a_w change with speed.

    pip install ./python            # once, into the active environment
    python examples/python_damping_sweep.py

Writes target/python_damping_sweep.csv (numpy) and, if matplotlib is installed,
target/python_damping_sweep.png.
"""

from pathlib import Path
import tomllib

import numpy as np

import maglev_design as md

ROOT = Path(__file__).resolve().parents[1]
base = tomllib.loads((ROOT / "problems" / "tr06_emsland_concrete.toml").read_text())
base["analysis"]["coupling"] = "coupled"
base["analysis"]["sweep"] = {"kmh_from": 100.0, "kmh_to": 450.0, "points": 36}

rows = []
curves = {}
for zeta in [0.1, 0.2, 0.3, 0.5, 0.7]:
    data = {**base, "vehicle": {**base["vehicle"], "secondary_damping_ratio": zeta}}
    result = md.Problem.from_dict(data, f"zeta_{zeta}").run()
    v = result.column("speed_kmh")
    acc = result.column("secondary_acc_max_g")
    aw = result.column("comfort_wk_rms_m_s2")
    curves[zeta] = (v, acc)
    rows += [(zeta, *r) for r in zip(v, acc, aw)]
    worst = int(np.argmax(acc))
    print(f"ζ_s = {zeta:.1f}: peak cabin {acc[worst]:.4f} g at {v[worst]:.0f} km/h, a_w up to {aw.max():.3f} m/s²")

out = ROOT / "target"
out.mkdir(exist_ok=True)
np.savetxt(
    out / "python_damping_sweep.csv",
    np.array(rows),
    delimiter=",",
    header="secondary_damping_ratio,speed_kmh,secondary_acc_max_g,comfort_wk_rms_m_s2",
    comments="",
)
print(f"wrote {out / 'python_damping_sweep.csv'}")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot")
else:
    fig, ax = plt.subplots(figsize=(7, 4))
    for zeta, (v, acc) in curves.items():
        ax.plot(v, acc, label=f"ζ_s = {zeta}")
    ax.axhline(0.05, color="k", ls=":", label="0.05 g (ANL-92/19 §4.2)")
    ax.set_xlabel("speed (km/h)")
    ax.set_ylabel("peak cabin acceleration (g)")
    ax.set_title("TR06 on the Emsland concrete guideway, coupled")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "python_damping_sweep.png", dpi=120)
    print(f"wrote {out / 'python_damping_sweep.png'}")
