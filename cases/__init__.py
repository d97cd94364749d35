"""What gets checked: bundled textbook robots and real URDF robots (and, later, exercises,
Hypothesis strategies and property checks)."""
