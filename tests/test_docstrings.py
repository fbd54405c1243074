"""Every public name has a valid numpydoc docstring, checked by numpydoc's own validator.

In python-control's manner (``control/tests/docstrings_test.py``): the public API is what
``elevator_analysis.__all__`` and ``elevator_analysis.plots.__all__`` advertise plus the
public methods and properties of the public classes, and each of them is run through
:func:`numpydoc.validate.validate`. Only the checks in :data:`CHECKS` fail a test; each is
listed with the reason it is kept.

Checks left out, and why:

- ``ES01`` (an extended summary), ``SA01`` (a See Also section): many one-line helpers are
  fully described by their summary and parameters; demanding more text would be filler.
- ``SS06`` (the summary fits on one line) and ``GL02`` (closing quotes on their own line):
  layout, not content; about twenty summaries wrap onto a second 100-column line.
- ``SS05`` (the summary starts with an infinitive): numpydoc's test is "the first word ends
  in s", which rejects the house's noun-phrase summaries ("Gains of the five controllers",
  "Parameters of a ... elevator"); a third-person verb ("Returns ...") is still fixed by hand.
- ``GL01`` (text starts on the line after the opening quotes): the house style starts the
  summary on the opening line, as PEP 257 does.
- ``RT03`` (a description under each return type): a type such as ``SimulationResult`` or
  ``matplotlib.figure.Figure`` already says what comes back; where it does not, the summary
  does.
- ``EX01`` for methods and properties: an Examples section is required of the functions and
  classes (whose examples use their methods); a method such as ``to_dict`` needs none.

Frozen dataclasses document their fields under ``Attributes`` (the house convention: the
fields *are* the attributes). For them numpydoc's parameter checks (``PR01``-``PR03``), which
read only a ``Parameters`` section, are replaced by :func:`test_dataclass_fields_documented`:
every constructor field is documented under ``Parameters`` or ``Attributes``, in the order of
the constructor.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import re
import textwrap

import pytest

numpydoc_validate = pytest.importorskip("numpydoc.validate")
from numpydoc.docscrape import NumpyDocString  # noqa: E402

import elevator_analysis as ea  # noqa: E402

#: The numpydoc checks this suite enforces, with the reason each one matters here.
CHECKS = {
    "GL03": "no double blank lines (a sign of a deleted section)",
    "GL05": "tabs are not used for indentation",
    "GL06": "no unknown sections (a misspelt 'Return' hides the returns)",
    "GL07": "sections in numpydoc's order, so a reader finds them",
    "GL08": "every public object has a docstring",
    "GL09": "a deprecation warning comes right after the summary",
    "GL10": "reST directives are well formed",
    "SS01": "a summary line exists",
    "SS02": "the summary starts with a capital letter",
    "SS03": "the summary ends with a full stop",
    "SS04": "the summary has no leading whitespace",
    "PR01": "every parameter is documented",
    "PR02": "no documented parameter that the signature does not have",
    "PR03": "parameters are documented in the order of the signature",
    "PR04": "every parameter has a type",
    "PR05": "a type does not end with a full stop",
    "PR06": "types use the short names (int, bool, str)",
    "PR07": "every parameter has a description (its unit and range live there)",
    "PR08": "a parameter description starts with a capital letter",
    "PR09": "a parameter description ends with a full stop",
    "PR10": "a space on both sides of the colon of 'name : type'",
    "RT01": "a function that returns something documents what",
    "RT02": "the first line of Returns is the type (or name : type)",
    "RT04": "a return description starts with a capital letter",
    "RT05": "a return description ends with a full stop",
    "YD01": "a generator documents what it yields",
    "EX01": "functions and classes show an example (methods are exempt, see above)",
}
METHOD_CHECKS = set(CHECKS) - {"EX01"}
PARAMETER_CHECKS = {"PR01", "PR02", "PR03"}


def _in_package(obj) -> bool:
    return (getattr(obj, "__module__", "") or "").startswith("elevator_analysis")


def _public_objects():
    """``(import path, object, kind)`` for every public function, class, method and
    property (of ``elevator_analysis`` and of its figures, ``elevator_analysis.plots``), each
    at the class that defines it (an inherited method is checked once)."""
    seen: dict[str, tuple[object, str]] = {}
    names = [(ea, n) for n in ea.__all__] + [(ea.plots, n) for n in ea.plots.__all__]
    for module, name in names:
        if name == "__version__":
            continue
        obj = getattr(module, name)
        if not (inspect.isclass(obj) or inspect.isfunction(obj)) or not _in_package(obj):
            continue  # constants such as CONTROLLER_NAMES are documented where defined
        path = f"{obj.__module__}.{obj.__qualname__}"
        seen[path] = (obj, "class" if inspect.isclass(obj) else "function")
        if not inspect.isclass(obj):
            continue
        for klass in obj.__mro__:
            if not _in_package(klass):
                continue
            for attr, value in vars(klass).items():
                if attr.startswith("_"):
                    continue
                if isinstance(value, (classmethod, staticmethod)):
                    value = value.__func__
                if inspect.isfunction(value) or isinstance(value, property):
                    seen.setdefault(f"{klass.__module__}.{klass.__qualname__}.{attr}",
                                    (value, "method"))
    return sorted((path, obj, kind) for path, (obj, kind) in seen.items())


PUBLIC = _public_objects()


def test_public_api_is_not_empty():
    """Guard: a broken walk would make every check below pass vacuously."""
    kinds = {kind for _, _, kind in PUBLIC}
    assert kinds == {"class", "function", "method"}
    assert len(PUBLIC) > 150  # 200-odd names and methods today; a collapse is a bug


@pytest.mark.parametrize("path, obj, kind", PUBLIC, ids=[p for p, _, _ in PUBLIC])
def test_numpydoc_valid(path, obj, kind):
    result = numpydoc_validate.validate(path)
    checks = METHOD_CHECKS if kind == "method" else set(CHECKS)
    if kind == "class" and dataclasses.is_dataclass(obj):
        checks = checks - PARAMETER_CHECKS  # see test_dataclass_fields_documented
    errors = [f"{code}: {msg}" for code, msg in result["errors"] if code in checks]
    assert not errors, f"{path} ({result['file']}:{result['file_line']}):\n" + "\n".join(
        errors)


def _documented_names(section) -> list[str]:
    """Names of a Parameters/Attributes section; ``a, b, c : type`` documents three."""
    names = []
    for param in section:
        names += [n.strip().lstrip("*") for n in param.name.split(",") if n.strip()]
    return names


DATACLASSES = [(p, o) for p, o, kind in PUBLIC if kind == "class" and dataclasses.is_dataclass(o)]


@pytest.mark.parametrize("path, cls", DATACLASSES, ids=[p for p, _ in DATACLASSES])
def test_dataclass_fields_documented(path, cls):
    doc = NumpyDocString(inspect.getdoc(cls) or "")
    documented = _documented_names(doc["Parameters"]) + _documented_names(doc["Attributes"])
    fields = [f.name for f in dataclasses.fields(cls) if f.init]
    missing = [f for f in fields if f not in documented]
    assert not missing, f"{path}: fields not documented under Parameters/Attributes: {missing}"
    order = [n for n in documented if n in fields]
    deduped = list(dict.fromkeys(order))
    assert deduped == fields, f"{path}: fields documented out of order: {deduped} != {fields}"


def _var_keyword_callables():
    """Every public function or method defined in the package that takes ``**kwargs``."""
    out = []
    for path, obj, kind in PUBLIC:
        func = obj.__init__ if kind == "class" else obj
        if isinstance(func, property) or not inspect.isfunction(func) or not _in_package(func):
            continue
        var_kw = [p.name for p in inspect.signature(func).parameters.values()
                  if p.kind is inspect.Parameter.VAR_KEYWORD]
        if var_kw:
            out.append((path, obj, func, var_kw[0]))
    return out


VAR_KEYWORD = _var_keyword_callables()


def test_var_keyword_walk_finds_the_known_ones():
    """Guard: simulate, compare and controller take ``**`` arguments today."""
    names = {path.rsplit(".", 1)[-1] for path, *_ in VAR_KEYWORD}
    assert {"simulate", "compare", "controller"} <= names


@pytest.mark.parametrize("path, obj, func, kwname", VAR_KEYWORD,
                         ids=[p for p, *_ in VAR_KEYWORD])
def test_var_keyword_documented(path, obj, func, kwname):
    """``**kwargs`` is a documented parameter, and every key the body reads out of it by a
    literal name (``kwargs.pop("key")``, ``kwargs.get("key")``, ``kwargs["key"]``) is named
    in the docstring, python-control's rule."""
    doc = inspect.getdoc(obj) or ""
    params = _documented_names(NumpyDocString(doc)["Parameters"])
    assert kwname in params, f"{path}: **{kwname} is not in its Parameters section"
    source = textwrap.dedent(inspect.getsource(func))
    keys = set(re.findall(rf"\b{kwname}\s*(?:\.(?:pop|get|setdefault)\(|\[)\s*['\"](\w+)['\"]",
                          source))
    undocumented = sorted(k for k in keys if not re.search(rf"\b{k}\b", doc))
    assert not undocumented, f"{path}: keys of **{kwname} not in the docstring: {undocumented}"


