"""crlb.motion: the mobile bound under linear-Gaussian motion models, against independent routes.

Oracles: a Kalman filter and RTS smoother in covariance form (the causal and
full bounds of a linear-Gaussian problem are its covariances), the posterior
CRLB Riccati recursion of Tichavsky et al. for one target, dense inversion of
the assembled Fisher matrix, and crlb.mobile's INS path for the random walk.
"""

import networkx as nx
import numpy as np
import pytest

from crlb import Gaussian, mobile_bounds
from crlb.errors import InvalidParameterError
from crlb.mobile import block_tridiagonal_bounds
from crlb.motion import (
    MotionBounds,
    MotionModel,
    constant_acceleration,
    constant_velocity,
    motion_block_bounds,
    random_walk,
)

# The recursions and the oracles differ by rounding only: a few hundred eps on
# these well-conditioned problems (cond(F) < 1e6), so 1e-9 relative has a margin of 1e3.
RTOL = 1e-9


def _rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _psd(rng, n, rank=None):
    X = rng.standard_normal((n, rank or n))
    return X @ X.T


def _joint(model, N):
    """A, Q, S, J0 of all agents in agent-major order [agent 0's state, agent 1's, ...]."""
    eye = np.eye(N)
    return (
        np.kron(eye, model.A),
        np.kron(eye, model.Q),
        np.kron(eye, model.step_information),
        np.kron(eye, model.prior),
    )


def _position_map(model, N):
    """Rows of the agent-major state that hold [x_1..x_N, y_1..y_N] (the network order)."""
    s = model.state_dim
    return np.array([k * s + model.positions[a] for a in range(model.dim) for k in range(N)])


def _agent_blocks(C, model, N, which):
    comps = model.positions if which == "pos" else model.velocities
    s = model.state_dim
    return np.stack(
        [C[np.ix_([k * s + c for c in comps], [k * s + c for c in comps])] for k in range(N)]
    )


def _measurements(rng, T, N, d, *, gaps=()):
    """Linear position measurements z_t = H_t p_t + v_t, R_t diagonal; G_t = H_t^T R_t^-1 H_t."""
    Hs, Rs, G = [], [], np.zeros((T, d * N, d * N))
    for t in range(T):
        m = 0 if t in gaps else int(rng.integers(1, 2 * d * N))
        H = rng.standard_normal((m, d * N))
        R = np.diag(rng.uniform(0.5, 2.0, m))
        Hs.append(H)
        Rs.append(R)
        G[t] = H.T @ np.linalg.solve(R, H)
    return Hs, Rs, G


def _kalman_rts(model, N, Hs, Rs):
    """Filtered and smoothed covariances of the joint state (covariance form, independent)."""
    A, Q, S, J0 = _joint(model, N)
    n = A.shape[0]
    pos = _position_map(model, N)
    P = np.linalg.inv(J0)  # a proper prior: the KF needs a covariance to start from
    filt, pred = [], []
    for t, (H, R) in enumerate(zip(Hs, Rs)):
        if t:
            P = A @ P @ A.T + Q
        pred.append(P)
        Hf = np.zeros((H.shape[0], n))
        Hf[:, pos] = H
        for Hm, Rm in ((Hf, R), *_own_sensor(S)):
            if Hm.shape[0]:
                K = P @ Hm.T @ np.linalg.inv(Hm @ P @ Hm.T + Rm)
                I_KH = np.eye(n) - K @ Hm
                P = I_KH @ P @ I_KH.T + K @ Rm @ K.T  # Joseph form
        filt.append(P)
    smooth = [filt[-1]]
    for t in range(len(Hs) - 2, -1, -1):
        C = filt[t] @ A.T @ np.linalg.inv(pred[t + 1])
        smooth.insert(0, filt[t] + C @ (smooth[0] - pred[t + 1]) @ C.T)
    return filt, smooth


def _own_sensor(S):
    """S = H^T R^-1 H as a measurement (H = R^-1/2 factor of S's range, R = I)."""
    lam, V = np.linalg.eigh(S)
    keep = lam > 1e-12 * max(lam.max(), 1.0)
    H = (V[:, keep] * np.sqrt(lam[keep])).T
    return [(H, np.eye(H.shape[0]))]


