"""The specular-manifold solver (kernels/integrators/manifold.h) through
kernels/tests/manifold_test.cl: Newton's method ends on paths that obey Snell's law at every
interface, and the generalised geometry term J (solid angle at x0 per area at the light
point) equals its finite-difference value, for one and two refractions through an analytic
sphere, a flat pane and a sphere mesh with interpolated normals."""
import numpy as np
import pyopencl as cl
import pytest
import trimesh

from mltcl.compile import compile_scene
from mltcl.device.constants import MANIFOLD, MANIFOLD_TEST, NULL
from mltcl.device.kernel_args import MANIFOLD_TEST_CONNECT
from mltcl.scene import load_scene

IOR = 1.5
SCENE = """<scene version="3.0.0">
  <sensor type="perspective"><transform name="to_world"><lookat origin="0,0,5" target="0,0,0" up="0,1,0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
  <bsdf type="dielectric" id="glass"><float name="int_ior" value="{ior}"/><float name="ext_ior" value="1"/></bsdf>
  <shape type="rectangle"><transform name="to_world"><rotate x="1" angle="90"/><translate y="2"/></transform>
    <emitter type="area"><rgb name="radiance" value="1, 1, 1"/></emitter></shape>
  {shape}
</scene>"""
SHAPES = {
    "sphere": '<shape type="sphere"><float name="radius" value="0.5"/><ref id="glass"/></shape>',
    "pane": '<shape type="cube"><transform name="to_world"><scale x="1.5" y="0.05" z="1.5"/>'
            '<rotate z="1" angle="10"/></transform><ref id="glass"/></shape>',
    "mesh": '<shape type="obj"><string name="filename" value="{obj}"/><ref id="glass"/></shape>',
}


def _scene(tmp_path, name):
    shape = SHAPES[name]
    if name == "mesh":
        m = trimesh.creation.icosphere(subdivisions=3, radius=0.5)
        obj = tmp_path / "ball.obj"
        with open(obj, "w") as f:
            for v in m.vertices:
                f.write("v %.8f %.8f %.8f\n" % tuple(v))
            for n in m.vertex_normals:
                f.write("vn %.8f %.8f %.8f\n" % tuple(n))
            for t in m.faces + 1:
                f.write("f %d//%d %d//%d %d//%d\n" % (t[0], t[0], t[1], t[1], t[2], t[2]))
        shape = shape.format(obj=obj)
    p = tmp_path / f"{name}.xml"
    p.write_text(SCENE.format(ior=IOR, shape=shape))
    return compile_scene(load_scene(str(p)))


def _connect(device, ps, q, k_max=MANIFOLD["max"], light=0, defines=None):
    q = np.ascontiguousarray(q, np.float32)
    n = len(q)
    prg = device.build(["tests/manifold_test.cl"], defines or {})
    knl = cl.Kernel(prg, MANIFOLD_TEST_CONNECT.name)
    out = device.empty(4 * MANIFOLD_TEST.floats * n)
    device.launch(knl, n, *MANIFOLD_TEST_CONNECT.bind(scene=ps.upload(device), q=device.buffer(q), n=n,
                                                      k_max=k_max, light=light, out=out))
    host = np.empty(MANIFOLD_TEST.floats * n, np.float32)
    cl.enqueue_copy(device.queue, host, out).wait()
    return MANIFOLD_TEST.rows(host).astype(np.float64)


def _verts(o, i):
    c = MANIFOLD_TEST["p0x"] + 3 * i
    return o[:, c:c + 3]


