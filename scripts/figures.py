#!/usr/bin/python3
"""The paper's figures from MIMI recordings (one SQLite file per session).

    /usr/bin/python3 scripts/figures.py REC.sqlite... --out DIR [--eval EVAL.json]
                     [--oracle R] [--trajectory-session N]

Writes, as PNG and PDF, into DIR:
  reward_vs_episodes   true reward of MIMI (phase B) by episode against random interfaces (phase A)
                       and the oracle, mean and standard error across recordings
  mi_vs_episodes       the MI score of MIMI's interfaces by episode against random interfaces'
  mi_vs_reward         every block's MI score against its true reward, Spearman's rho in the title
                       beside the ceiling the reward's own noise sets (mimi eval's
                       reward_split_half: its even against its odd episodes) and, with --eval, the
                       rho the interfaces alone explain (interface_rho); both rhos also go to stderr
  final_theta          (cursor) polar histogram of the last MIMI interface's rotation across
                       recordings, with the simulated users' intuitive angles
  final_params         (lander) the last MIMI interface's 2x4 matrix, averaged across recordings
  trajectories         the paths under the first and the last MIMI interface of one recording

The MI of a block is the score the study recorded (online, the config's estimator_seeds seeds)
unless --eval names the JSON that `mimi eval --json` printed for these recordings (10 seeds by
default): then its scores are used. Run with /usr/bin/python3, the interpreter that sees Debian's
numpy, scipy and matplotlib (scripts/setup installs them). Bad input prints one line on stderr and
exits with status 2.
"""

import argparse
import json
import math
import os
import sqlite3
import sys

# The straight-to-target oracle's reward (README.md, "The tasks"): what `mimi pilot --task cursor`
# measures. The lander has no such line (its ground truth is success).
ORACLE_REWARD = {"cursor": -0.0769}

# The lander's observation is relative to the screen centre and the pad height
# (envs/lunar_lander.cpp, update_observation): x_obs = (x - W/2) / (W/2) with W = 600/30 m, and
# the pad lies at y_obs = -(18/30) / (400/30/2), where the legs touch it.
LANDER_HALF_WIDTH = 10.0
LANDER_PAD_Y = -(18.0 / 30.0) / (400.0 / 30.0 / 2.0)
# The rows and columns of the lander's 2x4 interface (README.md, "Interfaces").
LANDER_ROWS = ["main engine", "lateral"]
LANDER_COLUMNS = ["finger 1", "finger 2", "finger 3", "finger 4"]

MIMI_COLOR = "#1f6fb4"
RANDOM_COLOR = "#8c8c8c"
ORACLE_COLOR = "#2a9d3a"
# The cursor's final interface is a rotation (final_theta), the lander's a 2x4 matrix
# (final_params).
FIGURES = {"cursor": ["reward_vs_episodes", "mi_vs_episodes", "mi_vs_reward", "final_theta",
                      "trajectories"],
           "lander": ["reward_vs_episodes", "mi_vs_episodes", "mi_vs_reward", "final_params",
                      "trajectories"]}


class BadInput(Exception):
    """Input the user named that cannot be used: reported as one line, exit status 2."""


def import_plotting():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
        from scipy import stats
    except ImportError as e:
        raise BadInput(f"{e.name} is missing: run scripts/setup (python3-numpy, python3-scipy, "
                       f"python3-matplotlib) and use /usr/bin/python3") from e
    return plt, np, stats


# ---- reading recordings ----------------------------------------------------------------------

def open_recording(path):
    if not os.path.isfile(path):
        raise BadInput(f"{path}: no such recording")
    # A read-write connection (used for reads only): read-only ones leave WAL files behind.
    try:
        db = sqlite3.connect(path)
        version = db.execute("PRAGMA user_version").fetchone()[0]
        tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    except sqlite3.DatabaseError as e:
        raise BadInput(f"{path}: not a MIMI recording ({e})") from e
    if version < 1 or not {"session", "blocks", "episodes", "steps"} <= tables:
        raise BadInput(f"{path}: not a MIMI recording")
    return db


