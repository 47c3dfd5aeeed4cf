"""Reproduces the seed paper's figures from crane-plan output.

    .venv/bin/python -m cranebench.plots --build build --out out/figs [--direction transfer|return]

Writes PNG files (matplotlib, Agg backend):
  fig3a_xz.png          x and z vs t                               (paper Fig. 3a)
  fig3b_x_derivs.png    x', x'', x''', x'''' = u_x vs t            (Fig. 3b)
  fig3c_z_derivs.png    z', z'', z''', z'''' = u_z vs t            (Fig. 3c)
  fig3d_psi.png         rope angle psi and psi' vs t               (Fig. 3d)
  fig3e_S.png           rope force per unit mass S = F/m vs t       (Fig. 3e)
  fig3f_path.png        payload path z(x)                          (Fig. 3f)
  fig4_Fd.png           trolley drive force F_d vs t               (Fig. 4)
  fig5_rope.png         rope length l vs t                         (Fig. 5)
  harbour_drives.png    harbour crane: phi, theta, M_A, M_B vs t   (no figure in the paper)
The bridge figures use the paper's example (xk = 9 m, zk = 8 m, tc = 20 s, zt = 17 m, m1 = 15 t,
m = 12.5 t); the harbour figure the default crane of config/crane.ini. The profiles come from the CLI
as CSV (the CLI's right-hand limits on [0, tc), left-hand limit at tc), so the steps of x'''', z''',
S' and F_d at t = 0, tau and tc show as (near-)vertical edges one sample wide; nothing is smoothed.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .paths import ROOT  # noqa: E402
PAPER_BRIDGE = dict(xk=9.0, zk=8.0, tc=20.0, zt=17.0, m1=15000.0, m=12500.0, g=9.81)
HARBOUR_EXAMPLE = dict(xk=20.0, zk=8.0)  # config/crane.ini [harbour] example (the crane geometry is the CLI's default)


def run_csv(exe: Path, machine: str, dt: float = 0.01, **opts) -> dict[str, np.ndarray]:
    args = [str(exe), machine, "--dt", repr(dt)]
    for k, v in opts.items():
        args += [f"--{k}", v if isinstance(v, str) else repr(float(v))]
    proc = subprocess.run(args, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(args)}: {proc.stderr.strip()}")
    lines = proc.stdout.strip().split("\n")
    data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    return {name: data[:, i] for i, name in enumerate(lines[0].split(","))}


def return_start(p: dict, direction: str) -> dict:
    """The return trip goes back from the hopper: start (x0 + xk, z0 + zk), displacement (-xk, -zk)."""
    if direction == "transfer":
        return {}
    return {"x0": p.get("x0", 0.0) + p["xk"], "z0": p.get("z0", 0.0) + p["zk"], "xk": -p["xk"], "zk": -p["zk"]}


def _axes(title: str, ylabel: str, xlabel: str = "t [s]"):
    fig, ax = plt.subplots(figsize=(7.0, 4.2), dpi=120)
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.4)
    return fig, ax


def _save(fig, path: Path, legend_ax=None):
    if legend_ax is not None:
        legend_ax.legend(loc="best", framealpha=0.9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _multi(path, title, t, series, tc):
    """One panel per series (derivatives differ by orders of magnitude), shared time axis."""
    fig, axes = plt.subplots(len(series), 1, figsize=(7.0, 1.9 * len(series) + 0.6), dpi=120, sharex=True)
    fig.suptitle(title)
    for ax, (label, unit, y) in zip(axes, series):
        ax.plot(t, y, lw=1.4)
        ax.set_ylabel(f"{label}\n[{unit}]")
        ax.grid(True, alpha=0.4)
        ax.axvline(0.5 * tc, color="0.6", lw=0.8, ls=":")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def bridge_figures(exe: Path, out: Path, direction: str, dt: float) -> list[Path]:
    p = PAPER_BRIDGE
    tc = p["tc"]
    d = run_csv(exe, "bridge", dt=dt, direction=direction, **{**p, **return_start(p, direction)})
    t = d["t"]
    tag = "" if direction == "transfer" else "_return"
    sub = (f"xk = {p['xk']:g} m, zk = {p['zk']:g} m, tc = {tc:g} s (transfer, vessel → hopper)" if direction == "transfer"
           else f"tc = {tc:g} s (return, hopper → vessel: from ({p['xk']:g}, {p['zk']:g}) m back to (0, 0))")
    files = []

    fig, ax = _axes(f"Fig. 3a: payload coordinates\n{sub}", "position [m]")
    ax.plot(t, d["x"], label="x")
    ax.plot(t, d["z"], label="z")
    ax.axvline(0.5 * tc, color="0.6", lw=0.8, ls=":", label=r"$\tau = t_c/2$")
    files.append(_save(fig, out / f"fig3a_xz{tag}.png", ax))

    files.append(_multi(out / f"fig3b_x_derivs{tag}.png", f"Fig. 3b: x-direction\n{sub}", t, [
        ("x'", "m/s", d["xd"]), ("x''", "m/s²", d["xdd"]), ("x'''", "m/s³", d["xddd"]),
        ("x'''' = u_x", "m/s⁴", d["xdddd"])], tc))
    files.append(_multi(out / f"fig3c_z_derivs{tag}.png", f"Fig. 3c: z-direction\n{sub}", t, [
        ("z'", "m/s", d["zd"]), ("z''", "m/s²", d["zdd"]), ("z'''", "m/s³", d["zddd"]),
        ("z'''' = u_z", "m/s⁴", d["zdddd"])], tc))
    files.append(_multi(out / f"fig3d_psi{tag}.png", f"Fig. 3d: rope angle\n{sub}", t, [
        ("ψ", "deg", np.degrees(d["psi"])), ("ψ'", "deg/s", np.degrees(d["psid"]))], tc))

    fig, ax = _axes(f"Fig. 3e: rope force per unit payload mass\n{sub}", "S = F/m [m/s²]")
    ax.plot(t, d["S"], label="S")
    ax.axhline(p["g"], color="0.5", lw=0.8, ls="--", label=f"g = {p['g']:g} m/s²")
    files.append(_save(fig, out / f"fig3e_S{tag}.png", ax))

    fig, ax = _axes(f"Fig. 3f: payload path z(x)\n{sub}", "z [m]", xlabel="x [m]")
    ax.plot(d["x"], d["z"], label="payload")
    ax.plot(d["xi"], np.full_like(d["xi"], p["zt"]), label=f"trolley (z = zt = {p['zt']:g} m)")
    for k in np.linspace(0, len(t) - 1, 11).astype(int):
        ax.plot([d["x"][k], d["xi"][k]], [d["z"][k], p["zt"]], color="0.7", lw=0.6)
    files.append(_save(fig, out / f"fig3f_path{tag}.png", ax))

    fig, ax = _axes(f"Fig. 4: trolley drive force\nzt = {p['zt']:g} m, m1 = {p['m1']:g} kg, m = {p['m']:g} kg ({direction})",
                    "F_d [kN]")
    ax.plot(t, d["Fd"] / 1e3, label="F_d = m1 ξ'' + m x''")
    ax.axhline(0.0, color="0.3", lw=0.6)
    files.append(_save(fig, out / f"fig4_Fd{tag}.png", ax))

    fig, ax = _axes(f"Fig. 5: rope length\nl = (zt - z)/cos ψ ({direction})", "l [m]")
    ax.plot(t, d["l"], label="l")
    ax2 = ax.twinx()
    ax2.plot(t, d["ld"], color="C1", lw=1.0, label="l'")
    ax2.set_ylabel("l' [m/s]", color="C1")
    ax2.tick_params(axis="y", colors="C1")
    lines = ax.get_lines() + ax2.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], loc="center right")
    files.append(_save(fig, out / f"fig5_rope{tag}.png"))
    return files


def harbour_figure(exe: Path, out: Path, direction: str, dt: float) -> Path:
    defaults = HARBOUR_EXAMPLE
    d = run_csv(exe, "harbour", dt=dt, direction=direction, **{**defaults, **return_start(defaults, direction)})
    t = d["t"]
    tag = "" if direction == "transfer" else "_return"
    return _multi(out / f"harbour_drives{tag}.png",
                  f"Harbour crane (config/crane.ini defaults, {direction}): jib, lever and drive torques", t, [
                      ("φ (jib)", "deg", np.degrees(d["phi"])), ("θ (lever)", "deg", np.degrees(d["theta"])),
                      ("M_A", "MN m", d["M_A"] / 1e6), ("M_B", "MN m", d["M_B"] / 1e6)], float(t[-1]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Reproduce the seed paper's Figs. 3a-3f, 4 and 5 (and a harbour-crane figure).")
    ap.add_argument("--build", default=str(ROOT / "build"), help="CMake build directory containing bin/crane-plan")
    ap.add_argument("--out", default=str(ROOT / "out" / "figs"), help="output directory for the PNG files")
    ap.add_argument("--direction", choices=["transfer", "return"], default="transfer")
    ap.add_argument("--dt", type=float, default=0.01, help="sample step of the profiles [s]")
    args = ap.parse_args(argv)
    exe = Path(args.build) / "bin" / "crane-plan"
    if not exe.is_file():
        print(f"{exe} not found: build first (make build)", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    files = bridge_figures(exe, out, args.direction, args.dt) + [harbour_figure(exe, out, args.direction, args.dt)]
    for f in files:
        print(f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
