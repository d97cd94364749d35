"""Textbook exercises and the checking of hand-derived answers (``robocheck exercise``).

Data: the bundled exercises ``NAME.toml`` in this folder and answers to them in
``answers/`` (``NAME.toml`` correct, ``NAME.wrong_*.toml`` each with one typical mistake).

Modules, from the bottom up (each imports only those above it):

- :mod:`~cases.exercises.results`: verdicts, findings, entry and answer results;
- :mod:`~cases.exercises.syntax`: the functions, the size limits and ``ParseError`` that the
  parser and the LaTeX translator share;
- :mod:`~cases.exercises.latex_input`: the whitelisted LaTeX subset of answers (``$...$``),
  translated into the parser's syntax, then parsed like any answer;
- :mod:`~cases.exercises.parser`: the whitelist tokenizer and parser of expressions and
  conditions (answers are never evaluated as Python), :class:`AnswerError`;
- :mod:`~cases.exercises.budget`: the symbolic budget of one answer (expanded-size
  estimates of parsed trees, "answer too large to check", CPU time);
- :mod:`~cases.exercises.evaluation`: parsed trees to SymPy or to numpy values;
- :mod:`~cases.exercises.trig_canonical`: the canonical form deciding trigonometric
  polynomial identities;
- :mod:`~cases.exercises.loading`: exercise files; :mod:`~cases.exercises.answer_files`: answer files;
- :mod:`~cases.exercises.hints`: hints for wrong answers and printing of expressions;
- :mod:`~cases.exercises.echo`: how each expression of an answer was read (``--show-parsed``);
- :mod:`~cases.exercises.reference`: the reference closed forms of an exercise;
- :mod:`~cases.exercises.derive`: closed forms printed by ``robocheck exercise derive``;
- :mod:`~cases.exercises.context`: reference, samples and the answer for one check;
- :mod:`~cases.exercises.matrices`, :mod:`~cases.exercises.conditions`,
  :mod:`~cases.exercises.ik`: the checks per entry kind;
- :mod:`~cases.exercises.checking`: :func:`~cases.exercises.checking.check_answer` and the
  terminal report;
- grading a class (``robocheck exercise grade``, docs/grading.md):
  :mod:`~cases.exercises.grading` (points, partial credit, practice and exam hints),
  :mod:`~cases.exercises.class_folder` (submissions and their exercises),
  :mod:`~cases.exercises.answer_view` (items as written, normal forms, the reference),
  :mod:`~cases.exercises.batch` (a class within per-answer budgets, in parallel).

Importing this package imports nothing: loading and parsing need neither SymPy nor numpy,
so a hostile answer is rejected before either is imported.
"""