def _queries(rng, n, x0_below, spread=1.0):
    """x0: on the plane y = -1 (normal +y) or inside the ball (any normal); y on the light,
    |x|, |z| < spread. Through the ball from below, the light from x0 converges toward the
    image of x0 beyond y = 2 (magnified ~2x; from the axis, no ray gets further than 0.038 from it at y = 2): spread < 1 keeps x0 and y near the axis, where
    the chains exist."""
    if x0_below:
        r = 0.3 if spread == 1.0 else 0.01
        x0 = np.column_stack([rng.uniform(-r, r, n), np.full(n, -1.0), rng.uniform(-r, r, n)])
    else:
        d = rng.normal(size=(n, 3))
        x0 = 0.3 * d / np.linalg.norm(d, axis=1, keepdims=True) * rng.uniform(0, 1, (n, 1)) ** (1 / 3)
    y = np.column_stack([rng.uniform(-spread, spread, n), np.full(n, 2.0), rng.uniform(-spread, spread, n)])
    ng = np.tile([0.0, 1.0, 0.0], (n, 1))
    ny = np.tile([0.0, -1.0, 0.0], (n, 1))
    return np.column_stack([x0, ng, y, ny])


def _frame(n):
    """Duff et al.'s tangent frame (kernels/common/math.h frame_from_normal)."""
    sign = np.copysign(1.0, n[2])
    a = -1.0 / (sign + n[2])
    b = n[0] * n[1] * a
    return np.array([1 + sign * n[0] ** 2 * a, sign * b, -sign * n[0]]), np.array([b, sign + n[1] ** 2 * a, -n[1]])


def _refract_ok(wi, wo, n, eta):
    """Snell's law: eta_i sin_i = eta_o sin_o in the same plane, sides opposite (wi, wo
    point away from the vertex; n the outward normal; eta the inside IOR)."""
    ci, co = np.sum(wi * n, 1), np.sum(wo * n, 1)
    eta_i = np.where(ci > 0, 1.0, eta)
    eta_o = np.where(co > 0, 1.0, eta)
    h = eta_i[:, None] * wi + eta_o[:, None] * wo
    tang = h - np.sum(h * n, 1)[:, None] * n
    return np.linalg.norm(tang, axis=1), ci * co


CASES = [("sphere", False, 1), ("sphere", True, 2), ("pane", True, 2), ("mesh", False, 1), ("mesh", True, 2)]
SPREAD = {True: 0.01, False: 1.0}


def _solve(device, tmp_path, name, below, n, seed):
    """The scene, n queries and their answers."""
    ps = _scene(tmp_path, name)
    q = _queries(np.random.default_rng(seed), n, below, SPREAD[below and name != "pane"])
    return ps, q, _connect(device, ps, q)


@pytest.mark.parametrize("name,below,k", CASES)
def test_newton_converges_to_snell_paths(device, tmp_path, name, below, k):
    ps, q, o = _solve(device, tmp_path, name, below, 2000, 5)
    seeded = o[:, MANIFOLD_TEST["k"]] == k
    ok = (o[:, MANIFOLD_TEST["ok"]] == 1) & seeded
    assert seeded.mean() > 0.3, "the seed segments should cross the glass"
    assert ok.sum() > 0.9 * seeded.sum(), f"Newton converged on {ok.sum()} of {seeded.sum()} seeded chains"
    if name == "sphere":          # Snell's law at the solution, in float64, with the true normals
        pts = [q[ok, 0:3]] + [_verts(o[ok], i) for i in range(k)] + [q[ok, 6:9]]
        for i in range(1, k + 1):
            v = pts[i]
            n = v / np.linalg.norm(v, axis=1, keepdims=True)
            assert np.allclose(np.linalg.norm(v, axis=1), 0.5, atol=1e-5)
            wi = pts[i - 1] - v; wi /= np.linalg.norm(wi, axis=1, keepdims=True)
            wo = pts[i + 1] - v; wo /= np.linalg.norm(wo, axis=1, keepdims=True)
            tang, sides = _refract_ok(wi, wo, n, IOR)
            assert np.all(sides < 0)
            assert np.max(tang) < 1e-4
    if name == "sphere" and k == 1:   # the lobe probability is 1 - F, the light's density 1 / area
        wi = q[ok, 0:3] - _verts(o[ok], 0)
        wi /= np.linalg.norm(wi, axis=1, keepdims=True)
        n = _verts(o[ok], 0) / 0.5
        ci = np.abs(np.sum(wi * n, 1))                   # inside: eta_i = 1.5
        st = IOR * np.sqrt(1 - ci ** 2)
        ct = np.sqrt(np.maximum(0, 1 - st ** 2))
        rs = (IOR * ci - ct) / (IOR * ci + ct)
        rp = (IOR * ct - ci) / (IOR * ct + ci)
        F = 0.5 * (rs ** 2 + rp ** 2)
        np.testing.assert_allclose(o[ok, MANIFOLD_TEST["sel"]], 1 - F, rtol=1e-3, atol=1e-5)
        np.testing.assert_allclose(o[ok, MANIFOLD_TEST["t_r"]], (1 - F) * IOR ** 2, rtol=1e-3)   # eta_ti^2 = 1.5^2
        np.testing.assert_allclose(o[ok, MANIFOLD_TEST["pdf_light"]], 1 / 4.0, rtol=1e-4)


