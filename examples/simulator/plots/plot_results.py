#!/usr/bin/env python3
"""Figures for qrecover-sim results (python3-matplotlib, headless).

  plot_results.py --trajectory-csv train.csv --experiment-json experiment.json --out DIR

--trajectory-csv (from `qrecover-sim train --trajectory-csv`) gives trajectories.png: the
robot's path untrained, during training and trained, against the path (the seed's Figure 5).
--experiment-json (from `qrecover-sim experiment --json`) gives learning_curves.png: greedy
evaluation pass rate and RMS cross-track against training episodes per configuration, with
95 % bands over seeds (the seed's Figure 7). Either input may be given alone.
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]


def read_episodes(path):
    """Episodes in file order: list of dicts with mode, x, y (lists) and the step count."""
    episodes = {}
    order = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        required = {"episode", "mode", "step", "x", "y", "cross_track"}
        missing = required - set(reader.fieldnames or [])
        if missing:
            sys.exit(f"{path}: not a qrecover-sim trajectory CSV (missing columns: "
                     f"{', '.join(sorted(missing))})")
        for line, row in enumerate(reader, start=2):
            try:
                key = int(row["episode"])
                x, y = float(row["x"]), float(row["y"])
            except (TypeError, ValueError):
                sys.exit(f"{path}:{line}: malformed row")
            if key not in episodes:
                episodes[key] = {"index": key, "mode": row["mode"], "x": [], "y": []}
                order.append(key)
            episodes[key]["x"].append(x)
            episodes[key]["y"].append(y)
    if not order:
        sys.exit(f"{path}: no steps")
    return [episodes[k] for k in order]


def pick_trajectories(episodes):
    """(label, episode) for untrained, during training and trained."""
    picks = []
    trained_before = 0
    for e in episodes:
        e["trained_before"] = trained_before
        if e["mode"] == "train":
            trained_before += 1
    first = episodes[0]
    if first["mode"] == "evaluate":
        picks.append(("untrained: greedy on an empty table", first))
    else:
        picks.append(("untrained: first training episode", first))
    training = [e for e in episodes if e["mode"] == "train"]
    if training:
        middle = training[len(training) // 2]
        picks.append((f"while training: training episode {middle['trained_before'] + 1}", middle))
    evaluations = [e for e in episodes if e["mode"] == "evaluate" and e is not first]
    if evaluations:
        last = evaluations[-1]
        picks.append((f"trained: greedy after {last['trained_before']} training episodes", last))
    return picks


def plot_trajectories(csv_path, out_dir, episode_length_m=4.0, pass_window_m=3.0,
                      tolerance_m=0.05):
    episodes = read_episodes(csv_path)
    picks = pick_trajectories(episodes)
    fig, axes = plt.subplots(len(picks), 1, figsize=(9, 2.6 * len(picks) + 0.6), sharex=True)
    if len(picks) == 1:
        axes = [axes]
    x_max = max(max(e["x"]) for _, e in picks)
    x_end = episode_length_m
    window_start = episode_length_m - pass_window_m
    tol_cm = 100.0 * tolerance_m
    for ax, (label, e), colour in zip(axes, picks, ["#7f7f7f", "#ff7f0e", "#1f77b4"]):
        xs = [0.0] + e["x"]
        ys = [0.0] + [100.0 * v for v in e["y"]]
        ax.axhline(0.0, color="black", lw=1.2, ls="--", label="path (y = 0)")
        ax.fill_between([window_start, x_end], -tol_cm, tol_cm, color="#2ca02c", alpha=0.12,
                        label=f"pass band: ±{tol_cm:g} cm over the last {pass_window_m:g} m")
        ax.plot(xs, ys, color=colour, lw=2.0, label="robot (odometry)")
        ax.set_title(label, fontsize=11, loc="left")
        ax.set_ylabel("y (cm)")
        ax.grid(alpha=0.3)
        lo, hi = min(ys), max(ys)
        pad = max(2.0, 0.15 * (hi - lo))
        ax.set_ylim(min(lo, -1.2 * tol_cm) - pad, max(hi, 1.2 * tol_cm) + pad)
    axes[0].legend(loc="upper left", fontsize=9, ncol=3, framealpha=0.9)
    axes[-1].set_xlabel("x along the path (m)")
    axes[-1].set_xlim(min(-0.05, min(min(e["x"]) for _, e in picks)), x_max + 0.05)
    fig.suptitle("A simulated Magni with a turn-rate bias learns to drive straight", fontsize=12)
    fig.tight_layout()
    path = os.path.join(out_dir, "trajectories.png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_curves(json_path, out_dir):
    with open(json_path) as f:
        try:
            data = json.load(f)
        except json.JSONDecodeError as e:
            sys.exit(f"{json_path}: not JSON ({e})")
    configs = data.get("configs")
    if not configs or "curves" not in configs[0]:
        sys.exit(f"{json_path}: no per-episode curves (write it with qrecover-sim experiment --json)")
    sc = data.get("scenario", {})
    seeds = configs[0]["seeds"]
    fig, (ax_pass, ax_rms) = plt.subplots(2, 1, figsize=(9, 8), sharex=True)
    for c, colour in zip(configs, COLOURS):
        cv = c["curves"]
        x = cv["training_episodes"]
        mean = c["episodes_to_learn"]["mean"]
        label = f"{c['name']} (mean {mean:.2f} episodes to learn)" if mean is not None else c["name"]
        ax_pass.plot(x, [100 * v for v in cv["pass_rate"]], "-o", ms=3, color=colour,
                     label=f"{label}: evaluation passes")
        ax_pass.fill_between(x, [100 * v for v in cv["pass_rate_ci95_lo"]],
                             [100 * v for v in cv["pass_rate_ci95_hi"]], color=colour, alpha=0.2)
        ax_pass.plot(x, [100 * v for v in cv["learned_fraction"]], "--", color=colour, lw=1.3,
                     label=f"{c['name']}: passed at least once")
        ax_rms.plot(x, [1000 * v for v in cv["rms_cross_track_m_median"]], "-o", ms=3,
                    color=colour, label=f"{c['name']}: median")
        ax_rms.fill_between(x, [1000 * v for v in cv["rms_cross_track_m_q25"]],
                            [1000 * v for v in cv["rms_cross_track_m_q75"]], color=colour,
                            alpha=0.2, label=f"{c['name']}: quartiles")
    pi = data.get("pi_baseline")
    if pi:
        ax_rms.axhline(1000 * pi["final_rms_cross_track_m"]["median"], color="black", ls=":",
                       lw=1.5, label="PI baseline (no learning): median")
    tolerance_mm = 1000 * sc.get("pass_tolerance_m", 0.05)
    ax_rms.axhline(tolerance_mm, color="#2ca02c", ls="--", lw=1,
                   label=f"pass limit on max |cross-track| ({tolerance_mm:g} mm)")
    ax_pass.set_ylabel("seeds (%)")
    ax_pass.set_ylim(-2, 102)
    ax_pass.set_title(f"Greedy evaluations over {seeds} seeds (bands: 95 % Wilson interval)",
                      fontsize=11, loc="left")
    ax_pass.legend(loc="lower right", fontsize=8.5)
    ax_pass.grid(alpha=0.3)
    ax_rms.set_yscale("log")
    ax_rms.set_ylabel("RMS cross-track, last 3 m (mm)")
    ax_rms.set_xlabel("training episodes")
    ax_rms.set_title("Tracking error of the greedy policy", fontsize=11, loc="left")
    ax_rms.legend(loc="upper right", fontsize=8.5, ncol=2)
    ax_rms.grid(alpha=0.3, which="both")
    fig.suptitle(f"Learning curves: bias {sc.get('bias_deg_s', '?')} deg/s, "
                 f"{sc.get('speed_m_s', '?')} m/s, period {sc.get('period_s', '?')} s",
                 fontsize=12)
    fig.tight_layout()
    path = os.path.join(out_dir, "learning_curves.png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectory-csv", help="CSV from qrecover-sim train --trajectory-csv")
    parser.add_argument("--experiment-json", help="JSON from qrecover-sim experiment --json")
    parser.add_argument("--out", required=True, help="folder for the PNG files")
    parser.add_argument("--episode-length-m", type=float, default=4.0,
                        help="the train run's --episode-length (for the pass band)")
    parser.add_argument("--pass-window-m", type=float, default=3.0)
    parser.add_argument("--pass-tolerance-m", type=float, default=0.05)
    args = parser.parse_args()
    if not args.trajectory_csv and not args.experiment_json:
        parser.error("give --trajectory-csv and/or --experiment-json")
    os.makedirs(args.out, exist_ok=True)
    for source in (args.trajectory_csv, args.experiment_json):
        if source and not os.path.isfile(source):
            sys.exit(f"{source}: no such file")
    if args.trajectory_csv:
        print("wrote " + plot_trajectories(args.trajectory_csv, args.out, args.episode_length_m,
                                           args.pass_window_m, args.pass_tolerance_m))
    if args.experiment_json:
        print("wrote " + plot_curves(args.experiment_json, args.out))


if __name__ == "__main__":
    main()
