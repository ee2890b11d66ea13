"""The critical delay under dispersion of the airfoil's parameters (issue 14)."""
import os
import signal
import threading
import time

import numpy as np
import pytest
from airfoil_delay import (
    AirfoilParameters,
    ParameterSamples,
    delay_margin_exact,
    design_lqr,
    dispersion,
    paper,
    sample_delay_margins,
    sample_parameters,
    sobol_indices,
    state_space,
    summarize_delay_margins,
)
from airfoil_delay import dispersion
from airfoil_delay.system import DelaySystem

SEVEN = {f: ("uniform", 0.05) for f in ("k_h", "k_alpha", "m", "I_cg", "x_cg", "c_h", "c_alpha")}


def test_samples_are_the_same_whatever_n_and_chunking():
    a = sample_delay_margins(30.0, 1, SEVEN, 5000, seed=3, chunk=4096)
    b = sample_delay_margins(30.0, 1, SEVEN, 9000, seed=3, chunk=65536)
    assert a.n == 5000 and a.tau_c.shape == (5000,)
    np.testing.assert_array_equal(a.tau_c, b.tau_c[:5000])
    for f in SEVEN:
        np.testing.assert_array_equal(a.samples[f], b.samples[f][:5000])
    c = sample_delay_margins(30.0, 1, SEVEN, 5000, seed=4)
    assert not np.array_equal(a.tau_c, c.tau_c)
    assert abs(a.samples["k_h"] / 2844.4 - 1).max() <= 0.05


def test_each_sample_is_the_margin_of_its_airfoil():
    """An independent loop: each sampled airfoil built on its own, the nominal gain, the
    exact margin -- the same numbers as the batched study."""
    s = sample_delay_margins(30.0, 1, SEVEN, 40, seed=1)
    G = design_lqr(30.0).G
    for k in range(40):
        p = AirfoilParameters(**{f: float(v[k]) for f, v in s.samples.items()})
        m = delay_margin_exact(*DelaySystem.closed_loop(*state_space(30.0, p), G))
        assert s.tau_c[k] == pytest.approx(m.tau_c, rel=1e-12) and s.omega_c[k] == pytest.approx(m.omega_c, rel=1e-12)
    # every Table 1 field at once (geometry and air included), and a given sample with a normal draw
    every = {f: ("uniform", 0.03) for f in ("s_p", "a_bar", "b", "rho_a", "k_h", "k_alpha", "m", "I_cg", "x_cg",
                                            "c_h", "c_alpha")}
    s_all = sample_delay_margins(30.0, 1, every, 12, seed=2)
    for k in range(12):
        p = AirfoilParameters(**{f: float(v[k]) for f, v in s_all.samples.items()})
        m = delay_margin_exact(*DelaySystem.closed_loop(*state_space(30.0, p), G))
        assert s_all.tau_c[k] == pytest.approx(m.tau_c, rel=1e-12)
    given = np.linspace(2700.0, 3000.0, 12)
    mixed = sample_delay_margins(30.0, 1, {"k_h": ("samples", given), "m": ("normal", 0.01)}, 12)
    np.testing.assert_array_equal(mixed.samples["k_h"], given)
    # several speeds: one row each, the controller designed at each
    many = sample_delay_margins([25.0, 30.0], 1, SEVEN, 40, seed=1)
    assert many.tau_c.shape == (2, 40)
    np.testing.assert_array_equal(many.tau_c[1], s.tau_c)


def test_unstable_samples_are_reported_not_dropped():
    s = sample_delay_margins(30.0, np.zeros((2, 4)), {"k_h": ("uniform", 0.01)}, 10)  # no control at 30 m/s
    assert s.n == 10 and np.all(s.unstable) and np.all(s.tau_c == 0) and np.all(np.isnan(s.omega_c))
    p, low, high = s.probability_of_flutter([0.0, 0.01])
    assert np.all(p == 1.0)


def test_statistics_a_designer_reads():
    s = sample_delay_margins(30.0, 1, SEVEN, 4000, seed=2)
    tau = np.linspace(0.02, 0.036, 9)
    p, low, high = s.probability_of_flutter(tau, confidence=0.95)
    assert np.all(np.diff(p) >= 0) and np.all((low <= p) & (p <= high))
    assert high[0] - p[0] == pytest.approx(np.sqrt(np.log(2 / 0.05) / 8000), rel=1e-12)
    q = s.quantiles([0.05, 0.5, 0.95])
    assert q[0] < q[1] < q[2] and abs(q[1] - 0.02797) < 5e-4
    sizes, mean, se = s.convergence()
    assert sizes[-1] == 4000 and mean[-1] == pytest.approx(s.tau_c.mean()) and se[-1] < se[0]


