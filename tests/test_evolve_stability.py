"""Linear stability about stationary states (tether.evolve.stability, tether stability)."""
import subprocess
import sys

import h5py
import numpy as np
import pytest

from tether.analysis.measure import measure, profile_from_state
from tether.cli.main import main
from tether.evolve import mechanics, spectral
from tether.evolve import stability as sb
from tether.evolve.frame import Frame
from tether.evolve.initial import prolate_grid
from tether.steady.files import write_state
from tether.steady.solve import solve_state
from tether.steady.state import SteadySettings


def sphere_exact(l):
    """Relaxation rates of the axisymmetric shape modes P_l of a sphere (equal
    viscosities, zero tension, units kappa / eta R0^3)."""
    l = np.asarray(l, dtype=float)
    return (l + 2) * (l - 1) * (l * (l + 1)) ** 2 / ((2 * l + 1) * (2 * l * l + 2 * l - 1))


@pytest.fixture(scope="module")
def pear(tmp_path_factory):
    """A stationary state at (Delta, Bo) = (0.93, 20) written by the stationary solver."""
    settings = SteadySettings()
    state = solve_state(0.93, 20.0, settings=settings)
    path = tmp_path_factory.mktemp("stab") / "pear.h5"
    write_state(path, state, measure(profile_from_state(state)), settings)
    return path


def test_sphere_shape_modes_have_the_exact_rates():
    B = spectral.basis(32)
    lin = sb.linearise(B, np.sin(B.theta), -np.cos(B.theta), 0.0, tension_gauge="mean")
    sh = sb.shape_spectrum(lin, 10)
    l = np.arange(2, 8)
    rates = sb.sphere_rates(sh["eigenvalues"], len(l))
    assert np.max(np.abs(rates / sphere_exact(l) - 1.0)) < 1e-7
    # the eigenvector of the slowest mode is P_2(cos theta) (normal displacement)
    v = sh["eigenvectors"][:, np.argmin(np.abs(sh["eigenvalues"] + sphere_exact(2)))].real
    p2 = 1.5 * np.cos(B.theta) ** 2 - 0.5
    assert abs(v @ p2) / (np.linalg.norm(v) * np.linalg.norm(p2)) > 1 - 1e-8
    # volume and area functionals coincide on a sphere: two constraints, not three
    assert sh["rank"] == 2


def test_translation_mode_is_neutral_and_is_the_shift():
    B = spectral.basis(32)
    lin = sb.linearise(B, np.sin(B.theta), -np.cos(B.theta), 0.0, tension_gauge="mean")
    sh = sb.shape_spectrum(lin, 4)
    tr = sh["translation"]
    assert abs(tr["eigenvalue"]) < 1e-4 and tr["overlap"] > 1 - 1e-8
    # re-centred: the neutral modes (translation; volume = area on a sphere) are at 0
    assert len(sh["neutral"]) == 2 and max(abs(x) for x in sh["neutral"]) < 1e-10


