#!/usr/bin/env python3
"""The JSON Schemas of experiments/schemas/ against real outputs (issue 40).

usage: test_schemas.py SCHEMAS RUNNER PLAN OUT [FAKE_RESULTS]
  Runs the first trial of PLAN with --frames through the real `ctcr-suction` into OUT and
  checks its trial record, summary.json and the frames' dataset manifest, the reference
  tables' summary.json files (experiments/reference/*/), and every record and
  summary.json of FAKE_RESULTS (a directory the fake trial made, failed trials included),
  against their schemas; then that broken documents are refused.
Runs under Debian's /usr/bin/python3 with python3-jsonschema (tools/bootstrap.sh).
"""
import copy
import json
import pathlib
import shutil
import subprocess
import sys

import jsonschema


def validator(schemas, name):
    schema = json.loads((schemas / f"{name}.schema.json").read_text())
    jsonschema.Draft7Validator.check_schema(schema)
    return jsonschema.Draft7Validator(schema)


def check(v, path):
    errors = sorted(v.iter_errors(json.loads(pathlib.Path(path).read_text())), key=str)
    if errors:
        e = errors[0]
        sys.exit(f"FAIL: {path}: {len(errors)} schema error(s), first at "
                 f"/{'/'.join(map(str, e.absolute_path))}: {e.message}")


def refused(v, doc, what):
    if v.is_valid(doc):
        sys.exit(f"FAIL: the schema accepted {what}")


def main():
    schemas, runner, plan, out = map(pathlib.Path, sys.argv[1:5])
    fake = pathlib.Path(sys.argv[5]) if len(sys.argv) > 5 else None
    record, summary, manifest = (validator(schemas, n)
                                 for n in ("trial_record", "summary", "dataset_manifest"))
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([str(runner), "run", str(plan), "--out", str(out), "--trials", "0",
                    "--frames", "--progress", "quiet"], check=True, stdout=subprocess.DEVNULL)
    records = sorted(out.glob("trials/*.json"))
    manifests = sorted(out.glob("frames/*/manifest.json"))
    if not records or not manifests:
        sys.exit(f"FAIL: the run left {len(records)} records and {len(manifests)} manifests")
    for p in records:
        check(record, p)
    check(summary, out / "summary.json")
    for p in manifests:
        check(manifest, p)
    checked = len(records) + 1 + len(manifests)
    # The reference tables' summaries (experiments/reference/*/), made by earlier builds.
    for p in sorted(schemas.parent.glob("reference/*/summary.json")):
        check(summary, p)
        checked += 1
    if fake:
        for p in sorted(fake.glob("trials/*.json")):
            check(record, p)
            checked += 1
        check(summary, fake / "summary.json")
        checked += 1

    # Not vacuous: what a reader must not get past the schemas.
    r = json.loads(records[0].read_text())
    bad = copy.deepcopy(r)
    bad["status"] = "done"
    refused(record, bad, "a record with status 'done'")
    bad = copy.deepcopy(r)
    bad["exection_time_s"] = bad.pop("execution_time_s")
    refused(record, bad, "a record with a misspelt key")
    bad = copy.deepcopy(r)
    bad["timeline"][0]["p_W_tip_m"] = [0.0, 0.0]
    refused(record, bad, "a tip position of 2 coordinates")
    s = json.loads((out / "summary.json").read_text())
    del s["scenarios"][0]["removed_percent"]["n"]
    refused(summary, s, "a statistic without its n")
    m = json.loads(manifests[0].read_text())
    m["frames"][0]["X_W_camera"] = m["frames"][0]["X_W_camera"][:12]
    refused(manifest, m, "a pose of 12 numbers")
    print(f"{checked} documents valid against their schemas, 5 broken ones refused")
    print("1 passed, 0 failed")


if __name__ == "__main__":
    main()
