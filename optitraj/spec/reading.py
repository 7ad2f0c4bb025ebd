"""Read spec and limits files defensively: encoding, size, nesting and alias expansion are bounded.

A YAML file is user input and may be hostile or just wrong (saved as latin-1 or UTF-16, a
binary file, a self-referencing alias, an "alias bomb" whose 500 bytes expand to 10^8 values,
a tag whose value does not parse). Every such file ends in a :class:`~optitraj.errors.SpecError`
naming the file and the problem, in bounded time and memory:

- the file is at most :data:`MAX_BYTES` bytes of UTF-8 (a UTF-8 byte-order mark is accepted);
- collections nest at most :data:`MAX_DEPTH` levels, counted through aliases;
- the document, with every alias expanded, has at most :data:`MAX_NODES` values;
- no alias may refer to a node that contains it.

Why a composed-graph check before construction: PyYAML shares the node of an anchor between
its aliases, so composing is cheap even for a bomb; the blow-up happens afterwards (merge keys
are flattened eagerly, and every consumer that walks the data visits each expansion). Sizes
are memoized per node, so the check costs O(file), not O(expansion).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from ..errors import SpecError, SpecIssue
from ..textfile import TextFileError, read_user_text

MAX_BYTES = 2_000_000
MAX_DEPTH = 64
MAX_NODES = 1_000_000


class _Limit(yaml.YAMLError):
    def __init__(self, message: str, mark=None):
        super().__init__(message)
        self.problem = message
        self.problem_mark = mark


def short(value: Any, n: int = 40) -> str:
    s = repr(value)
    return s if len(s) <= n else s[: n - 3] + "..."


class _Construct:
    """Loader mixin: a bad tagged value is an input error with a location, not a crash."""

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep)
        except yaml.YAMLError:
            raise
        except (ValueError, TypeError, KeyError, AttributeError, OverflowError):
            # Why: a tag such as ``!!int 1.5`` or ``!!bool maybe`` makes PyYAML's own
            # converters raise plain Python errors.
            tag = node.tag.rsplit(":", 1)[-1]
            raise _Limit(f"value {short(node.value)} is not a valid {tag}", node.start_mark) from None


class _Loader(_Construct, yaml.SafeLoader):
    """Pure-Python SafeLoader that caps nesting while composing (its composer recurses)."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _Limit(f"nested more than {MAX_DEPTH} levels deep", self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


# Why libyaml first: the pure-Python parser reads ~0.1-0.5 MB/s, libyaml ~10x faster; its
# nesting is checked on the event stream before composing. Its syntax-error messages are
# terser, so a file it refuses is re-read by the pure-Python parser for the message.
_FastLoader = type("_FastLoader", (_Construct, yaml.CSafeLoader), {}) if yaml.__with_libyaml__ else None


def _check_depth(text: str) -> None:
    loader = _FastLoader(text)
    depth = 0
    try:
        while loader.check_event():
            ev = loader.get_event()
            if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
            elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
                continue
            elif not isinstance(ev, (yaml.ScalarEvent, yaml.AliasEvent)):
                continue
            if depth + isinstance(ev, (yaml.ScalarEvent, yaml.AliasEvent)) > MAX_DEPTH:
                raise _Limit(f"nested more than {MAX_DEPTH} levels deep", ev.start_mark)
    finally:
        loader.dispose()


def _check_graph(root: Node) -> list[tuple[tuple, int]]:
    """Enforce the depth, size and no-cycle rules; return duplicate keys (path, line)."""
    memo: dict[int, tuple[int, int]] = {}
    active: set[int] = set()
    dupes: list[tuple[tuple, int]] = []
    total = [0]

    def visit(node: Node, depth: int, path: tuple) -> tuple[int, int]:
        key = id(node)
        if key in memo:
            size, height = memo[key]
            if depth + height > MAX_DEPTH:
                raise _Limit(f"nested more than {MAX_DEPTH} levels deep (counting aliases)", node.start_mark)
            total[0] += size
            if total[0] > MAX_NODES:
                raise _Limit(f"aliases expand this file to more than {MAX_NODES:,} values "
                             f"(the limit for a spec)", node.start_mark)
            return size, height
        if key in active:
            raise _Limit("recursive alias: a node contains an alias to itself", node.start_mark)
        if depth > MAX_DEPTH:
            raise _Limit(f"nested more than {MAX_DEPTH} levels deep (counting aliases)", node.start_mark)
        total[0] += 1
        if total[0] > MAX_NODES:
            raise _Limit(f"aliases expand this file to more than {MAX_NODES:,} values "
                         f"(the limit for a spec)", node.start_mark)
        active.add(key)
        size, height = 1, 0
        children: list[tuple[Node, Any]] = []
        if isinstance(node, MappingNode):
            seen = set()
            for k, v in node.value:
                name = k.value if isinstance(k, ScalarNode) else None
                if name is not None and name != "<<":
                    if name in seen:
                        dupes.append((path + (name,), k.start_mark.line + 1))
                    seen.add(name)
                children += [(k, None), (v, name)]
        elif isinstance(node, SequenceNode):
            children = [(v, i) for i, v in enumerate(node.value)]
        for child, step in children:
            s, h = visit(child, depth + 1, path + (step,) if step is not None else path)
            size += s
            height = max(height, h + 1)
        active.discard(key)
        memo[key] = (size, height)
        return size, height

    visit(root, 1, ())
    return dupes


