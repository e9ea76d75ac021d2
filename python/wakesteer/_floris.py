"""FLORIS, when it is importable (it stays an optional dependency).

With FLORIS installed, wakesteer's models subclass FLORIS's (``floris.FlorisModel``,
``floris.ParFlorisModel``), so every ``isinstance`` check in FLORIS's tools accepts them, and
their ``core.state`` is FLORIS's own ``State`` member. FLORIS's tools that rebuild a model from
``fmodel.core.as_dict()`` (``ParFlorisModel``, ``LayoutOptimizationRandomSearch``'s workers,
``merge_floris_models``) call ``floris.FlorisModel(dict)``; a wakesteer model's ``as_dict()``
carries the key :data:`MARKER`, and :func:`install_rebuild_hook` makes ``floris.FlorisModel``
(and ``floris.ParFlorisModel``) given such a dict, or a wakesteer model, build wakesteer's
model instead — FLORIS itself refuses the key (``Core.from_dict`` raises on extraneous keys),
so no FLORIS result changes, and nothing computes with FLORIS unnoticed.

Without FLORIS the bases are ``object`` and ``State`` is an enum with FLORIS's names.
"""

from __future__ import annotations

import enum

__all__ = ["floris", "FlorisBase", "ParFlorisBase", "State", "MARKER", "install_rebuild_hook", "register_counterpart"]

# The key a wakesteer model's `core.as_dict()` carries (value: the model class's name).
MARKER = "wakesteer"

try:
    import floris
    from floris.core import State

    FlorisBase: type = floris.FlorisModel
    ParFlorisBase: type = floris.ParFlorisModel
except ImportError:
    floris = None
    FlorisBase = object
    ParFlorisBase = object

    class State(enum.Enum):
        """FLORIS's ``floris.core.State``."""

        UNINITIALIZED = 0
        INITIALIZED = 1
        USED = 2


def built_by_wakesteer(configuration, ours: type) -> bool:
    """Whether ``configuration`` (FLORIS's first constructor argument) is a wakesteer model
    or a wakesteer model's ``core.as_dict()``."""
    return isinstance(configuration, ours) or (isinstance(configuration, dict) and MARKER in configuration)


# FLORIS class -> the wakesteer class its constructor builds from a wakesteer model.
_COUNTERPARTS: dict[type, type] = {}


def register_counterpart(floris_class: type, ours: type) -> None:
    """``floris_class(model or model.core.as_dict())`` builds ``ours`` from now on."""
    _COUNTERPARTS[floris_class] = ours


def install_rebuild_hook(ours: type) -> None:
    """Makes FLORIS's model classes given a wakesteer model, or its ``as_dict()``, build the
    registered wakesteer counterpart (:func:`register_counterpart`) and refuse otherwise;
    ``ours`` is ``wakesteer.FlorisModel`` (it and its subclasses construct normally)."""
    if floris is None or getattr(FlorisBase.__new__, "_wakesteer_hook", False):
        return

    def __new__(cls, *args, **kwargs):
        configuration = args[0] if args else kwargs.get("configuration")
        if issubclass(cls, ours) or not built_by_wakesteer(configuration, ours):
            return object.__new__(cls)
        target = _COUNTERPARTS.get(cls)
        if target is None:
            from ._errors import UnsupportedError

            raise UnsupportedError(
                f"`{cls.__module__}.{cls.__qualname__}` built from a wakesteer model is not supported "
                "(it would compute with FLORIS): wakesteer has FlorisModel, ParFlorisModel, "
                "UncertainFlorisModel and ApproxFlorisModel"
            )
        obj = object.__new__(target)
        if not isinstance(obj, cls):  # else Python calls __init__ itself
            obj.__init__(*args, **kwargs)
        return obj

    __new__._wakesteer_hook = True
    FlorisBase.__new__ = staticmethod(__new__)
