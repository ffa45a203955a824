"""The five theoretical systems: equilibria, regions, demonstrations, noise."""

import numpy as np
import pytest

from shared.ds.demos import Demonstration
from shared.eval.systems import SYSTEM_NAMES, get_system, make_systems, system5_second_attractor

SYSTEMS = [*make_systems().values(), system5_second_attractor()]


@pytest.mark.parametrize("system", SYSTEMS, ids=lambda s: s.name)
def test_equilibria_are_equilibria_and_target_is_stable_in_region(system):
    assert system.equilibria
    for eq in system.equilibria:
        assert np.max(np.abs(system.f(eq.x))) < 1e-8
    assert np.max(np.abs(system.f(system.target))) < 1e-10
    assert system.in_region(system.target)[0]
    target = [e for e in system.equilibria if np.allclose(e.x, system.target, atol=1e-6)]
    assert len(target) == 1 and target[0].stable
    # no other equilibrium inside the region
    others = [e for e in system.equilibria if not np.allclose(e.x, system.target, atol=1e-6)]
    assert not any(system.in_region(e.x)[0] for e in others)


def test_printed_equations_differ_from_the_text_as_documented():
    s2 = get_system("system2")
    stable = [e.x for e in s2.equilibria if e.stable]
    assert any(np.allclose(x, [353.634, 0.9637], atol=1e-3) for x in stable)
    assert any(
        np.allclose(e.x, [400.0, 0.5], atol=1e-6) and e.kind == "saddle" for e in s2.equilibria
    )
    s3 = get_system(3)
    saddles = sorted(e.x[0] for e in s3.equilibria if e.kind == "saddle")
    assert saddles == pytest.approx([-1.0, 1.0])
    s5 = get_system("System 5")
    assert np.linalg.norm(s5.f(np.array([12.98, -7.75, -2.5213]))) > 50
    lo, hi = np.array([-20.0, -11.0, -10.0]), np.array([30.0, -5.0, 2.0])
    assert not any(np.all((e.x >= lo) & (e.x <= hi)) for e in s5.equilibria)
    assert sum(e.stable for e in s5.equilibria) == 2


@pytest.mark.parametrize("system", SYSTEMS, ids=lambda s: s.name)
def test_region_boundary_flows_to_the_target(system):
    """The chosen region lies in the target's basin: a coarse boundary mesh converges."""
    axes = [np.linspace(a, b, 5) for a, b in zip(system.region_lo, system.region_hi, strict=True)]
    G = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, system.dim)
    G = G[~np.all((system.region_lo < G) & (system.region_hi > G), axis=1)]
    X, _ = system.integrate(G, steps=int(2 * system.duration / system.dt))
    dist = np.max(np.abs(X[:, -1] - system.target) / system.extent, axis=1)
    assert np.all(dist < 1e-3)


@pytest.mark.parametrize("name", SYSTEM_NAMES)
def test_demonstrations_start_on_the_boundary_and_end_at_the_target(name):
    system = get_system(name)
    demos = system.demonstrations(random_state=3)
    assert len(demos) == (10 if name == "system5" else 6)
    for demo in demos:
        assert isinstance(demo, Demonstration)
        x0 = demo.x[0]
        on_face = np.isclose(x0, system.region_lo) | np.isclose(x0, system.region_hi)
        assert on_face.any() and system.in_region(x0)[0]
        assert np.max(np.abs(demo.x[-1] - system.target) / system.extent) < 1e-3
        assert np.allclose(demo.v, system.f(demo.x))
        assert np.allclose(np.diff(demo.t), system.dt)
    again = system.demonstrations(random_state=3)
    assert all(np.array_equal(a.x, b.x) for a, b in zip(demos, again, strict=True))


def test_noisy_variant():
    system = get_system(4)
    clean = system.demonstrations(random_state=0)
    zero = system.demonstrations(random_state=0, noise_sigma2=0.0)
    assert all(np.array_equal(a.x, b.x) for a, b in zip(clean, zero, strict=True))
    noisy = system.demonstrations(random_state=0, noise_sigma2=1.0)
    assert all(np.array_equal(a.x[0], b.x[0]) for a, b in zip(clean, noisy, strict=True))
    residual = np.concatenate([d.v - system.f(d.x) for d in noisy])
    assert np.std(residual) > 0.1
    # the noise is signal-dependent: it vanishes at the target
    xi = np.concatenate([d.x for d in noisy]) - system.target
    ratio = residual / np.where(np.abs(xi) > 1e-9, xi, np.nan)
    assert np.nanstd(ratio) == pytest.approx(1.0, rel=0.1)
