#!/usr/bin/env python3
"""Checks the JSON Schemas against the files the product reads and writes.

usage: check_schemas.py SCHEMA_DIR PROBLEM_SCHEMA_FILES... --plans PLAN_FILES...
Every problem example must satisfy the problem schema, every written plan the plan schema,
and a structurally broken problem (a misspelt field) must be rejected by the schema too.
"""
import json
import sys

import jsonschema


def load(path):
    with open(path, encoding="utf-8") as handle:
        return json.load(handle)


def main(argv):
    schema_dir = argv[1]
    split = argv.index("--plans")
    problems, plans = argv[2:split], argv[split + 1:]
    problem_schema = load(f"{schema_dir}/snapplan.problem-1.schema.json")
    plan_schema = load(f"{schema_dir}/snapplan.plan-1.schema.json")
    for schema in (problem_schema, plan_schema):
        jsonschema.Draft202012Validator.check_schema(schema)
    for path in problems:
        jsonschema.Draft202012Validator(problem_schema).validate(load(path))
    # The plan schema refers to the problem schema's definitions (vehicle parameters).
    resolver = jsonschema.RefResolver.from_schema(
        plan_schema, store={problem_schema["$id"]: problem_schema, plan_schema["$id"]: plan_schema})
    for path in plans:
        jsonschema.Draft202012Validator(plan_schema, resolver=resolver).validate(load(path))
    broken = load(problems[0])
    broken["vehicles"][0]["keyframes"][0]["velocty"] = [0, 0, 0]
    if jsonschema.Draft202012Validator(problem_schema).is_valid(broken):
        raise SystemExit("the problem schema accepted an unknown keyframe field")
    print(f"{len(problems)} problem(s) and {len(plans)} plan(s) match their schemas")


if __name__ == "__main__":
    main(sys.argv)
