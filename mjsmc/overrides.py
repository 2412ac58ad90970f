"""Dotted-key overrides of scenario data (``--set plant.m2=2.0``), parsed as literals only."""

from __future__ import annotations

import ast
import copy
import re
from typing import Any

from mjsmc.errors import ConfigError

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")


def parse_value(text: str) -> Any:
    """A ``--set`` value: a Python literal (number, list, tuple, bool, None, quoted string) or a
    bare name (taken as a string). Never evaluated as code."""
    text = text.strip()
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        if _NAME.match(text):
            return text
        raise ConfigError(f"malformed value {text!r}: expected a number, a list, or a name") from None


def split_assignment(item: str, flag: str = "--set", expect: str = "KEY=VALUE") -> tuple[str, str]:
    """``KEY=TEXT`` -> (key, stripped text); a malformed item names ``flag`` and the form."""
    if "=" not in item:
        raise ConfigError(f"malformed {flag} {item!r}: expected {expect}")
    key, value = item.split("=", 1)
    key = key.strip()
    if not key:
        raise ConfigError(f"malformed {flag} {item!r}: empty key")
    return key, value.strip()


def parse_assignment(item: str) -> tuple[str, Any]:
    """``KEY=VALUE`` -> (key, parsed value)."""
    key, value = split_assignment(item)
    return key, parse_value(value)


def _coerce(key: str, old: Any, new: Any) -> Any:
    """Check the new value has the shape of the old one (numbers for numbers, lists for lists)."""
    if isinstance(old, bool):
        if not isinstance(new, bool):
            raise ConfigError(f"{key} must be true/false (True or False), got {new!r}")
        return new
    if isinstance(old, (int, float)) and not isinstance(old, bool):
        if isinstance(new, bool) or not isinstance(new, (int, float)):
            raise ConfigError(f"{key} must be a number, got {new!r}")
        if isinstance(old, int):
            if isinstance(new, float) and not new.is_integer():
                raise ConfigError(f"{key} must be an integer, got {new!r}")
            return int(new)
        return float(new)
    if isinstance(old, (list, tuple)):
        if isinstance(new, (int, float)) and not isinstance(new, bool):
            return new  # a scalar broadcast over the channels
        if not isinstance(new, (list, tuple)):
            raise ConfigError(f"{key} must be a list like {list(old)!r}, got {new!r}")
        return list(new)
    if isinstance(old, str) and not isinstance(new, str):
        raise ConfigError(f"{key} must be a name, got {new!r}")
    return new


def apply_overrides(data: dict, overrides: dict[str, Any]) -> dict:
    """A deep copy of ``data`` with each dotted key replaced; unknown keys are errors."""
    out = copy.deepcopy(data)
    for key, value in overrides.items():
        parts = key.split(".")
        node = out
        for depth, part in enumerate(parts[:-1]):
            if not isinstance(node, dict) or part not in node:
                raise ConfigError(f"unknown key {key!r} (no {'.'.join(parts[:depth + 1])!r})")
            node = node[part]
        leaf = parts[-1]
        if not isinstance(node, dict) or leaf not in node:
            known = ", ".join(sorted(node)) if isinstance(node, dict) else ""
            raise ConfigError(f"unknown key {key!r}" + (f"; known here: {known}" if known else ""))
        node[leaf] = _coerce(key, node[leaf], value)
    return out
