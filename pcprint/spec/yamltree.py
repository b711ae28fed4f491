"""YAML 1.2 text -> a plain tree (dicts, lists, scalars) plus where every key and value came from.

We compose nodes with ruamel.yaml (never construct Python objects from tags), so that

* every key and value has a 1-based (line, column),
* duplicate keys are caught here, with both lines (the constructor would silently keep one),
* scalars are resolved by the YAML 1.2 core schema (``5.5e6`` is a float, ``yes`` a string),
* only the core tags are accepted: a custom or ``!!python/...`` tag is an error, not code.

Paths are dotted, list items by 0-based index: ``layers.0.wall_mm``. The root is ``""``.
"""

from __future__ import annotations

import copy
import math
import os
import re
import stat
import threading
import warnings
from dataclasses import dataclass
from typing import Any

from pcprint.errors import SpecError

# its error, reader and nodes modules come with it (ruamel.yaml imports them)

__lazy_modules__ = ["ruamel.yaml"]
import ruamel.yaml as ruamel_yaml

# A spec is a few dozen values; this bounds alias expansion ("billion laughs") and junk.
MAX_NODES = 200_000
MAX_DEPTH = 64

_CORE = "tag:yaml.org,2002:"


@dataclass(frozen=True)
class Where:
    """Where a value came from: a file position, or an override (``file`` = ``--set ...``)."""

    file: str | None
    line: int | None = None
    col: int | None = None


@dataclass
class Tree:
    """The raw spec tree and the origin of each path (value and key positions)."""

    data: Any
    file: str
    values: dict[str, Where]
    keys: dict[str, Where]

    def where(self, path: str, *, key: bool = False) -> Where:
        """Origin of ``path`` (its key when ``key``), else of its nearest known ancestor."""
        table = self.keys if key else self.values
        p = path
        while True:
            if p in table:
                return table[p]
            if p in self.values:
                return self.values[p]
            if not p:
                return Where(self.file, 1, 1) if self.file else Where(None)
            p = p.rpartition(".")[0]


def join(path: str, key: str | int) -> str:
    return f"{path}.{key}" if path else str(key)


def error(where: Where, path: str | None, message: str, expected: str | None = None) -> SpecError:
    return SpecError(message, file=where.file, line=where.line, col=where.col, path=path or None, expected=expected)


# ---- reading a file ----------------------------------------------------------------------


#: No real spec comes near this; a larger file is refused before it is read.
MAX_SPEC_BYTES = 1 << 20
#: Flow collections ([...], {...}) nested deeper than this are refused before composing.
MAX_FLOW_DEPTH = 64


def read_text(path: str) -> str:
    """The file's text, or a clean SpecError (missing, directory, not a regular file, too
    large, unreadable, not UTF-8). Only a regular file is opened: a FIFO would block and
    /dev/zero never ends."""
    where = Where(path)
    if os.path.isdir(path):
        raise error(where, None, "is a directory", "a spec file (.yaml) or a preset name")
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode):
            kind = ("a FIFO" if stat.S_ISFIFO(st.st_mode) else "a character device" if stat.S_ISCHR(st.st_mode)
                    else "a socket" if stat.S_ISSOCK(st.st_mode) else "not a regular file")
            raise error(where, None, f"is {kind}", "a regular spec file (.yaml)")
        if st.st_size > MAX_SPEC_BYTES:
            raise error(where, None, f"is {st.st_size:,} bytes, more than any spec ({MAX_SPEC_BYTES:,} at most)",
                        "a spec file of at most 1 MiB")
        with open(path, "rb") as fh:
            raw = fh.read(MAX_SPEC_BYTES + 1)
        if len(raw) > MAX_SPEC_BYTES:  # it grew while we looked
            raise error(where, None, f"is more than {MAX_SPEC_BYTES:,} bytes", "a spec file of at most 1 MiB")
    except FileNotFoundError:
        raise error(where, None, "no such file", "a spec file (.yaml) or a preset name") from None
    except PermissionError:
        raise error(where, None, "cannot read the file: permission denied", "a readable spec file") from None
    except OSError as exc:
        raise error(where, None, f"cannot read the file: {exc.strerror or exc}", "a readable spec file") from None
    return decode(raw, path)


def decode(raw: bytes, filename: str) -> str:
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = raw[: exc.start]
        line = before.count(b"\n") + 1
        col = exc.start - (before.rfind(b"\n") + 1) + 1
        raise error(
            Where(filename, line, col),
            None,
            f"not valid UTF-8 text (byte 0x{raw[exc.start]:02x})",
            "a UTF-8 encoded YAML file",
        ) from None
    return text[1:] if text.startswith("\ufeff") else text


