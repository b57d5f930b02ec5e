"""A name -> class registry for one extensible kind (point-cloud sources, grounding backends …).

Classes register themselves with a decorator; the built-in ones live in modules that are
imported on first lookup, so importing the registry never pulls in a simulator.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from typing import Any, ClassVar, Generic, TypeVar

T = TypeVar("T")


class Registered:
    """Base of a registrable class: its registry ``name``, its typed ``config_class``
    and whether it reads privileged simulator information (recorded in every trace).

    The constructor takes an instance of ``config_class`` (its defaults when omitted)."""

    name: ClassVar[str] = ""
    config_class: ClassVar[type] = object
    privileged: ClassVar[bool] = False

    def __init__(self, config: Any | None = None) -> None:
        if config is None:
            config = self.config_class()
        if not isinstance(config, self.config_class):
            raise TypeError(f"{type(self).__name__} takes a {self.config_class.__name__}, got {type(config)}")
        self.config = config


class Registry(Generic[T]):
    """Classes of one kind by their ``name`` attribute.

    Args:
        kind: What is registered, for messages ("point-cloud source").
        error: Exception raised for an unknown name (its message lists the valid names).
        builtin: Modules that register the built-in classes when imported.
    """

    def __init__(self, kind: str, error: type[Exception], builtin: Sequence[str] = ()) -> None:
        self.kind = kind
        self.error = error
        self.builtin = tuple(builtin)
        self._classes: dict[str, type[T]] = {}

    def register(self, cls: type[T]) -> type[T]:
        """Class decorator: make ``cls`` available by its ``name``."""
        name = getattr(cls, "name", "")
        if not name:
            raise ValueError(f"{cls.__name__} has no name")
        self._classes[name] = cls
        return cls

    def _load_builtin(self) -> None:
        for module in self.builtin:
            importlib.import_module(module)

    def names(self) -> list[str]:
        """Registered names, sorted."""
        self._load_builtin()
        return sorted(self._classes)

    def get(self, name: str) -> type[T]:
        """The class registered as ``name``.

        Raises:
            The registry's ``error``: for an unknown name, listing the valid ones.
        """
        self._load_builtin()
        if name not in self._classes:
            raise self.error(f"unknown {self.kind} {name!r}; {self.kind}s are: {', '.join(sorted(self._classes))}")
        return self._classes[name]

    def make(self, name: str, config: Any | None = None) -> T:
        """Build the class registered as ``name`` (its default config unless one is given)."""
        return self.get(name)(config)