def _forwarded_to(func, kwname: str) -> set[str]:
    """Names of the package's functions and classes that ``func`` passes ``**kwname`` on to
    (``simulate_batch(cases, c, **kwargs)``); callees outside the package are left out."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    scope = dict(func.__globals__)
    for node in ast.walk(tree):  # imports inside the function (the house imports lazily)
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            module = importlib.import_module(node.module)
            scope.update({a.asname or a.name: getattr(module, a.name, None) for a in node.names})
    names = set()
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        if not any(k.arg is None and isinstance(k.value, ast.Name) and k.value.id == kwname
                   for k in node.keywords):
            continue
        chain, target = [], node.func
        while isinstance(target, ast.Attribute):
            chain.insert(0, target.attr)
            target = target.value
        if not isinstance(target, ast.Name):
            continue
        obj = scope.get(target.id)
        for attr in chain:
            obj = getattr(obj, attr, None)
        if obj is not None and (inspect.isfunction(obj) or inspect.isclass(obj)) \
                and _in_package(obj):
            names.add(obj.__name__)
    return names


@pytest.mark.parametrize("path, obj, func, kwname", VAR_KEYWORD,
                         ids=[p for p, *_ in VAR_KEYWORD])
def test_forwarded_var_keyword_names_its_destination(path, obj, func, kwname):
    """A ``**kwargs`` passed on to another function of the package says which, in its own
    entry, so a reader can follow it to where its keys are documented."""
    entry = next(p for p in NumpyDocString(inspect.getdoc(obj) or "")["Parameters"]
                 if kwname in _documented_names([p]))
    text = " ".join(entry.desc)
    missing = sorted(n for n in _forwarded_to(func, kwname) if n not in text)
    assert not missing, f"{path}: **{kwname} is passed on to {missing}; its entry must say so"
