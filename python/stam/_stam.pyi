"""Type stubs of the extension module `stam._stam` (re-exported by `stam`).

Shapes: H × W grids with row 0 at the bottom (ROS), n areas on graphs and rooms; the paper's
symbols in the docstrings."""

from os import PathLike
from typing import Any, Literal, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
Pose = Union[tuple[float, float, float], Sequence[float], npt.NDArray[np.float64]]

class StamError(ValueError):
    """An input stam refused."""

class FileFormatError(StamError):
    """A file stam could not read, with its place (1-based; 0 where unknown)."""

    file: str
    line: int
    column: int
    message: str

class NotFittedError(StamError):
    """A model used before fit."""

class Grid:
    """An occupancy grid: H × W cells, row 0 at the bottom, `resolution` m per cell."""

    def __init__(
        self,
        occupancy: npt.NDArray[np.int8],
        resolution: float,
        origin: Optional[Pose] = None,
        unknown: Union[Literal["lethal", "free"], float, None] = None,
    ) -> None:
        """From `nav_msgs/OccupancyGrid` values: 0 free, 100 occupied, −1 unknown."""
    @staticmethod
    def from_image(
        image: npt.NDArray[np.uint8],
        resolution: float,
        origin: Optional[Pose] = None,
        occupied_thresh: float = 0.65,
        free_thresh: float = 0.196,
        negate: bool = False,
        unknown: Union[Literal["lethal", "free"], float, None] = None,
    ) -> Grid:
        """From a grey image (row 0 at the top), read as map_server reads a trinary map."""
    @staticmethod
    def load(path: Union[str, PathLike[str]], unknown: Union[Literal["lethal", "free"], float, None] = None) -> Grid:
        """From a map_server YAML and its image."""
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def shape(self) -> tuple[int, int]: ...
    @property
    def resolution(self) -> float: ...
    @property
    def origin(self) -> tuple[float, float, float]: ...
    @property
    def occupancy(self) -> npt.NDArray[np.int8]:
        """(H, W), row 0 at the bottom: 0 free, 100 occupied, −1 unknown."""
    def cell_at(self, x: float, y: float) -> Optional[tuple[int, int]]:
        """(row, column) of the cell holding (x, y), or None off the grid."""

class World:
    """E, s_E(t) and τ(t) from a RON world file."""

    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> World:
        """Raises FileFormatError with file, line and column."""
    def at(self, time: float) -> World:
        """The world at time t."""
    def with_grid(self, grid: Grid, name: str = "grid") -> World:
        """The same entities, tasks and layers over your own map."""
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> str: ...
    @property
    def time(self) -> float: ...
    @property
    def spaces(self) -> list[tuple[str, str, int]]:
        """(name, kind, areas) per space."""
    @property
    def robot(self) -> tuple[float, float, float]: ...
    @property
    def entities(self) -> list[dict[str, Any]]: ...
    @property
    def tasks(self) -> list[dict[str, Any]]:
        """τ(t) at the world's time."""
    def run(self, time: Optional[float] = None, space: Union[int, str, None] = None) -> RunResult:
        """One tick of τ(t): every A_E^i, A_E = φ(…), the gain map m, β and the path."""

class RunResult:
    """What one tick gives."""

    @property
    def goal(self) -> Optional[dict[str, Any]]:
        """β (x, y, heading, area, gain, likelihood, admissible, distances), or None."""
    @property
    def reason(self) -> Optional[str]: ...
    @property
    def path(self) -> Optional[npt.NDArray[np.float64]]:
        """(N, 2) metres."""
    @property
    def path_areas(self) -> Optional[npt.NDArray[np.int64]]: ...
    @property
    def maps(self) -> dict[str, npt.NDArray[np.float32]]:
        """Each layer A_E^i, "composed" (A_E), "gain" (m), "cost"."""
    @property
    def composed(self) -> npt.NDArray[np.float32]:
        """A_E."""
    @property
    def resolution(self) -> Optional[float]: ...
    @property
    def origin(self) -> Optional[tuple[float, float, float]]: ...
    @property
    def extent(self) -> Optional[tuple[float, float, float, float]]:
        """For matplotlib's imshow(..., origin="lower", extent=...)."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """(n, 2): each area's position."""
    def to_dict(self) -> dict[str, Any]:
        """As `stam run --json` reports this space."""

