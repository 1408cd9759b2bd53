#!/usr/bin/env python3
"""Figures for qrecover-sim results (python3-matplotlib, headless).

  plot_results.py --trajectory-csv train.csv --experiment-json experiment.json --out DIR

--trajectory-csv (from `qrecover-sim train --trajectory-csv`) gives trajectories.png: the
robot's path untrained, during training and trained, against the path (the seed's Figure 5);
where the simulator's true position differs from the pose the learner saw (a flat tyre, a
localizer), it is drawn dotted beside it.
--experiment-json (from `qrecover-sim experiment --json`) gives learning_curves.png: greedy
evaluation pass rate and RMS cross-track against training episodes per configuration, with
95 % bands over seeds (the seed's Figure 7). --qtable (from `qrecover-sim train --qtable`)
gives table.png: per state, the value of every action, the greedy choice among the tried
actions, how often each pair was updated and the net turn rate the robot is commanded there (the
greedy action plus the learned trim: the two share the correction, so neither alone is the
damage); given the train run's --trajectory-csv too, it also estimates the damage as the turn
command that drives this robot straight (a number to check on the robot). Any input may be
given alone. --route-trajectory-csv (from `qrecover-sim train --route R --eval-untrained`)
gives route_laps.png: the route's laps from above and their cross-track along the lap, with the
PI's lap from --pi-trajectory-csv (`qrecover-sim experiment --route R --pi-trajectory-csv`).
"""
import argparse
import csv
import json
import os
import sys

import matplotlib
import matplotlib.colors

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]


def read_episodes(path):
    """Episodes in file order: list of dicts with mode and the x, y and action of every step."""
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
                cross_track = float(row["cross_track"])
                action = int(row["action"]) if row.get("action") not in (None, "") else None
                # The simulator's CSV has the true position too (the ROS node's has not).
                true_xy = ((float(row["true_x"]), float(row["true_y"]))
                           if row.get("true_x") not in (None, "") else None)
            except (TypeError, ValueError):
                sys.exit(f"{path}:{line}: malformed row")
            if key not in episodes:
                episodes[key] = {"index": key, "mode": row["mode"], "x": [], "y": [],
                                 "cross_track": [], "action": [], "true_x": [], "true_y": []}
                order.append(key)
            episodes[key]["x"].append(x)
            episodes[key]["y"].append(y)
            if true_xy is not None:
                episodes[key]["true_x"].append(true_xy[0])
                episodes[key]["true_y"].append(true_xy[1])
            episodes[key]["cross_track"].append(cross_track)
            episodes[key]["action"].append(action)
    if not order:
        sys.exit(f"{path}: no steps")
    return [episodes[k] for k in order]


def pick_trajectories(episodes):
    """(label, episode) for untrained, the first training episode and trained."""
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
    if training and training[0] is not first:
        # The first training episode is the wildest: how far learning takes the robot off the path.
        reach = max(abs(v) for v in training[0]["cross_track"]) if training[0]["y"] else 0.0
        picks.append((f"while learning: the first training episode "
                      f"(max |cross-track| {100.0 * reach:.1f} cm)", training[0]))
    evaluations = [e for e in episodes if e["mode"] == "evaluate" and e is not first]
    if evaluations:
        last = evaluations[-1]
        picks.append((f"trained: greedy after {last['trained_before']} training episodes", last))
    return picks


def truth_differs(e, by_m=0.001):
    """Whether the episode has a true position that differs from the reported one."""
    return len(e["true_x"]) == len(e["x"]) and any(
        abs(tx - x) > by_m or abs(ty - y) > by_m
        for tx, ty, x, y in zip(e["true_x"], e["true_y"], e["x"], e["y"]))


