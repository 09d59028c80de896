# SPDX-License-Identifier: Apache-2.0
"""The package's type stubs (p4pcal/_p4pcal.pyi) against the compiled module's own signatures:
every public name is in both, every function and method has the same parameters in the same
order with the same keyword-only marker and the same defaults present, every property is a
property in both; and every public function and property has a docstring, naming its unit
when its name carries one."""
import ast
import os
import re

import p4pcal
from p4pcal import _p4pcal

STUB = os.path.join(os.path.dirname(p4pcal.__file__), "_p4pcal.pyi")


def split_top_level(text):
    parts, depth, quote, current = [], 0, None, ""
    for ch in text:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(current.strip())
            current = ""
            continue
        current += ch
    if current.strip():
        parts.append(current.strip())
    return parts


def module_signature(function):
    """[(name, has_default)] with "*" for the keyword-only marker, from pybind11's docstring."""
    first = function.__doc__.splitlines()[0]
    match = re.match(r"^\w+\((.*)\)\s*->", first)
    assert match, f"{function.__name__}: no signature line in {first!r}"
    params = []
    for part in split_top_level(match.group(1)):
        if part == "*":
            params.append(("*", False))
            continue
        name = part.split(":")[0].split("=")[0].strip()
        if name != "self":
            params.append((name, "=" in part))
    return params


def stub_signature(node):
    args = node.args
    positional = args.posonlyargs + args.args
    defaults = [False] * (len(positional) - len(args.defaults)) + [True] * len(args.defaults)
    params = [(a.arg, d) for a, d in zip(positional, defaults) if a.arg != "self"]
    if args.kwonlyargs:
        params.append(("*", False))
        params += [(a.arg, d is not None) for a, d in zip(args.kwonlyargs, args.kw_defaults)]
    if args.kwarg:
        params.append(("**" + args.kwarg.arg, False))
    return params


def load_stub():
    tree = ast.parse(open(STUB).read())
    functions, classes = {}, {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            functions[node.name] = node
        elif isinstance(node, ast.ClassDef):
            members = {}
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    decorators = [d.id for d in item.decorator_list if isinstance(d, ast.Name)]
                    setter = any(isinstance(d, ast.Attribute) and d.attr == "setter" for d in item.decorator_list)
                    if setter:  # a settable property: its getter is the member
                        continue
                    members[item.name] = ("property" if "property" in decorators else "method", item)
            classes[node.name] = members
    return functions, classes


def public_names():
    return {n for n in dir(_p4pcal) if not n.startswith("_")}


def test_every_public_name_is_in_the_stub_and_back():
    functions, classes = load_stub()
    assert public_names() == set(functions) | set(classes)


def test_function_signatures_match():
    functions, _ = load_stub()
    for name, node in functions.items():
        assert module_signature(getattr(_p4pcal, name)) == stub_signature(node), name


def test_class_members_match():
    _, classes = load_stub()
    for class_name, members in classes.items():
        cls = getattr(_p4pcal, class_name)
        if issubclass(cls, BaseException):
            continue
        # __init__ when the class has a constructor (pybind11 lists object's own otherwise).
        actual = {n: v for n, v in vars(cls).items()
                  if not n.startswith("_") or n in ("__len__", "__getstate__", "__setstate__")
                  or (n == "__init__" and not (v.__doc__ or "").startswith("Initialize self"))}
        assert set(actual) == set(members), class_name
        for name, (kind, node) in members.items():
            if kind == "property":
                assert isinstance(actual[name], property), f"{class_name}.{name}"
            else:
                assert not isinstance(actual[name], property), f"{class_name}.{name}"
                if name not in ("__len__", "__getstate__", "__setstate__"):  # (object's protocol)
                    assert module_signature(getattr(cls, name)) == stub_signature(node), f"{class_name}.{name}"


UNIT_SUFFIXES = {"_deg": "deg", "_mm": "mm", "_px": "px"}


def test_every_public_function_and_property_has_a_docstring_naming_its_unit():
    for name in public_names():
        value = getattr(_p4pcal, name)
        if isinstance(value, type):
            assert value.__doc__, name
            for member, attribute in vars(value).items():
                if member.startswith("_"):
                    continue
                doc = attribute.__doc__ or ""
                if not isinstance(attribute, property):
                    doc = "\n".join(doc.splitlines()[1:])  # after pybind11's signature line
                assert doc.strip(), f"{name}.{member}: no docstring"
                for suffix, unit in UNIT_SUFFIXES.items():
                    if member.endswith(suffix):
                        assert unit in doc, f"{name}.{member}: the docstring does not name {unit}"
        elif callable(value):
            assert "\n".join(value.__doc__.splitlines()[1:]).strip(), f"{name}: no docstring"