def test_sobol_indices():
    si = sobol_indices(30.0, 1, SEVEN, n_base=256, seed=0)
    assert si.n == 256 * 9 and si.names == tuple(f for f in ("m", "k_alpha", "k_h", "c_alpha", "c_h", "I_cg", "x_cg"))
    assert np.all(si.ST >= -0.05) and si.ST.sum() == pytest.approx(1.0, abs=0.15)
    assert si.names[int(np.argmax(si.ST))] == "x_cg"  # the centre of mass drives tau_c
    assert np.all(np.isfinite(si.S1_conf)) and np.all(si.ST_conf > 0)
    again = sobol_indices(30.0, 1, SEVEN, n_base=256, seed=0)  # the bootstrap too is seeded (seed 0 included)
    np.testing.assert_array_equal(again.S1_conf, si.S1_conf)
    np.testing.assert_array_equal(again.ST_conf, si.ST_conf)
    with pytest.raises(ValueError, match="power of 2"):
        sobol_indices(30.0, 1, SEVEN, n_base=100)


@pytest.mark.parametrize("kwargs, match", [
    (dict(spread={"kh": ("uniform", 0.05)}), "no field 'kh'"),
    (dict(spread={"k_h": ("uniform", -0.05)}), "k_h"),
    (dict(spread={"k_h": ("triangular", 0.05)}), "distribution must be one of"),
    (dict(spread={"k_h": ("uniform", 1.5)}), "non-physical"),
    (dict(spread={"m": ("normal", 0.2)}), "non-physical: it reaches -0.4"),
    (dict(spread={"k_h": ("samples", [1.0, 2.0])}), "n = 10"),
    (dict(spread={"k_h": 0.05}), "pair"),
    (dict(spread={}), "non-empty"),
    (dict(n=0), "n must be"),
    (dict(V=0.0), "V must be"),
    (dict(controller=np.zeros((2, 6))), "controller"),
    (dict(controller=7), "controller"),
])
def test_bad_input_names_the_argument_before_anything_runs(kwargs, match, monkeypatch):
    def never(*args, **kw):
        raise AssertionError("nothing may run on bad input")

    monkeypatch.setattr(dispersion, "_chunk", never)
    args = dict(V=30.0, controller=1, spread={"k_h": ("uniform", 0.05)}, n=10)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        sample_delay_margins(args.pop("V"), args.pop("controller"), args.pop("spread"), args.pop("n"), **args)


def test_parameter_samples_match_single_airfoils():
    s = sample_parameters({"m": ("normal", 0.02), "x_cg": ("uniform", 0.05)}, 7, seed=5)
    air = ParameterSamples(**s)
    A, _ = state_space(30.0, air)
    for k in range(7):
        assert np.array_equal(A[k], state_space(30.0, air[k])[0])
    with pytest.raises(ValueError, match="one speed"):
        state_space([20.0, 30.0], air)


@pytest.fixture(scope="module")
def cluster_client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_a_two_worker_cluster_gives_the_same_numbers(cluster_client):
    here = sample_delay_margins([25.0, 30.0], 1, SEVEN, 12000, seed=7, chunk=4096)
    there = sample_delay_margins([25.0, 30.0], 1, SEVEN, 12000, seed=7, chunk=4096, client=cluster_client)
    np.testing.assert_array_equal(there.tau_c, here.tau_c)
    np.testing.assert_array_equal(there.omega_c, here.omega_c)
    for f in SEVEN:
        np.testing.assert_array_equal(there.samples[f], here.samples[f])


def test_a_killed_worker_changes_nothing(cluster_client):
    reference = sample_delay_margins(30.0, 1, SEVEN, 40000, seed=8)
    pid = next(iter(cluster_client.run(os.getpid).values()))
    killed = []

    def kill():
        time.sleep(0.4)
        os.kill(pid, signal.SIGKILL)
        killed.append(time.monotonic())

    thread = threading.Thread(target=kill)
    thread.start()
    result = sample_delay_margins(30.0, 1, SEVEN, 40000, seed=8, chunk=4096, client=cluster_client)
    done = time.monotonic()
    thread.join()
    assert killed and killed[0] < done, "the worker was killed while the study ran"
    assert result.n == 40000
    np.testing.assert_array_equal(result.tau_c, reference.tau_c)
    cluster_client.wait_for_workers(2, timeout=60)


def test_a_cluster_left_without_workers_stops_the_run_with_an_error(monkeypatch):
    """Issue 20: every worker gone, the run waited in f.result() for ever; now it says so."""
    distributed = pytest.importorskip("distributed")
    monkeypatch.setattr(dispersion, "NO_WORKER_GRACE", 3.0)
    monkeypatch.setattr(dispersion, "POLL", 0.5)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        threading.Timer(0.5, lambda: cluster.scale(0)).start()
        start = time.monotonic()
        with pytest.raises(RuntimeError, match="no worker for 3 s"):
            sample_delay_margins(30.0, 1, SEVEN, 200000, seed=9, chunk=4096, client=client)
        assert time.monotonic() - start < 60


def test_a_notebook_run_on_a_local_cluster_gives_the_paper_numbers():
    small = dict(n=3000, n_speeds=300, n_sobol=64, V_step=35)
    here = paper.run("ext_dispersion_lqr", **small).data
    there = paper.run("ext_dispersion_lqr", scheduler="local:2", **small).data
    np.testing.assert_array_equal(there.at.tau_c, here.at.tau_c)
    np.testing.assert_array_equal(there.over.tau_c, here.over.tau_c)


