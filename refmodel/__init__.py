"""refmodel: the from-scratch reference implementation of the textbook (pure numpy).

It imports no engine and nothing of adapters, cases or reports. Conventions: see
docs/conventions.md and :mod:`refmodel.robot`.
"""
