#!/usr/bin/env python3
"""Holds net/schema/ against the protocol: the schemas are valid draft 2020-12, the examples
of docs/api.md validate, and so does real traffic from schema_samples (with the parser's
verdict on client messages matching the schema's).

usage: check_schemas.py SCHEMA_DIR API_MD [SAMPLES_EXECUTABLE]
"""

import json
import pathlib
import re
import subprocess
import sys

import jsonschema
import referencing

FRAMES = {"state", "controller", "contacts", "event"}


def load(schema_dir):
    schemas = {}
    for path in sorted(schema_dir.rglob("*.json")):
        schema = json.loads(path.read_text())
        jsonschema.Draft202012Validator.check_schema(schema)
        schemas[str(path.relative_to(schema_dir).with_suffix(""))] = schema
    registry = referencing.Registry().with_resources(
        (s["$id"], referencing.Resource.from_contents(s)) for s in schemas.values())
    return {name: jsonschema.Draft202012Validator(s, registry=registry)
            for name, s in schemas.items()}


def schema_for(message):
    op = message.get("op")
    if op == "reply":
        return "server/reply"
    if op in FRAMES and "seq" in message:
        return "server/" + op
    return "client/message"


def main():
    schema_dir, api_md = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    validators = load(schema_dir)
    failures = []
    checked = 0

    for block in re.findall(r"```json\n(.*?)```", api_md.read_text(), re.S):
        message = json.loads(block)
        name = schema_for(message)
        errors = list(validators[name].iter_errors(message))
        checked += 1
        if errors:
            failures.append(f"docs example ({name}) {block.strip()[:80]}: {errors[0].message}")

    if len(sys.argv) > 3:
        lines = subprocess.run([sys.argv[3]], check=True, capture_output=True,
                               text=True).stdout.splitlines()
        for line in lines:
            sample = json.loads(line)
            errors = list(validators[sample["schema"]].iter_errors(sample["message"]))
            checked += 1
            if sample["valid"] and errors:
                failures.append(f"{sample['schema']} refuses {json.dumps(sample['message'])[:120]}:"
                                f" {errors[0].message}")
            if not sample["valid"] and not errors:
                failures.append(f"{sample['schema']} accepts what the parser refuses: "
                                f"{json.dumps(sample['message'])[:120]}")

    for failure in failures:
        print("FAIL", failure)
    print(f"{checked} messages checked against {len(validators)} schemas, "
          f"{len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
