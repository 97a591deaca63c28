"""Study kinds, one module each (like SALib's one module per method).

Every kind module has ``Options`` (pydantic, validated from the study's ``options``) and
``run(ctx) -> (result, headline)``; plan-based kinds also have ``plan(ctx) -> [Point]``
(used by ``--dry-run`` to count runs and store hits) and optionally ``count(ctx)`` (the plan's
length without building it), iterative ones ``budget(ctx)``; ``check(ctx)``, where present,
rejects at load time what a run would reject later.  A kind is registered in the study-kind
registry (``workbench/study_kinds.py``: name, module, display name, nature, report sections,
results class), which is where every list of kinds is read from; a kind outside the package
registers itself from its own file (``tests/extending/test_study_kind.py``).  The search
machinery the design kinds share (GA on Gray codes, NSGA, descent, pattern search, Pareto
fronts) is ``search.py``.
"""
