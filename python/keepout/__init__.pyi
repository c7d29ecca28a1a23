# Type stub of the keepout package: the public API (the modules it re-exports
# carry inline annotations; _core.pyi types the extension).
from typing import Dict, List

from . import so3 as so3
from ._analysis import evaluate as evaluate
from ._analysis import is_admissible as is_admissible
from ._analysis import margins as margins
from ._analysis import potential as potential
from ._check import check as check
from ._montecarlo import McRows as McRows
from ._montecarlo import montecarlo as montecarlo
from ._result import Result as Result
from ._result import simulate as simulate
from ._scenario import Scenario as Scenario
from ._scenario import ScenarioError as ScenarioError
from ._scenario import load_scenario as load_scenario

__version__: str
TOLERANCES: Dict[str, float]

def trajectory_header(n_cones: int) -> List[str]: ...
