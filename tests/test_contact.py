"""Contact between bodies: momentum exchanged between them is conserved, contact never pulls;
a rigid wall is the same condition against a body at rest.

Two small 2D planar blocks of an iron-like elastic solid (Mie-Grueneisen, G 0.80 Mbar, yield
far above the impact stress) touch along y = 0. Neither has any outside load, so the total
momentum is the only thing the contact may not change.
"""

import numpy as np
import pytest

from wsph.lattice import grid_lattice
from wsph.materials import ElasticPerfectlyPlastic, MieGruneisen, Solid
from wsph.scene import Body, Contact, FreeSurface, RigidWall, Scene, SceneError, TensorViscosity
from wsph.simulation import Simulation

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow

H = 0.1  # cm


def iron():
    return Solid(MieGruneisen(rho0=7.85, c0=0.4569, s=1.49, gamma0=2.17), ElasticPerfectlyPlastic(0.80, 0.1))


def blocks(v_top, v_bottom, width=0.4, height=0.4, t_end=0.3):
    top = grid_lattice([0.0, 0.0], [width, height], H)
    bottom = grid_lattice([0.0, -height], [width, 0.0], H)
    bodies = [Body("top", top, iron(), density=7.85, velocity=v_top),
              Body("bottom", bottom, iron(), density=7.85, velocity=v_bottom)]
    return Scene(name="contact_blocks", geometry="planar", bodies=bodies, t_end=t_end,
                 boundary_conditions=[FreeSurface(0), FreeSurface(1), Contact(bodies=(0, 1))],
                 viscosity=TensorViscosity(0.3, 0.25), cfl=0.5,
                 domain=((-1.0, -1.5, -1.0), (1.5, 1.5, 1.0)))


def body_momentum(sim):
    v = sim.motion.velocity.numpy()
    m = sim.motion.mass.numpy()
    return [np.sum(m[a:b, None] * v[a:b], axis=0) for a, b in sim.motion.ranges]


def test_contact_conserves_momentum_between_the_bodies():
    """A moving block strikes a block at rest: momentum passes from one to the other, the sum
    stays; the surfaces do not interpenetrate; contact traction is compressive only."""
    speed = 0.01  # cm/us
    sim = Simulation(blocks((0.0, -speed, 0.0), (0.0, 0.0, 0.0)), device="cpu")
    p0 = sum(body_momentum(sim))
    traction_min, traction_max, gap_min = 0.0, 0.0, np.inf
    for t in np.linspace(0.05, 0.3, 6):
        sim.run(until=t)
        tr = sim.contact.traction.numpy()
        traction_min = min(traction_min, tr.min())
        traction_max = max(traction_max, tr.max())
        active = np.linalg.norm(sim.contact.normal.numpy(), axis=1) > 0.5
        if active.any():
            gap_min = min(gap_min, sim.contact.gap.numpy()[active].min())
    top, bottom = body_momentum(sim)
    p_scale = abs(p0[1])
    # acoustic estimate of the impulse: traction rho c_L v/2 on the 0.4 cm face for 0.3 us
    impulse = 7.85 * 0.58 * 0.5 * speed * 0.4 * 0.3
    assert -bottom[1] > 0.5 * impulse, "too little momentum reached the struck block"
    # measured: 6e-16 (the compatible force conserves momentum, the contact exchanges it)
    assert abs((top + bottom)[1] - p0[1]) < 1e-10 * p_scale
    assert abs((top + bottom)[0]) < 1e-10 * p_scale
    assert traction_min < -0.5 * 7.85 * 0.58 * speed * 0.5, "the contact carried no compressive traction"
    assert traction_max <= 0.0, "contact must never pull"
    assert gap_min > -0.05 * H


def test_contact_never_pulls_separating_bodies():
    """Touching blocks moving apart: no contact, each body's momentum unchanged to round-off."""
    sim = Simulation(blocks((0.0, 0.01, 0.0), (0.0, -0.005, 0.0), t_end=0.2), device="cpu")
    before = body_momentum(sim)
    sim.run()
    after = body_momentum(sim)
    assert not (np.linalg.norm(sim.contact.normal.numpy(), axis=1) > 0.5).any()
    assert np.abs(sim.contact.traction.numpy()).max() == 0.0
    for b, a in zip(before, after):
        assert np.allclose(a, b, rtol=0, atol=1e-12 * np.abs(before[0]).max())


