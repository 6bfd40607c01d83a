# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Reading a user's YAML file within :class:`~uw_dataset.base.untrusted.Limits`.

PyYAML's composer and constructor recurse once per nesting level, and an alias is
kept as a shared reference that our readers then walk as often as it is repeated.
Before PyYAML builds anything, one iterative pass over the document's events (libyaml's
C parser where PyYAML has it) refuses, at the event that crosses a limit (line and
column in the message), so that no Python recursion limit is ever reached:

* lists and mappings nested deeper than ``max_depth``;
* more than ``max_nodes`` nodes, every alias counted as the subtree it stands for
  (an alias bomb), and an alias inside the node it names (a cycle);
* keys and strings longer than their limits, files larger than ``max_bytes``.

The data are then built by PyYAML's pure-Python safe loader, which also refuses
duplicate keys (a silent override is a typo).
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

import yaml

from uw_dataset.base.untrusted import SCENARIO_LIMITS, Limits, read_user_text
from uw_dataset.errors import ConfigError

__all__ = ['load_yaml_text', 'load_yaml_file']


class _PastLimit(yaml.MarkedYAMLError):
    """A document crossed one of its limits at ``problem_mark``."""


# libyaml's C parser gives the events ~25x faster than PyYAML's own (the pure-Python
# loader below still builds the data: its messages and marks stay as they were)
_EVENT_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


class _Open:
    """A list or mapping being read: its anchor, its first node's count, key or value next."""

    __slots__ = ('anchor', 'start', 'mapping', 'at_key')

    def __init__(self, anchor: str | None, start: int, mapping: bool) -> None:
        self.anchor, self.start, self.mapping, self.at_key = anchor, start, mapping, mapping


def _check_events(text: str, limits: Limits) -> None:
    """Walk the document's events once (no recursion) and refuse it past ``limits``."""
    stack: list[_Open] = []
    sizes: dict[str, int] = {}            # finished anchor -> nodes of its subtree
    nodes = 0
    for event in yaml.parse(text, Loader=_EVENT_LOADER):
        if isinstance(event, yaml.CollectionEndEvent):
            done = stack.pop()
            if done.anchor is not None:           # (PyYAML refuses a second &name)
                sizes[done.anchor] = nodes - done.start
            _next_item(stack)
            continue
        if not isinstance(event, yaml.NodeEvent):   # stream and document marks
            continue
        is_key = bool(stack) and stack[-1].at_key
        if isinstance(event, yaml.AliasEvent):
            if event.anchor in (o.anchor for o in stack):
                raise _refuse(event, f'alias *{event.anchor} is inside the node it names '
                                     '(a recursive alias)')
            nodes += sizes.get(event.anchor or '', 0)
        else:
            nodes += 1
        if nodes > limits.max_nodes:
            raise _refuse(event, f'more than {limits.max_nodes} values (aliases counted as '
                                 'what they repeat)')
        if isinstance(event, yaml.ScalarEvent):
            limit = limits.max_key_chars if is_key else limits.max_string_chars
            if len(event.value) > limit:
                raise _refuse(event, f'{"a key" if is_key else "a value"} longer than '
                                     f'{limit} characters')
        if isinstance(event, yaml.CollectionStartEvent):
            if len(stack) >= limits.max_depth:
                raise _refuse(event, f'nested deeper than {limits.max_depth} levels')
            stack.append(_Open(event.anchor, nodes - 1,
                               isinstance(event, yaml.MappingStartEvent)))
        else:
            _next_item(stack)


def _next_item(stack: list[_Open]) -> None:
    """One node of the innermost mapping is complete: a value follows a key and back."""
    if stack and stack[-1].mapping:
        stack[-1].at_key = not stack[-1].at_key


def _refuse(event: yaml.Event, problem: str) -> _PastLimit:
    return _PastLimit(None, None, problem, event.start_mark)  # type: ignore[arg-type]


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys (a silent override is a typo)."""


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode,
                       deep: bool = False) -> dict:
    mapping: dict = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            duplicate = key in mapping
        except TypeError:                     # a list or mapping as a key
            raise yaml.constructor.ConstructorError(
                None, None, f'a {type(key).__name__} is not a valid key',
                key_node.start_mark) from None
        if duplicate:
            raise yaml.constructor.ConstructorError(
                None, None, f'duplicate key {key!r}', key_node.start_mark)
        mapping[key] = loader.construct_object(value_node, deep=deep)
    return mapping


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                                 _construct_mapping)


def load_yaml_text(text: str, source: str, limits: Limits = SCENARIO_LIMITS,
                   error: Callable[[str], Exception] = ConfigError) -> object:
    """Parse one YAML document; anything malformed or past ``limits`` raises ``error``.

    The message is one line: ``SOURCE: malformed YAML: line L, column C: problem`` or
    ``SOURCE: past the input limits: line L, column C: problem``.
    """
    if len(text) > limits.max_bytes:
        raise error(f'{source}: past the input limits: larger than {limits.max_bytes} bytes')
    try:
        _check_events(text, limits)
        return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 (safe loader subclass)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        problem = getattr(exc, 'problem', None) or str(exc).splitlines()[0]
        if isinstance(exc, yaml.composer.ComposerError) and exc.context:
            problem = f'{exc.context.split(";")[0]} ({problem})'   # e.g. a duplicate anchor
        where = f'line {mark.line + 1}, column {mark.column + 1}: ' if mark else ''
        kind = 'past the input limits' if isinstance(exc, _PastLimit) else 'malformed YAML'
        raise error(f'{source}: {kind}: {where}{problem}') from None
    except (ValueError, OverflowError) as exc:  # e.g. an integer of 5 000 digits, 2001-13-45
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise error(f'{source}: malformed YAML: a value that cannot be read ({first})') \
            from None


def load_yaml_file(path: str | Path, limits: Limits = SCENARIO_LIMITS,
                   error: Callable[[str], Exception] = ConfigError) -> object:
    """Read a YAML file within ``limits``; I/O, encoding and syntax errors are one line."""
    path = Path(path)
    return load_yaml_text(read_user_text(path, limits.max_bytes, error), str(path), limits,
                          error)