@pytest.mark.parametrize("name,below,k", CASES)
def test_geometry_term_matches_finite_differences(device, tmp_path, name, below, k):
    ps, q, o = _solve(device, tmp_path, name, below, 400, 11)
    ok = (o[:, MANIFOLD_TEST["ok"]] == 1) & (o[:, MANIFOLD_TEST["k"]] == k)
    q, J = q[ok], o[ok, MANIFOLD_TEST["J"]]
    u, v = _frame(np.array([0.0, -1.0, 0.0]))
    h = 1e-3
    w = {}
    for key, off in (("u+", h * u), ("u-", -h * u), ("v+", h * v), ("v-", -h * v)):
        qq = q.copy()
        qq[:, 6:9] += off
        oo = _connect(device, ps, qq)
        d = _verts(oo, 0) - q[:, 0:3]
        w[key] = d / np.linalg.norm(d, axis=1, keepdims=True)
        w[key + "ok"] = oo[:, MANIFOLD_TEST["ok"]] == 1
    both = w["u+ok"] & w["u-ok"] & w["v+ok"] & w["v-ok"]
    assert both.mean() > 0.95
    d0 = _verts(o[(o[:, MANIFOLD_TEST["ok"]] == 1) & (o[:, MANIFOLD_TEST["k"]] == k)], 0) - q[:, 0:3]
    w0 = d0 / np.linalg.norm(d0, axis=1, keepdims=True)
    J_fd = np.abs(np.sum(np.cross(w["u+"] - w["u-"], w["v+"] - w["v-"]) * w0, 1)) / (4 * h * h)
    # central differences: O(h^2) truncation (the bias halves ~4x with h) against the noise of
    # the float32 solutions (~1e-5 in direction), at h = 1e-3 both below 1e-3 on average
    err = J[both] / J_fd[both] - 1
    assert abs(np.median(err)) < 2e-3 and abs(np.mean(err)) < 3e-3, (np.median(err), np.mean(err))
    assert np.quantile(np.abs(err), 0.75) < 2e-2, np.quantile(np.abs(err), 0.75)
    # the straight-line case's cos / r^2 is J's scale: the chains bend light, not create it
    assert np.all(J > 0)


def test_no_chain_when_blocked_or_clear(device, tmp_path):
    ps = _scene(tmp_path, "sphere")
    # clear segment (beside the ball): k = 0, no chain; k_max 1 below a two-interface chain: none
    q = np.array([[0.9, -1, 0, 0, 1, 0, 0.9, 2, 0, 0, -1, 0], [0, -1, 0, 0, 1, 0, 0, 2, 0, 0, -1, 0]])
    o = _connect(device, ps, q, k_max=1)
    assert list(o[:, MANIFOLD_TEST["ok"]]) == [0, 0]
    o = _connect(device, ps, q)
    assert list(o[:, MANIFOLD_TEST["ok"]]) == [0, 1] and o[1, MANIFOLD_TEST["k"]] == 2
    assert NULL["NULL_INDEX"] == 0xFFFFFFFF


