"""What gets checked: the bundled textbook robots and real URDF robots (:mod:`cases.catalog`),
Hypothesis strategies for random robots (:mod:`cases.strategies`), the property suite
(:mod:`cases.properties` and its pytest plugin) and the textbook exercises
(:mod:`cases.exercises`)."""
