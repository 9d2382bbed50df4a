"""A libFuzzer dictionary for the JSON readers: every property name and enumerated string of
the given JSON Schemas, as quoted tokens, plus JSON's own punctuation and literals.

    make_dictionary.py OUT schema.json...
"""
import json
import sys


def tokens(node, found):
    if isinstance(node, dict):
        for name, value in node.get("properties", {}).items():
            found.add(name)
        for value in node.get("enum", []):
            if isinstance(value, str):
                found.add(value)
        if isinstance(node.get("const"), str):
            found.add(node["const"])
        for value in node.values():
            tokens(value, found)
    elif isinstance(node, list):
        for value in node:
            tokens(value, found)


def main():
    found = set()
    for path in sys.argv[2:]:
        with open(path, encoding="utf-8") as schema:
            tokens(json.load(schema), found)
    lines = ['"\\"%s\\""' % name.replace("\\", "\\\\").replace('"', '\\"') for name in sorted(found)]
    lines += ['"{"', '"}"', '"["', '"]"', '":"', '","', '"null"', '"true"', '"false"', '"1e308"', '"-0"']
    with open(sys.argv[1], "w", encoding="utf-8") as out:
        out.write("\n".join(lines) + "\n")


main()
