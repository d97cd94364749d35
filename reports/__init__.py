"""Running cases through engines, comparing, and presenting: runner, CLI, HTML."""
