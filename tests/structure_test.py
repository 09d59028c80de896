#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The source tree's rules (docs/architecture.md), checked on the files as they are.

1. Layers: the library's folders are ordered; a file in include/p4pcal/<layer>/ or src/<layer>/
   includes headers of its own layer and the layers before it only.
2. A public header (include/p4pcal/) includes public headers only, never one of src/.
3. The CLI (tools/), the benchmarks and the Python module include public headers only (tests may
   test a private header, by its path in src/).
4. No library, CLI or Python-binding file over MAX_FILE_LINES lines, no function body over
   MAX_FUNCTION_LINES (from the line of its opening brace to that of its closing one). The tests
   are not held to these.
5. No include cycle among the library's modules (a module: a header with its source, by file stem
   within a layer, x_internal.h counted with x): a change on one side of a cycle needs the other
   read. A header may be shared by many sources; its module includes none of theirs back.
6. Every public header is in docs/architecture.md's table, and every CamelCase name a header's
   comment uses exists in the code (a renamed or deleted function leaves no comment naming it),
   but for the words of other projects in EXTERNAL_NAMES.

Usage: structure_test.py SOURCE_DIR. Exit 0 when every rule holds, else 1 with one line per
violation naming the file, the line and the rule.
"""
import os
import re
import sys

LAYERS = ["base", "estimators", "vision", "calibration", "analysis", "formats"]
MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 60
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
# CamelCase words of other projects and languages that headers' comments may use.
EXTERNAL_NAMES = {"ChArUco", "OpenCV", "NaN", "P4P", "AprilGrids", "SplitMix64", "UniformRandomBitGenerator",
                  "DataFrame", "PathLike", "TypeError", "ValueError", "KeyboardInterrupt", "FileNotFoundError", "DeprecationWarning"}
CAMEL = re.compile(r"\b[A-Z][a-z0-9]+(?:[A-Z][a-z0-9]*)+\b")


def layer_of_include(include):
    """The layer a quoted include names: p4pcal/<layer>/x.h (public) or <layer>/x.h (src/)."""
    parts = include.split("/")
    if parts[0] == "p4pcal" and len(parts) == 3 and parts[1] in LAYERS:
        return parts[1], True
    if len(parts) == 2 and parts[0] in LAYERS:
        return parts[0], False
    return None, parts[0] == "p4pcal"


def strip_comments_and_strings(text):
    """The text with comments, string and character literals and preprocessor lines blanked
    (newlines kept), so that braces can be counted."""
    out, i, n = [], 0, len(text)
    raw = re.compile(r'R"([^(]*)\(')
    while i < n:
        c = text[i]
        if text.startswith("//", i) or (c == "#" and (i == 0 or text[i - 1] == "\n")):
            j = text.find("\n", i)
            j = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i) + 2
        elif raw.match(text, i):
            delimiter = raw.match(text, i).group(1)
            j = text.find(")" + delimiter + '"', i) + len(delimiter) + 2
        elif c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum())):
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            j += 1
        else:
            out.append(c)
            i += 1
            continue
        out.append(re.sub(r"[^\n]", " ", text[i:j]))
        i = j
    return "".join(out)


def functions(text):
    """(name, first line, length in lines) of every function body at namespace or class scope."""
    code = strip_comments_and_strings(text)
    stack, found, statement_start = [], [], 0
    for i, c in enumerate(code):
        if c == ";":
            statement_start = i + 1
        elif c == "{":
            head = code[statement_start:i]
            if re.search(r"\bnamespace\b", head):
                kind = "scope"
            elif re.search(r"\benum\b", head):
                kind = "other"
            elif re.search(r"\b(struct|class|union)\b[^()]*$", head):
                kind = "scope"
            elif ")" in head and all(k == "scope" for k, _, _ in stack) and not re.search(r"=\s*$", head):
                kind = "function"
            else:
                kind = "other"
            name = ""
            if kind == "function":
                m = re.search(r"([\w:~]+)\s*\(", head)
                name = m.group(1) if m else "?"
            stack.append((kind, i, name))
            statement_start = i + 1
        elif c == "}":
            if stack:
                kind, start, name = stack.pop()
                if kind == "function":
                    first = code.count("\n", 0, start) + 1
                    last = code.count("\n", 0, i) + 1
                    found.append((name, first, last - first + 1))
            statement_start = i + 1
    return found


def module_of(path):
    """A module's name: the file's stem within its layer (include/p4pcal/L/x.h and src/L/x.cc
    are module L/x; src/L/x_internal.h too)."""
    parts = path.split(os.sep)
    layer = parts[2] if parts[0] == "include" else parts[1]
    stem = os.path.splitext(parts[-1])[0]
    return layer + "/" + re.sub(r"_internal$", "", stem)


def include_targets(root, path, text):
    """Project files that `path`'s quoted includes name, as paths relative to root."""
    found = []
    for m in INCLUDE.finditer(text):
        name = m.group(1)
        for candidate in (os.path.join("include", name), os.path.join("src", name),
                          os.path.join(os.path.dirname(path), name)):
            if os.path.isfile(os.path.join(root, candidate)):
                found.append(os.path.normpath(candidate))
                break
    return found


