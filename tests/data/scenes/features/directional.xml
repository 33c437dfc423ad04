<?xml version="1.0" encoding="utf-8"?>
<!-- two directional lights (direction / to_world, one with sampling_weight 3) under a dim
     constant sky, diffuse shapes: shadows from parallel light -->
<scene version="3.0.0">
    <integrator type="path"><integer name="max_depth" value="6"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0.5, 2.5, 4.5" target="0, 0.3, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent"><integer name="sample_count" value="64"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="48"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <emitter type="directional">
        <vector name="direction" value="0.5, -1, -0.35"/>
        <rgb name="irradiance" value="2.5, 2.3, 2.0"/>
        <float name="sampling_weight" value="3"/>
    </emitter>
    <emitter type="directional">
        <transform name="to_world"><lookat origin="0, 0, 0" target="-1, -0.6, 0.4" up="0, 1, 0"/></transform>
        <rgb name="irradiance" value="0.3, 0.4, 0.8"/>
    </emitter>
    <emitter type="constant">
        <rgb name="radiance" value="0.08, 0.09, 0.12"/>
    </emitter>
    <shape type="sphere">
        <point name="center" value="-0.5, 0.5, 0.2"/><float name="radius" value="0.5"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.8, 0.8"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale value="0.35"/><rotate y="1" angle="25"/><translate x="0.8" y="0.35" z="-0.3"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.9, 0.5, 0.2"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.6, 0.55"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><translate z="-1.6"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.55, 0.6"/></bsdf>
    </shape>
</scene>