def plot_trajectories(csv_path, out_dir, episode_length_m=4.0, pass_window_m=3.0,
                      tolerance_m=0.05, file_name="trajectories.png",
                      title="A simulated Magni with a turn-rate bias learns to drive straight"):
    episodes = read_episodes(csv_path)
    picks = pick_trajectories(episodes)
    # The robot on the floor, where the pose the learner saw is not it (an odometry blind to a
    # damage, or one corrected by a localizer).
    with_truth = any(truth_differs(e) for _, e in picks)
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
        ax.plot(xs, ys, color=colour, lw=2.0,
                label="robot: the pose the learner saw" if with_truth else "robot (odometry)")
        if with_truth and truth_differs(e):
            true_ys = [0.0] + [100.0 * v for v in e["true_y"]]
            ax.plot([0.0] + e["true_x"], true_ys, color=colour, lw=1.6, ls=":",
                    label="robot: its true position")
            ys = ys + true_ys
        ax.set_title(label, fontsize=11, loc="left")
        ax.set_ylabel("y (cm)")
        ax.grid(alpha=0.3)
        lo, hi = min(ys), max(ys)
        pad = max(2.0, 0.15 * (hi - lo))
        ax.set_ylim(min(lo, -1.2 * tol_cm) - pad, max(hi, 1.2 * tol_cm) + pad)
    axes[0].legend(loc="upper left", fontsize=9, ncol=3, framealpha=0.9)
    axes[-1].set_xlabel("x along the path (m)")
    axes[-1].set_xlim(min(-0.05, min(min(e["x"]) for _, e in picks)), x_max + 0.05)
    fig.suptitle(title, fontsize=12)
    fig.tight_layout()
    path = os.path.join(out_dir, file_name)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def driven_m(e):
    """Metres driven from the episode's first step, at each step."""
    out = [0.0]
    for i in range(1, len(e["x"])):
        out.append(out[-1] + ((e["x"][i] - e["x"][i - 1]) ** 2 + (e["y"][i] - e["y"][i - 1]) ** 2)
                   ** 0.5)
    return out


