"""Bad input gives a clear Python exception, never a crash of the interpreter."""

import numpy as np
import pytest

import stam
from conftest import WORLDS


def fitted():
    rng = np.random.default_rng(0)
    return stam.GaussianMixture(2, random_state=0).fit(rng.normal(size=(50, 2)))


@pytest.mark.parametrize(
    "x, error, text",
    [
        (np.array([["a", "b"], ["c", "d"]]), TypeError, "real numbers"),
        (np.array([[1 + 2j, 0], [0, 1]]), TypeError, "real numbers"),
        (np.array([object(), object()]).reshape(1, 2), TypeError, "real numbers"),
        (np.arange(10.0), ValueError, "2-D"),
        (np.zeros((2, 2, 2)), ValueError, "2-D"),
        (np.zeros((0, 2)), ValueError, "empty"),
        (np.array([[0.0, np.nan], [1.0, 2.0]]), ValueError, "NaN"),
        (np.array([[0.0, np.inf], [1.0, 2.0]]), ValueError, "infinity"),
    ],
)
def test_gaussian_mixture_refuses_bad_arrays(x, error, text):
    with pytest.raises(error, match=text):
        stam.GaussianMixture(1).fit(x)
    with pytest.raises(error, match=text):
        fitted().score_samples(x)


def test_more_components_than_samples():
    with pytest.raises(ValueError, match="n_samples"):
        stam.GaussianMixture(5).fit(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="n_samples"):
        stam.GaussianMixture("bic").fit(np.random.default_rng(0).normal(size=(4, 2)))


def test_wrong_features_and_parameters():
    with pytest.raises(ValueError, match="3 features"):
        fitted().predict(np.zeros((4, 3)))
    for kw in [dict(n_components=0), dict(n_components="three"), dict(covariance_type="diag"),
               dict(tol=-1.0), dict(reg_covar=float("nan")), dict(max_iter=0), dict(init_params="random")]:
        with pytest.raises((ValueError, TypeError)):
            stam.GaussianMixture(**kw)
    with pytest.raises(ValueError, match="together"):
        stam.GaussianMixture(2, means_init=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="positive definite"):
        stam.GaussianMixture(1, weights_init=[1.0], means_init=[[0.0, 0.0]], precisions_init=[[[1.0, 2.0], [2.0, 1.0]]])


def test_non_contiguous_and_other_dtypes_give_the_same_fit():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(200, 4))
    view = x[:, ::2]  # not contiguous
    assert not view.flags["C_CONTIGUOUS"]
    a = stam.GaussianMixture(2, random_state=0).fit(view)
    b = stam.GaussianMixture(2, random_state=0).fit(np.ascontiguousarray(view))
    assert np.array_equal(a.means_, b.means_)
    f = stam.GaussianMixture(2, random_state=0).fit(np.asfortranarray(view))
    assert np.array_equal(f.means_, b.means_)
    # float32 and int data are taken, as scikit-learn takes them.
    stam.GaussianMixture(1).fit(view.astype(np.float32))
    stam.GaussianMixture(1).fit((view * 10).astype(np.int32))
    stam.GaussianMixture(1).fit(view.tolist())


def test_grids_refuse_wrong_dtypes_shapes_and_sizes():
    with pytest.raises(TypeError, match="int8"):
        stam.Grid(np.zeros((4, 4)), resolution=0.1)
    with pytest.raises(ValueError, match="empty"):
        stam.Grid(np.zeros((0, 0), dtype=np.int8), resolution=0.1)
    with pytest.raises(ValueError, match="2-D"):
        stam.Grid(np.zeros(16, dtype=np.int8), resolution=0.1)
    for res in [0.0, -1.0, float("nan"), 1e9]:
        with pytest.raises(ValueError, match="resolution"):
            stam.Grid(np.zeros((4, 4), dtype=np.int8), resolution=res)
    with pytest.raises(ValueError, match="origin"):
        stam.Grid(np.zeros((4, 4), dtype=np.int8), resolution=0.1, origin=(0.0, np.nan, 0.0))
    with pytest.raises(ValueError):
        stam.Grid(np.zeros((4, 4), dtype=np.int8), resolution=0.1, unknown="maybe")
    with pytest.raises(TypeError, match="uint8"):
        stam.Grid.from_image(np.zeros((4, 4), dtype=np.int8), resolution=0.1)
    with pytest.raises(stam.StamError, match="free_thresh"):
        stam.Grid.from_image(np.zeros((4, 4), dtype=np.uint8), resolution=0.1, free_thresh=0.9)
    # A non-contiguous occupancy view is read in its logical order.
    occ = np.zeros((6, 8), dtype=np.int8)
    occ[1, 2] = 100
    g = stam.Grid(occ[::2, ::2], resolution=0.1)
    assert np.array_equal(g.occupancy, occ[::2, ::2])


def test_worlds_and_live_refuse_bad_arguments():
    world = stam.World.load(WORLDS / "apartment.ron")
    with pytest.raises(IndexError):
        world.run(space=7)
    with pytest.raises(KeyError):
        world.run(space="nowhere")
    with pytest.raises(ValueError, match="finite"):
        world.run(time=float("nan"))
    # The robot starts in a wall of this grid.
    with pytest.raises(stam.StamError, match="not passable"):
        world.with_grid(stam.Grid(np.full((80, 120), 100, dtype=np.int8), resolution=0.1))
    for kw in [dict(rate=0.0), dict(rate=1e9), dict(robot="fly"), dict(speed=-1.0), dict(margin=2.0),
               dict(horizon=-1.0), dict(horizon=100.0)]:
        with pytest.raises(ValueError):
            stam.Live(world, **kw)
    live = stam.Live(world)
    with pytest.raises(TypeError, match="dict"):
        live.tick(people=[1, 2, 3])
    with pytest.raises(ValueError, match="heading"):
        live.tick(people={"alice": (1.0, 2.0)})
    with pytest.raises(ValueError, match="NaN"):
        live.tick(people={"alice": (1.0, np.nan, 0.0)})
    with pytest.raises(ValueError, match="robot"):
        live.tick(robot=(1.0, 2.0))
    with pytest.raises(ValueError, match="finite"):
        live.tick(t=float("inf"))
    # After refusals the loop still ticks.
    assert live.tick()["goal"] is not None


def test_fremen_and_rooms_refuse_bad_arguments():
    for kw in [dict(order=-1), dict(order="many"), dict(periods=0), dict(period_max=0.0)]:
        with pytest.raises((ValueError, TypeError)):
            stam.FreMEn(**kw)
    with pytest.raises(ValueError, match="increase"):
        stam.FreMEn().fit([2.0, 1.0], [0.0, 1.0])
    with pytest.raises(stam.NotFittedError):
        stam.FreMEn().predict([0.0])
    with pytest.raises(ValueError, match="resolution"):
        stam.segment_rooms(np.zeros((10, 10), dtype=np.uint8))
    with pytest.raises(stam.StamError, match="door_width"):
        stam.segment_rooms(np.zeros((10, 10), dtype=np.uint8), resolution=0.05, door_width=(2.0, 1.0))
