#!/usr/bin/python3
"""The notebook exporter on a small results directory (made by
make_fake_results): it must execute headless without a cell error and the
HTML must hold Table II with the paper's numbers and every figure section.

Usage: test_export_notebook.py EXPORTER RESULTS_DIR
"""
import json
import subprocess
import sys
from pathlib import Path

# Figures the fake run yields: Table II boxes, removal, states, tips,
# collision timeline, clearance histogram (no frames in a fake run).
MIN_FIGURES = 6


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def main():
    exporter, results = sys.argv[1], Path(sys.argv[2])
    html = results / "notebook.html"
    html.unlink(missing_ok=True)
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