def load_recording(path):
    """The session, and its blocks with their episodes' rewards (steps are read on demand)."""
    db = open_recording(path)
    task, seed, source, config = db.execute(
        "SELECT task, seed, source, config FROM session WHERE id = 1").fetchone()
    blocks = []
    for block_id, phase, phase_index, params, mi, true_reward in db.execute(
            "SELECT id, phase, phase_index, params, mi, true_reward FROM blocks ORDER BY id"):
        rewards = [r for (r,) in db.execute(
            "SELECT true_reward FROM episodes WHERE block_id = ? ORDER BY idx", (block_id,))]
        blocks.append({"id": block_id, "phase": phase, "phase_index": phase_index,
                       "params": json.loads(params), "mi": mi, "true_reward": true_reward,
                       "episode_rewards": rewards})
    db.close()
    return {"path": path, "task": task, "seed": seed, "source": json.loads(source),
            "config": json.loads(config), "blocks": blocks}


def load_trajectories(path, block_id):
    """Per episode of the block: its positions (each step's state, then the final one) and goal."""
    db = open_recording(path)
    out = []
    for episode_id, goal, final_state, success in db.execute(
            "SELECT id, goal, final_state, success FROM episodes WHERE block_id = ? ORDER BY idx",
            (block_id,)):
        states = [json.loads(s) for (s,) in db.execute(
            "SELECT state FROM steps WHERE episode_id = ? ORDER BY t", (episode_id,))]
        states.append(json.loads(final_state))
        out.append({"states": states, "goal": json.loads(goal), "success": bool(success)})
    db.close()
    return out


def apply_eval(recordings, eval_path):
    """Replaces the recorded MI of each block by the score `mimi eval --json` gave it. Returns
    the report's pooled interface_rho (what the interfaces alone explain), or None."""
    try:
        with open(eval_path) as f:
            report = json.load(f)
        rows = report["blocks"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise BadInput(f"--eval {eval_path}: not the JSON of `mimi eval --json` ({e})") from e
    scores = {}
    for row in rows:
        for key in (os.path.realpath(row["file"]), os.path.basename(row["file"])):
            scores[(key, row["block"])] = row["mi"]
    missing = 0
    for rec in recordings:
        for b in rec["blocks"]:
            if b["phase"] not in ("A", "B"):
                continue
            for key in (os.path.realpath(rec["path"]), os.path.basename(rec["path"])):
                if (key, b["id"]) in scores:
                    b["mi"] = scores[(key, b["id"])]
                    break
            else:
                missing += 1
    if missing:
        print(f"figures: warning: --eval {eval_path} has no score for {missing} blocks; "
              f"their recorded MI is used", file=sys.stderr)
    reference = report.get("interface_rho")
    return reference.get("pooled") if isinstance(reference, dict) else None


# ---- what the figures show -------------------------------------------------------------------

def phase_blocks(rec, phase):
    return [b for b in rec["blocks"] if b["phase"] == phase and b["episode_rewards"]]


def mean_and_se(np, columns):
    """Per position: the mean across recordings and its standard error (NaN below 2 values)."""
    means, ses = [], []
    for values in columns:
        v = np.asarray(values, dtype=float)
        means.append(v.mean() if v.size else math.nan)
        ses.append(v.std(ddof=1) / math.sqrt(v.size) if v.size > 1 else math.nan)
    return np.asarray(means), np.asarray(ses)


def mimi_curve(np, recordings, value):
    """x: phase B's episodes done at each block's end; y: value(block), mean and SE across
    recordings."""
    per_position = []
    episodes_done = []
    for rec in recordings:
        done = 0
        for k, b in enumerate(phase_blocks(rec, "B")):
            done += len(b["episode_rewards"])
            v = value(b)
            if k == len(per_position):
                per_position.append([])
                episodes_done.append([])
            episodes_done[k].append(done)
            if v is not None:
                per_position[k].append(v)
    x = np.asarray([np.mean(d) for d in episodes_done])
    mean, se = mean_and_se(np, per_position)
    return x, mean, se


def random_level(np, recordings, value):
    """Phase A's mean of value(block) per recording, then mean and SE across recordings."""
    per_recording = []
    for rec in recordings:
        values = [value(b) for b in phase_blocks(rec, "A")]
        values = [v for v in values if v is not None]
        if values:
            per_recording.append(np.mean(values))
    mean, se = mean_and_se(np, [per_recording])
    return mean[0], se[0], len(per_recording)


def block_reward(b):
    return float(sum(b["episode_rewards"]) / len(b["episode_rewards"]))


def block_mi(b):
    return b["mi"]


def reward_label(task):
    """The ground truth's name: the cursor's reward (README.md), the lander's success."""
    return "success rate (ground truth)" if task == "lander" else "ground-truth reward"


def reward_axis(ax, task):
    """A success rate spans 0..1 whatever the data (all-failed sessions would plot as noise)."""
    if task == "lander":
        ax.set_ylim(-0.05, 1.05)


def sessions_label(n):
    return f"{n} session" + ("" if n == 1 else "s")


# ---- drawing ---------------------------------------------------------------------------------

def style(plt):
    plt.rcParams.update({
        "figure.dpi": 100, "savefig.dpi": 150, "font.size": 11, "axes.titlesize": 12,
        "axes.labelsize": 11, "legend.fontsize": 9.5, "axes.spines.top": False,
        "axes.spines.right": False, "axes.grid": True, "grid.alpha": 0.3,
        "legend.frameon": False})


def band(np, ax, x, mean, se, color, label):
    """A mean curve with its standard-error band (where there is one)."""
    ax.plot(x, mean, color=color, lw=2, marker="o", ms=3.5, label=label)
    ok = ~np.isnan(se)
    if ok.any():
        ax.fill_between(x[ok], (mean - se)[ok], (mean + se)[ok], color=color, alpha=0.2, lw=0)


def level(ax, mean, se, color, label, linestyle="--"):
    if math.isnan(mean):
        return
    ax.axhline(mean, color=color, lw=1.8, ls=linestyle, label=label)
    if not math.isnan(se):
        ax.axhspan(mean - se, mean + se, color=color, alpha=0.15, lw=0)


def save(fig, out_dir, name):
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out_dir, f"{name}.{ext}"))


