"""Arrays from other loaders: any dtype/order/strides of the same pixels give the same lights."""

import gc
import threading

import numpy as np
import pytest

import envlight
from conftest import random_map


def same_lights(a, b):
    assert a.to_json() == b.to_json()


@pytest.fixture(scope="module")
def base():
    return random_map(96, 192, seed=7)


@pytest.mark.parametrize("method", ["variance", "median"])
def test_float64_copy_gives_the_same_lights(base, method):
    same_lights(envlight.lights(base, method, 50), envlight.lights(base.astype(np.float64), method, 50))


def test_fortran_ordered_copy_gives_the_same_lights(base):
    f = np.asfortranarray(base)
    assert not f.flags.c_contiguous
    same_lights(envlight.lights(base, count=50), envlight.lights(f, count=50))
    same_lights(envlight.lights(base, count=50), envlight.lights(np.asfortranarray(base, np.float64), count=50))


def test_strided_view_equals_its_contiguous_copy():
    big = random_map(192, 384, seed=3)
    view = big[::2, ::2]
    assert not view.flags.c_contiguous
    same_lights(envlight.lights(view, count=40), envlight.lights(np.ascontiguousarray(view), count=40))


def test_negative_strides_and_channel_views_equal_their_copies(base):
    flipped = base[::-1, ::-1]
    same_lights(envlight.lights(flipped, count=30), envlight.lights(flipped.copy(), count=30))
    planar = np.ascontiguousarray(np.moveaxis(base, 2, 0))  # (3, H, W) as some loaders give
    hwc = np.moveaxis(planar, 0, 2)                          # a (H, W, 3) view with channel stride H*W
    same_lights(envlight.lights(hwc, count=30), envlight.lights(base, count=30))
    rgba = np.concatenate([base, np.ones_like(base[..., :1])], axis=2)
    same_lights(envlight.lights(rgba[..., :3], count=30), envlight.lights(base, count=30))


def test_read_only_input_is_accepted_and_never_modified(base):
    ro = base.copy()
    ro.flags.writeable = False
    before = ro.copy()
    ls = envlight.lights(ro, count=10)
    ls.irradiance_error(ro)
    ls.preview(ro)
    assert np.array_equal(ro, before)


def test_repair_never_modifies_the_callers_array():
    im = random_map(16, 32)
    im[3, 4, 1] = np.nan
    im[5, 6, 0] = -1
    before = im.copy()
    with pytest.warns(envlight.EnvlightWarning, match="repaired 1 negative value and 1 NaN"):
        envlight.lights(im, count=4, invalid="repair")
    assert np.array_equal(im, before, equal_nan=True)


def test_light_arrays_are_read_only_views_that_keep_the_set_alive(base):
    d = envlight.lights(base, count=12).directions
    gc.collect()
    assert d.shape == (12, 3) and d.dtype == np.float64 and not d.flags.writeable
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, rtol=0, atol=1e-12)
    with pytest.raises(ValueError):
        d[0, 0] = 1.0


def test_arrays_agree_with_the_light_objects(base):
    ls = envlight.lights(base, count=20)
    assert len(ls) == 20 and len(list(ls)) == 20
    for i, light in enumerate(ls):
        assert light.direction == tuple(ls.directions[i])
        assert light.rgb == tuple(ls.rgb[i])
        assert light.luminance == ls.luminance[i]
        assert light.solid_angle == ls.solid_angle[i]
        assert light.region == tuple(int(x) for x in ls.regions[i])
        assert light.theta_phi == tuple(ls.theta_phi[i])
        assert light.bounds == tuple(ls.bounds[i])
    assert ls[-1].region == ls[19].region
    with pytest.raises(IndexError):
        ls[20]
    assert ls.regions.dtype == np.int32 and ls.luminance.shape == (20,) and ls.theta_phi.shape == (20, 2)


def test_load_map_returns_the_loaders_buffer_without_a_copy(studio):
    assert studio.dtype == np.float32 and studio.flags.c_contiguous and studio.flags.writeable
    assert not studio.flags.owndata  # owned by the loaded map


def test_the_gil_is_released_while_the_lights_are_made():
    big = random_map(1024, 2048, seed=5)
    started = threading.Event()
    done = threading.Event()

    def work():
        started.set()
        envlight.lights(big, count=256)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    spins = 0
    while not done.is_set():
        spins += 1
    t.join()
    # With the GIL held for the whole call this loop could not run at all while it lasts.
    assert spins > 1000
