"""Every public class, function, method and property of the
``dropsph`` package, and every entry of the ``_core.pyi`` stubs, has a
numpydoc docstring; callables that take parameters document them in a
``Parameters`` section (for a class: in the class or ``__init__``
docstring)."""

import ast
import importlib
import inspect
import pathlib
import pkgutil
import re

import pytest

import dropsph

SECTION = re.compile(r"^\s*Parameters\s*\n\s*-{3,}\s*$", re.M)


def public_modules():
    names = ["dropsph"]
    for info in pkgutil.walk_packages(dropsph.__path__, "dropsph."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return sorted(names)


def parameters_of(func):
    try:
        sig = inspect.signature(func)
    except (TypeError, ValueError):
        return []
    return [p for p in sig.parameters.values() if p.name not in ("self", "cls")]


def check_callable(qualname, func, problems, doc=None):
    doc = inspect.getdoc(func) if doc is None else doc
    if not doc:
        problems.append(f"{qualname}: no docstring")
        return
    if parameters_of(func) and not SECTION.search(doc):
        problems.append(f"{qualname}: has parameters but no numpydoc 'Parameters' section")


def public_api():
    """(qualified name, kind, object, owner docstring) of every public member."""
    seen = set()
    for modname in public_modules():
        mod = importlib.import_module(modname)
        yield modname, "module", mod, None
        for name, obj in vars(mod).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != modname:
                continue
            if not (inspect.isclass(obj) or inspect.isfunction(obj)) or id(obj) in seen:
                continue
            seen.add(id(obj))
            yield f"{modname}.{name}", "class" if inspect.isclass(obj) else "function", obj, None
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    q = f"{modname}.{name}.{attr}"
                    if isinstance(member, property):
                        yield q, "property", member, None
                    elif attr.startswith("_"):
                        continue
                    elif isinstance(member, (staticmethod, classmethod)):
                        yield q, "function", member.__func__, None
                    elif inspect.isfunction(member):
                        yield q, "function", member, None


def test_public_api_has_numpydoc_docstrings():
    problems = []
    count = 0
    for qualname, kind, obj, _ in public_api():
        count += 1
        if kind == "module" or kind == "property":
            if not (obj.__doc__ or "").strip():
                problems.append(f"{qualname}: no docstring")
        elif kind == "function":
            check_callable(qualname, obj, problems)
        else:  # class: its docstring, plus Parameters for the constructor's arguments
            doc = inspect.getdoc(obj) or ""
            if not doc.strip():
                problems.append(f"{qualname}: no docstring")
                continue
            if issubclass(obj, BaseException):
                continue
            init = vars(obj).get("__init__")
            if init is not None and parameters_of(init):
                init_doc = inspect.getdoc(init) or ""
                if not (SECTION.search(doc) or SECTION.search(init_doc)):
                    problems.append(f"{qualname}: constructor has parameters but no 'Parameters' section")
    assert count > 100, count  # the walk found the API
    assert not problems, "\n".join(problems)


def stub_entries(tree):
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
            yield node.name, node
            if isinstance(node, ast.ClassDef):
                for sub in node.body:
                    if isinstance(sub, ast.FunctionDef) and (not sub.name.startswith("_") or sub.name == "__new__"):
                        yield f"{node.name}.{sub.name}", sub


def test_core_stubs_have_numpydoc_docstrings():
    stub = pathlib.Path(dropsph.__file__).with_name("_core.pyi")
    tree = ast.parse(stub.read_text())
    assert ast.get_docstring(tree), "_core.pyi: no module docstring"
    problems = []
    for name, node in stub_entries(tree):
        doc = ast.get_docstring(node)
        if not doc:
            problems.append(f"_core.{name}: no docstring")
            continue
        if isinstance(node, ast.FunctionDef):
            args = [a.arg for a in node.args.args + node.args.kwonlyargs if a.arg not in ("self", "cls")]
            is_property = any(isinstance(d, ast.Name) and d.id == "property" for d in node.decorator_list)
            if args and not is_property and not SECTION.search(doc):
                problems.append(f"_core.{name}: has parameters but no 'Parameters' section")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("name", ["write_vtk", "run", "add_probe", "save"])
def test_checker_sees_a_parameters_section(name):
    # the checker itself: these document their parameters
    problems = []
    check_callable(name, getattr(dropsph.Simulation, name), problems)
    assert not problems
