#!/usr/bin/env python3
"""Lists functions longer than a limit (default 80 lines) in the given folders.

A function may be longer when a comment just above it (within the 6 lines before its first
line) says why, starting with "Long function:". Exit status 1 when any other function is
over the limit. Lambdas count in the function that holds them.

    scripts/check-function-length.py [--limit 80] planner solvers server
"""
import argparse
import pathlib
import re
import sys

SCOPE_KEYWORDS = re.compile(r"^\s*(template\s*<.*>\s*)?(namespace|class|struct|enum|union|extern)\b")


def strip(text):
    """Comments and string literals blanked out, line structure kept."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif c == '"' or c == "'":
            if c == '"' and i > 0 and text[i - 1] == "R":  # raw string R"(...)"
                k = text.find("(", i)
                delim = ")" + text[i + 1:k] + '"'
                j = text.find(delim, k) + len(delim)
            else:
                j = i + 1
                while j < n and text[j] != c:
                    j += 2 if text[j] == "\\" else 1
                j += 1
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    raw = path.read_text()
    code = strip(raw)
    found = []
    stack = []  # per open brace: True when it opens a function body
    statement = []
    line = 1
    for ch in code:
        if ch == "\n":
            line += 1
        if ch == "{":
            inside_function = any(kind for kind, _, _ in stack)
            text = "".join(statement).strip()
            is_function = (not inside_function and "(" in text and not SCOPE_KEYWORDS.match(text)
                           and "=" not in text.split("(")[0])
            start = line - text.count("\n")
            stack.append((is_function, start, text))
            statement = []
        elif ch == "}":
            if stack:
                is_function, start, text = stack.pop()
                if is_function:
                    name = re.sub(r"\s+", " ", text.split("(")[0]).split(" ")[-1]
                    found.append((name, start, line))
            statement = []
        elif ch == ";":
            statement = []
        else:
            statement.append(ch)
    return raw.split("\n"), found


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--limit", type=int, default=80)
    parser.add_argument("folders", nargs="+")
    args = parser.parse_args()
    over, excused = [], []
    for folder in args.folders:
        for path in sorted(pathlib.Path(folder).rglob("*")):
            if path.suffix not in (".cpp", ".h") or "build" in path.parts:
                continue
            lines, found = functions(path)
            for name, start, end in found:
                length = end - start + 1
                if length <= args.limit:
                    continue
                before = "\n".join(lines[max(0, start - 7):start - 1])
                (excused if "Long function:" in before else over).append((length, f"{path}:{start}", name))
    for length, where, name in sorted(excused, reverse=True):
        print(f"{length:5} lines  {where}  {name}  (reason given)")
    for length, where, name in sorted(over, reverse=True):
        print(f"{length:5} lines  {where}  {name}  OVER {args.limit}")
    print(f"{len(over)} function(s) over {args.limit} lines without a reason, {len(excused)} with one")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