def note(ax, text):
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="#555555")


def mimi_against_random(np, ax, recordings, value, mimi_label):
    """Phase B's curve over its episodes and phase A's level; True when either has data."""
    x, mean, se = mimi_curve(np, recordings, value)
    if x.size:
        band(np, ax, x, mean, se, MIMI_COLOR, mimi_label)
        ax.set_xlim(0, x.max() * 1.02)
    r_mean, r_se, _ = random_level(np, recordings, value)
    level(ax, r_mean, r_se, RANDOM_COLOR, "random interfaces (phase A), mean")
    return bool(x.size) or not math.isnan(r_mean)


def draw_reward_vs_episodes(plt, np, recordings, oracle, out_dir):
    task = recordings[0]["task"]
    fig, ax = plt.subplots(figsize=(7, 4.3))
    has_data = mimi_against_random(np, ax, recordings, block_reward, "MIMI (phase B), mean per interface")
    if oracle is not None:
        ax.axhline(oracle, color=ORACLE_COLOR, lw=1.8, ls=":", label=f"oracle ({oracle:g})")
    if not has_data:
        note(ax, "no block of phase A or B")
    ax.set_xlabel("episodes in phase B")
    ax.set_ylabel(f"{reward_label(task)} (higher is better)")
    reward_axis(ax, task)
    ax.set_title(f"{reward_label(task).capitalize()}, {task} ({sessions_label(len(recordings))})\n"
                 f"bands: \u00b1 standard error across sessions", fontsize=11)
    ax.legend(loc="best")
    save(fig, out_dir, "reward_vs_episodes")
    plt.close(fig)


def draw_mi_vs_episodes(plt, np, recordings, out_dir):
    fig, ax = plt.subplots(figsize=(7, 4.3))
    if not mimi_against_random(np, ax, recordings, block_mi, "MIMI (phase B), each interface's score"):
        note(ax, "no scored block of phase A or B")
    ax.set_xlabel("episodes in phase B")
    ax.set_ylabel("MI score (nats)")
    ax.set_title(f"MI score of the interfaces, {recordings[0]['task']} "
                 f"({sessions_label(len(recordings))})\n"
                 f"bands: \u00b1 standard error across sessions", fontsize=11)
    ax.legend(loc="best")
    save(fig, out_dir, "mi_vs_episodes")
    plt.close(fig)


