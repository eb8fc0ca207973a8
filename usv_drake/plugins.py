"""Plug-ins: the code a user trusts, loaded from outside any scenario file.

A scenario file is data. It names laws, escapes, vessel models, controller pairs and other
entries by the names their registries hold, and those entries come from two places only,
both chosen by the user and never by a file:

- an installed package that declares entry points in one of the groups of
  :func:`entry_point_groups` (``usv_drake.laws``, ``usv_drake.controllers``, …); each entry
  point names the object to register (or a module that registers its entries when it is
  imported), and :func:`load_installed` loads them all, once per process;
- a module named on the command line (``--plugin MODULE`` or ``--plugin path/to/file.py``),
  or in Python by :func:`load_plugin`.

A scenario may name an attribute of a loaded plug-in module by import path
(``controller: my_module:PAIR``, :func:`resolve_import_path`); that never imports anything.
Modules of the standard library, of usv_drake and of its dependencies are never plug-ins,
and one import name is one module for the life of the process.
"""

import importlib
import importlib.machinery
import importlib.metadata
import importlib.util
import os
import re
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from types import ModuleType

#: The package's own distribution, whose dependencies cannot be plug-ins.
_DISTRIBUTION = "usv-drake"

#: An environment variable that, set, keeps installed plug-ins from loading (as pytest's
#: ``PYTEST_DISABLE_PLUGIN_AUTOLOAD``); ``--plugin`` still loads what it names.
DISABLE_AUTOLOAD = "USV_DRAKE_DISABLE_PLUGIN_AUTOLOAD"

#: Entry-point groups, by name: how an entry point's object is registered.
_GROUPS: dict[str, Callable[[object], object]] = {}

#: Plug-in modules, by import name: only these can be named by import path.
_TRUSTED: dict[str, ModuleType] = {}

#: What :func:`load_plugin` was given, in order, for worker processes to load again.
_LOADED: list[str] = []

_installed = False
_loading = False

#: A dotted module name (``pkg.module``).
_MODULE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


class PluginError(Exception):
    """A plug-in that cannot be loaded or named; the message says why, in one line."""


def add_entry_point_group(group: str, register: Callable[[object], object]) -> None:
    """Declares an entry-point group and how its entries are registered.

    Every registry declares one (``Registry(kind, group=...)`` does it). A group declared
    after :func:`load_installed` ran is loaded at once.

    Args:
        group: The group, ``usv_drake.<plural>``.
        register: Registers one entry point's object (called with an object, not a module).
    """
    _GROUPS[group] = register
    if _installed:
        _load_group(group, register)


def entry_point_groups() -> tuple[str, ...]:
    """The entry-point groups plug-ins can fill, in declaration order."""
    return tuple(_GROUPS)


def load_installed() -> None:
    """Loads every installed entry point of every group, once per process.

    Nothing is loaded while the environment variable :data:`DISABLE_AUTOLOAD` is set to
    anything but an empty string.

    Raises:
        PluginError: When an installed plug-in fails to load or to register.
    """
    global _installed, _loading
    if _installed or _loading or os.environ.get(DISABLE_AUTOLOAD):
        return
    _loading = True
    try:
        every = importlib.metadata.entry_points()  # one scan of the installed packages
        for group, register in list(_GROUPS.items()):
            _load_group(group, register, every.select(group=group))
        _installed = True
    finally:
        _loading = False


def _load_group(
    group: str,
    register: Callable[[object], object],
    entries: Iterable[importlib.metadata.EntryPoint] | None = None,
) -> None:
    """Loads and registers a group's installed entry points, in the order of their names."""
    if entries is None:
        entries = importlib.metadata.entry_points(group=group)
    for entry in sorted(entries, key=lambda e: e.name):
        where = f"installed plug-in {entry.name!r} (entry point of group {group}"
        where += f", package {entry.dist.name})" if entry.dist is not None else ")"
        module_name = entry.module
        protected = _protected(module_name, dependencies=False)
        if protected:
            raise PluginError(f"{where}: {module_name!r} {protected}")
        try:
            loaded = entry.load()
        except (Exception, SystemExit) as error:  # a user's package failed to import: say how
            raise PluginError(f"{where} failed to load: {type(error).__name__}: {error}") from None
        _trust(sys.modules[module_name])
        if isinstance(loaded, ModuleType):
            continue  # a module registers its entries as it is imported
        name = getattr(loaded, "name", None)
        if name != entry.name:
            raise PluginError(f"{where} names an object called {name!r}, not {entry.name!r}")
        try:
            register(loaded)
        except (TypeError, ValueError) as error:
            raise PluginError(f"{where} cannot be registered: {error}") from None


