"""The property suite (cases/properties) inside the project's own test run (`make test`).

The suite's test functions are imported here, so that pytest collects them with
``testpaths = ["tests"]``; the plugin (cases/pytest_plugin.py, entry point ``pytest11``)
parametrises them over every installed engine (refmodel, pinocchio, mujoco), runs them
under the ``ci`` Hypothesis profile (200 robots per property, derandomised) unless
another profile is asked for, and prints the robots tried per property and engine and
the suite's wall time at the end of the run. Outside this project the same suite runs as
``pytest --pyargs cases.properties [--robocheck-engine SPEC]`` (docs/properties.md).
"""

from cases.properties.test_coriolis import *  # noqa: F403
from cases.properties.test_energy import *  # noqa: F403
from cases.properties.test_equations_of_motion import *  # noqa: F403
from cases.properties.test_gravity import *  # noqa: F403
from cases.properties.test_inertia import *  # noqa: F403
from cases.properties.test_kinematics import *  # noqa: F403
from cases.properties.test_statics import *  # noqa: F403