def spearman(stats, a, b):
    """Spearman's rho, NaN where undefined (and where scipy would warn): fewer than 3 pairs, or a
    constant side (the lander's success rate is often 0 everywhere in short sessions)."""
    defined = len(a) > 2 and len(set(a)) > 1 and len(set(b)) > 1
    return stats.spearmanr(a, b).correlation if defined else math.nan


def reward_split_half(stats, blocks):
    """mimi eval's reward_split_half: rho between the blocks' mean reward over their even-numbered
    and over their odd-numbered episodes, how well the ground truth agrees with itself."""
    rewards = [b["episode_rewards"] for b in blocks if len(b["episode_rewards"]) > 1]
    return spearman(stats, [sum(r[0::2]) / len(r[0::2]) for r in rewards],
                    [sum(r[1::2]) / len(r[1::2]) for r in rewards])


def rho_text(rho, digits=2):
    return "undefined" if math.isnan(rho) else f"{rho:.{digits}f}"


def draw_mi_vs_reward(plt, np, stats, recordings, oracle, interface_rho, out_dir):
    fig, ax = plt.subplots(figsize=(6.2, 4.8))
    blocks = {phase: [b for rec in recordings for b in phase_blocks(rec, phase)]
              for phase in ("A", "B")}
    scored = {phase: [b for b in blocks[phase] if b["mi"] is not None] for phase in blocks}
    points = {phase: ([b["mi"] for b in bs], [block_reward(b) for b in bs])
              for phase, bs in scored.items()}
    ax.scatter(*points["A"], s=28, color=RANDOM_COLOR, alpha=0.8, edgecolor="white", lw=0.5,
               label="random interfaces (phase A)")
    ax.scatter(*points["B"], s=28, color=MIMI_COLOR, alpha=0.75, edgecolor="white", lw=0.5,
               label="MIMI (phase B)")
    if oracle is not None:
        ax.axhline(oracle, color=ORACLE_COLOR, lw=1.5, ls=":", label=f"oracle ({oracle:g})")
    mi = points["A"][0] + points["B"][0]
    reward = points["A"][1] + points["B"][1]
    rho = spearman(stats, mi, reward)
    halves = reward_split_half(stats, blocks["A"] + blocks["B"])
    if not mi:
        note(ax, "no scored block of phase A or B")
    ax.set_xlabel("MI score of the block (nats)")
    ax.set_ylabel(f"{reward_label(recordings[0]['task'])} of the block")
    reward_axis(ax, recordings[0]["task"])
    # mimi eval's interface_rho: the rho a score knowing each interface's expected reward reaches.
    reference = "" if interface_rho is None else f"; interface alone \u03c1 = {interface_rho:.2f}"
    ax.set_title(f"MI vs ground truth: Spearman \u03c1 = {rho_text(rho)}{reference}\n"
                 f"({len(mi)} blocks, {sessions_label(len(recordings))}; the reward's own halves "
                 f"\u03c1 = {rho_text(halves)})")
    ax.legend(loc="best")
    save(fig, out_dir, "mi_vs_reward")
    plt.close(fig)
    print(f"figures: mi_vs_reward: rho {rho_text(rho, 4)} over {len(mi)} blocks; the reward's own "
          f"halves agree at rho {rho_text(halves, 4)}", file=sys.stderr)