def load_plugin(spec: str) -> ModuleType:
    """Imports a plug-in module the user named: its entries register as it is imported.

    Args:
        spec: An importable module name (``my_laws``, ``lab.controllers``), the path of a
            ``.py`` file (imported under its file name without ``.py``), or of a package's
            folder (imported under the folder's name).

    Returns:
        The module.

    Raises:
        PluginError: When it cannot be imported, is a module of the standard library, of
            usv_drake or of its dependencies, or its import name is already another module.
    """
    if not isinstance(spec, str) or not spec.strip():
        raise PluginError(f"must be a module name or a .py file, got {spec!r}")
    path = Path(spec)
    if spec.endswith(".py") or path.is_file() or (path / "__init__.py").is_file():
        module = _load_file(path)
        key = str(path.resolve())
    else:
        module = _load_module(spec)
        key = spec
    if key not in _LOADED:
        _LOADED.append(key)
    return module


def _load_module(name: str) -> ModuleType:
    if not _MODULE_NAME.fullmatch(name):
        raise PluginError(f"{name!r} is neither a module name nor a .py file")
    protected = _protected(name)
    if protected:
        raise PluginError(f"{name!r} {protected}")
    if name in _TRUSTED:
        return _TRUSTED[name]
    try:
        module = importlib.import_module(name)
    except ModuleNotFoundError as error:
        raise PluginError(f"cannot import {name!r} ({error})") from None
    except (Exception, SystemExit) as error:  # the user's module failed: say how
        raise PluginError(f"importing {name!r} failed: {type(error).__name__}: {error}") from None
    return _trust(module)


def _load_file(path: Path) -> ModuleType:
    """A plug-in from a ``.py`` file, or from a package's folder (or its ``__init__.py``)."""
    if path.is_dir():
        path = path / "__init__.py"
    if not path.is_file() or path.suffix != ".py":
        raise PluginError(f"{str(path)!r} is not a .py file")
    package = path.name == "__init__.py"
    name = path.resolve().parent.name if package else path.stem
    if not name.isidentifier():
        raise PluginError(f"{str(path)!r}: {name!r} is not a Python module name")
    protected = _protected(name)
    if protected:
        raise PluginError(f"{str(path)!r}: {name!r} {protected}")
    resolved = path.resolve()
    known = sys.modules.get(name)
    if known is not None:
        origin = getattr(known, "__file__", None)
        if origin is not None and Path(origin).resolve() == resolved:
            return _trust(known)  # this very file, imported already
        where = f" from {origin}" if origin else ""
        raise PluginError(
            f"{str(path)!r}: a module named {name!r} is loaded already{where}; one import "
            "name is one module in a process (rename one of them)"
        )
    locations = [str(resolved.parent)] if package else None
    spec = importlib.util.spec_from_file_location(
        name, resolved, submodule_search_locations=locations
    )
    if spec is None or spec.loader is None:
        raise PluginError(f"{str(path)!r} cannot be imported")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException as error:
        del sys.modules[name]
        if not isinstance(error, Exception | SystemExit):
            raise  # Ctrl-C, SIGTERM: not the plug-in's failure
        raise PluginError(
            f"importing {str(path)!r} failed: {type(error).__name__}: {error}"
        ) from None
    return _trust(module)


def _trust(module: ModuleType) -> ModuleType:
    _TRUSTED[module.__name__] = module
    return module


def load_plugins(specs: Iterable[str] = ()) -> None:
    """The installed plug-ins (:func:`load_installed`), then each of ``specs`` in order.

    Raises:
        PluginError: As :func:`load_installed` and :func:`load_plugin` do.
    """
    load_installed()
    for spec in specs:
        load_plugin(spec)


def loaded_plugins() -> tuple[str, ...]:
    """What :func:`load_plugin` loaded in this process (module names, resolved paths).

    A worker process started by a study loads the same with :func:`load_plugins`.
    """
    return tuple(_LOADED)


def trusted_module(name: str) -> ModuleType | None:
    """The plug-in module of that import name, or ``None`` when it is not one.

    A submodule that a plug-in package imported already (``lab.controllers`` of the plug-in
    ``lab``) is part of that plug-in.
    """
    if name in _TRUSTED:
        return _TRUSTED[name]
    parts = name.split(".")
    for end in range(len(parts) - 1, 0, -1):
        if ".".join(parts[:end]) in _TRUSTED:
            return sys.modules.get(name)
    return None