def test_exact_jacobian_matches_differences_of_the_velocity():
    """J v against central differences of the time stepper's velocity along a smooth
    normal and a smooth tangential direction; the frozen-kernel W misses the kernel's
    geometric derivative, so it fails the same comparison."""
    N, bond = 64, 20.0
    r, z = prolate_grid(0.93, N)
    B = spectral.basis(N)
    lin = sb.linearise(B, r, z, bond, full=True)
    X0 = lin.X
    t = lin.terms
    th = np.tile(B.theta, 2)
    directions = (np.concatenate([t["n_r"], t["n_z"]]) * np.cos(3 * th),
                  np.concatenate([t["t_r"], t["t_z"]]) * np.sin(2 * th))
    for v in directions:
        e = 1e-5
        cd = (Frame(B, (X0 + e * v)[:N], (X0 + e * v)[N:], bond, 0.0).u
              - Frame(B, (X0 - e * v)[:N], (X0 - e * v)[N:], bond, 0.0).u) / (2 * e)
        scale = np.max(np.abs(cd))
        assert np.max(np.abs(lin.J @ v - cd)) < 1e-4 * scale
        assert np.max(np.abs(lin.W @ v - cd)) > 1e-2 * scale
    # the normal-gauge operator is the normal part of J on normal displacements (plus the
    # co-moving advection term, here not small: the prolate shape is not stationary)
    zeta = np.cos(3 * B.theta)
    Nm = sb.normal_matrix(t["n_r"], t["n_z"])
    e = 1e-5

    def sigma(X):
        fr = Frame(B, X[:N], X[N:], bond, 0.0)
        u = fr.u.copy()
        u[N:] -= lin.U
        nr, nz = fr.terms0["n_r"], fr.terms0["n_z"]
        return (u[:N] * nr + u[N:] * nz) / (t["n_r"] * nr + t["n_z"] * nz)
    cd = (sigma(X0 + e * Nm @ zeta) - sigma(X0 - e * Nm @ zeta)) / (2 * e)
    assert np.max(np.abs(lin.L @ zeta - cd)) < 1e-4 * np.max(np.abs(cd))


def test_shape_derivatives_of_divergence_and_normal():
    N = 48
    r, z = prolate_grid(0.5, N)
    B = spectral.basis(N)
    rng = np.random.default_rng(3)
    u = np.concatenate([np.sin(B.theta) * (1 + np.cos(B.theta)), np.cos(2 * B.theta)])
    v = np.concatenate([np.sin(2 * B.theta), 0.3 * np.cos(B.theta)]) * (1 + 0.1 * rng.random())
    X = np.concatenate([r, z])
    e = 1e-6

    def div(X):
        terms = mechanics.shape_terms(B, X[:N], X[N:], np.zeros(N), 0.0, 0.0)
        return mechanics.divergence_operator(B, X[:N], terms) @ u

    def normal(X):
        terms = mechanics.shape_terms(B, X[:N], X[N:], np.zeros(N), 0.0, 0.0)
        return np.concatenate([terms["n_r"], terms["n_z"]])
    cd = (div(X + e * v) - div(X - e * v)) / (2 * e)
    assert np.max(np.abs(sb.divergence_shape_derivative(B, r, z, u) @ v - cd)) \
        < 1e-6 * np.max(np.abs(cd))
    dnr, dnz = sb.normal_derivative(B, r, z)
    cd = (normal(X + e * v) - normal(X - e * v)) / (2 * e)
    assert np.max(np.abs(np.concatenate([dnr @ v, dnz @ v]) - cd)) < 1e-6 * np.max(np.abs(cd))


def test_pear_is_stable_with_converged_leading_eigenvalues(pear):
    # in the centroid pressure gauge; the slowest eigenvalue depends on the gauge (the next
    # ones do not: below), docs/stability.md "The pressure gauge"
    a = sb.stationary_stability(pear, 64, count=4, gauge="normal", pressure="none")
    b = sb.stationary_stability(pear, 96, count=4, gauge="normal", pressure="none")
    la, lb = a["shape"]["eigenvalues"], b["shape"]["eigenvalues"]
    assert np.all(la.real < 0) and np.all(lb.real < 0)
    # measured: the slowest mode -0.15986 (N = 64), -0.15918 (96); the next three agree
    # to 2e-5 relative
    assert abs(la[0] - lb[0]) < 1e-2 * abs(lb[0])
    assert np.max(np.abs(la[1:] - lb[1:]) / np.abs(lb[1:])) < 1e-4
    # the raw operator's translation eigenvalue sits in a cluster of three neutral modes
    # (translation, volume, area) that the difference error of K splits by ~1e-2 here
    tr = b["shape"]["translation"]
    assert abs(tr["eigenvalue"]) < 2e-2 and tr["overlap"] > 0.999
    # re-centred (Pi L), the three neutral modes are at 0 (measured: 2e-12, 4e-9, 4e-6),
    # their eigenvectors lie in the constraint directions, the physical ones do not
    sh = b["shape"]
    assert len(sh["neutral"]) == 3 and max(abs(x) for x in sh["neutral"]) < 1e-4
    assert min(sh["neutral_content"]) > 0.1 and sh["physical_content"] < 1e-2
    # the remeshing gauge gives the same shape spectrum
    c = sb.stationary_stability(pear, 64, count=4, gauge="remeshed", pressure="none")
    assert abs(c["shape"]["eigenvalues"][0] - la[0]) < 1e-3 * abs(la[0])
    # the rear-pole gauge of tether stability: stable too, with the same eigenvalues after
    # the slowest (measured: -0.5592 for the slowest, the next three to 4e-6 relative)
    d = sb.stationary_stability(pear, 64, count=4, gauge="normal")
    ld = d["shape"]["eigenvalues"]
    assert d["pressure"] == "rear" and np.all(ld.real < 0)
    assert np.max(np.abs(ld[1:] - la[1:]) / np.abs(la[1:])) < 1e-4


