"""Properties of the lights: energy, the furnace, nesting, directions."""

import math

import numpy as np
import pytest

import envlight
from conftest import random_map


@pytest.mark.parametrize("method", ["variance", "median"])
@pytest.mark.parametrize("count", [1, 7, 64])
def test_furnace_total_rgb_is_4pi_times_the_radiance(method, count):
    radiance = np.array([0.25, 1.0, 3.5])
    image = np.broadcast_to(radiance.astype(np.float32), (64, 128, 3))  # a zero-stride view, too
    ls = envlight.lights(image, method, count, refit="none")  # the papers' lights conserve energy
    np.testing.assert_allclose(ls.rgb.sum(axis=0), 4 * math.pi * radiance, rtol=1e-12)
    assert ls.solid_angle.sum() == pytest.approx(4 * math.pi, rel=1e-12)
    # Each light carries its own region's share: rgb = radiance x solid angle.
    np.testing.assert_allclose(ls.rgb, np.outer(ls.solid_angle, radiance), rtol=1e-12)


def test_furnace_irradiance_error_is_small_and_unbiased():
    image = np.full((64, 128, 3), 2.0, np.float32)
    rep = envlight.lights(image, count=256, refit="none").irradiance_error(image)
    assert rep.rel_rms < 0.01 and abs(rep.bias) < 1e-3
    assert rep.normals == 4096 and rep.block_size == 1


@pytest.mark.parametrize("method", ["variance", "median"])
@pytest.mark.parametrize("refit", ["irradiance", "none"])
def test_at_count_equals_a_fresh_call_for_every_n(method, refit):
    image = random_map(48, 96, seed=11)
    full = envlight.lights(image, method, 40, refit=refit)
    assert full.max_count == 40 and full.refit == refit
    for n in [1, 2, 3, 17, 39, 40]:
        assert full.at_count(n).to_json() == envlight.lights(image, method, n, refit=refit).to_json()
    # Nested: a subset of at_count(m) for m >= n, again nested.
    assert full.at_count(20).at_count(5).to_json() == full.at_count(5).to_json()


def test_total_energy_is_the_same_for_every_count():
    image = random_map(48, 96, seed=2)
    full = envlight.lights(image, count=100, refit="none")
    total = full.rgb.sum(axis=0)
    for n in [1, 10, 50]:
        np.testing.assert_allclose(full.at_count(n).rgb.sum(axis=0), total, rtol=1e-12)


def test_regions_tile_the_map():
    image = random_map(32, 64, seed=4)
    ls = envlight.lights(image, count=33)
    cover = np.zeros((32, 64), int)
    for x0, y0, x1, y1 in ls.regions:
        cover[y0:y1, x0:x1] += 1
    assert (cover == 1).all()


def test_directions_follow_the_frame():
    # One hot pixel at (u, v): the light is at phi = 2pi(u+1/2)/W, theta = pi(v+1/2)/H.
    h, w, u, v = 32, 64, 40, 9
    image = np.zeros((h, w, 3), np.float32)
    image[v, u] = 100
    light = max(envlight.lights(image, count=8), key=lambda l: l.luminance)
    theta, phi = math.pi * (v + 0.5) / h, 2 * math.pi * (u + 0.5) / w
    d = (math.sin(phi) * math.sin(theta), math.cos(theta), -math.cos(phi) * math.sin(theta))
    np.testing.assert_allclose(light.direction, d, atol=1e-12)
    np.testing.assert_allclose(light.theta_phi, (theta, phi), atol=1e-12)


def test_preview_draws_regions_and_lights():
    image = np.full((64, 128, 3), 0.5, np.float32)
    ls = envlight.lights(image, count=4)
    p = ls.preview(image)
    assert p.shape == (64, 128, 3) and p.dtype == np.uint8
    green = (p == [0, 255, 0]).all(axis=2)
    red = (p == [255, 0, 0]).all(axis=2)
    assert green.any() and red.sum() >= 4
    for x0, y0, x1, y1 in ls.regions:  # inner left edges are region lines
        if x0 > 0:
            assert green[y0 + 1:y1 - 1, x0].mean() > 0.8
    small = ls.preview(image, max_width=64)
    assert small.shape == (32, 64, 3)
    dark = ls.preview(image, exposure=0.01, max_width=64)
    assert dark[~((dark == [0, 255, 0]).all(2) | (dark == [255, 0, 0]).all(2))].max() < small.max()


def test_module_irradiance_error_of_foreign_lights_matches_the_sets():
    image = random_map(64, 128, seed=9)
    ls = envlight.lights(image, count=16, refit="none")
    mine = ls.irradiance_error(image, normals=512)
    foreign = envlight.irradiance_error(image, ls.directions.tolist(), np.array(ls.rgb), normals=512)
    assert str(foreign) == str(mine) and mine.normals == 512
    # Scaling the lights by 2 doubles the predicted irradiance: bias becomes ~ +1.
    doubled = envlight.irradiance_error(image, ls.directions, 2 * ls.rgb, normals=512)
    assert doubled.bias == pytest.approx(1.0, abs=1e-3)


def test_irradiance_reference_gives_the_one_shot_numbers_for_sets_and_arrays():
    image = random_map(64, 128, seed=13)
    full = envlight.lights(image, count=32)
    ref = envlight.IrradianceReference(image, normals=256)
    assert ref.shape == (64, 128) and ref.normals == 256 and ref.block_size == 1
    for n in (1, 8, 32):
        ls = full.at_count(n)
        assert str(ref.error(ls)) == str(ls.irradiance_error(image, normals=256))
        assert str(ref.error(ls.directions, ls.rgb)) == str(ref.error(ls))
    # More lights fit better on this smooth-ish random map.
    assert ref.error(full).rel_rms < ref.error(full.at_count(1)).rel_rms


def test_the_refit_lowers_the_irradiance_error_and_keeps_directions_and_regions():
    image = random_map(64, 128, seed=21)
    papers = envlight.lights(image, count=16, refit="none")
    refit = envlight.lights(image, count=16)
    assert refit.refit == "irradiance" and papers.refit == "none"
    np.testing.assert_array_equal(refit.directions, papers.directions)
    np.testing.assert_array_equal(refit.regions, papers.regions)
    ref = envlight.IrradianceReference(image, normals=1024)
    assert ref.error(refit).rel_rms < ref.error(papers).rel_rms
