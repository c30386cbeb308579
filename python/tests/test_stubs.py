"""The stubs describe every public name of the compiled module, and every public name has a
docstring."""

import ast
import inspect
from pathlib import Path

import impulso
from impulso import _impulso

STUB = Path(impulso.__file__).with_name("_impulso.pyi")


def stub_names():
    tree = ast.parse(STUB.read_text())
    names = {}
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
            members |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
            names[node.name] = members
        elif isinstance(node, ast.AnnAssign):
            names[node.target.id] = set()
    return names


def test_the_stubs_cover_the_module():
    stubs = stub_names()
    public = [n for n in dir(_impulso) if not n.startswith("_") or n == "__version__"]
    assert sorted(set(public) - set(stubs)) == []
    for name in public:
        obj = getattr(_impulso, name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            members = {m for m in vars(obj) if not m.startswith("_")}
            assert members <= stubs[name], (name, members - stubs[name])


def test_every_public_name_has_a_docstring():
    for module in (impulso, impulso.ceinms, impulso.cohort):
        assert (module.__doc__ or "").strip(), module
        for name in module.__all__:
            obj = getattr(module, name)
            if name == "__version__" or inspect.ismodule(obj):
                continue
            assert (obj.__doc__ or "").strip(), name
            if inspect.isclass(obj):
                for member, value in vars(obj).items():
                    if not member.startswith("_"):
                        assert (getattr(value, "__doc__", None) or "").strip(), f"{name}.{member}"