def test_cli_writes_the_spectrum_into_the_state(pear, tmp_path):
    path = tmp_path / "pear.h5"
    path.write_bytes(pear.read_bytes())
    with h5py.File(path, "r") as f:
        before = {k: f.attrs[k] for k in f.attrs}
        groups = set(f)
    assert main(["stability", "--state", str(path), "--grid", "48", "64", "--count", "3",
                 "--gauge", "remeshed", "--quiet"]) == 0
    with h5py.File(path, "r") as f:
        assert {k: f.attrs[k] for k in f.attrs}.keys() == before.keys()
        assert set(f) == groups | {"stability"}
        for N in (48, 64):
            g = f[f"stability/N{N}"]
            lam = g["eigenvalues"][()]
            assert lam.shape == (3, 2) and np.all(np.diff(lam[:, 0]) <= 0)
            assert g["eigenvectors_re"].shape == (N, 3)
            assert g.attrs["stable"] and g.attrs["relaxation_time"] == -1.0 / lam[0, 0]
            assert g.attrs["translation_overlap"] > 0.99 and g.attrs["gauge"] == "remeshed"
            assert g.attrs["pressure_gauge"] == "rear"
    # --pressure-gauge is recorded; with it the slowest eigenvalue moves, the rest not
    assert main(["stability", "--state", str(path), "--grid", "64", "--count", "3",
                 "--pressure-gauge", "none", "--quiet"]) == 0
    with h5py.File(path, "r") as f:
        g = f["stability/N64"]
        assert g.attrs["pressure_gauge"] == "none" and g.attrs["gauge"] == "normal"
    assert not list(tmp_path.glob("*.tmp-*"))


def test_cli_bad_input_names_the_parameter(pear, tmp_path):
    evolve_like = tmp_path / "evolve.h5"
    with h5py.File(evolve_like, "w") as f:
        f.attrs["format"] = "tether-evolve-1"
    cases = ((["--state", str(tmp_path / "missing.h5")], "--state"),
             (["--state", str(evolve_like)], "--state"),
             (["--state", str(pear), "--grid", "30"], "--grid"),
             (["--state", str(pear), "--grid", "100"], "--grid"),
             (["--state", str(pear), "--count", "0"], "--count"),
             (["--state", str(pear), "--gauge", "tangential"], "--gauge"))
    for args, word in cases:
        size = pear.stat().st_size
        proc = subprocess.run([sys.executable, "-m", "tether.cli", "stability", *args],
                              capture_output=True, text=True)
        assert proc.returncode == 2, proc.stderr
        assert word in proc.stderr and "Traceback" not in proc.stderr
        assert pear.stat().st_size == size
        with h5py.File(pear, "r") as f:
            assert "stability" not in f
