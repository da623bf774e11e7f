"""The package documents itself: docstrings everywhere, and a stub naming everything public."""

import ast
import inspect
import os

import fchps


def public_members(cls):
    return [n for n, _ in inspect.getmembers(cls) if not n.startswith("_")]


def test_every_public_function_class_and_method_has_a_docstring():
    missing = []
    for name in fchps.__all__:
        obj = getattr(fchps, name)
        if name == "__version__":
            continue
        if not (obj.__doc__ or "").strip():
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for member in public_members(obj):
                if not (getattr(obj, member).__doc__ or "").strip():
                    missing.append(f"{name}.{member}")
    assert not missing, missing


def test_the_stub_declares_every_public_name_and_method():
    stub = os.path.join(os.path.dirname(fchps.__file__), "__init__.pyi")
    tree = ast.parse(open(stub, encoding="utf-8").read())
    declared = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            declared[node.name] = node
        elif isinstance(node, ast.AnnAssign):
            declared[node.target.id] = node
    assert set(fchps.__all__) <= set(declared), set(fchps.__all__) - set(declared)
    for name in ("Result", "Scenario", "Model"):
        body = declared[name].body
        members = {n.name for n in body if isinstance(n, ast.FunctionDef)}
        members |= {n.target.id for n in body if isinstance(n, ast.AnnAssign)}
        cls = getattr(fchps, name)
        assert set(public_members(cls)) <= members, (name, set(public_members(cls)) - members)
