"""Keyword overrides of a scenario: ``pursuers_count=6`` is the dotted key ``pursuers.count``.

The section is the longest scenario section that prefixes the keyword followed by ``_``
(``evader_strategy_kind`` is ``evader_strategy.kind``). The values themselves are checked by
the Rust side exactly as the TOML file would be.
"""

from __future__ import annotations

from typing import Any, Mapping

from . import _native

_SECTIONS = sorted({key.split(".")[0] for key, _ in _native.scenario_keys()}, key=len, reverse=True)


def dotted_overrides(overrides: Mapping[str, Any] | None, keywords: Mapping[str, Any]) -> list[tuple[str, Any]]:
    """The (dotted key, value) pairs of an ``overrides`` dict and of keyword arguments."""
    pairs: list[tuple[str, Any]] = []
    if overrides is not None:
        if not isinstance(overrides, Mapping):
            raise _native.ConfigError(
                f"overrides must be a dict of dotted keys to values, got {type(overrides).__name__}"
            )
        for key, value in overrides.items():
            if not isinstance(key, str):
                raise _native.ConfigError(f"override key {key!r} is not a string")
            pairs.append((key, value))
    for name, value in keywords.items():
        pairs.append((keyword_to_key(name), value))
    return pairs


def keyword_to_key(name: str) -> str:
    """``pursuers_count`` -> ``pursuers.count``; an unknown section raises ConfigError."""
    for section in _SECTIONS:
        if name.startswith(section + "_") and len(name) > len(section) + 1:
            return f"{section}.{name[len(section) + 1:]}"
    raise _native.ConfigError(
        f"unknown keyword `{name}`: a scenario override is <section>_<key> with section one of "
        f"{', '.join(sorted(_SECTIONS))} (e.g. pursuers_count=6), or pass overrides={{'section.key': value}}"
    )
