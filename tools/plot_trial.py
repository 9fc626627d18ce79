#!/usr/bin/python3
"""Figures of one trial folder written by `canefollow sim`.

Usage: /usr/bin/python3 tools/plot_trial.py RUN_DIR

Writes into RUN_DIR:
  top_view.png           person (pelvis) and robot paths seen from above, with the robot's
                         heading every few seconds
  errors_over_time.png   following error x, y, theta against the true body pose
                         (`tracking`) and against the robot's own estimate (`tracking_self`)
  errors_by_segment.png  mean absolute errors per named path segment
  estimation.png         raw point-foot estimate against the true point-foot pose
Needs Debian's python3-matplotlib and python3-numpy only.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_log(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    cols = {}
    for i, name in enumerate(header):
        values = [r[i] for r in rows if len(r) == len(header)]
        try:
            cols[name] = np.array([float(v) for v in values])
        except ValueError:
            cols[name] = np.array(values)
    return cols


def wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def top_view(log, summary, out):
    fig, ax = plt.subplots(figsize=(8, 7))
    ax.plot(log["person_world_x_m"], log["person_world_y_m"], color="tab:blue", lw=1.5,
            label="person (pelvis, true)")
    ax.plot(log["robot_world_x_m"], log["robot_world_y_m"], color="tab:orange", lw=1.2,
            label="robot centre (true)")
    t = log["t_s"]
    step = max(1, int(round(2.0 / max(1e-9, np.median(np.diff(t)))))) if len(t) > 2 else 1
    for i in range(0, len(t), step):
        x, y, th = log["robot_world_x_m"][i], log["robot_world_y_m"][i], log["robot_world_theta_rad"][i]
        ax.arrow(x, y, 0.5 * math.cos(th), 0.5 * math.sin(th), width=0.03, color="tab:orange",
                 alpha=0.5, length_includes_head=True)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("world x (m)")
    ax.set_ylabel("world y (m)")
    ax.set_title(title(summary) + "\ntop view (arrows: robot heading every 2 s)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "top_view.png"), dpi=110)
    plt.close(fig)


def title(s):
    return "{scenario}, {subject}, {ground}, method {method}, {sensing}, seed {seed}".format(**s)


def errors_over_time(log, summary, out):
    t = log["t_s"]
    tx, ty, tth = log["target_x_m"], log["target_y_m"], log["target_theta_rad"]
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    series = [
        ("tracking (true body)", log["true_body_x_m"], log["true_body_y_m"], log["true_body_theta_rad"], "tab:blue"),
        ("tracking_self (own estimate)", log["est_phc_x_m"], log["est_phc_y_m"], log["est_phc_theta_rad"], "tab:red"),
    ]
    for name, x, y, th, color in series:
        axes[0].plot(t, 100 * (tx - x), color=color, lw=0.8, label=name)
        axes[1].plot(t, 100 * (ty - y), color=color, lw=0.8, label=name)
        axes[2].plot(t, np.degrees(wrap(tth - th)), color=color, lw=0.8, label=name)
    axes[0].set_ylabel("e_x (cm)")
    axes[1].set_ylabel("e_y (cm)")
    axes[2].set_ylabel("e_theta (deg)")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.axhline(0, color="k", lw=0.5)
    state = log.get("safety_state")
    if state is not None:
        following = np.array([s == "following" for s in state])
        for ax in axes:
            ax.fill_between(t, 0, 1, where=~following, transform=ax.get_xaxis_transform(),
                            color="grey", alpha=0.15, lw=0)
    axes[0].legend(loc="upper right")
    axes[0].set_title(title(summary) + "\nerror = target - pose (grey: not following)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "errors_over_time.png"), dpi=110)
    plt.close(fig)


def errors_by_segment(summary, out):
    segs = summary.get("segments", [])
    if not segs:
        return
    names = [s["name"] for s in segs] + ["overall"]
    kinds = ["tracking", "tracking_pointfoot", "tracking_self"]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    keys = [("x_mean_abs_m", 100, "mean |e_x| (cm)"), ("y_mean_abs_m", 100, "mean |e_y| (cm)"),
            ("theta_mean_abs_deg", 1, "mean |e_theta| (deg)")]
    width = 0.8 / len(kinds)
    for ax, (key, scale, label) in zip(axes, keys):
        for k, kind in enumerate(kinds):
            vals = [s[kind][key] for s in segs] + [summary[kind][key]]
            vals = [scale * v if v is not None else float("nan") for v in vals]
            ax.bar(np.arange(len(names)) + (k - 1) * width, vals, width, label=kind)
        ax.set_xticks(np.arange(len(names)))
        ax.set_xticklabels(names)
        ax.set_ylabel(label)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(title(summary) + ": errors by segment")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "errors_by_segment.png"), dpi=110)
    plt.close(fig)


def estimation(log, summary, out):
    t = log["t_s"]
    fig, axes = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    axes[0].plot(t, log["true_phc_x_m"], "k", lw=1, label="true point-foot x")
    axes[0].plot(t, log["raw_phc_x_m"], "tab:red", lw=0.7, label="raw P_hc x (eq. 11)")
    axes[0].plot(t, log["est_phc_x_m"], "tab:green", lw=0.9, label="est P_hc x (controller)")
    axes[0].plot(t, log["true_body_x_m"], "tab:blue", lw=0.9, label="true body x")
    axes[1].plot(t, log["true_phc_y_m"], "k", lw=1, label="true point-foot y")
    axes[1].plot(t, log["raw_phc_y_m"], "tab:red", lw=0.7, label="raw P_hc y")
    axes[1].plot(t, log["est_phc_y_m"], "tab:green", lw=0.9, label="est P_hc y")
    axes[1].plot(t, log["true_body_y_m"], "tab:blue", lw=0.9, label="true body y")
    axes[0].set_ylabel("x in body frame (m)")
    axes[1].set_ylabel("y in body frame (m)")
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[0].set_title(title(summary) + "\nthe person in the robot's body frame")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "estimation.png"), dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = sys.argv[1]
    log = read_log(os.path.join(out, "log.csv"))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    top_view(log, summary, out)
    errors_over_time(log, summary, out)
    errors_by_segment(summary, out)
    estimation(log, summary, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