def draw_final_theta(plt, np, recordings, out_dir):
    fig = plt.figure(figsize=(5.2, 5.4))
    ax = fig.add_subplot(projection="polar")
    thetas = []
    for rec in recordings:
        b_blocks = phase_blocks(rec, "B")
        if b_blocks and len(b_blocks[-1]["params"]) == 1:
            thetas.append(b_blocks[-1]["params"][0] % (2 * math.pi))
    bins = 24
    counts, edges = np.histogram(thetas, bins=bins, range=(0, 2 * math.pi))
    ax.bar(edges[:-1], counts, width=2 * math.pi / bins, align="edge", color=MIMI_COLOR,
           alpha=0.8, edgecolor="white", label="final MIMI interface")
    intuitive = sorted({float(r["source"].get("intuitive_angle", 0.0)) % (2 * math.pi)
                        for r in recordings if r["source"].get("kind") == "sim"})
    top = max(counts.max() if counts.size else 0, 1)
    for i, a in enumerate(intuitive):
        ax.plot([a, a], [0, top * 1.1], color=ORACLE_COLOR, lw=2, ls="--",
                label="simulated user's intuitive angle" if i == 0 else None)
    ax.set_ylim(0, top * 1.15)
    if top <= 6:
        ax.set_yticks(range(1, top + 1))
    ax.set_rlabel_position(202.5)  # the radial counts, away from the usual angles
    ax.set_theta_zero_location("E")
    ax.set_title(f"Final rotation \u03b8 of MIMI's interface\n({len(thetas)} of "
                 f"{sessions_label(len(recordings))}; the last phase-B block)", pad=14)
    if not thetas:
        note(ax, "no rotation interface in phase B\n(the cursor task's)")
    handles, labels = ax.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: labels[i] != "final MIMI interface")
    ax.legend([handles[i] for i in order], [labels[i] for i in order], loc="upper center",
              bbox_to_anchor=(0.5, -0.06))
    save(fig, out_dir, "final_theta")
    plt.close(fig)


def draw_final_params(plt, np, recordings, out_dir):
    """The lander's last MIMI interface, averaged across recordings, cell by cell."""
    finals = [phase_blocks(r, "B")[-1]["params"] for r in recordings if phase_blocks(r, "B")]
    finals = [f for f in finals if len(f) == 8]
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.grid(False)
    for side in ("top", "right"):
        ax.spines[side].set_visible(True)
    if finals:
        mean = np.mean(np.asarray(finals), axis=0).reshape(2, 4)
        image = ax.imshow(mean, cmap="RdBu_r", vmin=-1, vmax=1)
        for (i, j), v in np.ndenumerate(mean):
            ax.text(j, i, f"{v:+.2f}", ha="center", va="center", fontsize=10,
                    color="white" if abs(v) > 0.6 else "black")
        fig.colorbar(image, ax=ax, shrink=0.8, label="weight")
    else:
        note(ax, "no 2x4 interface in phase B")
    ax.set_xticks(range(4), LANDER_COLUMNS)
    ax.set_yticks(range(2), LANDER_ROWS)
    ax.set_title(f"MIMI's final interface, action = W \u00b7 fingers\n(mean of the last "
                 f"phase-B block of {len(finals)} of {sessions_label(len(recordings))})",
                 fontsize=11)
    save(fig, out_dir, "final_params")
    plt.close(fig)


def draw_trajectory_panel(plt, ax, rec, block, task):
    episodes = load_trajectories(rec["path"], block["id"])
    colors = plt.cm.viridis([i / max(len(episodes) - 1, 1) for i in range(len(episodes))])
    for color, e in zip(colors, episodes):
        xy = [(s[0], s[1]) for s in e["states"]]
        ax.plot([p[0] for p in xy], [p[1] for p in xy], color=color, lw=1.2, alpha=0.9)
        if task == "cursor":
            ax.add_patch(plt.Circle(e["goal"][:2], 0.05, color=color, fill=False, lw=1, alpha=0.8))
            ax.plot(*e["goal"][:2], marker="*", color=color, ms=9, mec="black", mew=0.4)
        elif task == "lander":  # goal: the pad's x1, x2 (world metres) and height
            pad = [(x - LANDER_HALF_WIDTH) / LANDER_HALF_WIDTH for x in e["goal"][:2]]
            ax.plot(pad, [LANDER_PAD_Y] * 2, color=color, lw=5, alpha=0.7, solid_capstyle="butt")
    if episodes:
        start = episodes[0]["states"][0]
        ax.plot(start[0], start[1], marker="o", color="black", ms=5, zorder=5)
    if task == "cursor":  # the whole arena, framed
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
        for side in ("top", "right"):
            ax.spines[side].set_visible(True)
    elif task == "lander":  # an episode ends once |x| reaches 1
        ax.set_xlim(-1.05, 1.05)
    params = block["params"]
    interface = (f"\u03b8 = {math.degrees(params[0]) % 360:.0f}\u00b0" if len(params) == 1
                 else f"{len(params)} parameters")
    successes = sum(e["success"] for e in episodes)
    outcome = "reached" if task == "cursor" else "landed"
    ax.set_title(f"block {block['id']} (B {block['phase_index']}), {interface}\n"
                 f"reward {block_reward(block):.3f}, {successes}/{len(episodes)} {outcome}")
    ax.set_xlabel("x")
    ax.set_ylabel("y")


