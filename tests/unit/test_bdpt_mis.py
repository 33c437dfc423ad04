"""BDPT's MIS weights (kernels/integrators/bdpt.h) of one path sum to 1 over the strategies
that can sample it, on BSDFs with a delta lobe beside a diffuse one (plastic, coating) and
on diffuse ones, for paths of 2 to 4 segments: the test kernel (kernels/tests/bdpt_mis_test.cl)
takes camera subpaths that end on the light and computes every strategy's weight of each,
with the light subpath's densities taken from the path alone. With manifold NEE
(kernels/integrators/bdpt_manifold.h) the same holds with its strategy among them, on paths
through a glass ball."""
import numpy as np
import pyopencl as cl
import pytest

from mltcl.compile import BSDF_TYPES, compile_scene
from mltcl.device.kernel_args import BDPT_MIS_TEST
from mltcl.integrators.passes import world_sphere
from mltcl.scene import load_string

SCENE = """<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="40"/>
 <transform name="to_world"><lookat origin="0, 0.5, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
 <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="32"/></film>
</sensor>
<shape type="sphere"><float name="radius" value="1"/>{bsdf}</shape>
<shape type="rectangle"><transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/>
 <translate y="-1"/></transform>{bsdf}</shape>
<shape type="rectangle">
 <transform name="to_world"><scale value="1.5"/><lookat origin="0, 2, 2.5" target="0, 0, 0" up="0, 1, 0"/></transform>
 <emitter type="area"><rgb name="radiance" value="4, 4, 4"/></emitter></shape>
</scene>"""
BSDFS = {"plastic": '<bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.2, 0.15, 0.1"/></bsdf>',
         "coating": '<bsdf type="coating"><float name="thickness" value="1"/><rgb name="sigma_a" value="0.6"/>'
                    '<bsdf type="diffuse"><rgb name="reflectance" value="0.9, 0.7, 0.5"/></bsdf></bsdf>',
         "diffuse": '<bsdf type="diffuse"/>'}
# a glass ball round a diffuse core, above a diffuse floor, under a small light: paths
# E D T T L (the caustic on the floor, seen from afar) and E T T D T T L (the core, seen from
# close), which BDPT's manifold strategy makes too
GLASS_SCENE = """<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="{fov}"/>
 <transform name="to_world"><lookat origin="{origin}" target="0, -0.6, 0" up="0, 1, 0"/></transform>
 <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="32"/></film>
</sensor>
<shape type="sphere"><point name="center" value="0, -0.4, 0"/><float name="radius" value="0.5"/>
 <bsdf type="dielectric"><float name="int_ior" value="1.5"/></bsdf></shape>
{core}
<shape type="rectangle"><transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/>
 <translate y="-1"/></transform><bsdf type="diffuse"/></shape>
<shape type="rectangle">
 <transform name="to_world"><scale value="0.4"/><lookat origin="0, 1.5, 0" target="0, -1, 0" up="0, 0, 1"/></transform>
 <emitter type="area"><rgb name="radiance" value="4, 4, 4"/></emitter></shape>
</scene>"""
CORE = '<shape type="sphere"><point name="center" value="0, -0.4, 0"/><float name="radius" value="0.25"/></shape>'
N, N_GLASS, HEAD = 1_000_000, 4_000_000, 8


def _weights(device, bsdf, k, manifold=False, core=True):
    if manifold:
        scene = load_string(GLASS_SCENE.format(fov=20, origin="0, 0, 2.5", core=CORE) if core else
                            GLASS_SCENE.format(fov=40, origin="0, 1, 4", core=""))
    else:
        scene = load_string(SCENE.format(bsdf=BSDFS[bsdf]))
    ps = compile_scene(scene)
    max_depth = 6 if manifold else 4
    defines = {"MLT_BDPT_MAX_DEPTH": max_depth, **({"MLT_BDPT_MANIFOLD_NEE": 1} if manifold else {})}
    prg = device.build(["tests/bdpt_mis_test.cl"], defines)
    knl = cl.Kernel(prg, BDPT_MIS_TEST.name)
    nout, n = HEAD + max_depth + 3, N_GLASS if manifold else N
    out = device.empty(4 * nout * n)
    device.launch(knl, n, *BDPT_MIS_TEST.bind(scene=ps.upload(device), world=world_sphere(scene), key=17 + k,
                                              n=n, k=k, out=out))
    host = np.empty(nout * n, np.float32)
    cl.enqueue_copy(device.queue, host, out).wait()
    o = host.reshape(n, nout).astype(np.float64)
    return o[o[:, 0] > 0]


