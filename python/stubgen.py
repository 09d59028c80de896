# SPDX-License-Identifier: Apache-2.0
"""Writes p4pcal/_p4pcal.pyi from its template (_p4pcal.pyi.in) and the built module: each line
"# @options NAME" becomes the stub of the options class NAME, one property per field of its table
(base/option_fields.h, through NAME._field_types()), so that a field renamed in the table is renamed
in the stub as in the CLI's flags and Python's keywords. Run by the build (python/CMakeLists.txt)
with the module importable:  stubgen.py TEMPLATE OUTPUT"""
import os
import re
import sys


def options_class(cls):
    lines = [f"class {cls.__name__}:", "    def __init__(self, **kwargs: Any) -> None: ..."]
    for name, reads, takes in cls._field_types():
        lines += ["    @property", f"    def {name}(self) -> {reads}: ...",
                  f"    @{name}.setter", f"    def {name}(self, value: {takes}) -> None: ..."]
    lines.append("    def to_dict(self) -> Dict[str, Any]: ...")
    return "\n".join(lines)


def main(template, output):
    from p4pcal import _p4pcal
    text = open(template, encoding="utf-8").read()
    marker = re.compile(r"^# @options (\w+)$", re.M)
    names = marker.findall(text)
    if not names:
        sys.exit(f"{template}: no '# @options NAME' line")
    stub = marker.sub(lambda m: options_class(getattr(_p4pcal, m.group(1))), text)
    first, rest = stub.split("\n", 1)  # after the licence line
    stub = first + "\n# Written by python/stubgen.py from python/p4pcal/_p4pcal.pyi.in: edit that file.\n" + rest
    temporary = output + ".tmp"
    with open(temporary, "w", encoding="utf-8") as f:
        f.write(stub)
    os.replace(temporary, output)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: stubgen.py TEMPLATE OUTPUT")
    main(sys.argv[1], sys.argv[2])
