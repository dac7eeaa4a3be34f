#!/usr/bin/env python3
"""SciPy reference values for the spacearm-signal crate.

Writes crates/spacearm-signal/tests/data/scipy_reference.json, read by
crates/spacearm-signal/tests/scipy_reference.rs. The Rust tests need no Python:
run this script (through tools/scipy/run.sh) only to regenerate the data.

What is computed, with SciPy's own functions:

* ``scipy.signal.get_window(name, n)`` (periodic, "DFT-even" form, SciPy's default)
  for boxcar, hann, hamming and flattop;
* ``scipy.signal.welch`` (one-sided, scaling='density', average='mean');
* ``scipy.signal.spectrogram`` (one-sided, mode='psd', scaling='density' and
  'spectrum').

The test signals are defined by formula, here and in the Rust test (keep the two
in step). Their pseudo-noise comes from numpy's PCG64 generator and is written to
the JSON as explicit numbers, so the Rust side does not need to reproduce numpy's
generator. Each signal's samples ``x`` are stored as well, so the Rust test can
check that its formula gives the same samples.

Spectrogram matrices are stored as [time][frequency] (the transpose of SciPy's
[frequency][time]), the layout of ``spacearm_signal::Spectrogram``.
"""

import argparse
import datetime
import json
import platform
import sys

import numpy as np
import scipy
import scipy.signal


def tones_chirp_noise():
    """Offset + two tones + linear chirp (20 -> 265.8 Hz) + white noise; n even."""
    fs, n = 1000.0, 2048
    noise = np.random.default_rng(20240601).standard_normal(n)
    t = np.arange(n) / fs
    x = (
        0.25
        + 1.5 * np.sin(2.0 * np.pi * 50.0 * t)
        + 0.7 * np.cos(2.0 * np.pi * 123.4 * t + 0.3)
        + 0.4 * np.sin(2.0 * np.pi * (20.0 * t + 60.0 * t * t))
        + 0.1 * noise
    )
    formula = (
        "t = i/fs; x = 0.25 + 1.5 sin(2π·50 t) + 0.7 cos(2π·123.4 t + 0.3)"
        " + 0.4 sin(2π(20 t + 60 t²)) + 0.1 noise[i]"
    )
    return "tones_chirp_noise", fs, formula, noise, x


def decaying_sine_odd():
    """Offset + exponentially decaying sine + weak noise; n odd."""
    fs, n = 200.0, 1001
    noise = np.random.default_rng(7).standard_normal(n)
    t = np.arange(n) / fs
    x = 0.02 + np.exp(-0.8 * t) * np.sin(2.0 * np.pi * 3.1 * t) + 0.05 * noise
    formula = "t = i/fs; x = 0.02 + exp(-0.8 t) sin(2π·3.1 t) + 0.05 noise[i]"
    return "decaying_sine_odd", fs, formula, noise, x


def white_noise():
    """Unit-variance white noise at fs = 1 Hz (so unit²/Hz equals unit²·s)."""
    fs, n = 1.0, 512
    noise = np.random.default_rng(12345).standard_normal(n)
    x = noise.copy()
    formula = "x = noise[i]"
    return "white_noise", fs, formula, noise, x


SIGNALS = [tones_chirp_noise, decaying_sine_odd, white_noise]

WINDOWS = ["boxcar", "hann", "hamming", "flattop"]
WINDOW_LENGTHS = [1, 2, 5, 16, 51]

# (signal, window, nperseg, noverlap, nfft, detrend); nfft None means nperseg.
WELCH_CASES = [
    ("tones_chirp_noise", "hann", 256, 128, None, "constant"),
    ("tones_chirp_noise", "hamming", 200, 50, 256, "constant"),
    ("tones_chirp_noise", "flattop", 512, 256, None, "constant"),
    ("tones_chirp_noise", "boxcar", 128, 0, 201, "constant"),
    ("tones_chirp_noise", "hann", 256, 192, None, False),
    ("decaying_sine_odd", "hann", 250, 125, None, "constant"),
    ("decaying_sine_odd", "hann", 201, 100, 201, "constant"),
    ("decaying_sine_odd", "hamming", 1001, 0, 1024, "constant"),
    ("white_noise", "hann", 64, 32, None, "constant"),
]

