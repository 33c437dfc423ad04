<?xml version="1.0" encoding="utf-8"?>
<scene version="3.0.0">
    <integrator type="path"><integer name="max_depth" value="6"/></integrator>
    <sensor type="thinlens">
        <float name="fov" value="45"/>
        <float name="aperture_radius" value="0.12"/>
        <float name="focus_distance" value="4.0"/>
        <transform name="to_world">
            <lookat origin="0, 1.5, 4.5" target="0, 0.3, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent"><integer name="sample_count" value="64"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="64"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <emitter type="point">
        <point name="position" value="1.5, 3, 2"/>
        <rgb name="intensity" value="12, 11, 9"/>
    </emitter>
    <emitter type="point">
        <transform name="to_world"><translate x="-2" y="1.5" z="1"/></transform>
        <rgb name="intensity" value="2, 3, 5"/>
    </emitter>
    <shape type="sphere">
        <point name="center" value="0, 0.5, 0.5"/><float name="radius" value="0.5"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.8, 0.8"/></bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" value="1.0, 0.3, 2.5"/><float name="radius" value="0.3"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.9, 0.4, 0.1"/></bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" value="-1.2, 0.4, -1.5"/><float name="radius" value="0.4"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.4, 0.9"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.6, 0.55"/></bsdf>
    </shape>
</scene>
