#!/usr/bin/python3
"""Writes a Jupyter notebook for a ctcr-suction results directory and executes
it headless to HTML with Debian's jupyter-nbconvert.

    /usr/bin/python3 notebooks_export/export_notebook.py RESULTS_DIR [--no-execute]

Writes RESULTS_DIR/notebook.ipynb and (unless --no-execute)
RESULTS_DIR/notebook.html: Table II against the paper, trial status, removal
over time, controller-state timelines, tip paths, collision timelines and the
clearance distribution, and sample frames when the run saved any.

Run it with Debian's /usr/bin/python3 (packages python3-nbformat,
python3-nbconvert, jupyter-nbconvert, python3-ipykernel, python3-matplotlib,
python3-pandas), never a pyenv or venv python: the kernel is the python that
runs jupyter-nbconvert.
"""

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

NBCONVERT = "/usr/bin/jupyter-nbconvert"

SETUP = r'''
import json, os
from pathlib import Path
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import display, Markdown
%matplotlib inline
pd.set_option("display.max_columns", 40)
pd.set_option("display.width", 200)

# The notebook lives in the results directory; nbconvert runs it there.
RESULTS = Path(os.environ.get("CTCR_RESULTS_DIR", "."))
# Keyed by the state names the records hold (controller's ToString(ControlState)):
# the paper's label, for the legend, and a colour.
STATES = {"homing": ("Homing", "tab:blue"), "move_to_liquid": ("Move to Liquid", "tab:orange"),
          "suction_liquid": ("Suction Liquid", "tab:green"),
          "finish_suction": ("Finish Suction", "tab:purple")}
STATE_COLOURS = {s: colour for s, (_, colour) in STATES.items()}
TUBE_COLOURS = {"inner": "tab:red", "middle": "tab:olive", "outer": "tab:cyan"}

def read_csv(name):
    p = RESULTS / name
    return pd.read_csv(p) if p.exists() and p.stat().st_size > 0 else pd.DataFrame()

trials = read_csv("trials.csv")
collisions = read_csv("collisions.csv")
summary = json.loads((RESULTS / "summary.json").read_text()) if (RESULTS / "summary.json").exists() else {"scenarios": [], "paper": {"rows": []}}
run_info = json.loads((RESULTS / "run.json").read_text()) if (RESULTS / "run.json").exists() else {}
timelines = {}
for p in sorted((RESULTS / "trials").glob("*.timeline.csv")):
    df = pd.read_csv(p)
    if len(df):
        timelines[p.name[:-len(".timeline.csv")]] = df
scenario_of = dict(zip(trials.get("trial_id", []), trials.get("scenario", [])))
print(f"{len(trials)} trial records, {len(timelines)} timelines, {len(collisions)} contact events")
'''

RUN_INFO = r'''
if run_info:
    display(pd.DataFrame([{k: (", ".join(v) if isinstance(v, list) else v) for k, v in run_info.items()}]).T.rename(columns={0: "last run"}))
else:
    print("no run.json")
'''

TABLE2 = r'''
paper = {r["scenario"]: r for r in summary["paper"]["rows"]}
rate = summary["paper"].get("controller_rate_hz", [None, None])
def pm(s, fmt):
    return "-" if not s or s.get("n", 1) == 0 else (fmt % s["mean"]) + (" ± " + fmt % s["std"] if "std" in s else "")
rows = []
for s in summary["scenarios"]:
    p = paper.get(s["scenario"], {})
    rows.append({
        "scenario": p.get("label", s["scenario"]),
        "ended / all": f'{s["finished"] + s["timeouts"]} / {s["trials"]}',
        "particles (ours)": pm(s["liquid_particles"], "%.0f"),
        "particles (paper)": pm(p.get("liquid_particles"), "%.0f"),
        "removed % (ours)": pm({"mean": s["removed_percent"]["mean"], "n": s["removed_percent"]["n"]}, "%.2f"),
        "removed % (paper)": pm(p.get("removed_percent"), "%.2f"),
        "time s (ours)": pm(s["execution_time_s"], "%.1f"),
        "time s (paper)": pm(p.get("execution_time_s"), "%.1f"),
        "ctrl Hz (ours)": pm(s["controller_rate_hz"], "%.1f"),
        "ctrl Hz (paper)": f"{rate[0]:g}-{rate[1]:g}" if rate[0] else "-",
        "collisions / trial": pm(s["collision_events"], "%.1f"),
    })
display(Markdown("Paper: " + summary["paper"].get("citation", "")))
display(pd.DataFrame(rows).set_index("scenario") if rows else Markdown("*no records*"))
'''