# (signal, window, nperseg, noverlap, nfft, detrend, scaling); mode is always 'psd'.
SPECTROGRAM_CASES = [
    ("tones_chirp_noise", "hann", 128, 64, None, "constant", "density"),
    ("tones_chirp_noise", "hann", 128, 64, None, "constant", "spectrum"),
    ("tones_chirp_noise", "hamming", 100, 75, 128, "constant", "spectrum"),
    ("tones_chirp_noise", "flattop", 256, 200, 301, "constant", "density"),
    ("tones_chirp_noise", "boxcar", 64, 0, None, False, "spectrum"),
    ("decaying_sine_odd", "hann", 101, 50, None, "constant", "density"),
    ("decaying_sine_odd", "hann", 200, 150, 256, "constant", "spectrum"),
    ("white_noise", "hamming", 32, 16, 33, "constant", "density"),
]


def floats(a):
    """A numpy array as a list of Python floats (json writes them round-trip exact)."""
    return [float(v) for v in np.asarray(a, dtype=np.float64).ravel()]


def write_json(out, fh):
    """Provenance pretty-printed; one line per signal, window and case, to stay small."""
    fh.write("{\n")
    provenance = json.dumps(out["provenance"], indent=1, ensure_ascii=False).replace("\n", "\n ")
    fh.write(f' "provenance": {provenance},\n')
    sections = [k for k in out if k != "provenance"]
    for i, key in enumerate(sections):
        fh.write(f' "{key}": [\n')
        items = out[key]
        for j, item in enumerate(items):
            sep = "," if j + 1 < len(items) else ""
            fh.write(f"  {json.dumps(item, separators=(',', ':'), ensure_ascii=False)}{sep}\n")
        fh.write(" ]" + ("," if i + 1 < len(sections) else "") + "\n")
    fh.write("}\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", required=True, help="path of the JSON file to write")
    args = parser.parse_args()

    signals = {}
    signal_entries = []
    for make in SIGNALS:
        name, fs, formula, noise, x = make()
        signals[name] = (fs, x)
        signal_entries.append(
            {
                "name": name,
                "fs": fs,
                "n": int(x.size),
                "formula": formula,
                "noise": floats(noise),
                "x": floats(x),
            }
        )

    windows = [
        {"window": w, "n": n, "values": floats(scipy.signal.get_window(w, n))}
        for w in WINDOWS
        for n in WINDOW_LENGTHS
    ]

    welch = []
    for sig, win, nperseg, noverlap, nfft, detrend in WELCH_CASES:
        fs, x = signals[sig]
        f, p = scipy.signal.welch(
            x,
            fs=fs,
            window=win,
            nperseg=nperseg,
            noverlap=noverlap,
            nfft=nfft,
            detrend=detrend,
            return_onesided=True,
            scaling="density",
            average="mean",
        )
        welch.append(
            {
                "signal": sig,
                "window": win,
                "nperseg": nperseg,
                "noverlap": noverlap,
                "nfft": nperseg if nfft is None else nfft,
                "detrend": detrend if detrend else "none",
                "f": floats(f),
                "psd": floats(p),
            }
        )

    spectrograms = []
    for sig, win, nperseg, noverlap, nfft, detrend, scaling in SPECTROGRAM_CASES:
        fs, x = signals[sig]
        f, t, sxx = scipy.signal.spectrogram(
            x,
            fs=fs,
            window=win,
            nperseg=nperseg,
            noverlap=noverlap,
            nfft=nfft,
            detrend=detrend,
            return_onesided=True,
            scaling=scaling,
            mode="psd",
        )
        spectrograms.append(
            {
                "signal": sig,
                "window": win,
                "nperseg": nperseg,
                "noverlap": noverlap,
                "nfft": nperseg if nfft is None else nfft,
                "detrend": detrend if detrend else "none",
                "scaling": scaling,
                "f": floats(f),
                "t": floats(t),
                # [time][frequency], row-major
                "sxx": [floats(row) for row in sxx.T],
            }
        )

    out = {
        "provenance": {
            "generator": "tools/scipy/generate_signal_reference.py",
            "command": "bash tools/scipy/run.sh",
            "date_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "python": platform.python_version(),
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "platform": platform.platform(),
            "notes": "get_window is periodic (fftbins=True); welch/spectrogram are one-sided "
            "with boundary=None, padded=False; spectrogram mode='psd'; sxx is [time][frequency].",
        },
        "signals": signal_entries,
        "windows": windows,
        "welch": welch,
        "spectrogram": spectrograms,
    }
    with open(args.output, "w", encoding="utf-8") as fh:
        write_json(out, fh)
    print(f"wrote {args.output}", file=sys.stderr)


if __name__ == "__main__":
    main()
