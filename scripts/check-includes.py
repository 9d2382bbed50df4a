#!/usr/bin/env python3
"""Checks that #include lines run one way: between libraries along the layers below, and
between files with no cycle at all.

A library is a folder with its own CMake target (planner/model, solvers, client/cli, …);
a unit is a header and its source file together (plan.h with plan.cpp). The check fails
when
  - a library includes a header of a library it may not use (LAYERS below, from
    docs/architecture.md), or
  - units include each other, directly or around a longer cycle (a file including its own
    header does not count).
Run from anywhere: scripts/check-includes.py [-v]
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent

# Each library and the libraries its files may include (besides its own).
LAYERS = {
    "solvers": [],
    "geometry": [],
    "planner/polynomial": [],
    "planner/model": ["planner/polynomial", "geometry", "solvers"],
    "planner/formulation": ["planner/model", "planner/polynomial", "geometry", "solvers"],
    "planner/analysis": ["planner/model", "planner/polynomial", "geometry", "solvers"],
    "planner/io": ["planner/model", "planner/polynomial", "geometry", "solvers"],
    "planner/views": ["planner/analysis", "planner/io", "planner/model", "planner/polynomial", "geometry",
                      "solvers"],
    "planner": ["planner/formulation", "planner/analysis", "planner/io", "planner/views", "planner/model",
                "planner/polynomial", "geometry", "solvers"],
    "idl": ["planner", "planner/io", "planner/views", "planner/model", "planner/analysis", "planner/polynomial", "geometry",
            "solvers", "planner/formulation"],
    "server": ["idl", "planner", "planner/io", "planner/views", "planner/model", "planner/analysis", "planner/polynomial",
               "planner/formulation", "geometry", "solvers"],
    "client": ["idl", "planner", "planner/io", "planner/views", "planner/model", "planner/analysis", "planner/polynomial",
               "planner/formulation", "geometry", "solvers"],
}
LAYERS["client/cli"] = LAYERS["client"] + ["client"]
# The Python module wraps the planner (no service).
LAYERS["python"] = [layer for layer in LAYERS["client"] if layer != "idl"]
# The benchmark runner (snapplan-bench) may use everything the command line does.
LAYERS["benchmarks/runner"] = LAYERS["client/cli"]
# The micro-benchmarks may use everything (and tests/support, outside this check).
LAYERS["benchmarks"] = LAYERS["benchmarks/runner"] + ["benchmarks/runner", "server"]
SOURCE_FOLDERS = list(LAYERS)


def library_of(path):
    relative = path.relative_to(ROOT).as_posix()
    best = None
    for library in LAYERS:
        if relative.startswith(library + "/") and (best is None or len(library) > len(best)):
            best = library
    return best


def unit_of(path):
    return (library_of(path), path.stem)


def main():
    verbose = "-v" in sys.argv
    files = [p for folder in {f.split("/")[0] for f in SOURCE_FOLDERS} for p in (ROOT / folder).rglob("*")
             if p.suffix in (".h", ".cpp") and "build" not in p.relative_to(ROOT).parts]
    headers = {}  # "snapplan/planner/model/plan.h" → path
    for p in files:
        parts = p.relative_to(ROOT).parts
        if "include" in parts:
            headers["/".join(parts[parts.index("include") + 1:])] = p
    include = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
    problems = []
    graph = {}
    for p in files:
        library, unit = library_of(p), unit_of(p)
        graph.setdefault(unit, set())
        for number, line in enumerate(p.read_text().splitlines(), 1):
            m = include.match(line)
            if not m:
                continue
            name = m.group(1)
            target = headers.get(name) or (p.parent / name if (p.parent / name).exists() else None)
            if target is None:
                continue  # generated (snapplan.h from idlc) or outside the tree
            target_library, target_unit = library_of(target), unit_of(target)
            if target_library != library and target_library not in LAYERS[library]:
                problems.append(f"{p.relative_to(ROOT)}:{number}: {library} may not include {name} ({target_library})")
            if target_unit != unit:
                graph[unit].add(target_unit)
    # Cycles between units: strongly connected components with more than one unit (Tarjan).
    index, low, on_stack, stack, components = {}, {}, set(), [], []
    sys.setrecursionlimit(10000)

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            components.append(component)

    for v in list(graph):
        if v not in index:
            visit(v)
    for component in components:
        if len(component) > 1:
            names = ", ".join(sorted(f"{lib}/{stem}" for lib, stem in component))
            problems.append(f"units include each other: {names}")
    if verbose:
        for unit in sorted(graph, key=str):
            print(f"{unit[0]}/{unit[1]} -> " + ", ".join(sorted(f"{l}/{s}" for l, s in graph[unit])))
    for problem in problems:
        print(problem)
    edges = sum(len(v) for v in graph.values())
    print(f"{len(files)} files, {len(graph)} units, {edges} include edges between units: "
          f"{len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
