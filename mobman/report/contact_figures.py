"""Figure of a contact analysis: the ZMP path inside the support polygon, and the margins over time.

Built without pyplot (no global state, any backend), like :mod:`mobman.report.figures`;
render it with :func:`mobman.report.figures.figure_files`.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from mobman.analysis.contact.analysis import ContactResult
from mobman.report.figures import legend_beside


def contact_figure(res: ContactResult, title: str = "ground contact") -> Figure:
    """Left: the support polygon, the contacts and the ZMP path in the platform's frame (x ahead, y left); where
    the contacts move with their steering (casters), also the polygon of the sample with the smallest margin.

    Right, against time: the tip-over margin [m], each drive wheel's friction
    usage [-] (every wheel's on a base that is not a differential drive) and every contact's normal load [N].
    """
    fig = Figure(figsize=(12, 6.5), layout="constrained")
    grid = fig.add_gridspec(3, 2, width_ratios=(1.0, 1.3))
    plan = fig.add_subplot(grid[:, 0])
    margin_ax = fig.add_subplot(grid[0, 1])
    usage_ax = fig.add_subplot(grid[1, 1], sharex=margin_ax)
    load_ax = fig.add_subplot(grid[2, 1], sharex=margin_ax)
    geom = res.geometry
    closed = np.vstack([geom.polygon, geom.polygon[:1]])
    plan.fill(closed[:, 0], closed[:, 1], color="tab:green", alpha=0.12, label="support polygon")
    plan.plot(closed[:, 0], closed[:, 1], color="tab:green")
    plan.plot(geom.points[:, 0], geom.points[:, 1], "ks", markersize=5, label="contacts")
    for name, (x, y, _) in zip(geom.names, geom.points):
        plan.annotate(name, (x, y), fontsize="x-small", xytext=(3, 3), textcoords="offset points")
    # The ZMP and the centre of mass in the platform frame, where the polygon is fixed.
    c, s = np.cos(res.pose[:, 2]), np.sin(res.pose[:, 2])
    d = res.wrench.com[:, :2] - res.pose[:, :2]
    zmp, com = res.zmp_root, np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], -1)
    points = plan.scatter(zmp[:, 0], zmp[:, 1], c=res.t, s=8, cmap="viridis", label="ZMP", zorder=3)
    plan.plot(com[:, 0], com[:, 1], "r--", linewidth=1, label="centre of mass (ground projection)")
    worst = int(np.argmin(res.tip_margin))
    plan.plot(*zmp[worst], "rx", markersize=10, label=f"smallest margin, t={res.t[worst]:.2f} s")
    if res.points is not None:  # contacts that move with their steering: the polygon where the margin is least
        moved = res.polygons()[worst]
        ring = np.vstack([moved, moved[:1]])
        plan.plot(ring[:, 0], ring[:, 1], color="tab:orange", linestyle="--",
                  label=f"support polygon at t={res.t[worst]:.2f} s")  # fmt: skip
        plan.plot(res.points[worst, :, 0], res.points[worst, :, 1], "o", color="tab:orange", markersize=4)
    fig.colorbar(points, ax=plan, label="time [s]", shrink=0.6)
    plan.set_aspect("equal", adjustable="datalim")
    plan.set_xlabel("x ahead [m]")
    plan.set_ylabel("y left [m]")
    plan.grid(True, alpha=0.3)
    plan.legend(loc="best", fontsize="x-small")
    plan.set_title("ZMP in the platform frame")

    margin_ax.plot(res.t, res.tip_margin, color="tab:green")
    margin_ax.axhline(0.0, color="r", linewidth=1)
    value, at = res.min_tip_margin
    margin_ax.set_title(f"tip-over margin: min {value:.4f} m at t={at:.2f} s" + ("  TIPS" if res.tips else ""))
    margin_ax.set_ylabel("margin [m]")
    for k in range(res.friction_usage.shape[1]):
        usage_ax.plot(res.t, res.friction_usage[:, k], label=res.wheel_name(k).replace(" drive", ""))
    usage_ax.axhline(1.0, color="r", linewidth=1)
    usage_ax.set_ylabel(f"friction usage [-] (mu={res.mu:g})")
    legend_beside(usage_ax, res.friction_usage.shape[1])
    for k, name in enumerate(geom.names):
        load_ax.plot(res.t, res.normal[:, k], label=name)
    load_ax.axhline(0.0, color="k", linewidth=0.8)
    load_ax.set_ylabel("normal load [N]")
    load_ax.set_xlabel("time [s]")
    legend_beside(load_ax, len(geom.names))
    for ax in (margin_ax, usage_ax, load_ax):
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    return fig