@pytest.mark.parametrize(
    "make",
    [
        lambda J0: constant_velocity(0.5, 0.1, 2, prior=J0),
        lambda J0: constant_velocity(2.0, 1.0, 2, sigma_ins=0.3, prior=J0),
        lambda J0: constant_acceleration(0.1, 0.2, 2, sigma_ins=1.0, prior=J0),
    ],
    ids=["ncv", "ncv+ins", "nca+ins"],
)
def test_kalman_rts(make):
    """Causal bound = KF covariance, full bound = RTS covariance (positions and velocities)."""
    rng = np.random.default_rng(5)
    N, T = 3, 12
    s = make(None).state_dim
    model = make(_psd(rng, s) + np.eye(s))
    Hs, Rs, G = _measurements(rng, T, N, 2, gaps=(3, 4, 5))
    b = motion_block_bounds(G, model)
    assert isinstance(b, MotionBounds)
    filt, smooth = _kalman_rts(model, N, Hs, Rs)
    for t in range(T):
        for which, cov in (("pos", b.causal_cov), ("vel", b.causal_velocity_cov)):
            assert _rel(cov[t], _agent_blocks(filt[t], model, N, which)) < RTOL
        for which, cov in (("pos", b.full_cov), ("vel", b.full_velocity_cov)):
            assert _rel(cov[t], _agent_blocks(smooth[t], model, N, which)) < RTOL
    assert b.causal_localizable.all() and b.full_velocity_identifiable.all()


def test_pcrb_riccati_single_target():
    """One target: the causal bound is J_{t+1} = (Q + A J_t^-1 A^T)^-1 + H^T R^-1 H from J_0."""
    rng = np.random.default_rng(2)
    model = constant_acceleration(0.3, 0.5, 2, sigma_ins=0.8, prior=_psd(rng, 6) + np.eye(6))
    T = 30
    R_inv = np.linalg.inv(np.array([[2.0, 0.3], [0.3, 1.0]]))  # position fix, correlated axes
    G = np.broadcast_to(R_inv, (T, 2, 2))
    HRH = model.step_information.copy()
    HRH[np.ix_([0, 1], [0, 1])] += R_inv
    J = model.prior + HRH
    b = motion_block_bounds(G, model)
    for t in range(T):
        C = np.linalg.inv(J)
        assert _rel(b.causal_cov[t, 0], C[:2, :2]) < RTOL
        assert _rel(b.causal_velocity_cov[t, 0], C[2:4, 2:4]) < RTOL
        J = np.linalg.inv(model.Q + model.A @ C @ model.A.T) + HRH


def _dense_fisher(G, model, N):
    """F assembled densely in agent-major order per step, straight from the definition."""
    A, Q, S, J0 = _joint(model, N)
    W = np.linalg.inv(Q)
    T, n = G.shape[0], A.shape[0]
    pos = _position_map(model, N)
    F = np.zeros((T * n, T * n))
    for t in range(T):
        b = slice(t * n, (t + 1) * n)
        F[b, b] += S + (J0 if t == 0 else 0.0)
        F[np.ix_(t * n + pos, t * n + pos)] += G[t]
        if t + 1 < T:
            c = slice((t + 1) * n, (t + 2) * n)
            F[b, b] += A.T @ W @ A
            F[c, c] += W
            F[b, c] -= A.T @ W
            F[c, b] -= W @ A
    return F


@pytest.mark.parametrize("prior", [True, False])
def test_dense_inverse(prior):
    """Full bound = diagonal blocks of the inverse of the assembled F; causal = last block of
    the inverse of each prefix (steps 1..t with the data up to t)."""
    rng = np.random.default_rng(11)
    N, T = 4, 6
    model = constant_velocity(1.5, 0.25, 2, prior=np.eye(4) * 0.1 if prior else None)
    _, _, G = _measurements(rng, T, N, 2)
    G += np.kron(np.eye(2), np.eye(N)) * 0.5  # every position seen at every step: F invertible
    b = motion_block_bounds(G, model)
    F = _dense_fisher(G, model, N)
    n = 4 * N
    Finv = np.linalg.inv(F)
    for t in range(T):
        blk = Finv[t * n : (t + 1) * n, t * n : (t + 1) * n]
        assert _rel(b.full_cov[t], _agent_blocks(blk, model, N, "pos")) < RTOL
        assert _rel(b.full_velocity_cov[t], _agent_blocks(blk, model, N, "vel")) < RTOL
        if t == 0 and not prior:  # velocities unknown: the positions' bound is G(1)^-1
            idx = np.arange(N)[:, None] + N * np.arange(2)
            want = np.linalg.inv(G[0])[idx[:, :, None], idx[:, None, :]]
            assert _rel(b.causal_cov[0], want) < RTOL
            continue
        Ft = _dense_fisher(G[: t + 1], model, N)
        blk = np.linalg.inv(Ft)[t * n :, t * n :]
        assert _rel(b.causal_cov[t], _agent_blocks(blk, model, N, "pos")) < RTOL
        assert _rel(b.causal_velocity_cov[t], _agent_blocks(blk, model, N, "vel")) < RTOL
    if not prior:  # no velocity information at step 1 before the dynamics link it
        assert not b.causal_velocity_identifiable[0].any()
        assert np.isinf(b.causal_velocity_rmse[0]).all()
        assert b.full_velocity_identifiable.all()


