#!/usr/bin/python3
"""The notebook exporter on a small results directory (made by
make_fake_results, plus two synthetic frames saved as --frames saves them):
it must execute headless without a cell error and the HTML must hold Table II
with the paper's numbers and every figure section, the frames' among them.

Usage: test_export_notebook.py EXPORTER RESULTS_DIR
       test_export_notebook.py --frames-run EXPORTER RUN_DIR   (a real `run --frames` output)
"""
import json
import subprocess
import sys
from pathlib import Path

# Figures the fake run yields: Table II boxes, removal, states, tips,
# collision timeline, clearance histogram, and the sample frames.
MIN_FIGURES = 7


def write_frames(results):
    """Two frames of one trial in the --frames layout: rgb/, 16-bit depth/ (1e-4 m
    units, 0 = invalid), labels/ (class ids) and the manifest's depth scale."""
    from PIL import Image
    import numpy as np
    d = results / "frames" / "fake-p0-s1"
    for sub in ("rgb", "depth", "labels"):
        (d / sub).mkdir(parents=True, exist_ok=True)
    for i in range(2):
        name = f"{i:06d}.png"
        rgb = np.zeros((6, 8, 3), np.uint8); rgb[..., 0] = 200; rgb[2:4, 2:5] = (250, 30, 30)
        Image.fromarray(rgb).save(d / "rgb" / name)
        depth = np.full((6, 8), 1500 + i, np.uint16); depth[0, 0] = 0
        Image.fromarray(depth).save(d / "depth" / name)
        labels = np.zeros((6, 8), np.uint8); labels[2:4, 2:5] = 2
        Image.fromarray(labels).save(d / "labels" / name)
    (d / "manifest.json").write_text(json.dumps({"depth_scale_m": 1e-4, "frames": []}))


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def frames_run(exporter, results):
    """A real `run --frames` directory: the frames cell shows its trial's frames."""
    rc = subprocess.run(["/usr/bin/python3", exporter, str(results), "--name", "frames_nb"]).returncode
    if rc != 0:
        fail(f"exporter exited {rc} on the --frames run")
    text = (results / "frames_nb.html").read_text()
    trial = sorted(p.parent.name for p in (results / "frames").glob("*/rgb"))
    if not trial:
        fail("the --frames run saved no rgb/ frames")
    if f"sample frames: {trial[0]}," not in text:
        fail("the frames cell did not show the run's frames")
    for bad in ("Traceback", "output_error"):
        if bad in text:
            fail(f"a cell raised: '{bad}' in the HTML")
    print("ok: the --frames run's frames shown")


def main():
    if sys.argv[1] == "--frames-run":
        return frames_run(sys.argv[2], Path(sys.argv[3]))
    exporter, results = sys.argv[1], Path(sys.argv[2])
    html = results / "notebook.html"
    html.unlink(missing_ok=True)
    write_frames(results)
    rc = subprocess.run(["/usr/bin/python3", exporter, str(results)]).returncode
    if rc != 0:
        fail(f"exporter exited {rc}")
    if not html.exists():
        fail("no notebook.html written")
    text = html.read_text()
    for needle in ("Table II", "46166", "99.84", "removed % (ours)", "Tip paths",
                   "contact events", "two_spheres-p1-s1", "fake failure"):
        if needle not in text:
            fail(f"'{needle}' missing from the HTML")
    # The fake trial emits the records' state names; each must have a colour.
    if "uncoloured states (grey): none" not in text:
        fail("a controller state of the timelines has no colour in STATE_COLOURS")
    for bad in ("Traceback", "output_error"):
        if bad in text:
            fail(f"a cell raised: '{bad}' in the HTML")
    if "sample frames: fake-p0-s1, 2 of 2" not in text:
        fail("the frames cell did not show the saved frames")
    figures = text.count("data:image/png;base64")
    if figures < MIN_FIGURES:
        fail(f"{figures} figures, expected at least {MIN_FIGURES}")
    nb = json.loads((results / "notebook.ipynb").read_text())
    if nb["metadata"]["kernelspec"]["name"] != "python3":
        fail("kernelspec is not python3")
    # No-execute mode writes only the notebook.
    rc = subprocess.run(["/usr/bin/python3", exporter, str(results), "--name", "plain",
                         "--no-execute"]).returncode
    if rc != 0 or not (results / "plain.ipynb").exists() or (results / "plain.html").exists():
        fail("--no-execute did not write just the .ipynb")
    # A folder that is not a results directory is refused.
    rc = subprocess.run(["/usr/bin/python3", exporter, str(results / "trials" / "nope")]).returncode
    if rc != 2:
        fail(f"non-results directory gave exit {rc}, expected 2")
    print(f"ok: {figures} figures")


if __name__ == "__main__":
    main()
