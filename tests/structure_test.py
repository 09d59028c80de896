#!/usr/bin/env python3
"""The source tree's rules (docs/architecture.md), checked on the files as they are.

1. Layers: the library's folders are ordered; a file in include/p4pcal/<layer>/ or src/<layer>/
   includes headers of its own layer and the layers before it only.
2. A public header (include/p4pcal/) includes public headers only, never one of src/.
3. The CLI (tools/), the benchmarks and the Python module include public headers only (tests may
   test a private header, by its path in src/).
4. No library or CLI file over MAX_FILE_LINES lines, no function body over MAX_FUNCTION_LINES
   (from the line of its opening brace to that of its closing one), except the files and
   functions listed in LONG_FILES and LONG_FUNCTIONS with their length at most: lists that may
   only shrink (a listed one that grew, or fell within the limit and is still listed, fails too).

Usage: structure_test.py SOURCE_DIR. Exit 0 when every rule holds, else 1 with one line per
violation naming the file, the line and the rule.
"""
import os
import re
import sys

LAYERS = ["base", "estimators", "vision", "calibration", "analysis", "formats"]
MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 60
# (file, function name): its length when issue 17 left it over the limit. Shrink, never grow.
LONG_FUNCTIONS = {
    ("src/analysis/budget.cc", "ComputeBudgetOrThrow"): 89,
    ("src/analysis/simulate.cc", "SimulateOrThrow"): 91,
    ("src/calibration/calibrate.cc", "CalibrateOrThrow"): 107,
    ("src/calibration/projection_uncertainty.cc", "ProjectionUncertaintyGrid"): 69,
    ("src/calibration/views.cc", "CollectViews"): 71,
    ("src/estimators/covariance.cc", "ComputePoseCovariance"): 102,
    ("src/estimators/refine.cc", "LevenbergMarquardt"): 73,
    ("src/estimators/refine.cc", "RefinePose"): 86,
    ("src/estimators/refine.cc", "Solve"): 70,
    ("src/formats/corners_file.cc", "ParseCornersFile"): 72,
    ("src/formats/target_comparison_report.cc", "TargetComparisonSvg"): 68,
    ("src/formats/target_spec.cc", "ParseTargetSpec"): 62,
    ("src/formats/yaml_sections.cc", "ParseTarget"): 63,
    ("src/vision/detect_files.cc", "DetectTargetInFileOrThrow"): 67,
    ("src/vision/image_pose.cc", "PoseFromDetection"): 66,
    ("src/vision/png_gray.cc", "DecodeGrayPng"): 65,
    ("src/vision/render.cc", "ShadeDn"): 62,
    ("tools/cmd_budget.cc", "RunBudget"): 70,
    ("tools/cmd_calibrate.cc", "RunCalibrate"): 148,
    ("tools/cmd_pose.cc", "RunPose"): 65,
    ("tools/cmd_render.cc", "RunRender"): 80,
    ("tools/cmd_simulate.cc", "RunSimulate"): 70,
}
# Files issue 17 left over the limit, with their length then. Shrink, never grow.
LONG_FILES = {
    "src/base/io.cc": 451,
    "src/estimators/closed_form.cc": 427,
}

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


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


def source_files(root, folders, extensions=(".h", ".cc")):
    for folder in folders:
        for directory, _, names in os.walk(os.path.join(root, folder)):
            for name in sorted(names):
                if name.endswith(extensions):
                    yield os.path.relpath(os.path.join(directory, name), root)


def check(root, long_files=None, long_functions=None):
    """Every violation of the rules in `root`, one line each."""
    long_files = LONG_FILES if long_files is None else long_files
    long_functions = LONG_FUNCTIONS if long_functions is None else long_functions
    errors = []
    library = list(source_files(root, ["include/p4pcal", "src"]))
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
    seen = set()
    for path in library + list(source_files(root, ["tools"])):
        text = open(os.path.join(root, path), encoding="utf-8").read()
        lines = text.count("\n")
        allowed_lines = long_files.get(path)
        if allowed_lines is not None:
            if lines > allowed_lines:
                errors.append(f"{path}: grew to {lines} lines (listed at {allowed_lines})")
            elif lines <= MAX_FILE_LINES:
                errors.append(f"{path}: {lines} lines now: take it off LONG_FILES")
        elif lines > MAX_FILE_LINES:
            errors.append(f"{path}: {lines} lines (at most {MAX_FILE_LINES})")
        longest = {}  # overloads: the longest of a name counts
        for name, first, length in functions(text):
            if length > longest.get(name, (0, 0))[1]:
                longest[name] = (first, length)
        for name, (first, length) in longest.items():
            allowed = long_functions.get((path, name))
            if allowed is not None:
                seen.add((path, name))
                if length > allowed:
                    errors.append(f"{path}:{first}: {name} grew to {length} lines (listed at {allowed})")
                elif length <= MAX_FUNCTION_LINES:
                    errors.append(f"{path}:{first}: {name} is {length} lines now: take it off LONG_FUNCTIONS")
            elif length > MAX_FUNCTION_LINES:
                errors.append(f"{path}:{first}: {name} is {length} lines (at most {MAX_FUNCTION_LINES})")
    for path, name in sorted(set(long_functions) - seen):
        errors.append(f"{path}: {name} is listed in LONG_FUNCTIONS but not found")
    return errors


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
    }
    expected = ["include/p4pcal/base/a.h:1", "include/p4pcal/formats/b.h:1", "src/estimators/long.cc:1",
                "tools/cli.cc:1"]
    with tempfile.TemporaryDirectory() as root:
        for path, text in planted.items():
            os.makedirs(os.path.dirname(os.path.join(root, path)), exist_ok=True)
            open(os.path.join(root, path), "w").write(text)
        errors = check(root, {}, {})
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