@pytest.mark.parametrize("bsdf", sorted(BSDFS))
@pytest.mark.parametrize("k", [2, 3, 4])
def test_mis_weights_of_a_path_sum_to_one(device, bsdf, k):
    o = _weights(device, bsdf, k)
    delta = o[:, 4].astype(int) != 0
    # enough paths of both kinds: with a delta lobe sampled somewhere (mixed BSDFs) and without
    assert (~delta).sum() > 150, len(o)
    if bsdf != "diffuse":
        assert delta.sum() > 100, (delta.sum(), len(o))
    assert np.all(o[:, 5] == BSDF_TYPES[bsdf])
    w = o[:, HEAD:HEAD + k + 1]
    assert np.all(w >= 0) and np.all(w <= 1 + 1e-5)
    # float32: the sums of paths of 2 segments are 1 within 1e-6; longer paths, where the
    # walk's densities come from its ray directions (from offset origins) and the light
    # side's from vertex positions, within 6e-4 at worst, 1e-4 at the 99.9th percentile,
    # 7e-6 on average, as much on diffuse as on mixed BSDFs. A wrong lobe probability
    # moves a sum by about that probability's relative error (0.1 .. 1).
    for col in (1, 2):
        err = np.abs(o[:, col] - 1)
        assert err.max() < 2e-3 and np.quantile(err, 0.999) < 3e-4 and err.mean() < 2e-5, \
            (col, err.max(), np.quantile(err, 0.999), err.mean(), o[np.argmax(err)].tolist())
    # a path whose lobe at x_1 .. x_{k-1} was a delta somewhere has fewer strategies; a path
    # of diffuse vertices has all k + 1
    assert np.all(o[~delta, 3] == k + 1)
    assert np.all(o[delta, 3] < k + 1)


@pytest.mark.parametrize("k,core", [(4, False), (4, True), (6, True)], ids=["caustic-4", "core-4", "core-6"])
def test_mis_weights_with_the_manifold_strategy_sum_to_one(device, k, core):
    o = _weights(device, None, k, manifold=True, core=core)
    made = o[:, -2] > 0
    w_m = o[:, -1]
    assert made.sum() > 500 and (~made).sum() > 500, (made.sum(), len(o))
    assert np.all(w_m[~made] == 0) and np.all((w_m >= 0) & (w_m <= 1))
    if core:
        # E T D T L, E T D R D T L (D on the core): only s = 0 and the manifold strategy,
        # which takes almost all (the light is small seen from D)
        assert w_m[made].mean() > 0.5, w_m[made].mean()
    else:
        # the caustic E D T T L on the floor: light tracing (s = 4, t = 1) takes most, the
        # manifold strategy some (its mean weight there 0.008)
        assert o[made, HEAD + 4].mean() > 0.5 and w_m[made].mean() > 2e-3, (o[made, HEAD + 4].mean(), w_m.max())
    # every path's weights (the BDPT strategies' divided by 1 + R, the manifold one's R / (1 + R))
    # sum to 1, within float32 and the solver's tolerance (its chain converged to 2e-5, the
    # sampled one exact): at most 3e-5 at the 99.9th percentile, 1e-6 on average. Leaving
    # the manifold strategy out moves the mean by 0.002 (caustic) to 0.4 (core); the power
    # heuristic's R = rho^2 w_0 taken as rho w_0 in bdmf_r (not in s = 0's reweighing) by 0.01 on the core;
    # the connections (s >= k + 2) left unreweighed by 0.002 on the caustic.
    for col in (1, 2):
        err = np.abs(o[:, col] - 1)
        assert np.quantile(err, 0.999) < 3e-4 and err.mean() < 2e-5, \
            (col, err.max(), np.quantile(err, 0.999), err.mean(), o[np.argmax(err)].tolist())
