#!/usr/bin/python3
"""PNG plots of a `carmen evaluate` output directory: per case, the long-exposure PSFs of every
reconstructor (log scale), their azimuthally averaged radial profiles, and the residual
variance per Zernike mode. Usage: scripts/plot_results.py DIR
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_fits(path):
    """Minimal reader for the 2-D BITPIX -64 images carmen writes (FITS primary HDU)."""
    with open(path, "rb") as f:
        header = {}
        while True:
            block = f.read(2880)
            if len(block) < 2880:
                raise ValueError(f"{path}: truncated FITS header")
            for i in range(0, 2880, 80):
                card = block[i:i + 80].decode("ascii")
                key = card[:8].strip()
                if card[8:10] == "= ":
                    header[key] = card[10:].split("/")[0].strip()
                if key == "END":
                    break
            else:
                continue
            break
        if int(header["BITPIX"]) != -64 or int(header["NAXIS"]) != 2:
            raise ValueError(f"{path}: expected a 2-D BITPIX -64 image")
        nx, ny = int(header["NAXIS1"]), int(header["NAXIS2"])
        data = np.frombuffer(f.read(8 * nx * ny), dtype=">f8")
        if data.size != nx * ny:
            raise ValueError(f"{path}: truncated FITS data")
        return data.reshape(ny, nx), header


def plot_case(out_dir, case):
    name = case["name"]
    recs = case["reconstructors"]
    # results.json's order; the L+A convergence entries (la_<frames>) are a study of their own.
    names = [r for r in case["order"] if not (r.startswith("la_") and r[3:].isdigit())]
    # PSF images, log stretch, central 2 arcsec; at most four a row.
    cols = min(4, len(names))
    rows = (len(names) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3 * cols, 3.5 * rows), squeeze=False)
    for ax in axes.flat[len(names):]:
        ax.set_visible(False)
    for ax, r in zip(axes.flat, names):
        img, hdr = read_fits(os.path.join(out_dir, recs[r]["psf_fits"]))
        scale = float(hdr["PIXSCALE"])
        half = min(img.shape[0] // 2, int(1.0 / scale))
        c = img.shape[0] // 2
        cut = img[c - half:c + half, c - half:c + half]
        ext = [-half * scale, half * scale, -half * scale, half * scale]
        ax.imshow(np.log10(np.maximum(cut, 1e-5)), origin="lower", extent=ext, vmin=-5, vmax=0,
                  cmap="inferno")
        ax.set_title(f"{r}\nStrehl {recs[r]['strehl']:.3f}", fontsize=9)
        ax.set_xlabel("arcsec")
    fig.suptitle(f"{name}: long-exposure PSFs (log10, peak of the perfect PSF = 1)")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, f"psf_{name}.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    for r in names:
        p = recs[r]["radial_profile"]
        ax.semilogy(p["radius_arcsec"], np.maximum(p["value"], 1e-7),
                    label=f"{r} ({recs[r]['wfe_nm']:.0f} nm)")
    ax.set_xlim(0, 1.5)
    ax.set_xlabel("radius (arcsec)")
    ax.set_ylabel("azimuthal average (perfect peak = 1)")
    ax.set_title(f"{name}: radial profiles")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, f"profile_{name}.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    modes = np.arange(2, 2 + len(recs[names[0]]["mode_var_nm2"]))
    for r in names:
        if r == "ideal":
            continue
        ax.semilogy(modes, np.maximum(recs[r]["mode_var_nm2"], 1e-3), "o-", ms=3, label=r)
    ax.set_xlabel("Zernike mode (Noll)")
    ax.set_ylabel("residual variance (nm$^2$)")
    ax.set_title(f"{name}: residual variance per mode")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, f"modes_{name}.png"), dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_results.py DIR (a carmen evaluate output directory)")
    out_dir = sys.argv[1]
    with open(os.path.join(out_dir, "results.json")) as f:
        results = json.load(f)
    for case in results["cases"]:
        plot_case(out_dir, case)
    print(f"plots written to {out_dir}")


if __name__ == "__main__":
    main()
