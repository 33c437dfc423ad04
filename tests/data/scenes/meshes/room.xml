<?xml version="1.0" encoding="utf-8"?>
<!-- Shared part of the mesh scenes: camera, floor, back wall, one rectangle light and a
     dim sky. The including scene adds the mesh under test, with id "lumpy". -->
<scene version="3.0.0">
    <integrator type="path"><integer name="max_depth" value="6"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="38"/>
        <transform name="to_world">
            <lookat origin="0.6, 1.2, 5.4" target="0, 0.05, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent"><integer name="sample_count" value="64"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="96"/>
            <integer name="height" value="72"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <emitter type="constant"><rgb name="radiance" value="0.05, 0.05, 0.06"/></emitter>
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/><translate y="-1.25"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.55, 0.55, 0.5"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><translate z="-2.5"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.4, 0.45, 0.55"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.9" y="0.6"/><rotate x="1" angle="65"/><translate x="-1.2" y="2.8" z="1.4"/></transform>
        <emitter type="area"><rgb name="radiance" value="14, 13, 11"/></emitter>
    </shape>
</scene>