TABLE2_PLOT = r'''
ended = trials[trials["status"].isin(["finished", "timeout"])] if len(trials) else trials
if len(ended):
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.5))
    labels = [paper.get(s, {}).get("label", s) for s in ended["scenario"].unique()]
    for ax, col, key, unit in [(axes[0], "removed_percent", "removed_percent", "removed %"),
                               (axes[1], "execution_time_s", "execution_time_s", "time (s)")]:
        groups = [ended[ended["scenario"] == s][col].values for s in ended["scenario"].unique()]
        ax.boxplot(groups, labels=labels)
        for i, s in enumerate(ended["scenario"].unique(), start=1):
            p = paper.get(s, {}).get(key)
            if p:
                ax.plot([i - 0.3, i + 0.3], [p["mean"]] * 2, "r-", lw=2, label="paper" if i == 1 else None)
        ax.set_ylabel(unit)
        ax.legend()
    fig.suptitle("ours (boxes, per trial) vs paper mean (red)")
    plt.show()
else:
    print("no trial ran to an end")
'''

STATUS = r'''
if len(trials):
    display(trials.groupby(["scenario", "status"]).size().unstack(fill_value=0))
    failed = trials[trials["status"] == "failed"]
    if len(failed):
        display(Markdown("**Failed trials**"))
        display(failed[["trial_id", "reason"]])
    display(trials.drop(columns=["plan"]).set_index("trial_id"))
'''

REMOVAL = r'''
if timelines:
    scen = sorted({scenario_of.get(t, "?") for t in timelines})
    fig, axes = plt.subplots(1, len(scen), figsize=(4.5 * len(scen), 3.5), squeeze=False)
    for ax, s in zip(axes[0], scen):
        for tid, df in timelines.items():
            if scenario_of.get(tid) == s:
                ax.plot(df["t_s"], df["removed_percent"], label=tid)
        ax.set_title(s); ax.set_xlabel("sim time (s)"); ax.set_ylabel("removed %"); ax.set_ylim(0, 101)
        ax.legend(fontsize=7)
    plt.tight_layout(); plt.show()
else:
    print("no timelines")
'''

STATES = r'''
if timelines:
    fig, ax = plt.subplots(figsize=(11, 0.35 * len(timelines) + 1.2))
    for row, (tid, df) in enumerate(timelines.items()):
        t = df["t_s"].values; st = df["state"].values
        start = 0
        for i in range(1, len(t) + 1):
            if i == len(t) or st[i] != st[start]:
                end = t[i] if i < len(t) else t[-1]
                ax.barh(row, end - t[start], left=t[start], color=STATE_COLOURS.get(st[start], "grey"), height=0.8)
                start = i
    ax.set_yticks(range(len(timelines))); ax.set_yticklabels(list(timelines), fontsize=7)
    ax.set_xlabel("sim time (s)")
    ax.legend(handles=[plt.Rectangle((0, 0), 1, 1, color=c) for c in STATE_COLOURS.values()],
              labels=[label for label, _ in STATES.values()], loc="upper center", bbox_to_anchor=(0.5, -0.25), ncol=4, fontsize=8)
    ax.set_title("controller state over time")
    plt.tight_layout(); plt.show()
    uncoloured = sorted({s for df in timelines.values() for s in df["state"].unique()} - set(STATE_COLOURS))
    print("uncoloured states (grey):", ", ".join(map(str, uncoloured)) if uncoloured else "none")
'''

TIPS = r'''
if timelines:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for tid, df in timelines.items():
        axes[0].plot(df["tip_x_mm"], df["tip_y_mm"], lw=0.8, label=tid)
        axes[1].plot(df["tip_x_mm"], df["tip_z_mm"], lw=0.8)
    axes[0].set_xlabel("x (mm)"); axes[0].set_ylabel("y (mm)"); axes[0].set_title("tip path, top view (world)")
    axes[1].set_xlabel("x (mm)"); axes[1].set_ylabel("z (mm)"); axes[1].set_title("tip path, side view (world)")
    axes[0].axis("equal"); axes[1].axis("equal")
    axes[0].legend(fontsize=6)
    plt.tight_layout(); plt.show()
'''

