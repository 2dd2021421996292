"""The verdict on a stationary state's spectra across grids (tether.analysis.spectra)."""
import numpy as np

from tether.analysis.spectra import (eigen_sensitivity, grid_verdict, high_share,
                                     spectrum_summary, state_rows)


def row(N, lead, slow, unstable=1, comoving=1e-6, delta=0.97, bo=490.0):
    return dict(delta=delta, bo=bo, N=N, leading=[lead, 0.0], slowest_decaying=[slow, 0.0],
                unstable=unstable, comoving=comoving)


def test_rows_are_finest_first_and_of_one_state():
    spectra = dict(rows=[row(512, 1, -1), row(1024, 1, -1), row(768, 1, -1),
                         row(2048, 1, -1, delta=0.93)])
    assert [r["N"] for r in state_rows(spectra, 0.97, 490.0)] == [1024, 768, 512]
    assert state_rows(spectra, 0.5, 490.0) == []


def test_the_two_finest_fixed_point_grids_are_compared():
    # the finest grid is not a fixed point of its equations: it is skipped
    rows = [row(2048, 50.0, -9.0, comoving=5e-3), row(1760, 26.0, -0.33),
            row(1408, 26.9, -0.326), row(1024, 0.002, -21.6)]
    verdict, compared = grid_verdict(rows)
    assert verdict == "converged"
    assert [r["N"] for r in compared] == [1760, 1408]


def test_disagreement_in_any_of_the_three_is_not_converged():
    base = row(1408, 26.9, -0.326)
    for other in (row(1760, 26.9, -0.5),                 # slowest decaying off by 35 %
                  row(1760, 20.0, -0.326),               # leading off by 26 %
                  row(1760, 26.9, -0.326, unstable=2)):  # one more unstable eigenvalue
        assert grid_verdict([other, base])[0] == "not converged"
    # 9 % apart is agreement at the default 10 %, not at 5 %
    near = row(1760, 26.9 * 1.09, -0.326)
    assert grid_verdict([near, base])[0] == "converged"
    assert grid_verdict([near, base], agreement=0.05)[0] == "not converged"


def test_fewer_than_two_fixed_point_grids():
    assert grid_verdict([])[0] == "not computed"
    rows = [row(1408, 26.9, -0.326, comoving=2.5e-4), row(1024, 0.002, -21.6, comoving=6.8e-3)]
    verdict, compared = grid_verdict(rows)
    assert verdict == "one grid" and [r["N"] for r in compared] == [1408]


def test_summary_gives_the_relaxation_time_of_the_compared_grids():
    spectra = dict(rows=[row(280, 24.6, -0.1131), row(560, 23.9, -0.0837)])
    s = spectrum_summary(spectra, 0.97, 490.0)
    assert s["compared"] == [560, 280]
    assert abs(s["relaxation_time"][0] - 1 / 0.0837) < 1e-12
    assert s["verdict"] == "not converged"     # -0.0837 against -0.1131: 26 % apart


def test_mode_extent_of_a_smooth_bump_and_of_a_grid_oscillation():
    import numpy as np

    from tether.analysis.spectra import mode_extent
    theta = np.linspace(0.0, np.pi, 401)
    r, z = np.sin(theta), -np.cos(theta)            # unit circle: arclength = theta
    width = 0.2
    bump = np.exp(-0.5 * ((np.pi - theta) / width) ** 2)   # peaked at the rear pole
    half_width, high = mode_extent(r, z, bump)
    # |zeta| >= max / 2 up to width * sqrt(2 ln 2) from the peak, to one node spacing
    assert abs(half_width - width * np.sqrt(2 * np.log(2))) <= np.pi / 400
    assert high < 1e-8
    # the same bump on twice the nodes has the same width
    theta2 = np.linspace(0.0, np.pi, 801)
    hw2, _ = mode_extent(np.sin(theta2), -np.cos(theta2),
                         np.exp(-0.5 * ((np.pi - theta2) / width) ** 2))
    assert abs(hw2 - half_width) <= np.pi / 400
    # a node-to-node oscillation is all in the upper half of the spectrum
    _, high = mode_extent(r, z, (-1.0) ** np.arange(401) * bump)
    assert high > 0.95


def test_high_share_of_a_node_to_node_oscillation_and_of_a_smooth_function():
    n = 200
    j = np.arange(n)
    assert high_share((-1.0) ** j) > 0.99
    assert high_share((-1.0) ** j * np.exp(-((j - 180) / 6.0) ** 2)) > 0.99   # localised
    assert high_share(np.cos(np.pi * (j + 0.5) * 3 / n)) < 1e-20                # DCT mode 3
    assert high_share(np.exp(-((j - 100) / 30.0) ** 2)) < 1e-12


def test_eigen_sensitivity_of_a_non_normal_matrix():
    # [[a, c], [0, b]]: for lam = a, v = (1, 0) and w ~ (1, c / (a - b)), so the condition
    # is sqrt(1 + (c / (a - b))^2); a normal matrix has condition 1
    a, b, c = 3.0, 1.0, 40.0
    lam, V, Wl, cond = eigen_sensitivity(np.array([[a, c], [0.0, b]]), 2)
    assert np.allclose(lam.real, [a, b])
    assert np.allclose(cond, np.hypot(1.0, c / (a - b)), rtol=1e-12)
    A = np.array([[a, c], [0.0, b]])
    for k in range(2):
        assert np.allclose(A @ V[:, k], lam[k] * V[:, k])
        assert np.allclose(Wl[:, k].conj() @ A, lam[k] * Wl[:, k].conj())
    rng = np.random.default_rng(1)
    S = rng.standard_normal((6, 6))
    _, _, _, cond = eigen_sensitivity(S + S.T, 3)
    assert np.allclose(cond, 1.0, rtol=1e-10)
    # the predicted shift (w^H E v) / (w^H v) for a small E
    E = 1e-7 * rng.standard_normal((2, 2))
    lam2 = eigen_sensitivity(A + E, 1)[0][0]
    _, V, Wl, _ = eigen_sensitivity(A, 1)
    shift = (Wl[:, 0].conj() @ E @ V[:, 0]) / (Wl[:, 0].conj() @ V[:, 0])
    assert abs((lam2 - a) - shift) < 1e-3 * abs(shift)
