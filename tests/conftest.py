"""Test configuration: make tests/ importable (the faulty engine lives here, test-only)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