COLLISIONS = r'''
if len(collisions):
    ids = list(dict.fromkeys(list(timelines) + list(collisions["trial_id"].unique())))
    fig, ax = plt.subplots(figsize=(11, 0.35 * len(ids) + 1.2))
    for _, c in collisions.iterrows():
        ax.barh(ids.index(c["trial_id"]), max(c["duration_s"], 0.05), left=c["t_start_s"],
                color=TUBE_COLOURS.get(c["tube"], "grey"), height=0.8)
    ax.set_yticks(range(len(ids))); ax.set_yticklabels(ids, fontsize=7)
    ax.set_xlabel("sim time (s)"); ax.set_title("contact events (colour = tube)")
    ax.legend(handles=[plt.Rectangle((0, 0), 1, 1, color=c) for c in TUBE_COLOURS.values()],
              labels=list(TUBE_COLOURS), fontsize=8)
    plt.tight_layout(); plt.show()
    display(collisions.groupby("controller_state").agg(events=("duration_s", "size"),
            contact_s=("duration_s", "sum"), worst_depth_mm=("max_depth_mm", "max")))
    display(collisions.groupby("tube").agg(events=("duration_s", "size"),
            contact_s=("duration_s", "sum"), worst_depth_mm=("max_depth_mm", "max")))
else:
    print("no contact events")
if timelines:
    allc = pd.concat([df.assign(trial_id=t) for t, df in timelines.items()])
    allc = allc[np.isfinite(pd.to_numeric(allc["min_clearance_mm"], errors="coerce"))]  # inf: not computed
    if len(allc):
        fig, ax = plt.subplots(figsize=(7, 3.5))
        ax.hist(allc["min_clearance_mm"], bins=40)
        ax.axvline(0, color="r")
        ax.set_xlabel("min tube-phantom clearance (mm), < 0 = penetrating")
        ax.set_ylabel("timeline samples"); ax.set_title("clearance distribution")
        plt.tight_layout(); plt.show()
forced = {t: df for t, df in timelines.items()
          if "contact_force_N" in df and pd.to_numeric(df["contact_force_N"], errors="coerce").fillna(0).gt(0).any()}
if forced:
    fig, axes = plt.subplots(len(forced), 1, figsize=(11, 1.6 * len(forced) + 0.8), sharex=True, squeeze=False)
    for ax, (tid, df) in zip(axes[:, 0], forced.items()):
        ax.plot(df["t_s"], pd.to_numeric(df["contact_force_N"], errors="coerce"), lw=0.8)
        ax.set_ylabel("N", fontsize=7); ax.set_title(tid, fontsize=7, loc="left")
    axes[-1, 0].set_xlabel("sim time (s)")
    fig.suptitle("contact force on the tube over time (sum of magnitudes, at decision times)")
    plt.tight_layout(); plt.show()
    if "peak_force_N" in collisions:
        display(collisions.groupby("controller_state")["peak_force_N"].describe(percentiles=[0.5, 0.95]))
else:
    print("no contact forces recorded")
'''

FRAMES = r'''
# Sample frames of the first trial saved with --frames: RGB, and its depth and labels beside it.
rgb_dirs = sorted(p for p in (RESULTS / "frames").glob("*/rgb") if p.is_dir()) if (RESULTS / "frames").exists() else []
if rgb_dirs:
    import json as _json
    import matplotlib.image as mpimg
    trial_dir = rgb_dirs[0].parent
    manifest = trial_dir / "manifest.json"
    depth_scale = _json.loads(manifest.read_text()).get("depth_scale_m", 1e-4) if manifest.exists() else 1e-4
    frames = sorted(rgb_dirs[0].glob("*.png"))
    pick = frames[::max(1, len(frames) // 4)][:4]
    print(f"sample frames: {trial_dir.name}, {len(pick)} of {len(frames)}")
    fig, axes = plt.subplots(len(pick), 3, figsize=(9, 2.6 * len(pick)), squeeze=False)
    for row, p in zip(axes, pick):
        row[0].imshow(mpimg.imread(p)); row[0].set_title(f"{trial_dir.name} {p.name}: RGB", fontsize=6)
        d = trial_dir / "depth" / p.name
        if d.exists():
            depth_m = mpimg.imread(d) * 65535.0 * depth_scale  # 16-bit PNG read as [0, 1]
            im = row[1].imshow(np.ma.masked_equal(depth_m, 0.0), cmap="viridis")
            fig.colorbar(im, ax=row[1], fraction=0.046, label="m")
            row[1].set_title("depth (invalid: blank)", fontsize=6)
        lab = trial_dir / "labels" / p.name
        if lab.exists():
            row[2].imshow(np.rint(mpimg.imread(lab) * 255.0), cmap="tab10", vmin=0, vmax=9, interpolation="nearest")
            row[2].set_title("labels", fontsize=6)
        for ax in row: ax.axis("off")
    plt.tight_layout(); plt.show()
else:
    print("no frames saved (run with --frames)")
'''