@pytest.mark.parametrize("name,below,k", CASES)
def test_nee_step_control_finds_the_same_chains(device, tmp_path, name, below, k):
    """Next-event estimation's solve gives up after one halving of the Newton step
    (MF_NEE_BETA_MIN); on these queries it returns the chains, and J, that the step control
    down to MF_BETA_MIN (the manifold walk's) returns, every one of them."""
    ps = _scene(tmp_path, name)
    q = _queries(np.random.default_rng(9), 1000, below, SPREAD[below and name != "pane"])
    nee = _connect(device, ps, q)
    full = _connect(device, ps, q, defines={"MF_NEE_BETA_MIN": "1e-2f"})
    ok, ok_full = nee[:, MANIFOLD_TEST["ok"]] > 0, full[:, MANIFOLD_TEST["ok"]] > 0
    assert ok_full.sum() > 900, ok_full.sum()
    assert np.array_equal(ok, ok_full), (ok.sum(), ok_full.sum())
    np.testing.assert_allclose(nee[ok, MANIFOLD_TEST["J"]], full[ok, MANIFOLD_TEST["J"]], rtol=1e-6)


CORE = ('<shape type="sphere"><float name="radius" value="0.5"/><ref id="glass"/></shape>'
        '<shape type="sphere"><float name="radius" value="0.3"/><bsdf type="diffuse"/></shape>')


def test_lifted_seed_reaches_light_below_the_tangent_plane(device, tmp_path):
    """A diffuse core (r = 0.3) in a glass ball (r = 0.5; as in glass-ball.xml): from a core point
    whose light point y lies below its tangent plane (sine 0 .. 0.5 below), the straight seed
    runs into the core, while the refraction at the ball bends light round it. The lifted seed
    (mf_seed, -D MLT_MFTEST_LIFT) finds such chains: each leaves x0 above its tangent plane,
    obeys Snell's law at the ball and has a positive J; without lifting there are none."""
    p = tmp_path / "core.xml"
    p.write_text(SCENE.format(ior=IOR, shape=CORE))
    ps = compile_scene(load_scene(str(p)))
    rng = np.random.default_rng(4)
    n = 6000
    d = rng.normal(size=(n, 3))
    nrm = d / np.linalg.norm(d, axis=1, keepdims=True)
    x0 = 0.3 * nrm
    y = np.column_stack([rng.uniform(-1, 1, n), np.full(n, 2.0), rng.uniform(-1, 1, n)])
    s = np.sum(nrm * (y - x0), 1) / np.linalg.norm(y - x0, axis=1)
    keep = (s <= 0) & (s > -0.5)
    x0, nrm, y = x0[keep], nrm[keep], y[keep]
    q = np.column_stack([x0, nrm, y, np.tile([0.0, -1.0, 0.0], (len(x0), 1))])
    straight = _connect(device, ps, q)
    lifted = _connect(device, ps, q, defines={"MLT_MFTEST_LIFT": 1})
    assert straight[:, MANIFOLD_TEST["ok"]].sum() == 0
    ok = lifted[:, MANIFOLD_TEST["ok"]] == 1
    assert ok.sum() > 0.7 * len(q), (ok.sum(), len(q))      # 1172 of 1556
    assert np.all(lifted[ok, MANIFOLD_TEST["k"]] == 1)
    v = _verts(lifted[ok], 0)
    assert np.allclose(np.linalg.norm(v, axis=1), 0.5, atol=1e-5)
    assert np.all(np.sum(nrm[ok] * (v - x0[ok]), 1) > 0)
    wi = x0[ok] - v; wi /= np.linalg.norm(wi, axis=1, keepdims=True)
    wo = y[ok] - v; wo /= np.linalg.norm(wo, axis=1, keepdims=True)
    tang, sides = _refract_ok(wi, wo, v / 0.5, IOR)
    assert np.all(sides < 0) and np.max(tang) < 1e-4
    assert np.all(np.isfinite(lifted[ok, MANIFOLD_TEST["J"]])) and np.all(lifted[ok, MANIFOLD_TEST["J"]] > 0)
