"""The project's own error types.

Every problem with user input surfaces as a :class:`ConfigError` that names the file,
the key path inside it, what was expected and what was found. The CLI turns any
:class:`RacesimError` into one message on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

from pathlib import Path


class RacesimError(Exception):
    """Base class of every error racesim raises on purpose."""


class ConfigError(RacesimError):
    """Bad input: a file, a key path inside it, what was expected and what was found."""

    def __init__(
        self,
        message: str,
        *,
        file: str | Path | None = None,
        key: str | None = None,
        expected: str | None = None,
        found: object = None,
        has_found: bool = False,
    ) -> None:
        self.file = str(file) if file is not None else None
        self.key = key
        self.expected = expected
        self.found = found
        self.reason = message
        parts = []
        if self.file:
            parts.append(self.file)
        if key:
            shown_key = key if key.isprintable() else repr(key)[1:-1]  # keep the message on one line
            parts.append(f"key '{shown_key}'")
        head = ": ".join(parts)
        text = f"{head}: {message}" if head else message
        if expected:
            text += f"; expected {expected}"
        if has_found or found is not None:
            shown = repr(found)
            if len(shown) > 80:
                shown = shown[:77] + "..."
            text += f", found {shown}"
        super().__init__(text)

    def at(self, file: str | Path | None = None, key_prefix: str | None = None) -> ConfigError:
        """The same error placed in ``file`` and under ``key_prefix`` (for nested loads)."""
        key = self.key
        if key_prefix:
            key = f"{key_prefix}.{key}" if key else key_prefix
        return ConfigError(
            self.reason,
            file=self.file or file,
            key=key,
            expected=self.expected,
            found=self.found,
            has_found=self.found is not None,
        )


class SolveError(RacesimError):
    """A numerical solve that could not produce a usable result."""