def resolve_import_path(spec: str) -> object:
    """The attribute an import path ``module:attribute`` names in a loaded plug-in.

    Nothing is imported: the module must be a plug-in loaded already (installed, or named
    by ``--plugin``), so a scenario file cannot make the program run code.

    Args:
        spec: ``module:attribute`` (the attribute may be dotted).

    Returns:
        The object.

    Raises:
        PluginError: When it is not an import path, the module is not a loaded plug-in or
            has no such attribute.
    """
    module_name, _, attribute = spec.partition(":")
    if not module_name or not attribute:
        raise PluginError(f"{spec!r} is not an import path module:attribute")
    module = trusted_module(module_name)
    protected = _protected(module_name, dependencies=False)
    if module is None and protected:
        raise PluginError(f"{module_name!r} {protected}; name a registered entry instead")
    if module is None:
        raise PluginError(
            f"{module_name!r} is not a loaded plug-in: a scenario file never imports code; "
            f"name it on the command line (--plugin {module_name} or --plugin "
            f"path/to/{module_name.rpartition('.')[2]}.py) or install it with an entry point"
        )
    found: object = module
    for part in attribute.split("."):
        if not part or not hasattr(found, part):
            raise PluginError(f"{module_name!r} has no attribute {attribute!r}")
        found = getattr(found, part)
    return found


def _protected(name: str, dependencies: bool = True) -> str:
    """Why a module may not be a plug-in (``""`` when it may).

    Args:
        name: The module's import name.
        dependencies: Check usv_drake's dependencies too (the standard library and
            usv_drake itself always are).
    """
    top = name.partition(".")[0]
    if top in sys.stdlib_module_names or top in sys.builtin_module_names:
        return "is a module of Python's standard library, never a plug-in"
    if top == "usv_drake":
        return "is part of usv_drake itself, never a plug-in"
    if dependencies and _is_dependency(top):
        return "is a module of one of usv_drake's dependencies, never a plug-in"
    return ""


_dependencies: frozenset[str] | None = None

#: Dependencies known without reading any metadata.
_KNOWN_DEPENDENCIES = frozenset({"pydrake", "numpy", "yaml", "matplotlib", "scipy"})


def _is_dependency(top: str) -> bool:
    """Whether an importable top-level name is one of usv_drake's dependencies.

    A name nothing installed provides (a plug-in file's own) cannot be one, and finding
    that out imports nothing; only an importable name is looked up in the metadata.
    """
    if top in _KNOWN_DEPENDENCIES:
        return True
    try:
        found = importlib.machinery.PathFinder.find_spec(top)
    except (ImportError, ValueError):
        found = None
    return found is not None and top in _dependency_modules()


def _dependency_modules() -> frozenset[str]:
    """The top-level modules of every distribution usv_drake depends on, however deeply.

    Read from the installed distributions' metadata once, when a ``--plugin`` is checked
    (a few tenths of a second); installed entry points are the user's own packages and
    need no such check.
    """
    global _dependencies
    if _dependencies is None:
        installed: dict[str, importlib.metadata.Distribution] = {}
        for distribution in importlib.metadata.distributions():
            installed.setdefault(_normal(distribution.metadata["Name"] or ""), distribution)
        wanted, seen = [_DISTRIBUTION], set()
        while wanted:
            name = _normal(wanted.pop())
            if name in seen or name not in installed:
                continue
            seen.add(name)
            for requirement in installed[name].requires or []:
                match = re.match(r"[A-Za-z0-9][A-Za-z0-9._-]*", requirement)
                if match:
                    wanted.append(match.group(0))
        modules = set(_KNOWN_DEPENDENCIES)
        for name in seen - {_normal(_DISTRIBUTION)}:
            modules |= _top_level_modules(installed[name])
        _dependencies = frozenset(modules)
    return _dependencies


def _top_level_modules(distribution: importlib.metadata.Distribution) -> set[str]:
    """The importable top-level names a distribution installs."""
    listed = distribution.read_text("top_level.txt")
    if listed:
        return set(listed.split())
    found = set()
    for file in distribution.files or []:
        first = file.parts[0] if file.parts else ""
        if len(file.parts) == 1 and first.endswith(".py"):
            found.add(first.removesuffix(".py"))
        elif len(file.parts) > 1 and first != ".." and not first.endswith((".dist-info", ".data")):
            found.add(first)
    return found


def _normal(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()
