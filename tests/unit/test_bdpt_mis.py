"""BDPT's MIS weights (kernels/integrators/bdpt.h) of one path sum to 1 over the strategies
that can sample it, on BSDFs with a delta lobe beside a diffuse one (plastic, coating) and
on diffuse ones, for paths of 2 to 4 segments: the test kernel (kernels/tests/bdpt_mis_test.cl)
takes camera subpaths that end on the light and computes every strategy's weight of each,
with the light subpath's densities taken from the path alone."""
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
N, HEAD = 1_000_000, 8


def _weights(device, bsdf, k):
    scene = load_string(SCENE.format(bsdf=BSDFS[bsdf]))
    ps = compile_scene(scene)
    prg = device.build(["tests/bdpt_mis_test.cl"], {"MLT_BDPT_MAX_DEPTH": 4})
    knl = cl.Kernel(prg, BDPT_MIS_TEST.name)
    nout = HEAD + 5
    out = device.empty(4 * nout * N)
    device.launch(knl, N, *BDPT_MIS_TEST.bind(scene=ps.upload(device), world=world_sphere(scene), key=17 + k,
                                              n=N, k=k, out=out))
    host = np.empty(nout * N, np.float32)
    cl.enqueue_copy(device.queue, host, out).wait()
    o = host.reshape(N, nout).astype(np.float64)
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
