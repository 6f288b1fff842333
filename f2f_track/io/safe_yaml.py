"""YAML for data files: the safe loader (no Python objects, no code), bounded in size, aliases
and nesting, so a small hostile file cannot take seconds and gigabytes (an alias bomb: each
level's list repeated nine times in the next, 483 bytes expanding to 9^9 elements for whatever
walks the result).

Calibrations, model cards and bodypart maps are a few kilobytes and use anchors rarely if ever:
the limits leave them untouched.
"""

from __future__ import annotations

import yaml

__all__ = ["MAX_YAML_BYTES", "MAX_ALIASES", "MAX_DEPTH", "MAX_EXPANDED_NODES", "YAMLLimitError", "load_yaml"]

MAX_YAML_BYTES = 1 << 20
MAX_ALIASES = 100
MAX_DEPTH = 32
#: Nodes the document would have with every alias written out (a bomb's 9^9).
MAX_EXPANDED_NODES = 1_000_000


class YAMLLimitError(yaml.YAMLError):
    """A document beyond the limits: refused whatever format it claims to be."""


class _BoundedLoader(yaml.SafeLoader):
    """The safe loader, counting aliases and nesting while it composes the node graph (before
    anything is expanded)."""

    def __init__(self, stream):
        super().__init__(stream)
        self._aliases = 0
        self._depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                raise YAMLLimitError(f"more than {MAX_ALIASES} aliases (an alias bomb?)")
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise YAMLLimitError(f"nested deeper than {MAX_DEPTH} levels")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def _expanded_nodes(node, memo: dict) -> int:
    """How many nodes ``node`` stands for with its aliases written out (memoised per node: an
    alias is the same node object as its anchor)."""
    key = id(node)
    if key not in memo:
        memo[key] = 1  # a cycle counts once
        if isinstance(node, yaml.SequenceNode):
            memo[key] += sum(_expanded_nodes(n, memo) for n in node.value)
        elif isinstance(node, yaml.MappingNode):
            memo[key] += sum(_expanded_nodes(k, memo) + _expanded_nodes(v, memo) for k, v in node.value)
        if memo[key] > MAX_EXPANDED_NODES:
            raise YAMLLimitError(f"more than {MAX_EXPANDED_NODES} nodes with its aliases expanded (an alias bomb)")
    return memo[key]


def load_yaml(text: str):
    """``yaml.safe_load`` within the limits; raises ``yaml.YAMLError`` (the callers turn it into
    their own error naming the file) for a larger, deeper or alias-heavier document."""
    if len(text) > MAX_YAML_BYTES:
        raise YAMLLimitError(f"{len(text)} characters, more than {MAX_YAML_BYTES}")
    loader = _BoundedLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _expanded_nodes(node, {})
        return loader.construct_document(node)
    finally:
        loader.dispose()
