<?xml version="1.0" encoding="utf-8"?>
<scene version="3.0.0">
    <integrator type="path"><integer name="max_depth" value="6"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0, 1.5, 4.5" target="0, 0.3, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent"><integer name="sample_count" value="64"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="96"/>
            <integer name="height" value="64"/>
            <rfilter type="tent"><float name="radius" value="1.5"/></rfilter>
        </film>
    </sensor>
    <emitter type="constant"><rgb name="radiance" value="0.4, 0.4, 0.4"/></emitter>
    <emitter type="point"><point name="position" value="-1, 3, 2"/><rgb name="intensity" value="10, 10, 10"/></emitter>
    <shape type="cube">
        <transform name="to_world">
            <scale x="0.6" y="0.3" z="0.4"/>
            <matrix value="0.866 0 0.5 0.8  0 1 0 0.3  -0.5 0 0.866 0  0 0 0 1"/>
        </transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.5, 0.2"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.4" y="0.8"/>
            <matrix value="1 0 0 -0.9  0 1 0 0.8  0 0 1 -0.5  0 0 0 1"/>
        </transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.5, 0.8"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.6, 0.55"/></bsdf>
    </shape>
</scene>