def read_text(path: str | Path) -> str:
    """The text of a UTF-8 file (BOM allowed) of at most MAX_BYTES; SpecError naming it otherwise."""
    try:
        return read_user_text(path, "YAML", MAX_BYTES)
    except TextFileError as exc:
        raise SpecError(str(path), [SpecIssue("<file>", str(exc))]) from None


def _load(loader_cls, text: str) -> tuple[Any, Node | None, list[tuple[tuple, int]]]:
    if loader_cls is _FastLoader:
        _check_depth(text)
    loader = loader_cls(text)
    try:
        root = loader.get_single_node()
        if root is None:
            return None, None, []
        dupes = _check_graph(root)
        return loader.construct_document(root), root, dupes
    finally:
        loader.dispose()


def _spec_error(source: str, text: str, exc: yaml.YAMLError) -> SpecError:
    if isinstance(exc, yaml.reader.ReaderError):
        ch = exc.character if isinstance(exc.character, str) else chr(exc.character)
        return SpecError(source, [SpecIssue("<yaml>", f"not valid YAML: character U+{ord(ch):04X} "
                                            "is not allowed in a YAML file",
                                            text.count("\n", 0, exc.position) + 1)])
    mark = getattr(exc, "problem_mark", None)
    line = mark.line + 1 if mark is not None else None
    problem = getattr(exc, "problem", None) or str(exc)
    prefix = "" if isinstance(exc, _Limit) else "not valid YAML: "
    return SpecError(source, [SpecIssue("<yaml>", prefix + problem, line)])


def load_yaml(text: str, source: str) -> tuple[Any, Node | None, list[tuple[tuple, int]]]:
    """Parse one YAML document within the limits.

    Returns
    -------
    (data, root node or None, duplicate keys as (path, line))
    """
    if _FastLoader is not None:
        try:
            return _load(_FastLoader, text)
        except _Limit as exc:
            raise _spec_error(source, text, exc) from None
        except Exception:  # noqa: BLE001, S110 - refused: re-read below for the clearer message
            pass
    try:
        return _load(_Loader, text)
    except yaml.YAMLError as exc:
        raise _spec_error(source, text, exc) from None


def check_tree(data: Any, source: str) -> None:
    """Depth, size and cycle limits on already-parsed data (the Python API's input)."""
    memo: dict[int, tuple[int, int]] = {}
    active: set[int] = set()
    total = [0]

    def fail(msg: str):
        raise SpecError(source, [SpecIssue("<root>", msg)])

    def visit(obj: Any, depth: int) -> int:
        if depth > MAX_DEPTH:
            fail(f"nested more than {MAX_DEPTH} levels deep")
        if not isinstance(obj, (dict, list, tuple, set, frozenset)):
            total[0] += 1
            return 0
        key = id(obj)
        if key in memo:
            size, height = memo[key]
            total[0] += size
            if depth + height > MAX_DEPTH:
                fail(f"nested more than {MAX_DEPTH} levels deep")
        else:
            if key in active:
                fail("a list or mapping contains itself")
            active.add(key)
            before = total[0]
            total[0] += 1
            items = obj.values() if isinstance(obj, dict) else obj
            height = 0
            for x in items:
                height = max(height, visit(x, depth + 1) + 1)
            active.discard(key)
            memo[key] = (total[0] - before, height)
        if total[0] > MAX_NODES:
            fail(f"more than {MAX_NODES:,} values (the limit for a spec)")
        return memo[key][1]

    visit(data, 1)


def too_large(x: Any) -> bool:
    """True for an integer beyond the float range (``float(x)`` would overflow)."""
    if isinstance(x, bool) or not isinstance(x, int):
        return False
    try:
        return not math.isfinite(float(x))
    except OverflowError:
        return True


def line_of(root: Node | None, path: tuple) -> int | None:
    """1-based line of ``path`` in the node graph: the deepest part of the path found."""
    if root is None:
        return None
    node, line = root, root.start_mark.line + 1
    for p in path:
        if isinstance(node, MappingNode):
            want = p if isinstance(p, str) else str(p)
            hit = None
            for k, v in node.value:
                if isinstance(k, ScalarNode) and k.value == want:
                    hit = (k, v)
            if hit is None:
                break
            line, node = hit[0].start_mark.line + 1, hit[1]
        elif isinstance(node, SequenceNode) and isinstance(p, int) and 0 <= p < len(node.value):
            node = node.value[p]
            line = node.start_mark.line + 1
        else:
            break
    return line
