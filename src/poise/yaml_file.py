"""Reading a user's YAML file safely: the one way poise reads scenario, sweep and robot files.

A YAML file from a user may be hostile or simply wrong; :func:`read_yaml`
turns every problem into one :class:`~poise.errors.ConfigError` line naming
the file (and the line, or the key) before anything else reads the data:

- larger than :data:`MAX_BYTES` (also bounds a pipe or a device read as a file);
- not UTF-8 (a BOM is allowed);
- nested deeper than :data:`MAX_DEPTH` (checked on the event stream, which
  recurses nowhere, so 5,000 brackets never reach a recursive composer);
- more than :data:`MAX_NODES` values once aliases are expanded (a
  "billion laughs" file of 450 bytes that expands to 43 million items is
  stopped by counting, the expanded size of every anchor known when it ends,
  without expanding anything);
- a key given twice in one mapping (YAML would silently keep the last);
- tags beyond JSON's types (``!!binary``, ``!!set``, ``!!omap``,
  ``!!pairs``; Python tags are refused by the safe loader anyway). Dates and
  times stay the strings they are written as.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from poise.errors import ConfigError, clip, quote

#: Largest file read (bytes): shipped scenario and sweep files are below 10 kB.
MAX_BYTES = 1 << 20
#: Deepest nesting of mappings and lists (a scenario needs 4, a sweep grid of push profiles 6).
MAX_DEPTH = 32
#: Most values (scalars, lists and mappings), counted with every alias expanded.
MAX_NODES = 1_000_000

_Base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml when present, same behaviour


class _Loader(_Base):  # type: ignore[misc, valid-type]
    """The safe loader, refusing duplicate keys and the tags JSON has no type for."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:  # type: ignore[override]
        seen: set[object] = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue  # ``<<: *base`` may be overridden key by key: that is what it is for
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:
                raise yaml.constructor.ConstructorError(
                    None, None, f"a key must be a plain value (got {quote(key)})", key_node.start_mark) from None
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {quote(key)} is given twice in one mapping", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_int(self, node: yaml.ScalarNode) -> int:  # type: ignore[override]
        try:
            return super().construct_yaml_int(node)
        except ValueError:  # Python refuses to read integers of more than 4,300 digits
            raise yaml.constructor.ConstructorError(
                None, None, f"the integer {clip(node.value, 24)} has too many digits", node.start_mark) from None


def _refuse_tag(loader: _Loader, node: yaml.Node) -> None:
    raise yaml.constructor.ConstructorError(
        None, None, f"tag {node.tag.replace('tag:yaml.org,2002:', '!!')} is not accepted (use plain values)",
        node.start_mark)


for _tag in ("binary", "set", "omap", "pairs"):
    _Loader.add_constructor(f"tag:yaml.org,2002:{_tag}", _refuse_tag)
_Loader.add_constructor("tag:yaml.org,2002:timestamp", _Loader.construct_yaml_str)
_Loader.add_constructor("tag:yaml.org,2002:int", _Loader.construct_yaml_int)


def _check_shape(text: str, source: str) -> None:
    """Depth and expanded size from the event stream, before anything is composed."""
    sizes: dict[str, int] = {}  # anchor → expanded values under it
    open_nodes: list[list[object]] = []  # [anchor, values so far] of every open list and mapping
    total = 0
    for event in yaml.parse(text, Loader=_Loader):
        if isinstance(event, yaml.CollectionStartEvent):
            open_nodes.append([event.anchor, 1])
            if len(open_nodes) > MAX_DEPTH:
                line = event.start_mark.line + 1 if event.start_mark else "?"
                raise ConfigError(f"{source}: nested deeper than {MAX_DEPTH} levels at line {line}")
            size = 1
        elif isinstance(event, yaml.CollectionEndEvent):
            anchor, size = open_nodes.pop()
            if anchor is not None:
                sizes[anchor] = size  # type: ignore[index]
            if open_nodes:
                open_nodes[-1][1] += size  # type: ignore[operator]
            continue  # its values were counted as they came
        elif isinstance(event, yaml.AliasEvent):
            size = sizes.get(event.anchor, 1)
        elif isinstance(event, yaml.ScalarEvent):
            size = 1
            if event.anchor is not None:
                sizes[event.anchor] = 1
        else:
            continue
        if open_nodes and not isinstance(event, yaml.CollectionStartEvent):
            open_nodes[-1][1] += size  # type: ignore[operator]
        total += size
        if total > MAX_NODES:
            raise ConfigError(f"{source}: more than {MAX_NODES:,} values once its aliases are expanded"
                              " (nested aliases?); refused")


def _decode(data: bytes, source: str) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data[: error.start].count(b"\n") + 1
        raise ConfigError(f"{source}: not UTF-8 text (byte 0x{data[error.start]:02x} at line {line})") from None


def _read_bytes(path: Path, source: str) -> bytes:
    """The file's bytes, at most :data:`MAX_BYTES` of them; a FIFO or a device (which could block or never
    end) is refused before it is opened."""
    try:
        if path.exists() and not path.is_dir() and not path.is_file():
            raise ConfigError(f"{source}: not a regular file (a pipe or a device); give a YAML file")
        with path.open("rb") as file:
            data = file.read(MAX_BYTES + 1)
    except OSError as error:
        raise ConfigError(f"{source}: cannot read: {error.strerror or error}") from None
    if len(data) > MAX_BYTES:
        raise ConfigError(f"{source}: larger than {MAX_BYTES // 1024} KiB; a poise file is a few kB")
    return data


def parse_yaml(text: str, source: str) -> object:
    """YAML text as Python data, under the limits above; ``source`` names it in errors."""
    try:
        _check_shape(text, source)
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - _Loader is the safe loader, restricted further
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(error, "problem", None)
        if problem and "maximum nesting depth" in problem:  # libyaml's scanner met it before _check_shape's limit
            raise ConfigError(f"{source}: nested deeper than {MAX_DEPTH} levels{where}") from None
        raise ConfigError(f"{source}: not valid YAML{where}" + (f": {clip(problem)}" if problem else "")) from None


def read_yaml(path: Path | str) -> object:
    """Read a YAML file under the limits above (any top-level value; see :func:`poise.validation.load_yaml`)."""
    path = Path(path)
    source = clip(str(path), 200)
    return parse_yaml(_decode(_read_bytes(path, source), source), source)
