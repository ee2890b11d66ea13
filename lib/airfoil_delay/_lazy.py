"""Lazy imports, so that ``import airfoil_delay`` costs little (SPEC 1 of the Scientific Python
community, "Lazy loading of submodules and functions").

Two pieces, both declared at module top (the import happens at first use):

* :func:`attach` gives a package the module ``__getattr__`` of PEP 562 for names it exports
  from its submodules: a submodule is imported when one of its names is first asked for;
* :func:`load` gives a stand-in for a heavy third-party library (SALib, python-control,
  dask.distributed), which imports it when one of its attributes is first used.
"""
import importlib
import sys
import types

__all__ = ["attach", "load"]


def attach(package, exports):
    """``(__getattr__, __dir__, __all__)`` for ``package`` exporting ``exports``, a mapping
    ``{submodule: [name, ...]}`` (submodules relative to the package).

    Examples
    --------
    >>> getattr_, dir_, all_ = attach("airfoil_delay", {"system": ["DelayMargin"]})
    >>> all_, getattr_("DelayMargin").__name__
    (['DelayMargin'], 'DelayMargin')
    """
    where = {name: module for module, names in exports.items() for name in names}
    names = list(where)

    def __getattr__(name):
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{where[name]}"), name)
        setattr(sys.modules[package], name, value)  # the next access is a plain attribute
        return value

    def __dir__():
        return sorted(set(names) | set(vars(sys.modules[package])))

    return __getattr__, __dir__, names


class _Deferred(types.ModuleType):
    """A stand-in for a module not imported yet: the first attribute asked for imports it."""

    def __getattr__(self, attr):
        module = importlib.import_module(self.__name__)
        return getattr(module, attr)


def load(name):
    """The module ``name``, imported at the first use of one of its attributes (an imported
    module is returned as it is). Nothing is imported here, not even the parent packages: a
    missing library raises its ImportError at first use.

    Examples
    --------
    >>> load("json").dumps([1])
    '[1]'
    """
    return sys.modules.get(name) or _Deferred(name)