def test_riemann_state_is_the_acoustic_jump():
    """u*, s* of the kernel's Warp functions against the closed form and the jump conditions."""
    import warp as wp

    from wsph.kernels import contact_face as k

    @wp.kernel
    def evaluate(inp: wp.array(dtype=wp.float64), out: wp.array(dtype=wp.float64)):
        out[0] = k.riemann_velocity(inp[0], inp[1], inp[2], inp[3], inp[4], inp[5])
        out[1] = k.riemann_stress(inp[0], inp[1], inp[2], inp[3], inp[4], inp[5])

    rng = np.random.default_rng(3)
    for _ in range(5):
        za, zb = rng.uniform(1, 5, 2)
        sa, sb = rng.uniform(-0.1, 0.1, 2)
        ua, ub = rng.uniform(-0.02, 0.02, 2)
        out = wp.zeros(2, dtype=wp.float64, device="cpu")
        wp.launch(evaluate, dim=1, inputs=[wp.array([za, zb, sa, sb, ua, ub], dtype=wp.float64, device="cpu"), out],
                  device="cpu")
        u, s = out.numpy()
        assert np.isclose(u, (za * ua + zb * ub + sb - sa) / (za + zb), rtol=1e-14)
        assert np.isclose(s, (zb * sa + za * sb + za * zb * (ub - ua)) / (za + zb), rtol=1e-14)
        # the jump across each side's wave (n from A to B): s* - s_A = z_A (u* - u_A),
        # s* - s_B = -z_B (u* - u_B): slowing A down compresses it
        assert np.isclose(s - sa, za * (u - ua), atol=1e-14)
        assert np.isclose(s - sb, -zb * (u - ub), atol=1e-14)


def test_contact_validation():
    top = grid_lattice([0.0, 0.0], [0.4, 0.4], H)
    bottom = grid_lattice([0.0, -0.4], [0.4, 0.0], H)
    bodies = [Body("a", top, iron(), density=7.85), Body("b", bottom, iron(), density=7.85)]
    with pytest.raises(SceneError, match=r"boundary_conditions\[1\]\.bodies"):
        Scene(name="x", geometry="planar", bodies=bodies, t_end=1.0,
              boundary_conditions=[FreeSurface(0), Contact(bodies=(0, 1))])
    with pytest.raises(SceneError, match=r"boundary_conditions\[2\]\.bodies"):
        Scene(name="x", geometry="planar", bodies=bodies, t_end=1.0,
              boundary_conditions=[FreeSurface(0), FreeSurface(1), Contact(bodies=(0, 0))])
    with pytest.raises(SceneError, match=r"boundary_conditions\[2\]\.tolerance"):
        Scene(name="x", geometry="planar", bodies=bodies, t_end=1.0,
              boundary_conditions=[FreeSurface(0), FreeSurface(1), Contact(bodies=(0, 1), tolerance=2.0)])


def test_contact_corner_keeps_its_free_side():
    """The edge particle of a pressed face carries the contact traction along n and none
    along the free side: sigma_xx = sigma_xy = 0 there, sigma_yy = s* < 0 (one condition per
    direction of the local frame), while face particles inside keep their tangential stress."""
    sim = Simulation(blocks((0.0, -0.01, 0.0), (0.0, 0.0, 0.0), t_end=0.15), device="cpu")
    sim.run()
    y = sim.stress.positions.numpy()
    sig = sim.stress.stress.numpy()
    active = np.linalg.norm(sim.contact.normal.numpy(), axis=1) > 0.5
    corner = np.linalg.norm(sim.contact.tangent.numpy(), axis=1) > 0.5
    top = np.arange(*sim.stress.ranges[0])
    face = top[y[top, 1] < y[top, 1].min() + 0.5 * H]
    edges = face[(y[face, 0] < 0.5 * H) | (y[face, 0] > 0.4 - 0.5 * H)]
    inner = np.setdiff1d(face, edges)
    assert active[face].all()
    assert corner[edges].all() and not corner[inner].any()
    tr = sim.contact.traction.numpy()
    assert np.abs(sig[edges, 0, 0]).max() < 1e-15 and np.abs(sig[edges, 0, 1]).max() < 1e-15
    assert np.allclose(sig[edges, 1, 1], tr[edges], rtol=0, atol=1e-15) and tr[edges].max() < 0.0
    assert np.abs(sig[inner, 0, 0]).min() > 1e-4