def draw_trajectories(plt, recordings, session_index, out_dir):
    rec = recordings[session_index]
    b_blocks = phase_blocks(rec, "B")
    fig, axes = plt.subplots(1, 2, figsize=(9.4, 5.0))
    if not b_blocks:
        for ax in axes:
            note(ax, "no phase-B block")
    else:
        for ax, block, which in ((axes[0], b_blocks[0], "first"), (axes[1], b_blocks[-1], "last")):
            draw_trajectory_panel(plt, ax, rec, block, rec["task"])
            ax.set_title(f"{which} MIMI interface: " + ax.get_title())
    goal = {"cursor": "star and circle: target", "lander": "bar: the pad"}.get(rec["task"], "")
    fig.suptitle(f"{rec['task'].capitalize()} trajectories of {os.path.basename(rec['path'])} "
                 f"(dot: start; {goal}; colour: episode order)", fontsize=11)
    save(fig, out_dir, "trajectories")
    plt.close(fig)


# ---- command line ----------------------------------------------------------------------------

def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("recordings", nargs="+", help="MIMI recordings (.sqlite), one per session")
    p.add_argument("--out", required=True, help="folder for the figures (created if missing)")
    p.add_argument("--eval", help="the JSON `mimi eval --json` printed for these recordings")
    p.add_argument("--oracle", type=float,
                   help="the oracle's reward line (default: -0.0769 for the cursor, none else)")
    p.add_argument("--trajectory-session", type=int, default=0,
                   help="which recording's trajectories to draw (0-based, default 0)")

    def error(message):  # argparse's own is a usage block; the project's contract is one line
        raise BadInput(message)
    p.error = error
    return p.parse_args(argv)


def main(argv):
    args = parse_args(argv)
    recordings = [load_recording(path) for path in args.recordings]
    tasks = sorted({r["task"] for r in recordings})
    if len(tasks) > 1:
        raise BadInput(f"the recordings mix tasks ({', '.join(tasks)}): draw each task apart")
    if not 0 <= args.trajectory_session < len(recordings):
        raise BadInput(f"--trajectory-session {args.trajectory_session}: there are "
                       f"{len(recordings)} recordings")
    interface_rho = apply_eval(recordings, args.eval) if args.eval else None
    oracle = args.oracle if args.oracle is not None else ORACLE_REWARD.get(tasks[0])
    plt, np, stats = import_plotting()  # after the checks on the input, which then fail fast
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as e:
        raise BadInput(f"--out {args.out}: {e.strerror}") from e
    style(plt)
    draw_reward_vs_episodes(plt, np, recordings, oracle, args.out)
    draw_mi_vs_episodes(plt, np, recordings, args.out)
    draw_mi_vs_reward(plt, np, stats, recordings, oracle, interface_rho, args.out)
    if tasks[0] == "lander":
        draw_final_params(plt, np, recordings, args.out)
    else:
        draw_final_theta(plt, np, recordings, args.out)
    draw_trajectories(plt, recordings, args.trajectory_session, args.out)
    names = FIGURES.get(tasks[0], FIGURES["cursor"])
    print(f"figures: wrote {', '.join(names)} (.png, .pdf) to {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except BadInput as e:
        print(f"figures: error: {e}", file=sys.stderr)
        sys.exit(2)
