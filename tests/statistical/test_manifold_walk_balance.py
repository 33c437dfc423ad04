"""Detailed balance of the manifold walk (kernels/integrators/manifold_walk.h), pair by pair.

For pairs (x, y) that a chain of ``--integrator mlt --manifold-walk`` really proposes (x: the
chains' states from the bootstrap starts and the same chains 8 mutations later, with the walk
on; y: the walk's proposal at x with path_space_run's random numbers), the test kernel
(kernels/tests/manifold_walk_test.cl) gives the kernel's log I(x), log I(y), log_t of the
move and of the reverse move (the walk from y to x's film point), and its own pieces of the
ratio from the pair: the lens Jacobian Jl and the generalised geometry term Jg by central
differences of traced rays (manifold_walk.h's header: T(y -> x) / T(x -> y) = (Jg(y) / Jl(y)) / (Jg(x) /
Jl(x)), the kinds' choice apart). Checks, per pair, in float64:

  * the walk applies exactly where the design's rule says (E S* D S+ L, a chain of at most
    MLT_MANIFOLD_MAX smooth interfaces to an area light);
  * the film point moved by the drawn r in [r1, r2];
  * reversibility: the reverse move exists and remakes x (every vertex to 1e-3 of its edge),
    and its log_t is minus the forward one (to TOL_FD: it is taken at the remade x);
  * the kernel's log_t equals log T(y -> x) - log T(x -> y) from the test's Jl and the
    differenced Jg, to TOL_FD (the differences' error; a 5% error in any T is 0.049);
  * detailed balance: log I(x) + log T(x -> y) + log a(x -> y) = log I(y) + log T(y -> x) +
    log a(y -> x), with a from the kernel's own log_r both ways.

Scenes: glass-ball (E S D S L: seen and lit through glass), glass-lamp (E D S L, E D S S L: a
small lamp in a glass ball) and cbox-spheres (E D S+ L caustics through a glass and by a
mirror sphere). Seeds fixed.
"""
import numpy as np
import pyopencl as cl
import pytest

from mltcl.device.constants import MANIFOLD
from mltcl.device.kernel_args import MANIFOLD_WALK_TEST
from test_path_space_balance import KINDS, N_CHAINS, N_PROP, SETTINGS, _log_a, start_chains

NOUT = 24                                   # the kernel's MWT_NOUT
TOL_FD = 2e-2                               # in log: Jg by central differences of traced rays
P_MANIFOLD = float(SETTINGS.p_manifold)
WALK_KINDS = dict(KINDS, p_manifold=P_MANIFOLD)
# columns
ST, NX, APPLIES, LIX, LIY, LT, LTR, LR, LRR, REV, REV_ERR = range(11)
LJL_X, LJL_Y, LJG_X, LJG_Y, FILM_R, LPK_X, LPK_Y, K, J, FILMX, FILMY, R_DRAWN = range(11, 23)

# valid pairs each scene must give (measured: glass-ball 2880, glass-lamp 35447, cbox-spheres 1541)
MIN_PAIRS = {"glass-ball": 2000, "glass-lamp": 20000, "cbox-spheres": 1000}

_CACHE = {}


def _walk_proposals(dev, scene_name):
    prg, target, chains = start_chains(dev, scene_name, "tests/manifold_walk_test.cl", kinds=WALK_KINDS)
    knl = cl.Kernel(prg, MANIFOLD_WALK_TEST.name)
    out = dev.empty(4 * NOUT * N_CHAINS * N_PROP)
    res = []
    for state_set in range(2):
        if state_set:
            chains.run(8)            # path_space_run with the walk on: x a few mutations on
        dev.launch(knl, N_CHAINS * N_PROP, *MANIFOLD_WALK_TEST.bind(
            target=target, key=chains.key, n_chains=N_CHAINS, aos=int(chains.aos), verts=chains.verts,
            chain_n=chains.chain_n, chain_time=chains.chain_time, max_vertices=chains.max_v,
            iter_base=1000 * (1 + state_set), n_iter=N_PROP, out=out, **WALK_KINDS))
        o = np.empty(NOUT * N_CHAINS * N_PROP, np.float32)
        cl.enqueue_copy(dev.queue, o, out).wait()
        res.append(o.reshape(-1, NOUT))
    return np.concatenate(res).astype(np.float64)


@pytest.fixture(params=sorted(MIN_PAIRS))
def walks(request, device):
    key = (request.param, id(device))
    if key not in _CACHE:
        _CACHE[key] = _walk_proposals(device, request.param)
    return request.param, _CACHE[key]