def module_graph(root, paths):
    """{module: set of the other modules its files include}."""
    modules = {}
    for path in paths:
        mine = modules.setdefault(module_of(path), set())
        for target in include_targets(root, path, open(os.path.join(root, path), encoding="utf-8").read()):
            if module_of(target) != module_of(path):
                mine.add(module_of(target))
    return modules


def strongly_connected(graph):
    """Tarjan's strongly connected components of {node: set(successors)}, each sorted."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def comment_names(root, headers, code_folders):
    """(header, line, name) of each CamelCase name in a header's comments that no code defines or
    uses (comments and strings stripped), EXTERNAL_NAMES aside."""
    words = set()
    for path in source_files(root, code_folders):
        words.update(re.findall(r"\w+", strip_comments_and_strings(open(os.path.join(root, path)).read())))
    for path in source_files(root, ["python"], (".py", ".py.in", ".pyi", ".pyi.in")):  # the binding's Python names
        words.update(re.findall(r"\w+", open(os.path.join(root, path), encoding="utf-8").read()))
    missing = []
    for path in headers:
        for number, line in enumerate(open(os.path.join(root, path), encoding="utf-8").read().split("\n"), 1):
            comment = line.find("//")
            if comment < 0:
                continue
            for name in CAMEL.findall(line[comment:]):
                if name not in words and name not in EXTERNAL_NAMES:
                    missing.append((path, number, name))
    return missing


FLAG_IN_STRING = re.compile(r'"[^"\n]*--[a-z][^"\n]*"')


def source_files(root, folders, extensions=(".h", ".cc")):
    for folder in folders:
        for directory, _, names in os.walk(os.path.join(root, folder)):
            for name in sorted(names):
                if name.endswith(extensions):
                    yield os.path.relpath(os.path.join(directory, name), root)


def layer_errors(root, library):
    """Files outside the layer folders, and includes of a later layer or of a private header."""
    errors = []
    for path in library:
        parts = path.split(os.sep)
        public = parts[0] == "include"
        own = parts[2] if public else parts[1]
        if own not in LAYERS:
            if not (public and len(parts) == 3):  # include/p4pcal/*.h at the top: none expected
                errors.append(f"{path}: not in a layer folder ({', '.join(LAYERS)})")
            else:
                errors.append(f"{path}: a public header outside the layer folders")
            continue
        text = open(os.path.join(root, path), encoding="utf-8").read()
        for number, line in enumerate(text.split("\n"), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            layer, is_public = layer_of_include(m.group(1))
            if layer is None:
                if not m.group(1).startswith("generated/"):
                    errors.append(f"{path}:{number}: includes \"{m.group(1)}\", which is in no layer")
                continue
            if public and not is_public:
                errors.append(f"{path}:{number}: a public header includes the private \"{m.group(1)}\"")
            if LAYERS.index(layer) > LAYERS.index(own):
                errors.append(f"{path}:{number}: {own}/ includes \"{m.group(1)}\" of the later layer {layer}/")
    for path in source_files(root, ["tools", "bench", "python"]):
        text = open(os.path.join(root, path), encoding="utf-8").read()
        for number, line in enumerate(text.split("\n"), 1):
            m = INCLUDE.match(line)
            if m:
                layer, is_public = layer_of_include(m.group(1))
                if layer is not None and not is_public:
                    errors.append(f"{path}:{number}: includes the library's private \"{m.group(1)}\"")
    return errors


def documentation_errors(root, library):
    """Public headers docs/architecture.md does not list; names a header comment has that the code lacks."""
    errors = []
    architecture = os.path.join(root, "docs", "architecture.md")
    table = open(architecture, encoding="utf-8").read() if os.path.isfile(architecture) else ""
    for path in library:
        if path.startswith("include" + os.sep) and path[len("include/"):] not in table \
                and os.path.basename(path) not in table:
            errors.append(f"{path}: a public header docs/architecture.md does not list")
    headers = [p for p in library + list(source_files(root, ["tools", "python"])) if p.endswith(".h")]
    for path, number, name in comment_names(root, headers, ["include", "src", "tools", "python", "tests", "bench"]):
        errors.append(f"{path}:{number}: the comment names {name}, which the code does not have")
    return errors


def placement_errors(root, library):
    """Tests outside the layers' folders; library strings that name a CLI flag (OptionFlag does)."""
    errors = []
    for path in source_files(root, ["tests"], ("_test.cc",)):
        folder = path.split(os.sep)[1] if path.count(os.sep) >= 2 else ""
        if folder not in LAYERS + ["cli", "python", "fuzz"]:
            errors.append(f"{path}: a test outside tests/<layer>/, tests/cli/ and tests/python/")
    for path in library:
        for number, line in enumerate(open(os.path.join(root, path), encoding="utf-8").read().split("\n"), 1):
            if FLAG_IN_STRING.search(line.split("//")[0]):
                errors.append(f"{path}:{number}: a string names a CLI flag (name it through its options table)")
    return errors


