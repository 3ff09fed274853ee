#!/usr/bin/env python3
"""Closed-loop trials through the real `ctcr-suction` program.

usage: test_closed_loop.py removal RUNNER PLAN OUT   -- finished with removed % >= 99.9, the timeline's
         liquid pixels from the pool at the start to a tenth at most at the end, the
         fluid asleep only while the tube first approaches, the load cell's removed mass
         within 2% of the sink's count
       test_closed_loop.py determinism RUNNER PLAN OUT -- records identical
         across two runs and across --jobs 1 / --jobs 2 (wall-clock fields aside)
       test_closed_loop.py generalisation RUNNER PLAN OUT -- every trial finishes
         (Finish Suction, not the cap) with >= 99.9% removed
"""
import json
import pathlib
import shutil
import subprocess
import sys

# The coarse Bowl trial (1,500 particles) removes them all and finishes at 10.2 s of its
# 25 s cap (2026-12-25); 99.9% lets one particle stay (0.067%), not two. It asked 95%
# (issue 8), which 75 particles left behind passed.
MIN_REMOVED_PERCENT = 99.9
GENERAL_MIN_REMOVED_PERCENT = 99.9  # issue 39: placements no plan has, finished as the rest
LOAD_CELL_REL = 0.02  # issue 37: the load cell's removed mass matches the sink's count within 2%
WALL_CLOCK_KEYS = ("wall_s", "controller_rate_hz")  # measured, not simulated
STATE_WALL_CLOCK_KEYS = ("world_step_wall_s",)  # per state in state_work, measured too


def run(runner, plan, out, jobs):
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([runner, "run", plan, "--out", str(out), "--jobs", str(jobs),
                    "--progress", "lines"], check=True)
    records = {}
    for f in sorted(pathlib.Path(out, "trials").glob("*.json")):
        r = json.loads(f.read_text())
        for k in WALL_CLOCK_KEYS:
            r.pop(k, None)
        for work in r.get("state_work", {}).values():
            for k in STATE_WALL_CLOCK_KEYS:
                work.pop(k, None)
        records[f.name] = r
    if not records:
        sys.exit(f"FAIL: no trial records in {out}")
    return records


def main():
    mode, runner, plan, out = sys.argv[1:5]
    out = pathlib.Path(out)
    if mode == "removal":
        for name, r in run(runner, plan, out / "a", 1).items():
            print(f"{name}: status={r['status']} removed={r['removed_percent']:.2f}% "
                  f"time={r['execution_time_s']:.1f}s reason={r['reason']}")
            # Finished: Finish Suction decided it, not the cap.
            if r["status"] != "finished" or r["removed_percent"] < MIN_REMOVED_PERCENT:
                sys.exit(f"FAIL: {name} removed {r['removed_percent']:.2f}% "
                         f"(need {MIN_REMOVED_PERCENT}% and Finish Suction), status {r['status']}")
            # The timeline records what the controller saw: the pool from home at the
            # start, far fewer liquid pixels at the end, the tip's window within the frame.
            tl = r["timeline"]
            px = [s["liquid_px"] for s in tl]
            if any(s["liquid_px_around_tip"] < 0 or s["liquid_px_around_tip"] > s["liquid_px"]
                   for s in tl):
                sys.exit(f"FAIL: {name}: a pixel count is negative or the tip's window exceeds the frame's")
            if not px[0] > 0 or not px[-1] < px[0] // 10:
                sys.exit(f"FAIL: {name}: liquid pixels {px[0]} at the start, {px[-1]} at the end")
            # A world's fluid sleeps until the tube first comes near (engine::SleepsWhenStill)
            # and never after: the seeded pool sleeps while the tube approaches, and the
            # stirred pool stays awake through suction and homing.
            asleep = {k: w.get("fluid_asleep_s", 0.0) for k, w in r["state_work"].items()}
            if not asleep.get("move_to_liquid", 0.0) > 0.0:
                sys.exit(f"FAIL: {name}: the seeded pool never slept before the tube came: {asleep}")
            if asleep.get("suction_liquid", 0.0) > 0.0 or asleep.get("homing", 0.0) > 0.0:
                sys.exit(f"FAIL: {name}: the pool slept after the tube had stirred it: {asleep}")
            # The phantom's mount weighs what the sink took: settled before it first drew,
            # and after Finish Suction with the tube out of the liquid.
            cell, sink = r.get("load_cell_removed_g"), r.get("sink_removed_g")
            if cell is None or sink is None or not sink > 0.0:
                sys.exit(f"FAIL: {name}: no load cell or sink mass in the record ({cell}, {sink})")
            print(f"{name}: load cell weighed {cell:.4f} g removed, the sink counted {sink:.4f} g "
                  f"({cell / sink - 1.0:+.2%})")
            if abs(cell - sink) > LOAD_CELL_REL * sink:
                sys.exit(f"FAIL: {name}: load cell {cell:.4f} g vs sink {sink:.4f} g, "
                         f"beyond {LOAD_CELL_REL:.0%}")
    elif mode == "determinism":
        a = run(runner, plan, out / "a", 1)
        b = run(runner, plan, out / "b", 1)
        c = run(runner, plan, out / "c", 2)
        for name in a:
            if a[name] != b.get(name):
                sys.exit(f"FAIL: {name} differs between two runs")
            if a[name] != c.get(name):
                sys.exit(f"FAIL: {name} differs between --jobs 1 and --jobs 2")
        print(f"{len(a)} trial records identical across runs and --jobs")
    elif mode == "generalisation":
        records = run(runner, plan, out / "a", 2)
        bad = []
        for name, r in records.items():
            print(f"{name}: status={r['status']} removed={r['removed_percent']:.2f}% "
                  f"time={r['execution_time_s']:.1f}s homings={r['homing_count']} "
                  f"reason={r['reason']}")
            if r["status"] != "finished" or r["removed_percent"] < GENERAL_MIN_REMOVED_PERCENT:
                bad.append(name)
        if bad:
            sys.exit(f"FAIL: {', '.join(bad)} did not finish with >= "
                     f"{GENERAL_MIN_REMOVED_PERCENT}% removed")
    else:
        sys.exit(f"unknown mode {mode}")
    print("1 passed, 0 failed")


if __name__ == "__main__":
    main()
