"""The vocabulary shared by the answer parser and the LaTeX translator: the whitelisted
functions, the size limits of one expression and :class:`ParseError`.

:mod:`cases.exercises.parser` and :mod:`cases.exercises.latex_input` both import it (so the
parser can hand a ``$...$`` entry to the translator without an import circle); the parser
re-exports every name.
"""

from __future__ import annotations

#: characters per expression, and nesting depth of parentheses, function calls and braces
MAX_CHARS = 20_000
MAX_DEPTH = 50

#: the functions an answer may call, with their number of arguments
FUNCTIONS: dict[str, int] = {
    "sin": 1, "cos": 1, "tan": 1, "asin": 1, "acos": 1, "atan": 1, "atan2": 2,
    "sqrt": 1, "exp": 1, "log": 1, "abs": 1,
}


class ParseError(ValueError):
    """A problem in one expression string; the loaders add the file and field."""