# ---- YAML -> tree ------------------------------------------------------------------------


def parse_tree(text: str, filename: str) -> Tree:
    """Compose ``text`` as one YAML 1.2 document and convert it; never returns None data
    for an empty file (that is an error). A text parsed lately (at most
    :data:`TREES_KEPT` of them, each of at most :data:`TREE_KEPT_CHARS` characters) is not
    composed again: its tree is copied (the page's every field change loads the same
    preset; composing is most of a load), each caller getting a tree of its own."""
    key = (text, filename)
    with _TREES_LOCK:
        kept = _TREES.get(key)
    if kept is None:
        kept = _parse_tree(text, filename)
        if len(text) <= TREE_KEPT_CHARS:
            with _TREES_LOCK:
                _TREES[key] = kept
                while len(_TREES) > TREES_KEPT:
                    _TREES.pop(next(iter(_TREES)))
    # the origins (frozen Where) are shared; the data, which overrides change, is copied
    return Tree(data=copy.deepcopy(kept.data), file=kept.file, values=dict(kept.values), keys=dict(kept.keys))


#: the trees :func:`parse_tree` keeps (oldest first), how many, and the longest text kept
_TREES: dict[tuple[str, str], Tree] = {}
_TREES_LOCK = threading.Lock()
TREES_KEPT = 32
TREE_KEPT_CHARS = 65536


def _parse_tree(text: str, filename: str) -> Tree:
    text = text[1:] if text.startswith("\ufeff") else text
    data, values, keys = compose_value(text, filename, Where(filename, 1, 1))
    if data is None and _only_comments(text):
        raise error(Where(filename), None, "the file is empty", "a YAML mapping of spec fields, starting with 'pcprint: 1'")
    return Tree(data=data, file=filename, values=values, keys=keys)


def _only_comments(text: str) -> bool:
    return all(not ln.strip() or ln.lstrip().startswith("#") or ln.strip() in ("---", "...") for ln in text.splitlines())


def _refuse_deep_flow(text: str, label: str, fixed: Where | None) -> None:
    """Refuse flow collections nested deeper than MAX_FLOW_DEPTH before the composer sees
    them (its recursion costs seconds at a depth of 1000). A plain character count: a
    bracket inside a quoted string counts too, which no real spec comes near."""
    depth = 0
    for pos, ch in enumerate(text):
        if ch in "[{":
            depth += 1
            if depth > MAX_FLOW_DEPTH:
                line = text.count("\n", 0, pos) + 1
                col = pos - (text.rfind("\n", 0, pos) + 1) + 1
                raise error(fixed or Where(label, line, col), None,
                            f"collections nested more than {MAX_FLOW_DEPTH} deep", "a spec of plain fields and lists")
        elif ch in "]}":
            depth = max(0, depth - 1)


#: a lower bound of a document's values, counted before composing: every ',' of a flow
#: collection separates two, every block list item ('- ') is one (a comma inside a quoted
#: string counts too, which no real spec comes near)
_ITEM = __import__("re").compile(r",|^[ \t]*- ", __import__("re").M)


def _refuse_many_items(text: str, label: str, fixed: Where | None) -> None:
    """Refuse a document of more than MAX_NODES items before the composer spends a minute
    on it (a 1 MiB flow list holds ~500,000)."""
    if len(text) <= MAX_NODES:  # fewer characters than the limit: nothing to count
        return
    for n, m in enumerate(_ITEM.finditer(text), start=1):
        if n > MAX_NODES:
            pos = m.start()
            line = text.count("\n", 0, pos) + 1
            col = pos - (text.rfind("\n", 0, pos) + 1) + 1
            raise error(fixed or Where(label, line, col), None, "the document is too large",
                        f"at most {MAX_NODES} values")


#: ``key:<TAB>value`` - YAML 1.2 allows a tab as the separation after a plain key's colon
#: (s-separate-in-line); ruamel.yaml refuses it, so it is read as a space (same column)
_KEY_TAB = __import__("re").compile(r"^([ ]*(?:-[ ]+)?[A-Za-z0-9_][A-Za-z0-9_.\-]*:)(\t+)", __import__("re").M)