def test_contact_needs_the_partner_close_not_only_level():
    """A block passing beside another one (offset sideways by one spacing, faces level) is
    never in contact: an open gap is the distance to the partner point, not its offset along
    the normal (which is zero here)."""
    top = grid_lattice([0.4 + H, 0.0], [0.8 + H, 0.4], H)
    bottom = grid_lattice([0.0, -0.4], [0.4, 0.0], H)
    bodies = [Body("top", top, iron(), density=7.85, velocity=(0.0, -0.01, 0.0)),
              Body("bottom", bottom, iron(), density=7.85)]
    scene = Scene(name="contact_beside", geometry="planar", bodies=bodies, t_end=0.2,
                  boundary_conditions=[FreeSurface(0), FreeSurface(1), Contact(bodies=(0, 1))],
                  viscosity=TensorViscosity(0.3, 0.25), cfl=0.5, domain=((-1.0, -1.5, -1.0), (1.5, 1.5, 1.0)))
    sim = Simulation(scene, device="cpu")
    before = body_momentum(sim)
    engaged = False
    for t in np.linspace(0.02, 0.2, 10):
        sim.run(until=t)
        engaged |= bool((np.linalg.norm(sim.contact.normal.numpy(), axis=1) > 0.5).any())
    after = body_momentum(sim)
    assert not engaged
    for b, a in zip(before, after):
        assert np.allclose(a, b, rtol=0, atol=1e-12 * np.abs(before[0]).max())


def wall_block(speed, t_end):
    """The top block of :func:`blocks` moving at ``speed`` onto a rigid wall at y = 0."""
    top = grid_lattice([0.0, 0.0], [0.4, 0.4], H)
    return Scene(name="wall_block", geometry="planar", t_end=t_end,
                 bodies=[Body("top", top, iron(), density=7.85, velocity=(0.0, -speed, 0.0))],
                 boundary_conditions=[FreeSurface(0), RigidWall(axis=1, position=0.0, bodies=(0,))],
                 viscosity=TensorViscosity(0.3, 0.25), cfl=0.5, domain=((-1.0, -1.5, -1.0), (1.5, 1.5, 1.0)))


def test_rigid_wall_is_the_mirror_image_of_two_blocks_and_lets_go():
    """A block striking a rigid wall moves exactly as each of two blocks meeting head-on at the
    same speed (the contact's Riemann state against infinite impedance at rest is the symmetric
    one); the wall only pushes, nothing passes it, and the block bounces off and leaves it."""
    speed = 0.01  # cm/us
    wall = Simulation(wall_block(speed, 2.0), device="cpu")
    pair = Simulation(blocks((0.0, -speed, 0.0), (0.0, speed, 0.0), t_end=2.0), device="cpu")
    assert wall.contact.grid is None  # no other body: no partner search
    p0 = body_momentum(wall)[0][1]
    worst, traction_max, lowest, touched = 0.0, 0.0, np.inf, False
    for t in np.linspace(0.1, 2.0, 20):
        wall.run(until=t)
        pair.run(until=t)
        y = wall.stress.positions.numpy()
        # measured: 1e-17 cm while in contact, 2e-7 cm after the block leaves (the pair's
        # gap is counted between the two faces, the wall's to the wall)
        worst = max(worst, np.abs(y - pair.stress.positions.numpy()[:wall.stress.count]).max())
        traction_max = max(traction_max, wall.contact.traction.numpy().max())
        lowest = min(lowest, y[:, 1].min())
        touched |= bool((np.linalg.norm(wall.contact.normal.numpy(), axis=1) > 0.5).any())
    assert worst < 1e-5 * H
    assert touched and traction_max <= 0.0
    assert lowest > -0.05 * H
    p1 = body_momentum(wall)[0][1]
    assert p1 > 0.5 * abs(p0)  # moving away (measured 0.67 of the impact momentum)
    assert not (np.linalg.norm(wall.contact.normal.numpy(), axis=1) > 0.5).any()
    assert wall.stress.positions.numpy()[:, 1].min() > 0.0