# --- reduced on the workers (issue 24): counts, moments and a quantile sketch -------------------

WIDE = {"k_h": ("uniform", 0.3), "k_alpha": ("uniform", 0.3), "m": ("normal", 0.05)}


@pytest.mark.parametrize("V", [30.0, [30.0, 50.0]])
def test_the_summary_is_the_samples_reduced(V):
    """Exact flutter counts, moments to rounding and every quantile within the sketch's relative
    accuracy of the sample of its rank; and any chunking gives the same counts."""
    tau = np.array([0.0, 0.015, 0.025, 0.028, 0.03, 1.0])
    full = sample_delay_margins(V, 1, WIDE, 5000, seed=3, progress=False)
    s = summarize_delay_margins(V, 1, WIDE, 5000, seed=3, chunk=4096, tau=tau, progress=False)
    t = full.tau_c
    np.testing.assert_array_equal(s.flutter, (t[..., :, None] <= tau).sum(axis=-2))
    np.testing.assert_allclose(s.mean, t.mean(axis=-1), rtol=1e-12)
    np.testing.assert_allclose(s.variance, t.var(axis=-1, ddof=1), rtol=1e-9)
    np.testing.assert_array_equal(s.unstable, (t == 0).sum(axis=-1))
    q = np.linspace(0.0, 1.0, 41)
    exact = np.moveaxis(np.quantile(t, q, axis=-1, method="lower"), 0, -1)
    got = s.quantiles(q)
    assert got.shape == exact.shape
    rel = np.abs(got / exact - 1.0)
    assert rel.max() <= dispersion.SKETCH_ACCURACY * (1 + 1e-9), rel.max()
    assert (np.abs(got * (1 + 3 * dispersion.SKETCH_ACCURACY) / exact - 1) > dispersion.SKETCH_ACCURACY).all()
    other = summarize_delay_margins(V, 1, WIDE, 5000, seed=3, chunk=65536, tau=tau, progress=False)
    np.testing.assert_array_equal(other.counts, s.counts)
    np.testing.assert_array_equal(other.flutter, s.flutter)
    p, low, high = s.probability_of_flutter()
    np.testing.assert_array_equal(p, full.probability_of_flutter(tau)[0])


def test_a_hundred_million_cases_keep_the_client_memory_bounded(monkeypatch):
    """The client's memory does not grow with n: 10^8 cases (the airfoil model replaced by a cheap
    stand-in that draws tau_c from the blocks' seeds, so that the test is quick) peak at a few tens
    of MB on the client, as 10^7 do; the gathered API refuses them, naming the reduced one."""
    import tracemalloc

    def fake(blocks, n, seed, spec, nominal, V, gains):
        m = min((blocks[-1] + 1) * dispersion.BLOCK, n) - blocks[0] * dispersion.BLOCK
        rng = np.random.default_rng([seed, blocks[0]])
        return 0.028 * (1 + 0.05 * rng.standard_normal((len(V), m))), None

    monkeypatch.setattr(dispersion, "_chunk", fake)
    peaks = {}
    for n in (10**7, 10**8):
        tracemalloc.start()
        s = summarize_delay_margins(30.0, 1, SEVEN, n, chunk=2**21, tau=[0.028], progress=False)
        peaks[n] = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        assert s.n == n and s.finite == n and s.flutter[0] == pytest.approx(n / 2, rel=1e-2)
    assert peaks[10**8] < 1.2 * peaks[10**7] + 1e6, peaks  # independent of n
    assert peaks[10**8] < 2e8, peaks  # far below the 1 GB of the issue
    with pytest.raises(ValueError, match="summarize_delay_margins"):
        sample_delay_margins(30.0, 1, SEVEN, 10**8)


def test_a_cluster_gives_the_same_summary(cluster_client):
    here = summarize_delay_margins([25.0, 30.0], 1, SEVEN, 12000, seed=7, chunk=4096, tau=[0.02], progress=False)
    there = summarize_delay_margins([25.0, 30.0], 1, SEVEN, 12000, seed=7, chunk=4096, tau=[0.02], progress=False,
                                    client=cluster_client)
    np.testing.assert_array_equal(there.counts, here.counts)
    np.testing.assert_array_equal(there.mean, here.mean)  # merged in task order: the same rounding


@pytest.mark.parametrize("kwargs, match", [
    (dict(tau=[-0.01]), "tau"),
    (dict(spread={"k_h": ("samples", np.ones(10))}), "sample_delay_margins"),
    (dict(n=10**13), "n must be"),
    (dict(client=object()), "client"),
])
def test_the_summary_refuses_bad_input(kwargs, match):
    args = dict(V=30.0, controller=1, spread={"k_h": ("uniform", 0.05)}, n=10)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        summarize_delay_margins(args.pop("V"), args.pop("controller"), args.pop("spread"), args.pop("n"), **args)
