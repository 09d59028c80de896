#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The source tree's size and shape, measured: what issue 32 asks to compare before and after a
layout change, printed one line per figure.

- the longest function and the largest file of the library, CLI and Python binding;
- the public headers and the heaviest include closure among them (the project's headers a
  consumer parses when it includes that one, itself included);
- the data members of `Calibration` and `ImagePose`;
- the lines of the CLI (tools/) and of the Python binding (python/src/);
- modules (a header with its source, by file stem) that include each other;
- places that repeat six or more lines of the same text (whitespace and comments ignored, blank
  lines skipped), the largest first.

Usage: code_metrics.py [SOURCE_DIR]. Uses structure_test.py's parsing (the same brace counting
and comment stripping).
"""
import collections
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import structure_test as st  # noqa: E402

WINDOW = 6


def read(root, path):
    return open(os.path.join(root, path), encoding="utf-8").read()


def closure(root, start, graph):
    seen, todo = set(), [start]
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        todo.extend(graph.get(path, []))
    return seen


def struct_members(text, name):
    """Data members declared at the top level of `struct name { ... };` (nested types, functions
    and access labels not counted; `int a, b;` counts two)."""
    code = st.strip_comments_and_strings(text)
    m = re.search(r"\bstruct\s+" + name + r"\s*\{", code)
    if not m:
        return 0
    depth, i, statement, count = 1, m.end(), "", 0
    while depth > 0 and i < len(code):
        c = code[i]
        if c == "{":
            depth += 1
            if depth == 2:
                statement = statement + "{"
        elif c == "}":
            depth -= 1
            if depth == 1 and (re.search(r"\b(struct|class|enum)\b", statement)
                               or re.match(r"[^=]*\(", statement)):
                statement = ""  # a nested type (its `;` follows) or an inline function's body
        elif depth == 1 and c == ";":
            s = statement.strip()
            is_function = re.match(r"[^=]*\(", s) or "operator" in s  # a parenthesis before any `=`
            if s and not is_function and not re.match(r"(using|typedef|friend|static)\b", s):
                count += 1 + re.sub(r"<[^<>]*>|\([^()]*\)|\{[^{}]*\}", "", s).count(",")
            statement = ""
        elif depth == 1:
            statement += c
            if c == ":" and re.fullmatch(r"\s*(public|private|protected)\s*:", statement):
                statement = ""
        i += 1
    return count


def repeated_blocks(root, paths):
    """Maximal runs of >= WINDOW normalised lines that occur at two or more places."""
    lines_of = {}
    windows = collections.defaultdict(list)
    for path in paths:
        code = st.strip_comments_and_strings(read(root, path))
        kept = [(n + 1, re.sub(r"\s+", " ", line).strip()) for n, line in enumerate(code.split("\n"))]
        kept = [(n, s) for n, s in kept if s and s not in ("{", "}", "};", "});", ")")]
        lines_of[path] = kept
        for k in range(len(kept) - WINDOW + 1):
            windows[tuple(s for _, s in kept[k:k + WINDOW])].append((path, k))
    def apart(places):  # drop places overlapping an earlier one in the same file
        kept = []
        for path, k in places:
            if not any(p == path and abs(k - kk) < WINDOW for p, kk in kept):
                kept.append((path, k))
        return kept
    repeated = {key: apart(places) for key, places in windows.items()}
    repeated = {key: places for key, places in repeated.items() if len(places) > 1}
    # Merge consecutive repeated windows of one place into a run; report each run once.
    runs, covered = [], set()
    for key, places in sorted(repeated.items(), key=lambda kv: kv[1][0]):
        path, k = places[0]
        if (path, k) in covered:
            continue
        end = k
        while True:
            nxt = tuple(s for _, s in lines_of[path][end + 1:end + 1 + WINDOW])
            if len(nxt) == WINDOW and nxt in repeated and len(repeated[nxt]) == len(places):
                end += 1
            else:
                break
        for j in range(k, end + 1):
            covered.add((path, j))
        where = [f"{p}:{lines_of[p][kk][0]}" for p, kk in places]
        for p, kk in places[1:]:
            for j in range(kk, kk + end - k + 1):
                covered.add((p, j))
        runs.append((end - k + WINDOW, where))
    runs.sort(key=lambda r: -r[0])
    return runs


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
    library = list(st.source_files(root, ["include/p4pcal", "src"]))
    code = library + list(st.source_files(root, ["tools", "python/src"]))
    longest, largest = ("", "", 0), ("", 0)
    for path in code:
        text = read(root, path)
        if text.count("\n") > largest[1]:
            largest = (path, text.count("\n"))
        for name, first, length in st.functions(text):
            if length > longest[2]:
                longest = (f"{path}:{first}", name, length)
    print(f"longest function: {longest[2]} lines ({longest[1]}, {longest[0]})")
    print(f"largest file: {largest[1]} lines ({largest[0]})")

    graph = {path: st.include_targets(root, path, read(root, path)) for path in library}
    public = [p for p in library if p.startswith("include" + os.sep)]
    heaviest = max(public, key=lambda p: len(closure(root, p, graph)))
    print(f"public headers: {len(public)}; heaviest include closure: {len(closure(root, heaviest, graph))} "
          f"project headers ({heaviest})")

    for name in ("Calibration", "ImagePose"):
        for header in public:
            text = read(root, header)
            if re.search(r"^struct " + name + r" \{", text, re.M):
                print(f"fields of {name}: {struct_members(text, name)} ({header})")

    for label, folder in (("CLI (tools/)", "tools"), ("Python binding (python/src/)", "python/src")):
        files = list(st.source_files(root, [folder]))
        print(f"lines of the {label}: {sum(read(root, p).count(chr(10)) for p in files)} in {len(files)} files")

    modules = st.module_graph(root, library)
    pairs = sorted({tuple(sorted((a, b))) for a in modules for b in modules[a] if a in modules.get(b, ())})
    print(f"modules that include each other: {len(pairs)}" + "".join(f"\n  {a} <-> {b}" for a, b in pairs))
    cycles = [c for c in st.strongly_connected(modules) if len(c) > 1]
    print(f"include cycles among modules (strongly connected sets): {len(cycles)}" + "".join(f"\n  {' -> '.join(c)}" for c in cycles))

    flags = [(p, n) for p in library for n, line in enumerate(read(root, p).split("\n"), 1)
             if re.search(r'"[^"\n]*--[a-z][^"\n]*"', line.split("//")[0])]  # code, not comments
    print(f"library lines whose strings name a CLI flag: {len(flags)} in {len({p for p, _ in flags})} files")

    runs = repeated_blocks(root, code)
    print(f"places repeating >= {WINDOW} lines: {len(runs)}; the largest:")
    for length, where in runs[:8]:
        print(f"  {length} lines x {len(where)}: {', '.join(where[:4])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