def _graph(seen, shift):
    G = nx.Graph()
    G.add_node("car", pos=(shift, 0.0))
    G.add_node("bus", pos=(shift + 3.0, 4.0))
    G.add_node("a", pos=(10.0, 0.0), anchor=True)
    G.add_node("b", pos=(0.0, 10.0), anchor=True)
    G.add_edge("car", "bus")
    if seen:
        G.add_edges_from([("car", "a"), ("bus", "b"), ("car", "b")])
    return G


@pytest.mark.parametrize("sigma", [0.5, 1e-4, 1e4])
def test_random_walk_reproduces_mobile(sigma):
    """The preset gives the bound of the INS path of crlb.mobile to 1e-12 (inf where it is)."""
    graphs = [_graph(t % 4 == 1, 0.3 * t) for t in range(9)]
    noise = Gaussian(0.7)
    ref = mobile_bounds(graphs, noise, sigma_displacement=sigma)
    b = mobile_bounds(graphs, noise, motion=random_walk(sigma, 2))
    assert isinstance(b, MotionBounds) and b.full_velocity_cov is None
    for got, want in ((b.full_cov, ref.full_cov), (b.causal_cov, ref.causal_cov)):
        fin = np.isfinite(want)
        np.testing.assert_array_equal(np.isfinite(got), fin)
        assert _rel(got[fin], want[fin]) < 1e-12
    np.testing.assert_array_equal(b.causal_localizable, ref.causal_localizable)
    assert not b.causal_localizable[0].any()  # no anchor seen yet at t = 1


def test_random_walk_blocks_weak_and_strong_links():
    """The eigenvalue path (a link 1e-8 times the measurements) agrees with crlb.mobile's."""
    rng = np.random.default_rng(4)
    G = np.stack([_psd(rng, 6, rank=3) * 1e4 for _ in range(7)])
    for q in (1e-4, 1.0, 1e4):
        ref = block_tridiagonal_bounds(G, q, dim=2)
        b = motion_block_bounds(G, random_walk(q**-0.5, 2))
        for got, want in ((b.full_cov, ref.full_cov), (b.causal_cov, ref.causal_cov)):
            fin = np.isfinite(want)
            np.testing.assert_array_equal(np.isfinite(got), fin)
            if fin.any():
                assert _rel(got[fin], want[fin]) < 1e-9


def test_weak_link_ncv_against_dense():
    """NCV with a link far weaker than the ranging takes the eigenvalue path: still exact."""
    rng = np.random.default_rng(8)
    N, T = 2, 5
    model = constant_velocity(1e6, 1.0, 2, prior=np.eye(4) * 1e-3)
    G = np.stack([_psd(rng, 2 * N) * 1e3 for _ in range(T)])
    b = motion_block_bounds(G, model)
    Finv = np.linalg.inv(_dense_fisher(G, model, N))
    n = 4 * N
    for t in range(T):
        blk = Finv[t * n : (t + 1) * n, t * n : (t + 1) * n]
        assert _rel(b.full_cov[t], _agent_blocks(blk, model, N, "pos")) < RTOL


def test_unseen_agent_is_inf_not_a_number():
    """An agent never observed has no bound (inf), whatever its motion model."""
    G = np.zeros((5, 4, 4))
    G[:, [0, 2], [0, 2]] = 1.0  # agent 0 sees x and y; agent 1 nothing
    b = motion_block_bounds(G, constant_velocity(1.0, 0.1, 2))
    assert b.full_localizable[:, 0].all() and not b.full_localizable[:, 1].any()
    assert np.isinf(b.full_rmse[:, 1]).all() and np.isinf(b.causal_velocity_rmse[:, 1]).all()
    assert np.isfinite(b.full_velocity_rmse[:, 0]).all()