def size_errors(root, library):
    """Files over MAX_FILE_LINES and functions over MAX_FUNCTION_LINES (library, CLI, binding)."""
    errors = []
    for path in library + list(source_files(root, ["tools", "python"])):
        text = open(os.path.join(root, path), encoding="utf-8").read()
        lines = text.count("\n")
        if lines > MAX_FILE_LINES:
            errors.append(f"{path}: {lines} lines (at most {MAX_FILE_LINES})")
        for name, first, length in functions(text):
            if length > MAX_FUNCTION_LINES:
                errors.append(f"{path}:{first}: {name} is {length} lines (at most {MAX_FUNCTION_LINES})")
    return errors


def check(root):
    """Every violation of the rules in `root`, one line each."""
    library = list(source_files(root, ["include/p4pcal", "src"]))
    cycles = [f"{c[0]}: an include cycle among the modules {', '.join(c)}"
              for c in strongly_connected(module_graph(root, library)) if len(c) > 1]
    return (layer_errors(root, library) + cycles + documentation_errors(root, library) +
            placement_errors(root, library) + size_errors(root, library))


def self_test():
    """The rules catch what they are for, on a small tree made for it: each planted violation
    must be reported, and the clean files must not be."""
    import tempfile
    planted = {
        "include/p4pcal/base/a.h": '#include "p4pcal/formats/b.h"\n',         # a later layer
        "include/p4pcal/formats/b.h": '#include "base/private.h"\n',          # private from public
        "src/base/private.h": "",
        "src/estimators/long.cc": "int F() {\n" + "  ;\n" * 60 + "}\n",     # 62 lines
        "src/estimators/ok.cc": '#include "p4pcal/base/a.h"\nint G() {\n  return 1;\n}\n',
        "tools/cli.cc": '#include "base/private.h"\n',                         # private from the CLI
        # a cycle: estimators/loop (its header and source) and estimators/back include each other
        "src/estimators/loop.h": "",
        "src/estimators/loop.cc": '#include "estimators/back.h"\n',
        "src/estimators/back.h": '#include "estimators/loop.h"\n',
        "include/p4pcal/vision/unlisted.h": "",                                 # not in the table
        "include/p4pcal/vision/named.h": "// See DeletedFunction().\n",         # names what is gone
        "docs/architecture.md": "| a.h | b.h | named.h |\n",
        "src/vision/advice.cc": '// "--flag" in a comment is fine\nconst char* kAdvice = "use --threads 1";\n',
        "tests/issue_8_test.cc": "",                                             # a test filed by history
        "tests/vision/detect_test.cc": "",
        "tests/cli/pose_test.cc": "",
    }
    expected = ["include/p4pcal/base/a.h:1", "include/p4pcal/formats/b.h:1", "src/estimators/long.cc:1",
                "tools/cli.cc:1", "estimators/back", "include/p4pcal/vision/unlisted.h",
                "include/p4pcal/vision/named.h:1", "src/vision/advice.cc:2",
                "tests/issue_8_test.cc"]
    with tempfile.TemporaryDirectory() as root:
        for path, text in planted.items():
            os.makedirs(os.path.dirname(os.path.join(root, path)), exist_ok=True)
            open(os.path.join(root, path), "w").write(text)
        errors = check(root)
    missing = [e for e in expected if not any(error.startswith(e + ":") for error in errors)]
    extra = [error for error in errors if not any(error.startswith(e + ":") for e in expected)]
    for e in missing:
        print(f"self-test: the violation planted at {e} was not reported")
    for error in extra:
        print(f"self-test: reported a violation not planted: {error}")
    if missing or extra:
        return 1
    print(f"self-test: the {len(expected)} planted violations reported, nothing else")
    return 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
    errors = check(root)
    for error in errors:
        print(error)
    if errors:
        print(f"{len(errors)} structure rule(s) broken (docs/architecture.md)")
        return 1
    print("layers, includes, file and function lengths: as docs/architecture.md says")
    return 0


if __name__ == "__main__":
    sys.exit(main())