def test_two_walls_for_two_bodies_each_let_go():
    """Two blocks side by side, each on a wall of its own (two RigidWall conditions): each
    moves as the block on a single wall and leaves it (every particle's contact state is
    reset each step, whichever wall lists its body)."""
    speed = 0.01
    single = Simulation(wall_block(speed, 2.0), device="cpu")
    single.run()
    left = grid_lattice([0.0, 0.0], [0.4, 0.4], H)
    right = grid_lattice([1.0, 0.0], [1.4, 0.4], H)
    scene = Scene(name="two_walls", geometry="planar", t_end=2.0,
                  bodies=[Body("left", left, iron(), density=7.85, velocity=(0.0, -speed, 0.0)),
                          Body("right", right, iron(), density=7.85, velocity=(0.0, -speed, 0.0))],
                  boundary_conditions=[FreeSurface(0), FreeSurface(1), RigidWall(axis=1, position=0.0, bodies=(0,)),
                                       RigidWall(axis=1, position=0.0, bodies=(1,))],
                  viscosity=TensorViscosity(0.3, 0.25), cfl=0.5, domain=((-1.0, -1.5, -1.0), (2.5, 1.5, 1.0)))
    sim = Simulation(scene, device="cpu")
    sim.run()
    p_single = body_momentum(single)[0][1]
    for p in body_momentum(sim):
        assert abs(p[1] / p_single - 1.0) < 1e-9
    assert not (np.linalg.norm(sim.contact.normal.numpy(), axis=1) > 0.5).any()
    assert sim.stress.positions.numpy()[:, 1].min() > 0.0


def test_rigid_wall_validation():
    lat = grid_lattice([0.0, 0.0], [0.4, 0.4], H)
    body = [Body("a", lat, iron(), density=7.85)]
    cases = [
        (RigidWall(axis=2), r"boundary_conditions\[1\]\.axis"),
        (RigidWall(axis=1.0), r"boundary_conditions\[1\]\.axis"),
        (RigidWall(position=float("nan")), r"boundary_conditions\[1\]\.position"),
        (RigidWall(bodies=("a",)), r"boundary_conditions\[1\]\.bodies"),
        (RigidWall(bodies=0), r"boundary_conditions\[1\]\.bodies"),
        (RigidWall(position=0.2), r"boundary_conditions\[1\]\.position"),  # through the body
        (RigidWall(bodies=(1,)), r"boundary_conditions\[1\]\.bodies"),
        (RigidWall(tolerance=1.5), r"boundary_conditions\[1\]\.tolerance"),
        (RigidWall(face_bound="fine"), r"boundary_conditions\[1\]\.face_bound"),
        (RigidWall(face_bound=None), r"boundary_conditions\[1\]\.face_bound"),
    ]
    for wall, field in cases:
        with pytest.raises(SceneError, match=field):
            Scene(name="x", geometry="planar", bodies=body, t_end=1.0, boundary_conditions=[FreeSurface(0), wall])
    with pytest.raises(SceneError, match=r"boundary_conditions\[0\]\.bodies.*FreeSurface"):
        Scene(name="x", geometry="planar", bodies=body, t_end=1.0, boundary_conditions=[RigidWall()])
    # one face bound per body: two walls of body 0 that disagree
    with pytest.raises(SceneError, match=r"boundary_conditions\[1\]\.face_bound.*boundary_conditions\[2\]"):
        Scene(name="x", geometry="planar", bodies=body, t_end=1.0,
              boundary_conditions=[FreeSurface(0), RigidWall(face_bound="lattice"), RigidWall(axis=0)])
