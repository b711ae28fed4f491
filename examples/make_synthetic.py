"""Make examples/shaker-3layer-synthetic.csv: SYNTHETIC shaker-table data for the 3layer preset.

Not a measurement. The points are the pcprint model of the 3layer preset, turned into the raw
channels of the paper's test (an accelerometer on the shaker, a piezo cable in the bore
through a charge amplifier of gain 1e9 V/C), for three specimens whose trapped resin differs a
little, with multiplicative noise on the output and 60 Hz mains pickup on the cable at the
points next to a mains harmonic. Every parameter is written into the CSV's comment lines.

    python examples/make_synthetic.py            # rewrites examples/shaker-3layer-synthetic.csv
    python examples/make_synthetic.py -o FILE

docs/measurements.md describes the file format and what ``pcprint compare`` does with it.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

PRESET = "3layer"
SEED = 20210512  # the paper's publication date
#: the model's radius convention the points are made with (the default since the whole-part
#: solve supported it; the file made with lamella_mid, the paper's, had its corner at 1270 Hz)
RADIUS = "gap_mid"
AMP_GAIN_V_PER_C = 1e9  # the paper's charge amplifier
#: specimen: (viscosity override in Pa s, cable sensitivity in C/m)
SPECIMENS = {"A": (4.5, 2.0e-4), "B": (4.1, 1.6e-4), "C": (5.0, 2.5e-4)}
FREQ_POINTS = 64  # log-spaced from 20 Hz to 3 kHz (the paper's band), rounded to 1 Hz
MAINS_HZ = 60.0
#: extra points on mains harmonics (the paper saw irregularities at multiples of 60 Hz)
MAINS_POINTS_HZ = (60, 120, 180, 300, 420, 600, 901, 1200, 1799, 2400)
PICKUP_WITHIN_HZ = 1.5  # pickup reaches a point this close to a harmonic
PICKUP_V = 0.02  # mains pickup amplitude at the amplifier output, V (random phase)
DISP_M = 10e-6  # shaker displacement amplitude, m, until the acceleration limit
ACCEL_MAX_M_S2 = 50.0  # the shaker's acceleration limit, m/s^2
NOISE_DB = 0.3  # standard deviation of the output's multiplicative noise, dB


def frequencies() -> np.ndarray:
    f = np.unique(np.rint(np.logspace(math.log10(20.0), math.log10(3000.0), FREQ_POINTS)))
    return np.unique(np.concatenate([f, np.asarray(MAINS_POINTS_HZ, float)]))


def rows():
    """(freq_hz, input_accel_m_s2, output_v, specimen) rows, specimen by specimen."""
    from pcprint import api

    rng = np.random.default_rng(SEED)
    f = frequencies()
    w = 2.0 * math.pi * f
    out = []
    for name, (mu, sens) in SPECIMENS.items():
        design = api.load(PRESET, [f"fluid.viscosity_pa_s={mu}", f"model.radius={RADIUS}"], mesh=False)
        t = np.abs(api.respond(design, freq_hz=f).transmittance)
        accel = np.minimum(DISP_M * w**2, ACCEL_MAX_M_S2)
        disp = accel / w**2
        volts = sens * t * disp * AMP_GAIN_V_PER_C * 10.0 ** (rng.normal(0.0, NOISE_DB, f.size) / 20.0)
        k = np.maximum(np.rint(f / MAINS_HZ), 1.0)
        near = np.abs(f - k * MAINS_HZ) <= PICKUP_WITHIN_HZ
        phase = rng.uniform(0.0, 2.0 * math.pi, f.size)
        volts = np.where(near, np.abs(volts + PICKUP_V * np.exp(1j * phase)), volts)
        out += [(fi, ai, vi, name) for fi, ai, vi in zip(f, accel, volts)]
    return out


def csv_text() -> str:
    lines = [
        "# SYNTHETIC DATA, NOT A MEASUREMENT: made by examples/make_synthetic.py from the pcprint model",
        f"# preset {PRESET}, model.radius {RADIUS}; specimens (fluid.viscosity_pa_s, cable sensitivity C/m): "
        + "; ".join(f"{k} ({mu:g} Pa s, {s:g} C/m)" for k, (mu, s) in SPECIMENS.items()),
        f"# charge amplifier gain {AMP_GAIN_V_PER_C:g} V/C (pcprint compare --amp-gain 1e9);"
        f" shaker {DISP_M:g} m amplitude up to {ACCEL_MAX_M_S2:g} m/s^2",
        f"# output noise {NOISE_DB:g} dB (normal, multiplicative); {MAINS_HZ:g} Hz mains pickup {PICKUP_V:g} V"
        f" (random phase) at points within {PICKUP_WITHIN_HZ:g} Hz of a harmonic; seed {SEED}",
        "freq_hz,input_accel_m_s2,output_v,specimen",
    ]
    lines += [f"{f:g},{a:.6g},{v:.6g},{s}" for f, a, v, s in rows()]
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default=str(Path(__file__).with_name("shaker-3layer-synthetic.csv")))
    args = ap.parse_args()
    Path(args.output).write_text(csv_text(), encoding="utf-8")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