def plot_route_laps(csv_path, pi_csv_path, out_dir, tolerance_m=0.05):
    """route_laps.png: a route's laps from above and their cross-track along the lap, untrained,
    the first training lap and trained (from `train --route R --eval-untrained`), with the PI
    baseline's lap (from `experiment --pi-trajectory-csv`)."""
    picks = pick_trajectories(read_episodes(csv_path))
    # The labels without pick_trajectories' reach: the legend gives every lap's.
    laps = [(label.split(" (max")[0].replace("episode", "lap"), e, colour)
            for (label, e), colour in zip(picks, ["#7f7f7f", "#ff7f0e", "#1f77b4"])]
    if pi_csv_path:
        pi = read_episodes(pi_csv_path)[0]
        laps.append(("PI with the route's feed-forward (no learning)", pi, "#9467bd"))
    fig, (top, side) = plt.subplots(1, 2, figsize=(13, 6.4),
                                    gridspec_kw={"width_ratios": [1, 1.5]})
    tol_cm = 100.0 * tolerance_m
    for label, e, colour in laps:
        worst = 100.0 * max(abs(v) for v in e["cross_track"])
        top.plot(e["x"], e["y"], color=colour, lw=1.6, label=label)
        side.plot(driven_m(e), [100.0 * v for v in e["cross_track"]], color=colour, lw=1.4,
                  label=f"{label}: max |cross-track| {worst:.1f} cm")
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_title("from above (odometry)", fontsize=11, loc="left")
    top.grid(alpha=0.3)
    side.axhspan(-tol_cm, tol_cm, color="#2ca02c", alpha=0.12,
                 label=f"pass band: ±{tol_cm:g} cm")
    side.axhline(0.0, color="black", lw=1.0, ls="--")
    side.set_xlabel("distance driven in the lap (m, between the reported poses)")
    side.set_ylabel("cross-track (cm)")
    side.set_title("off the route, along the lap", fontsize=11, loc="left")
    side.grid(alpha=0.3)
    side.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=8)
    fig.suptitle("A simulated Magni learns a route: its laps untrained, while learning, trained, "
                 "and a PI's", fontsize=12)
    fig.tight_layout()
    path = os.path.join(out_dir, "route_laps.png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_curves(json_path, out_dir, file_name="learning_curves.png"):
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
    extras = []
    if sc.get("latency_s"):
        extras.append(f"latency {sc['latency_s']:g} s")
    if sc.get("motor_ratio", 1.0) != 1.0:
        extras.append(f"motor ratio {sc['motor_ratio']:g}")
    if sc.get("turn_noise_deg_s"):
        extras.append(f"turn noise {sc['turn_noise_deg_s']:g} deg/s")
    if sc.get("magni_limits"):
        extras.append("Magni limits")
    fig.suptitle(f"Learning curves: bias {sc.get('bias_deg_s', '?')} deg/s, "
                 f"{sc.get('speed_m_s', '?')} m/s, period {sc.get('period_s', '?')} s"
                 + ("\n" + ", ".join(extras) if extras else ""), fontsize=12)
    fig.tight_layout()
    path = os.path.join(out_dir, file_name)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def read_qtable(path):
    """(bin_edges_deg, actions_deg_s, q rows, visit rows, config name, trim deg/s, speed m/s) of
    a qrecover table file."""
    edges, actions, q, visits, name, trim, speed = [], {}, {}, {}, "?", 0.0, 0.0
    with open(path) as f:
        lines = f.read().splitlines()
    if not lines or not lines[0].startswith("qrecover-qtable "):
        sys.exit(f"{path}:1: not a qrecover table file")
    for number, line in enumerate(lines, start=1):
        key, _, rest = line.partition(": ")
        try:
            if key == "config":
                name = rest
            elif key == "trim_rad_s":
                trim = float(rest) * 180.0 / 3.141592653589793
            elif key == "bin_edges_rad":
                edges = [float(v) * 180.0 / 3.141592653589793 for v in rest.split()]
            elif key.startswith("action "):
                actions[int(key.split()[1])] = float(rest.split()[1]) * 180.0 / 3.141592653589793
                speed = float(rest.split()[0])
            elif key.startswith("q "):
                q[int(key.split()[1])] = [float(v) for v in rest.split()]
            elif key.startswith("visits "):
                visits[int(key.split()[1])] = [int(v) for v in rest.split()]
        except (IndexError, ValueError):
            sys.exit(f"{path}:{number}: malformed line: {line[:60]}")
    if not q or len(q) != len(visits):
        sys.exit(f"{path}: no Q rows or visit rows")
    states = sorted(q)
    return (edges, [actions[a] for a in sorted(actions)], [q[s] for s in states],
            [visits[s] for s in states], name, trim, speed)


def state_labels(edges, states):
    """'< -20', '-20..-15', ... for the angle bins; bins repeat for product states."""
    bins = [f"< {edges[0]:g}"] + [f"{a:g}..{b:g}" for a, b in zip(edges, edges[1:])] + \
        [f"> {edges[-1]:g}"] if edges else [str(s) for s in range(states)]
    per_angle = max(1, states // len(bins))
    return [bins[s // per_angle] + (f" / prev {s % per_angle}" if per_angle > 1 else "")
            for s in range(states)]


def greedy_actions(q, visits):
    """Per state, the greedy action among the tried ones (what an evaluation does); None when
    nothing was tried there."""
    out = []
    for qr, nr in zip(q, visits):
        tried = [a for a in range(len(qr)) if nr[a] > 0]
        out.append(max(tried, key=lambda a: qr[a]) if tried else None)
    return out


def straight_command(csv_path, actions, trim, window_start_m):
    """The damage as a number to check on the robot: the mean turn command (deg/s) of the last
    evaluation's steps past window_start_m along the path (each step's action plus the saved
    trim), and how many steps it averages; None without an evaluation or its actions."""
    evaluations = [e for e in read_episodes(csv_path) if e["mode"] == "evaluate"]
    if not evaluations:
        return None
    last = evaluations[-1]
    turns = [actions[a] + trim for x, a in zip(last["x"], last["action"])
             if x >= window_start_m and a is not None and 0 <= a < len(actions)]
    return (sum(turns) / len(turns), len(turns)) if turns else None


def plot_table(qtable_path, out_dir, csv_path=None, window_start_m=1.0):
    edges, actions, q, visits, name, trim, speed = read_qtable(qtable_path)
    states = len(q)
    fig, (ax_q, ax_n, ax_net) = plt.subplots(
        1, 3, figsize=(16, 0.45 * states + 2.8), sharey=True,
        gridspec_kw={"width_ratios": [5, 5, 2.2]})
    tried_q = [[v if n > 0 else float("nan") for v, n in zip(qr, nr)] for qr, nr in zip(q, visits)]
    image = ax_q.imshow(tried_q, aspect="auto", cmap="viridis")
    fig.colorbar(image, ax=ax_q, label="Q (tried pairs; blank: never updated)")
    counts = ax_n.imshow([[max(n, 0.5) for n in row] for row in visits], aspect="auto",
                         cmap="magma", norm=matplotlib.colors.LogNorm())
    fig.colorbar(counts, ax=ax_n, label="updates (log)")
    greedy = greedy_actions(q, visits)
    for s in range(states):
        if greedy[s] is not None:
            for ax in (ax_q, ax_n):
                ax.add_patch(plt.Rectangle((greedy[s] - 0.5, s - 0.5), 1, 1, fill=False,
                                           edgecolor="red", lw=2.2))
        for a in range(len(actions)):
            ax_n.text(a, s, str(visits[s][a]), ha="center", va="center", fontsize=7,
                      color="white" if visits[s][a] < 10 else "black")
    labels = [f"{a:g}" for a in actions]
    for ax, title in ((ax_q, "value of each action"), (ax_n, "how often it was learnt")):
        ax.set_xticks(range(len(actions)))
        ax.set_xticklabels(labels)
        ax.set_xlabel("action: turn rate (deg/s)")
        ax.set_title(title + " (red: the greedy choice)", fontsize=11, loc="left")
    net = [actions[g] + trim if g is not None else float("nan") for g in greedy]
    ax_net.barh(range(states), [0.0 if v != v else v for v in net], color="#1f77b4")
    for s, v in enumerate(net):
        ax_net.text(0.0, s, "untried" if v != v else f"{v:+.1f}", va="center", fontsize=8,
                    ha="left" if v != v or v < 0 else "right")
    ax_net.axvline(0.0, color="black", lw=0.8)
    ax_net.set_xlabel("deg/s")
    ax_net.set_title("net turn command", fontsize=11, loc="left")
    ax_q.set_yticks(range(states))
    ax_q.set_yticklabels(state_labels(edges, states), fontsize=8)
    ax_q.set_ylabel("state: combined angle (deg)")
    title = (f"What '{name}' learnt ({os.path.basename(qtable_path)}): net turn command = greedy "
             f"action + learned trim ({trim:+.1f} deg/s); the two share the correction, neither "
             f"alone is the damage")
    estimate = straight_command(csv_path, actions, trim, window_start_m) if csv_path else None
    if estimate:
        line = (f"drives straight with a mean turn command of {estimate[0]:+.1f} deg/s at "
                f"{speed:g} m/s (last evaluation, {estimate[1]} steps past {window_start_m:g} m, "
                f"saved trim): on the robot, ({speed:g} m/s, {estimate[0]:+.1f} deg/s) should "
                f"drive straight")
        print(line)
        title += "\n" + line
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = os.path.join(out_dir, "table.png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectory-csv", help="CSV from qrecover-sim train --trajectory-csv")
    parser.add_argument("--experiment-json", help="JSON from qrecover-sim experiment --json")
    parser.add_argument("--qtable", help="table file from qrecover-sim train --qtable")
    parser.add_argument("--curves-name", default="learning_curves.png",
                        help="file name of the learning-curve figure in --out")
    parser.add_argument("--trajectories-name", default="trajectories.png",
                        help="file name of the --trajectory-csv figure in --out")
    parser.add_argument("--trajectories-title",
                        default="A simulated Magni with a turn-rate bias learns to drive straight",
                        help="title of the --trajectory-csv figure")
    parser.add_argument("--out", required=True, help="folder for the PNG files")
    parser.add_argument("--episode-length-m", type=float, default=4.0,
                        help="the train run's --episode-length (for the pass band)")
    parser.add_argument("--pass-window-m", type=float, default=3.0)
    parser.add_argument("--pass-tolerance-m", type=float, default=0.05)
    parser.add_argument("--route-trajectory-csv",
                        help="CSV from qrecover-sim train --route R --eval-untrained "
                             "--trajectory-csv: route_laps.png")
    parser.add_argument("--pi-trajectory-csv",
                        help="CSV from qrecover-sim experiment --route R --pi-trajectory-csv: the "
                             "PI's lap in route_laps.png")
    args = parser.parse_args()
    if not (args.trajectory_csv or args.experiment_json or args.qtable or
            args.route_trajectory_csv):
        parser.error("give --trajectory-csv, --experiment-json, --qtable and/or "
                     "--route-trajectory-csv")
    if args.pi_trajectory_csv and not args.route_trajectory_csv:
        parser.error("--pi-trajectory-csv needs --route-trajectory-csv")
    os.makedirs(args.out, exist_ok=True)
    for source in (args.trajectory_csv, args.experiment_json, args.qtable,
                   args.route_trajectory_csv, args.pi_trajectory_csv):
        if source and not os.path.isfile(source):
            sys.exit(f"{source}: no such file")
    if args.trajectory_csv:
        print("wrote " + plot_trajectories(args.trajectory_csv, args.out, args.episode_length_m,
                                           args.pass_window_m, args.pass_tolerance_m,
                                           args.trajectories_name, args.trajectories_title))
    if args.experiment_json:
        print("wrote " + plot_curves(args.experiment_json, args.out, args.curves_name))
    if args.qtable:
        print("wrote " + plot_table(args.qtable, args.out, args.trajectory_csv,
                                    args.episode_length_m - args.pass_window_m))
    if args.route_trajectory_csv:
        print("wrote " + plot_route_laps(args.route_trajectory_csv, args.pi_trajectory_csv,
                                         args.out, args.pass_tolerance_m))


if __name__ == "__main__":
    main()
