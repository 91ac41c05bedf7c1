"""The bodies' modes for the tendon-motion pairing of the explicit exchange: a tendon whose top follows a
prescribed surge (beam and spring) and a hull that takes the lateral force and the hinge height
(``hinge = "mixed"``), against the force-driven runs they invert and against closed forms."""
import math

import numpy as np
import pytest

from fmus.common.fluid_kinematics import NodeKinematics
from fmus.hull.pitch_dynamics import RigidHull
from fmus.hull.properties import HullProperties
from fmus.tendon.beam import BeamTendon
from fmus.tendon.properties import TendonProperties
from fmus.tendon.spring import SpringTendon

T = 5.33e7
H = 0.05


def _current(n):
    """A uniform 1 m/s current: drag on a moving tendon, so that the replay is not a linear identity."""
    z = np.zeros(n)
    return NodeKinematics(np.full(n, 1.0), z, z, z)


def test_a_beam_whose_top_replays_a_force_driven_run_needs_that_force():
    """Pulled by 100 kN for 10 s, then released: the top's end states, prescribed to a second beam, give
    back the force held (to rounding: with one substep the trapezoidal rule sees only the path's end
    state, which is the first run's) and the same shape."""
    p = TendonProperties()
    pulled, follower = BeamTendon(p, T), BeamTendon(p, T)
    for b in (pulled, follower):
        b.set_state(np.zeros(b.N), top_force=(T, 0.0))
    kin = _current(pulled.N)
    for k in range(300):
        fy = 1e5 if k < 200 else 0.0
        pulled.advance(H, (T, fy), kin)
        follower.advance(H, (T, -1e9), kin, top_path=(pulled.v[-1], pulled.v_t[-1]))   # fy is ignored
        assert follower.top_force[1] == pytest.approx(fy, abs=1e-6 * 1e5)
    np.testing.assert_allclose(follower.v, pulled.v, rtol=0, atol=1e-9)
    assert abs(pulled.v[-1]) > 0.1


def test_a_beam_top_held_at_an_offset_needs_its_static_force():
    b = BeamTendon(TendonProperties(), T)
    b.set_state(b.static_shape(2.0, T), top_force=(T, 0.0))
    want = float((b.stiffness(T) @ b.v)[-1])
    for _ in range(20):
        b.advance(H, (T, 0.0), top_path=(2.0, 0.0))
    assert b.top_force[1] == pytest.approx(want, rel=1e-9)
    assert b.v[-1] == 2.0 and np.max(np.abs(b.v_t)) < 1e-9


@pytest.mark.parametrize("EA", [0.0, 4e9])
def test_a_spring_top_moved_to_a_surge_pulls_with_the_pendulum_force(EA):
    """The step-average lateral force on the way from y0 to y1 (trapezoidal) of a spring under the vertical
    force fx: fx y / sqrt(L^2 - y^2), L stretched by the tension it carries when elastic."""
    s = SpringTendon(470.0, EA, top_tension=T)
    s.place(0.0, T)
    s.advance(H, (T, 0.0), top_path=(3.0, 0.0))
    tension = T
    for _ in range(50):
        L = s.chord(tension)
        tension = T * L / math.sqrt(L * L - 9.0)
    L = s.chord(tension)
    assert s.top_force[1] == pytest.approx(0.5 * T * 3.0 / math.sqrt(L * L - 9.0), rel=1e-12)
    assert s.position[0] == pytest.approx(math.sqrt(L * L - 9.0), rel=1e-12)
    s.advance(H, (T, 0.0), top_path=(3.0, 0.5))
    assert s.top_force[1] == pytest.approx(T * 3.0 / math.sqrt(L * L - 9.0), rel=1e-12)
    # the top's velocity is the path's derivative on the chord, not a difference over the step: a hull
    # that follows the height on a cubic needs slopes that belong to the positions
    assert s.velocity[1] == 0.5
    assert s.velocity[0] == pytest.approx(-3.0 * 0.5 / math.sqrt(L * L - 9.0), rel=1e-12)


def test_a_spring_refuses_a_surge_beyond_its_length_and_a_pushing_force():
    s = SpringTendon(470.0, 0.0, top_tension=T)
    with pytest.raises(Exception, match="not below the chord length"):
        s.advance(H, (T, 0.0), top_path=(471.0, 0.0))
    with pytest.raises(Exception, match="slack"):
        s.advance(H, (-1.0, 0.0), top_path=(1.0, 0.0))


def test_a_mixed_hull_at_rest_stays_there_and_gives_its_tension():
    """Hinge height held (its path ends where it starts), no lateral force, at the stable pitch: nothing
    moves, and the step-average tension is the one a fixed hinge reports."""
    from fmus.hull.equilibrium import stable_equilibrium
    p = HullProperties()
    pitch = stable_equilibrium(p, 470.0, 0.0).pitch
    fixed = RigidHull(p, 470.0, 0.0, pitch, "fixed")
    mixed = RigidHull(p, 470.0, 0.0, pitch, "mixed")
    fixed.advance(H)
    for _ in range(10):
        mixed.advance(H, (0.0, 0.0), hinge_end=(470.0, 0.0, 0.0, 0.0))
    assert mixed.reaction[0] == pytest.approx(fixed.reaction[0], rel=1e-9)
    assert abs(mixed.q[1]) < 1e-9 and abs(mixed.q[2] - pitch) < 1e-9


def test_a_mixed_hull_moves_as_the_free_hull_under_the_same_lateral_force():
    """With the hinge height held, a lateral force of 1 MN moves a mixed hull as it moves a free hull whose
    vertical force is the mixed hull's tension of each step (so that its height barely changes): the
    same surge to 1e-4 of its travel."""
    from fmus.hull.equilibrium import stable_equilibrium
    p = HullProperties()
    pitch = stable_equilibrium(p, 470.0, 0.0).pitch
    mixed = RigidHull(p, 470.0, 0.0, pitch, "mixed")
    free = RigidHull(p, 470.0, 0.0, pitch, "free")
    for _ in range(100):
        mixed.advance(H, (0.0, 1e6), hinge_end=(470.0, 0.0, 0.0, 0.0))
        free.advance(H, (mixed.reaction[0], 1e6))
    travel = abs(mixed.q[1])
    assert travel > 0.01
    assert abs(free.q[1] - mixed.q[1]) < 1e-4 * travel