class Live:
    """The live loop: A_E, β and the path kept up to date."""

    def __init__(
        self,
        world: World,
        rate: float = 10.0,
        robot: Literal["drive", "fixed"] = "drive",
        speed: float = 0.5,
        margin: float = 0.05,
        horizon: float = 2.5,
        full: bool = False,
        space: Union[int, str, None] = None,
        start: Optional[float] = None,
    ) -> None: ...
    def tick(
        self,
        t: Optional[float] = None,
        people: Optional[dict[str, Sequence[float]]] = None,
        robot: Optional[Pose] = None,
        maps: bool = False,
    ) -> dict[str, Any]:
        """One tick, as one line of `stam play --json`; people: {id: (x, y, heading[, vx, vy])}."""
    @property
    def robot(self) -> tuple[float, float, float]: ...
    @property
    def robots(self) -> list[tuple[float, float, float]]: ...
    @property
    def summary(self) -> dict[str, Any]:
        """The run's figures so far, as `stam play --json`'s summary line (HuNavSim's metrics among them)."""
    @property
    def ticks(self) -> int: ...

class GaussianMixture:
    """θ = ⟨π_i, μ_i, Σ_i⟩ by EM, with scikit-learn's names and shapes."""

    def __init__(
        self,
        n_components: Union[int, Literal["bic"], None] = None,
        *,
        covariance_type: Literal["full"] = "full",
        tol: float = 1e-3,
        reg_covar: float = 1e-6,
        max_iter: int = 100,
        n_init: int = 1,
        init_params: Literal["kmeans", "k-means++"] = "kmeans",
        weights_init: Optional[ArrayLike] = None,
        means_init: Optional[ArrayLike] = None,
        precisions_init: Optional[ArrayLike] = None,
        random_state: Optional[int] = None,
        max_components: int = 8,
    ) -> None: ...
    def fit(self, X: ArrayLike, y: Any = None) -> GaussianMixture: ...
    def fit_predict(self, X: ArrayLike, y: Any = None) -> npt.NDArray[np.int64]: ...
    def score_samples(self, X: ArrayLike) -> npt.NDArray[np.float64]: ...
    def score(self, X: ArrayLike, y: Any = None) -> float: ...
    def predict(self, X: ArrayLike) -> npt.NDArray[np.int64]: ...
    def predict_proba(self, X: ArrayLike) -> npt.NDArray[np.float64]: ...
    def bic(self, X: ArrayLike) -> float: ...
    def aic(self, X: ArrayLike) -> float: ...
    def sample(self, n_samples: int = 1, random_state: Optional[int] = None) -> npt.NDArray[np.float64]: ...
    def condition(self, indices: Sequence[int], values: ArrayLike) -> GaussianMixture:
        """GMR: p(x_out | x_in = values) over the other dimensions."""
    def get_params(self, deep: bool = True) -> dict[str, Any]: ...
    weights_: npt.NDArray[np.float64]
    means_: npt.NDArray[np.float64]
    covariances_: npt.NDArray[np.float64]
    precisions_: npt.NDArray[np.float64]
    precisions_cholesky_: npt.NDArray[np.float64]
    converged_: bool
    n_iter_: int
    lower_bound_: float
    n_features_in_: int
    n_components_: int
    bic_candidates_: list[dict[str, Any]]

class FollowingSignature:
    """The learned following signature."""

    @property
    def mixture(self) -> GaussianMixture: ...
    @property
    def columns(self) -> list[str]: ...
    @property
    def frame(self) -> str: ...
    def density(self, target: Pose) -> GaussianMixture:
        """Good follower positions (x, y) for a target at (x, y, heading), by GMR."""
    def save(self, path: Union[str, PathLike[str]], name: str = "learned") -> None: ...

def learn_following(
    demos: Union[ArrayLike, list[ArrayLike]],
    frame: Literal["target", "polar", "absolute"] = "target",
    max_components: int = 8,
    n_init: int = 5,
    random_state: int = 0,
) -> FollowingSignature:
    """θ from demonstrations of columns target_x, target_y, target_heading, follower_x,
    follower_y, follower_heading; k by BIC."""

class FreMEn:
    """p(t) as the mean plus the strongest periodic components."""

    def __init__(
        self, order: Union[int, Literal["auto"], None] = None, periods: int = 84, period_max: float = 604800.0, epoch: float = 0.0
    ) -> None: ...
    def fit(self, times: ArrayLike, states: ArrayLike) -> FreMEn: ...
    def predict(self, times: ArrayLike) -> npt.NDArray[np.float64]: ...
    order_: int
    mean_: float
    components_: list[tuple[float, float, float]]
    validation_mse_: Optional[list[float]]

class Rooms:
    """Rooms and doors of a map."""

    @property
    def labels(self) -> npt.NDArray[np.uint32]:
        """Room id per cell (0 none), in the input's row order."""
    @property
    def rooms(self) -> list[dict[str, Any]]: ...
    @property
    def doors(self) -> list[dict[str, Any]]: ...
    def room_at(self, x: float, y: float) -> Optional[int]: ...
    def __len__(self) -> int: ...

def segment_rooms(
    map: Union[Grid, npt.NDArray[np.uint8]],
    resolution: Optional[float] = None,
    min_room_area: float = 2.5,
    door_width: tuple[float, float] = (0.5, 2.0),
) -> Rooms: ...