def compose_value(text: str, label: str, fallback: Where, *, fixed: Where | None = None):
    """Compose ``text`` -> (plain value, value origins, key origins).

    ``fixed``: give every path this origin instead of file positions (for ``--set`` values)."""
    _refuse_deep_flow(text, label, fixed)
    _refuse_many_items(text, label, fixed)
    if "\t" in text:
        text = _KEY_TAB.sub(lambda m: m.group(1) + " " * len(m.group(2)), text)
    for i, ln in enumerate(text.splitlines()):
        # A %YAML 1.1 directive would switch ruamel to 1.1 scalars (`yes` a boolean, 010 octal).
        if ln.startswith("%YAML") and ln.split()[1:2] != ["1.2"]:
            where = fixed or Where(label, i + 1, 1)
            raise error(where, None, f"unsupported directive {ln.strip()!r}", "YAML 1.2 (no directive, or %YAML 1.2)")
    yaml = ruamel_yaml.YAML(typ="rt", pure=True)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            node = yaml.compose(text)
    except ruamel_yaml.error.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = " ".join(str(exc.problem or exc.context or "invalid YAML").split())
        if exc.context and exc.problem:
            problem = f"{' '.join(str(exc.context).split())}, {problem}"
        where = fixed or (Where(label, mark.line + 1, mark.column + 1) if mark else fallback)
        raise error(where, None, f"YAML syntax error: {problem}", "valid YAML 1.2") from None
    except ruamel_yaml.reader.ReaderError as exc:
        pos = getattr(exc, "position", 0) or 0
        before = text[:pos]
        line = before.count("\n") + 1
        col = pos - (before.rfind("\n") + 1) + 1
        ch = getattr(exc, "character", "")
        code = f"#x{ord(ch):02x}" if isinstance(ch, str) and ch else (f"#x{ch:02x}" if isinstance(ch, int) else "?")
        where = fixed or Where(label, line, col)
        raise error(where, None, f"YAML syntax error: unacceptable character {code}", "printable text") from None
    except ruamel_yaml.error.YAMLError as exc:
        where = fixed or fallback
        raise error(where, None, f"YAML syntax error: {' '.join(str(exc).split())}", "valid YAML 1.2") from None
    except RecursionError:
        raise error(fixed or fallback, None, "YAML nesting is too deep", f"at most {MAX_DEPTH} levels") from None
    values: dict[str, Where] = {}
    keys: dict[str, Where] = {}
    if node is None:
        return None, values, keys
    conv = _Converter(label, values, keys, fixed)
    data = conv.convert(node, "", 0)
    return data, values, keys


class _Converter:
    def __init__(self, label: str, values: dict, keys: dict, fixed: Where | None):
        self.label = label
        self.values = values
        self.keys = keys
        self.fixed = fixed
        self.count = 0
        self.stack: set[int] = set()

    def at(self, node) -> Where:
        if self.fixed is not None:
            return self.fixed
        m = node.start_mark
        return Where(self.label, m.line + 1, m.column + 1)

    def convert(self, node, path: str, depth: int) -> Any:
        self.count += 1
        where = self.at(node)
        if self.count > MAX_NODES:
            raise error(where, path, "the document is too large (aliases expand too far?)", f"at most {MAX_NODES} values")
        if depth > MAX_DEPTH:
            raise error(where, path, "nesting is too deep", f"at most {MAX_DEPTH} levels")
        self.values[path] = where
        tag = str(node.tag) if node.tag is not None else ""
        if isinstance(node, ruamel_yaml.nodes.ScalarNode):
            return scalar(node.value, _core_tag(node, tag), where, path)
        if id(node) in self.stack:
            raise error(where, path, "recursive YAML alias", "a finite tree of values")
        self.stack.add(id(node))
        try:
            if isinstance(node, ruamel_yaml.nodes.SequenceNode):
                if tag != _CORE + "seq":
                    raise error(where, path, f"unsupported YAML tag {_short(tag)}", "a plain YAML list")
                return [self.convert(item, join(path, i), depth + 1) for i, item in enumerate(node.value)]
            if isinstance(node, ruamel_yaml.nodes.MappingNode):
                if tag != _CORE + "map":
                    raise error(where, path, f"unsupported YAML tag {_short(tag)}", "a plain YAML mapping")
                out: dict[str, Any] = {}
                for knode, vnode in node.value:
                    kwhere = self.at(knode)
                    if not isinstance(knode, ruamel_yaml.nodes.ScalarNode):
                        raise error(kwhere, path, "a field name must be a plain word, not a list or mapping", "field: value")
                    if str(knode.tag) == _CORE + "merge":
                        raise error(kwhere, path, "YAML merge keys (<<) are not supported", "the fields written out")
                    if _explicit_tag(knode):
                        raise error(kwhere, path, f"a YAML tag on a field name ({_short(str(knode.tag))})",
                                    "a plain field name")
                    key = str(knode.value)
                    kpath = join(path, key)
                    if key in out:
                        first = self.keys.get(kpath)
                        line = f"line {first.line}" if first and first.line else "earlier"
                        raise error(kwhere, kpath, f"duplicate key, first given at {line}", "each field once")
                    self.keys[kpath] = kwhere
                    out[key] = self.convert(vnode, kpath, depth + 1)
                    if out[key] is None and isinstance(vnode, ruamel_yaml.nodes.ScalarNode) and not vnode.value:
                        # `key:` with nothing after it: ruamel marks the next line; the key is clearer
                        self.values[kpath] = kwhere
                return out
        finally:
            self.stack.discard(id(node))
        raise error(where, path, "unsupported YAML node", "plain YAML values")  # pragma: no cover