def test_walk_applies_by_the_design_rule(walks):
    name, o = walks
    st = o[o[:, LIX] > -np.inf]
    own, kernel = st[:, APPLIES].astype(int) & 1, st[:, APPLIES].astype(int) >> 1
    assert np.array_equal(own, kernel), np.sum(own != kernel)
    assert np.all(o[o[:, ST] >= 1, APPLIES] == 3)            # every move made from a state it applies to
    k = st[own == 1, K]
    assert np.all((k >= 1) & (k <= MANIFOLD["max"]))
    print(f"\n[{name}] {len(st)} states, the walk applies to {own.sum()} (chain lengths "
          f"{dict(zip(*np.unique(k.astype(int), return_counts=True)))})")


def test_walk_balances(walks):
    name, o = walks
    v = o[o[:, ST] == 2]
    assert len(v) >= MIN_PAIRS[name], len(v)
    # the film point moved by the drawn distance
    assert np.all(np.abs(v[:, FILM_R] / v[:, R_DRAWN] - 1) < 1e-3), np.abs(v[:, FILM_R] / v[:, R_DRAWN] - 1).max()
    assert np.all((v[:, R_DRAWN] >= KINDS["lens_r1"]) & (v[:, R_DRAWN] <= KINDS["lens_r2"]))
    # reversibility: the reverse move remakes x. Where the chain's map from D to the film
    # folds, the reverse move's own check (the walk from x's chain as remade, 1e-6 off x's)
    # can fail: measured 1 pair of 1541 on cbox-spheres (E D S S L, a = 0.04), none elsewhere.
    back = v[:, REV] == 1
    assert np.sum(~back) <= 2e-3 * len(v), v[~back][:, [NX, K, J, LT, LR, FILM_R, LIX, LIY]]
    assert np.all(v[back, REV_ERR] < 1e-3), v[back, REV_ERR].max()
    # the reverse move's log_t, at its x (Newton's, within 1e-3 of x's vertices: Jl and Jg there
    # differ by that much; measured up to 6.5e-3 in log), is minus the forward one
    assert np.all(np.abs(v[back, LT] + v[back, LTR]) < TOL_FD), np.abs(v[back, LT] + v[back, LTR]).max()
    # T from the pair: the film density (symmetric) and kind choice, Jl / Jg at the new state
    fd = np.isfinite(v[:, LJG_X]) & np.isfinite(v[:, LJG_Y])
    assert fd.mean() > 0.95, fd.mean()         # differences that fail: a moved chain past a rim (cbox 3.7%)
    w = v[fd]
    lTf = w[:, LPK_X] + w[:, LJL_Y] - w[:, LJG_Y]
    lTr = w[:, LPK_Y] + w[:, LJL_X] - w[:, LJG_X]
    d_t = np.abs(w[:, LT] - (lTr - lTf))
    la, lar = _log_a(w[:, LR].copy()), _log_a(-w[:, LR])    # the reverse's log_r: minus the forward's
    d_b = np.abs((w[:, LIX] + lTf + la) - (w[:, LIY] + lTr + lar))
    per_k = {int(k): (int(np.sum(w[:, K] == k)), float(np.median(d_t[w[:, K] == k]))) for k in np.unique(w[:, K])}
    print(f"\n[{name} manifold walk] {int(np.sum(o[:, ST] >= 1))} moves made, {len(v)} valid pairs, {len(w)} "
          f"differenced; |log_t - log T ratio| median {np.median(d_t):.1e}, 99% {np.quantile(d_t, 0.99):.1e}, "
          f"over 0.049: {np.mean(d_t > 0.049):.2%}; per chain length (pairs, median) {per_k}; max |balance| "
          f"{d_b.max():.2e}; mean a {np.exp(la).mean():.3f}")
    # Central differences fail where the chain's map folds (measured on cbox-spheres' E D S S L
    # through the glass ball: 9 of 214 pairs from 2 states off by 0.05 .. 0.14). A T off by 5%
    # for a class of paths would move its median to 0.049.
    for k, (n, med) in per_k.items():
        if n >= 50:
            assert med < 5e-3, (k, n, med)
    assert np.mean(d_t > 0.049) < 0.01 and np.quantile(d_t, 0.95) < TOL_FD, np.quantile(d_t, [0.95, 0.99])
    assert np.mean(d_b > 0.049) < 0.01, np.quantile(d_b, [0.95, 0.99])
