r"""The lexer of Spot's LTL syntax, and which names can be written as bare propositions.

Words are cut as Spot's scanner (``spot/parsetl/scantl.ll``, Spot 2.9) cuts them. Where an operand
is expected, a word that begins with ``F``, ``G`` or ``X`` is that prefix operator followed by the
rest of the word, unless the letter is followed by a digit: ``Fp0`` is ``F p0``, ``GFa`` is
``G F a``, ``XFp1`` is ``X F p1``, ``FireExit`` is ``F ireExit``, but ``F0`` and ``X1a`` are
propositions. After an operand (a proposition or ``)``), a word that begins with ``F G M R U V W X``
is that operator followed by the rest (``a Ub`` is ``a U b``). ``U R V W M xor`` alone are binary
operators; ``true``/``false`` in any case, ``1`` and ``0`` are constants. Any double-quoted text is
a proposition (``"FireExit"``; ``\"`` and ``\\`` escape).

One deliberate difference: Spot 2.10 and later reserve ``H``, ``O``, ``Y`` for past operators;
vrpc has none, so they start ordinary names (``Hall``, ``Office``), as in Spot 2.9.

vrpc's extension: after ``@`` a word is always a region name (``nurse@FirstAid``), and so is every
word of a region list ``@(RoomB | RoomC)``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from vrpc.errors import SpecError

_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_SYMBOLS: tuple[tuple[str, str], ...] = (
    ("<-->", "<->"),
    ("<->", "<->"),
    ("<=>", "<->"),
    ("-->", "->"),
    ("->", "->"),
    ("=>", "->"),
    ("&&", "&"),
    ("/\\", "&"),
    ("||", "|"),
    ("\\/", "|"),
    ("[]", "G"),
    ("<>", "F"),
    ("&", "&"),
    ("|", "|"),
    ("^", "xor"),
    ("!", "!"),
    ("~", "!"),
    ("(", "("),
    (")", ")"),
    ("@", "@"),
    # Spot's UTF-8 spellings (``ltlfilt -8``).
    ("¬", "!"),
    ("∧", "&"),
    ("∨", "|"),
    ("⊕", "xor"),
    ("→", "->"),
    ("↔", "<->"),
    ("□", "G"),
    ("◇", "F"),
    ("○", "X"),
)
_BINARY_WORDS = {"U": "U", "R": "R", "V": "R", "W": "W", "M": "M", "xor": "xor"}
_PREFIX_LETTERS = frozenset("FGX")
_OPERATOR_LETTERS = frozenset("FGMRUVWX")  # none of them starts a proposition after an operand


@dataclass(frozen=True)
class Token:
    """One token.

    Attributes:
        kind: ``"id"``, ``"str"`` (a quoted proposition), ``"const"``, ``"eof"`` or an operator:
            ``! X F G U R W M & | xor -> <-> ( ) @``.
        value: The text (the name for ``id``/``str``, ``"true"``/``"false"`` for constants).
        col: The 0-based column where it starts.
    """

    kind: str
    value: str
    col: int


def _const(word: str) -> str | None:
    low = word.lower()
    return low if low in ("true", "false") else None


def tokenize(text: str) -> list[Token]:
    """Cut ``text`` into tokens as Spot's scanner does, ending with an ``eof`` token.

    Raises:
        SpecError: On an unterminated quoted proposition or an unknown character.
    """
    toks: list[Token] = []
    i, n = 0, len(text)
    operand = True  # Spot's INITIAL start condition: an operand may come (else ``not_prop``)
    regions = 0  # 1: right after '@'; 2: inside an '@( ... )' region list

    def push(kind: str, value: str, col: int) -> None:
        nonlocal operand
        toks.append(Token(kind, value, col))
        operand = kind not in ("id", "str", ")")

    while i < n:
        c = text[i]
        if c.isspace():
            i += 1
            continue
        if c == '"':
            j = i + 1
            buf: list[str] = []
            while j < n and text[j] != '"':
                if text[j] == "\\" and j + 1 < n:
                    j += 1
                buf.append(text[j])
                j += 1
            if j >= n:
                raise SpecError("unterminated quoted proposition", text, i)
            push("str", "".join(buf), i)
            regions = 0 if regions == 1 else regions
            i = j + 1
            continue
        m = _WORD.match(text, i)
        if m:
            w = m.group(0)
            if regions:
                push("id", w, i)
                regions = 0 if regions == 1 else regions
                i = m.end()
                continue
            const = _const(w)
            if const is not None:
                push("const", const, i)
            elif w in _BINARY_WORDS:
                push(_BINARY_WORDS[w], w, i)
            elif operand and w[0] in _PREFIX_LETTERS and not (len(w) > 1 and w[1].isdigit()):
                push(w[0], w[0], i)  # Fp0 = F p0: the rest is lexed again
                i += 1
                continue
            elif not operand and w[0] in _OPERATOR_LETTERS:
                push(_BINARY_WORDS.get(w[0], w[0]), w[0], i)  # a Ub = a U b
                i += 1
                continue
            else:
                push("id", w, i)
            i = m.end()
            continue
        if c in "01":
            push("const", "true" if c == "1" else "false", i)
            i += 1
            continue
        for sym, kind in _SYMBOLS:
            if text.startswith(sym, i):
                push(kind, sym, i)
                if kind == "@":
                    regions = 1
                elif kind == "(" and regions == 1:
                    regions = 2
                elif (kind == ")" and regions == 2) or regions == 1:
                    regions = 0
                i += len(sym)
                break
        else:
            raise SpecError(f"unknown token {c!r}", text, i)
    toks.append(Token("eof", "", n))
    return toks


def is_reserved_word(name: str) -> bool:
    """Whether ``name`` is an LTL operator or constant word, never a proposition when bare.

    These are the words made only of ``F``, ``G``, ``X`` (``F``, ``GF``, ``XXG``), the binary
    operators ``U R V W M xor`` and the constants ``true`` and ``false`` in any case.
    """
    if _const(name) is not None or name in _BINARY_WORDS:
        return True
    return bool(name) and set(name) <= _PREFIX_LETTERS


def is_bare_name(name: str) -> bool:
    """Whether ``name`` can be written as a bare (unquoted) proposition in a formula.

    It must be an identifier ``[A-Za-z_][A-Za-z0-9_]*``, not a reserved word
    (:func:`is_reserved_word`), and not split by Spot's lexer: a name beginning with ``F``, ``G``
    or ``X`` is one only when a digit follows that letter (``F0`` yes, ``FireExit`` no: write
    ``"FireExit"``). ``H``, ``O`` and ``Y`` start ordinary names in vrpc.
    """
    if not _IDENT.match(name) or is_reserved_word(name):
        return False
    return not (name[0] in _PREFIX_LETTERS and not (len(name) > 1 and name[1].isdigit()))


def quote_name(name: str) -> str:
    """A proposition name as a formula writes it: bare when :func:`is_bare_name`, else quoted."""
    if is_bare_name(name):
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def split_hint(name: str) -> str | None:
    """How Spot's lexer reads a word that is not a bare name, for error messages.

    Returns:
        ``None`` when ``name`` is a bare name or not an identifier; else a phrase such as
        ``"F(ireExit)"`` (a split word) or ``"the operator 'U'"``.
    """
    if not _IDENT.match(name) or is_bare_name(name):
        return None
    if is_reserved_word(name):
        kind = "constant" if _const(name) is not None else "operator"
        return f"the {kind} {name!r}"
    k = 0
    while k < len(name) and name[k] in _PREFIX_LETTERS and not (
        k + 1 < len(name) and name[k + 1].isdigit()
    ):
        k += 1
    rest = name[k:]
    return "".join(f"{op}(" for op in name[:k]) + rest + ")" * k


def unsplit(text: str, name: str) -> str | None:
    """The word of ``text`` that Spot's lexer split into prefix operators and ``name``.

    For ``text = "GF FireExit"`` and ``name = "ireExit"`` it is ``"FireExit"``; ``None`` when no
    word of ``text`` was split that way. Error messages use it to suggest the quoted form.
    """
    for m in _WORD.finditer(text):
        w = m.group(0)
        head = w[: len(w) - len(name)]
        if (
            len(w) > len(name)
            and w.endswith(name)
            and set(head) <= _PREFIX_LETTERS
            and not is_bare_name(w)
            and not (name[0].isdigit())
        ):
            return w
    return None