def build_notebook(results_dir: Path) -> nbformat.NotebookNode:
    nb = new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    md = new_markdown_cell
    code = lambda s: new_code_cell(s.strip())
    nb.cells = [
        md(f"# ctcr-suction results: `{results_dir.name}`\n\n"
           "Generated by `notebooks_export/export_notebook.py` from the run directory's tables "
           "(`trials.csv`, `summary.json`, `collisions.csv`, `trials/*.timeline.csv`)."),
        code(SETUP),
        md("## Run"), code(RUN_INFO),
        md("## Table II: ours vs the paper\n\nOurs: mean ± sample std over trials that ended "
           "(finished or timeout); failed trials are counted only."),
        code(TABLE2), code(TABLE2_PLOT),
        md("## Trials"), code(STATUS),
        md("## Removal over time"), code(REMOVAL),
        md("## Controller state timelines"), code(STATES),
        md("## Tip paths"), code(TIPS),
        md("## Collisions and clearance"), code(COLLISIONS),
        md("## Sample frames"), code(FRAMES),
    ]
    return nb


def execute_to_html(notebook: Path, timeout_s: int) -> int:
    """Runs Debian's jupyter-nbconvert on `notebook`, writing NAME.html beside it
    atomically (nbconvert writes a temporary name that replaces NAME.html only once
    it succeeded)."""
    env = dict(os.environ)
    # Keep pyenv/venv pythons out of the kernel and the converter.
    env["PATH"] = "/usr/bin:/bin"
    for k in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "PYENV_VERSION"):
        env.pop(k, None)
    env["PYTHONNOUSERSITE"] = "1"
    env["PYDEVD_DISABLE_FILE_VALIDATION"] = "1"  # ipykernel's frozen-modules notice
    env["CTCR_RESULTS_DIR"] = str(notebook.parent.resolve())
    with tempfile.TemporaryDirectory(prefix="ctcr-nb-") as tmp:
        # Private runtime/config dirs: HOME may be shared or read-only.
        env["JUPYTER_RUNTIME_DIR"] = os.path.join(tmp, "runtime")
        env["JUPYTER_CONFIG_DIR"] = os.path.join(tmp, "config")
        env["IPYTHONDIR"] = os.path.join(tmp, "ipython")
        env["MPLCONFIGDIR"] = os.path.join(tmp, "mpl")
        tmp_stem = f"{notebook.stem}.tmp.{os.getpid()}"
        tmp_html = notebook.with_name(tmp_stem + ".html")
        cmd = [NBCONVERT, "--to", "html", "--execute",
               f"--ExecutePreprocessor.timeout={timeout_s}",
               "--ExecutePreprocessor.kernel_name=python3",
               "--output", tmp_stem, str(notebook.resolve())]  # cwd is its folder
        try:
            rc = subprocess.run(cmd, env=env, cwd=str(notebook.parent)).returncode
            if rc == 0:
                os.replace(tmp_html, notebook.with_suffix(".html"))
        finally:
            tmp_html.unlink(missing_ok=True)
        return rc


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results_dir", type=Path, help="a ctcr-suction run directory (--out of run)")
    ap.add_argument("--name", default="notebook", help="file stem of the .ipynb and .html")
    ap.add_argument("--no-execute", action="store_true", help="only write the .ipynb")
    ap.add_argument("--timeout", type=int, default=600, help="seconds per cell")
    args = ap.parse_args(argv)

    d = args.results_dir
    if not (d / "trials.csv").exists() and not (d / "trials").is_dir():
        print(f"export_notebook: {d} is not a results directory (no trials.csv or trials/)",
              file=sys.stderr)
        return 2
    nb = build_notebook(d.resolve())
    path = d / f"{args.name}.ipynb"
    tmp = path.with_name(path.name + f".tmp.{os.getpid()}")
    nbformat.write(nb, str(tmp))
    os.replace(tmp, path)  # atomic, like every other file of a run directory
    print(f"wrote {path}")
    if args.no_execute:
        return 0
    if not os.access(NBCONVERT, os.X_OK):
        print(f"export_notebook: {NBCONVERT} missing (apt-get install jupyter-nbconvert)",
              file=sys.stderr)
        return 1
    rc = execute_to_html(path, args.timeout)
    if rc == 0:
        print(f"wrote {path.with_suffix('.html')}")
    return rc


if __name__ == "__main__":
    sys.exit(main())