#: the YAML 1.2 core schema's plain int and float forms (yaml.org/spec/1.2.2, 10.3.2)
_CORE_INT = __import__("re").compile(r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+")
_CORE_FLOAT = __import__("re").compile(
    r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?|[-+]?\.(inf|Inf|INF)|\.(nan|NaN|NAN)")
#: no spec value needs an integer of more characters (and int() refuses 4300 decimal digits)
MAX_INT_CHARS = 1000


def _explicit_tag(node) -> bool:
    """Whether the node was written with a tag (``!foo key``, ``!!str key``)."""
    ctag = getattr(node, "ctag", None)
    handle = getattr(ctag, "handle", None) if ctag is not None else None
    if handle is not None:
        return True
    tag = str(node.tag) if node.tag is not None else ""
    return bool(tag) and not tag.startswith(_CORE)


def _core_tag(node, tag: str) -> str:
    """The tag of a plain scalar by the YAML 1.2 core schema, which ruamel's resolver
    departs from: ``.1e2`` is a float (ruamel: a string), ``1_0`` a string (ruamel: 10)."""
    if getattr(node, "style", None) is not None or _explicit_tag(node):
        return tag  # quoted, block or explicitly tagged: as written
    text = node.value
    if tag in (_CORE + "int", _CORE + "float") and "_" in text:
        return _CORE + "str"
    if tag == _CORE + "str":
        if _CORE_INT.fullmatch(text):
            return _CORE + "int"
        if _CORE_FLOAT.fullmatch(text):
            return _CORE + "float"
    return tag


def _short(tag: str) -> str:
    return "!!" + tag[len(_CORE):] if tag.startswith(_CORE) else tag


def scalar(text: str, tag: str, where: Where, path: str) -> Any:
    """YAML 1.2 core schema scalar (tag already resolved by the composer)."""
    kind = tag[len(_CORE):] if tag.startswith(_CORE) else None
    if kind == "str":
        return text
    if kind == "null":
        if text.strip() not in ("", "~", "null", "Null", "NULL"):
            raise error(where, path, f"cannot read {text!r} as null", "null or ~")
        return None
    if kind == "bool":
        low = text.strip().lower()
        if low not in ("true", "false"):
            raise error(where, path, f"cannot read {text!r} as a boolean", "true or false")
        return low == "true"
    if kind == "int":
        t = text.strip()
        if len(t) > MAX_INT_CHARS:
            raise error(where, path, f"an integer of {len(t):,} characters", f"a YAML integer of at most "
                        f"{MAX_INT_CHARS} characters")
        try:
            low = t.lower().lstrip("+-")
            if low.startswith(("0o", "0x", "0b")):
                value = int(t, 0)
            else:
                value = int(t, 10)
        except ValueError:
            raise error(where, path, f"cannot read {text!r} as an integer", "a YAML integer") from None
        return value
    if kind == "float":
        t = text.strip()
        low = t.lower()
        if low in (".inf", "+.inf"):
            return math.inf
        if low == "-.inf":
            return -math.inf
        if low in (".nan", "+.nan", "-.nan"):
            return math.nan
        try:
            return float(t)
        except ValueError:
            raise error(where, path, f"cannot read {text!r} as a number", "a YAML number") from None
    raise error(where, path, f"unsupported YAML tag {_short(tag) or '?'}", "a plain YAML value")


_NOT_IN_A_COMMENT = None


def comment_text(text: str) -> str:
    """``text`` safe as (part of) one YAML comment line: a line break (CR, LF, NEL, LS, PS)
    or another control character is shown as an escape (``\\r``, ``\\n``, ``\\x85``), so a
    file name can never end the comment and start a YAML line of its own."""
    global _NOT_IN_A_COMMENT
    if _NOT_IN_A_COMMENT is None:
        _NOT_IN_A_COMMENT = re.compile("[\x00-\x08\x0a-\x1f\x7f-\x9f\u2028\u2029\ufeff]")

    def shown(m) -> str:
        c = m.group()
        if c in "\n\r":
            return "\\n" if c == "\n" else "\\r"
        return f"\\x{ord(c):02x}" if ord(c) < 0x100 else f"\\u{ord(c):04x}"

    return _NOT_IN_A_COMMENT.sub(shown, text)