def test_custom_layout_and_padding():
    """A model whose state is not positions-first (and s not a multiple of d) gives the same
    bound as the same model written positions-first."""
    rng = np.random.default_rng(3)
    base = constant_velocity(1.0, 0.5, 1, prior=np.eye(2))  # [p, v]
    # state [v, p, b] with an extra random-walk bias b that no measurement sees
    A = np.zeros((3, 3))
    A[:2, :2] = base.A[::-1, ::-1]
    A[2, 2] = 1.0
    Q = np.eye(3) * 0.3
    Q[:2, :2] = base.Q[::-1, ::-1]
    P0 = np.eye(3)
    P0[:2, :2] = base.prior[::-1, ::-1]
    custom = MotionModel(A=A, Q=Q, positions=[1], velocities=[0], prior=P0)
    G = np.stack([_psd(rng, 2) for _ in range(6)])
    b, ref = motion_block_bounds(G, custom), motion_block_bounds(G, base)
    assert _rel(b.full_cov, ref.full_cov) < 1e-12
    assert _rel(b.causal_velocity_cov, ref.causal_velocity_cov) < 1e-12


def test_result_frozen_and_summaries():
    b = motion_block_bounds(
        np.ones((3, 2, 2)) + np.eye(2), constant_velocity(1.0, 1.0, 1), agents=["a", "b"]
    )
    with pytest.raises(ValueError, match="read-only"):
        b.full_cov[0, 0, 0, 0] = 1.0
    assert b.n_steps == 3 and b.at(2, "causal").agents == ("a", "b")
    d = b.to_dict()
    assert d["motion"] == "constant_velocity" and d["causal_velocity"]["mean_rmse"][0] is None
    assert len(d["full_velocity"]["rmse"]) == 3
    only = motion_block_bounds(np.ones((3, 1, 1)), random_walk(1.0, 1), smoothing=False)
    assert only.full_cov is None and only.causal_cov is not None


def test_presets_match_bar_shalom():
    dt, q = 0.1, 2.0
    m = constant_velocity(q, dt, 2)
    np.testing.assert_allclose(m.Q[0, [0, 2]], q * np.array([dt**3 / 3, dt**2 / 2]), rtol=1e-15)
    np.testing.assert_allclose(m.Q[2, 2], q * dt, rtol=1e-15)
    np.testing.assert_array_equal(m.A[:2, 2:], dt * np.eye(2))
    a = constant_acceleration(q, dt, 1)
    want = q * np.array(
        [
            [dt**5 / 20, dt**4 / 8, dt**3 / 6],
            [dt**4 / 8, dt**3 / 3, dt**2 / 2],
            [dt**3 / 6, dt**2 / 2, dt],
        ]
    )
    np.testing.assert_allclose(a.Q, want, rtol=1e-14)
    np.testing.assert_allclose(a.A, [[1, dt, dt**2 / 2], [0, 1, dt], [0, 0, 1]], rtol=1e-15)
    ins = constant_velocity(q, dt, 2, sigma_ins=0.5)
    np.testing.assert_array_equal(np.diag(ins.step_information), [0, 0, 4, 4])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"A": [[1.0, 1.0], [0.0, 1.0]], "Q": [[1.0, 0.0], [0.0, 0.0]]}, "Q must be positive"),
        ({"A": [[1.0, 1.0], [0.0, 1.0]], "Q": [[1.0, 0.5], [0.0, 1.0]]}, "Q must be symmetric"),
        ({"A": [[1.0, 1.0], [0.0, 0.0]], "Q": np.eye(2)}, "A must be invertible"),
        ({"A": [[1.0, 1.0]], "Q": np.eye(2)}, "A must be a square"),
        ({"A": np.eye(2), "Q": np.eye(3)}, r"Q must have shape \(2, 2\)"),
        ({"A": np.eye(2), "Q": [[1.0, np.nan], [np.nan, 1.0]]}, "Q must be finite"),
        ({"A": np.eye(2), "Q": np.eye(2), "positions": [2]}, "positions must be"),
        ({"A": np.eye(2), "Q": np.eye(2), "positions": [0, 0]}, "positions must be"),
        ({"A": np.eye(2), "Q": np.eye(2), "velocities": [0]}, "velocities must be"),
        ({"A": np.eye(2), "Q": np.eye(2), "prior": -np.eye(2)}, "prior must be positive semi"),
        ({"A": np.eye(2), "Q": np.eye(2), "step_information": np.eye(3)}, "step_information"),
        ({"A": "x", "Q": np.eye(2)}, "A must be a real matrix"),
    ],
)
def test_model_bad_input(kwargs, match):
    kwargs = {"positions": [0], **kwargs}
    with pytest.raises(InvalidParameterError, match=match) as exc:
        MotionModel(**kwargs)
    assert exc.value.param is not None


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: constant_velocity(0.0, 0.1), "q must be"),
        (lambda: constant_velocity(1.0, -0.1), "dt must be"),
        (lambda: constant_acceleration(1.0, 0.1, dim=4), "dim must be 1, 2 or 3"),
        (lambda: random_walk(np.inf), "sigma must be"),
        (lambda: constant_velocity(1.0, 0.1, sigma_ins=-1.0), "sigma_ins must be"),
        (
            lambda: motion_block_bounds(np.ones((2, 3, 3)), constant_velocity(1.0, 1.0, 2)),
            "not a multiple",
        ),
        (lambda: motion_block_bounds(np.ones((2, 2, 2)), "cv"), "motion must be"),
        (
            lambda: motion_block_bounds(-np.ones((2, 1, 1)), random_walk(1.0, 1)),
            "not positive semidefinite",
        ),
    ],
)
def test_bad_input(call, match):
    with pytest.raises(InvalidParameterError, match=match):
        call()


