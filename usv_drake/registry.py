"""Named entries a user can add to: vessel models, controller pairs, repulsion laws, escapes.

A :class:`Registry` maps each entry's ``name`` to the entry. The built-ins are registered
exactly as a user's entry is, with :meth:`Registry.register`, and a lookup of a name that
is not there says which names are. A registry with an entry-point ``group`` is also filled
from installed plug-ins (:mod:`usv_drake.plugins`).
"""

import difflib
from collections.abc import Iterator, Mapping

from usv_drake.plugins import add_entry_point_group


class UnknownNameError(KeyError):
    """A name no entry of a registry has; the message lists the names it has.

    Attributes:
        name: The name looked up.
        message: The message: ``must be one of a, b, got 'x'`` (with a suggestion when a
            known name is close), ready to follow a key path.
    """

    def __init__(self, name: str, message: str):
        super().__init__(name)
        self.name = name
        self.message = message

    def __str__(self) -> str:
        return self.message


class Registry[T](Mapping[str, T]):
    """Entries by name, in the order they were registered.

    Args:
        kind: What an entry is, for messages (``vessel model``).
        group: The entry-point group installed packages fill it through
            (``usv_drake.laws``); each entry point names an entry to register.
    """

    def __init__(self, kind: str, group: str | None = None):
        self.kind = kind
        self.group = group
        self._entries: dict[str, T] = {}
        if group is not None:
            add_entry_point_group(group, self.register)

    def register(self, entry: T, *, replace: bool = False) -> T:
        """Adds an entry under its ``name``.

        Args:
            entry: Any object with a ``name`` attribute (a non-empty string without ``:``,
                which marks an import path).
            replace: Replace an entry registered under the same name; otherwise that is an
                error (registering the very same object again is not).

        Returns:
            The entry, so that ``X = REGISTRY.register(MyEntry())`` reads naturally.

        Raises:
            ValueError: When the name is not a plain string or is taken.
        """
        name = getattr(entry, "name", None)
        if not isinstance(name, str) or not name or ":" in name:
            raise ValueError(
                f"a {self.kind} needs a name attribute: a non-empty string without ':', "
                f"got {name!r}"
            )
        taken = self._entries.get(name)
        if taken is not None and taken is not entry and not replace:
            raise ValueError(
                f"a {self.kind} named {name!r} is already registered; pass replace=True "
                "to replace it"
            )
        self._entries[name] = entry
        return entry

    def unregister(self, name: str) -> T:
        """Removes the entry called ``name`` and returns it.

        Raises:
            UnknownNameError: When there is none.
        """
        entry = self[name]
        del self._entries[name]
        return entry

    def lookup(self, name: str) -> T:
        """The entry called ``name``.

        Raises:
            UnknownNameError: When there is none; the message lists the known names.
        """
        return self[name]

    def unknown(self, name: object, alternative: str = "") -> str:
        """What to say about a name that is not registered: the known names, a suggestion.

        Args:
            name: The name.
            alternative: What else would have been accepted (``an import path``).
        """
        names = self.names()
        close = difflib.get_close_matches(name, names, n=1) if isinstance(name, str) else []
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        choices = ", ".join(names) + (f" or {alternative}" if alternative else "")
        return f"must be one of {choices}, got {name!r}{hint}"

    def names(self) -> tuple[str, ...]:
        """The registered names, in registration order."""
        return tuple(self._entries)

    def __getitem__(self, name: str) -> T:
        try:
            return self._entries[name]
        except (KeyError, TypeError):
            raise UnknownNameError(name, self.unknown(name)) from None

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"Registry({self.kind!r}: {', '.join(self._entries)})"
