#!/usr/bin/python3
"""Plots of a phaselead-tune output directory (paper Figs. 6-10, 14 and the predictor study).

Usage: /usr/bin/python3 apps/scripts/plot_tune.py OUT_DIR   (writes OUT_DIR/*.png)
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def col(rs, key, cast=float):
    return np.array([cast(r[key]) for r in rs])


def save(fig, out, name):
    p = os.path.join(out, name)
    fig.tight_layout()
    fig.savefig(p, dpi=120)
    plt.close(fig)
    print("wrote", p)


def main(out):
    have = lambda n: os.path.exists(os.path.join(out, n))  # noqa: E731
    if have("anc.csv"):
        a = rows(os.path.join(out, "anc.csv"))
        fig, ax = plt.subplots(figsize=(5, 3.5))
        ax.errorbar(col(a, "f_max"), col(a, "anc_mean"), yerr=col(a, "anc_std"), marker="o", capsize=3, label="ours (exact NC)")
        ax.plot(col(a, "f_max"), col(a, "anc_steady"), "x--", label="ours (steady evaluator)")
        ax.axvline(3.0, color="gray", ls=":", label="paper's optimum (3 Hz)")
        ax.set_xlabel("f_max [Hz]")
        ax.set_ylabel("ANC (eq. 15)")
        ax.set_title("Fig. 6: ANC vs upper harmonic bound")
        ax.legend(fontsize=8)
        save(fig, out, "fig6_anc.png")
    if have("cells.csv"):
        c = rows(os.path.join(out, "cells.csv"))
        f, d = col(c, "f_max"), col(c, "delay_ms")
        fs, ds = np.unique(f), np.unique(d)
        z = np.full((len(fs), len(ds)), np.nan)
        for r in c:
            z[np.searchsorted(fs, float(r["f_max"])), np.searchsorted(ds, float(r["delay_ms"]))] = float(r["nc_mean"])
        fig, axs = plt.subplots(1, 3, figsize=(13, 3.6))
        im = axs[0].imshow(z, origin="lower", aspect="auto", extent=[ds[0] - 5, ds[-1] + 5, fs[0] - 0.25, fs[-1] + 0.25])
        fig.colorbar(im, ax=axs[0], label="NC (eq. 16)")
        axs[0].set_xlabel("delay [ms]")
        axs[0].set_ylabel("f_max [Hz]")
        axs[0].set_title("optimal NC per cell")
        for fm in fs:
            m = f == fm
            axs[1].semilogy(d[m], col(c, "tau_alpha_s")[m], "o-", ms=3, label=f"{fm:g} Hz")
            axs[2].semilogy(d[m], col(c, "tau_lambda_s")[m], "o-", ms=3)
        axs[1].set_title("optimal τ_α [s]")
        axs[2].set_title("optimal τ_λ [s]")
        for ax in axs[1:]:
            ax.set_xlabel("delay [ms]")
        axs[1].legend(fontsize=6, ncol=2)
        save(fig, out, "cells.png")
    if have("sensitivity.csv"):
        s = rows(os.path.join(out, "sensitivity.csv"))
        fig, axs = plt.subplots(1, 3, figsize=(13, 3.6))
        for ax, which, title in zip(axs, ["alpha", "lambda", "delta"], ["Fig. 7: vs α", "Fig. 8: vs λ", "Fig. 9: vs δ"]):
            sub = [r for r in s if r["param"] == which]
            for dm in sorted({float(r["delay_ms"]) for r in sub}):
                rr = [r for r in sub if float(r["delay_ms"]) == dm]
                x = col(rr, "delta" if False else ("value" if which == "delta" else "tau_s"))
                y, e = col(rr, "nc_mean"), col(rr, "nc_std")
                ax.plot(x, y, "o-", ms=3, label=f"{dm:g} ms")
                ax.fill_between(x, y - e, y + e, alpha=0.15)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("δ" if which == "delta" else f"memory τ_{'α' if which == 'alpha' else 'λ'} [s] (factor e^(−Δt/τ))")
            ax.set_ylabel("NC (held-out)")
            ax.set_title(title)
            ax.axhline(1.0, color="gray", lw=0.5)
            ax.legend(fontsize=8)
        save(fig, out, "fig7_9_sensitivity.png")
    if have("xi.csv"):
        x = rows(os.path.join(out, "xi.csv"))
        fig, ax = plt.subplots(figsize=(5, 3.5))
        xi, m, e = col(x, "xi"), col(x, "nrmse_tuned_mean"), col(x, "nrmse_tuned_std")
        ax.errorbar(xi, m, yerr=e, marker="o", ms=3, capsize=2, label="tuned preset")
        ax.plot(xi, col(x, "nrmse_xi1preset_mean"), "x--", label="ξ = 1 preset")
        ax.axvline(1.2, color="gray", ls=":", label="paper's best ξ = 1.2")
        ax.set_xlabel("ξ")
        ax.set_ylabel("NRMSE at 100 ms (held-out)")
        ax.set_title("Fig. 10: compensation factor")
        ax.legend(fontsize=8)
        save(fig, out, "fig10_xi.png")
    if have("delay.csv"):
        d = rows(os.path.join(out, "delay.csv"))
        fig, ax = plt.subplots(figsize=(5, 3.5))
        dm = col(d, "delay_ms")
        for key, lab in [("xi1", "ξ = 1 (= two-port)"), ("xi12", "ξ = 1.2"), ("xistar", f"ξ* = {float(d[0]['xistar']):.2f}")]:
            ax.errorbar(dm, col(d, key + "_mean"), yerr=col(d, key + "_std"), marker="o", ms=3, capsize=2, label=lab)
        ax.axhline(1.0, color="gray", lw=0.5)
        ax.set_xlabel("one-way delay [ms]")
        ax.set_ylabel("NRMSE (held-out)")
        ax.set_title("Fig. 14: NRMSE vs delay (one-port)")
        ax.legend(fontsize=8)
        save(fig, out, "fig14_delay.png")
    if have("study.csv"):
        s = rows(os.path.join(out, "study.csv"))
        fig, ax = plt.subplots(figsize=(7, 4))
        names = []
        for r in s:
            if r["predictor"] not in names:
                names.append(r["predictor"])
        for n in names:
            rr = [r for r in s if r["predictor"] == n]
            ax.errorbar(col(rr, "delay_ms"), col(rr, "nrmse_mean"), yerr=col(rr, "nrmse_std"), marker="o", ms=3, capsize=2, label=n)
        ax.set_yscale("log")
        ax.set_xlabel("one-way delay [ms]")
        ax.set_ylabel("NRMSE (held-out)")
        ax.set_title("Predictor study (each tuned on the training set)")
        ax.legend(fontsize=7)
        save(fig, out, "study.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_tune.py OUT_DIR")
    main(sys.argv[1])