def test_mobile_bounds_motion_argument_errors():
    graphs = [_graph(True, 0.0), _graph(True, 0.1)]
    with pytest.raises(InvalidParameterError, match="not both") as exc:
        mobile_bounds(graphs, Gaussian(1.0), motion=random_walk(1.0), sigma_displacement=1.0)
    assert exc.value.param == "motion"
    with pytest.raises(InvalidParameterError, match="network is 2-D"):
        mobile_bounds(graphs, Gaussian(1.0), motion=constant_velocity(1.0, 0.1, dim=3))


def test_cli_mobile_motion(tmp_path, capsys):
    """``crlb mobile FILE --motion cv --q Q --dt DT`` gives the library's bound."""
    import json

    from crlb.mobile_files import write_mobile
    from crlb.noise import paper_mixture
    from tests.cli import run

    graphs = [_graph(True, 0.3 * t) for t in range(4)]
    path = tmp_path / "road.json"
    write_mobile(path, graphs, sigma_ins=1.0, dt=0.1)
    flags = ["--motion", "cv", "--q", "2", "--dt", "0.1", "--sigma-ins", "0.5"]
    code, out, _ = run(
        capsys, "mobile", str(path), *flags, "--json", "--sigma", "0.7", "--alpha", "0.8"
    )
    assert code == 0, out
    data = json.loads(out)
    noise = paper_mixture(0.8, 0.7, tau=5.0)  # what the flags build
    want = mobile_bounds(graphs, noise, motion=constant_velocity(2.0, 0.1, sigma_ins=0.5))
    np.testing.assert_allclose(data["full"]["rmse"], want.full_rmse, rtol=1e-12)
    assert data["motion"] == "constant_velocity" and len(data["causal_velocity"]["rmse"]) == 4
    code, _, err = run(capsys, "mobile", str(path), "--motion", "ca", "--dt", "0.1")
    assert code == 1 and "--q" in err


@pytest.mark.parametrize("order", [2, 3])
def test_units_do_not_matter(order):
    """NCV / NCA at dt = 1 ms: the same bound in seconds and in milliseconds (Q spans 14
    orders of magnitude in seconds; the balanced units make that harmless)."""
    rng = np.random.default_rng(9)
    make = constant_velocity if order == 2 else constant_acceleration
    q, dt = 3.0, 1e-3  # [m^2/s^3] or [m^2/s^5], [s]
    G = np.stack([_psd(rng, 4) for _ in range(40)])
    b_s = motion_block_bounds(G, make(q, dt, 2, sigma_ins=0.2))
    # time in ms: q [m^2/ms^(2 order - 1)], velocity in m/ms (sigma_ins 0.2 m/s = 2e-4 m/ms)
    b_ms = motion_block_bounds(G, make(q * 1e-3 ** (2 * order - 1), 1.0, 2, sigma_ins=2e-4))
    assert _rel(b_s.full_cov, b_ms.full_cov) < RTOL
    assert _rel(b_s.causal_cov, b_ms.causal_cov) < RTOL
    assert _rel(b_s.full_velocity_cov, b_ms.full_velocity_cov * 1e6) < RTOL  # (m/ms)^2 -> (m/s)^2


def test_weak_link_path_refuses_information_with_a_negative_diagonal():
    """The eigenvalue path of a link (weak Q against M) must not read a negative row as "unseen"."""
    from crlb._motion_recursion import Link
    from crlb.errors import InvalidParameterError

    link = Link(np.eye(2), np.eye(2), 1)
    M = np.diag([4.0, -1.0])
    with pytest.raises(InvalidParameterError, match="step t = 3 is not positive semidefinite"):
        link.through_eigen(M, 3)
    P = link.through_eigen(np.diag([4.0, 0.0]), 3)  # a zero row stays exactly zero
    np.testing.assert_allclose(P, np.diag([4.0 / 5.0, 0.0]), rtol=1e-15)
