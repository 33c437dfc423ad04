<?xml version="1.0" encoding="utf-8"?>
<!-- spot (cutoff 35, beam 20, a wavelength:value intensity), a cylinder, a serialized mesh
     (shape_index 1), a rectangle area light with sampling_weight 4 next to a dim point light -->
<scene version="3.0.0">
    <integrator type="path"><integer name="max_depth" value="6"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world">
            <lookat origin="0, 2.2, 4.2" target="0, 0.4, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent"><integer name="sample_count" value="64"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="48"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="-0.6, 3, 1.5" target="0.1, 0, -0.2" up="0, 1, 0"/></transform>
        <spectrum name="intensity" value="400:14, 550:18, 700:24"/>
        <float name="cutoff_angle" value="35"/>
        <float name="beam_width" value="20"/>
    </emitter>
    <emitter type="point">
        <point name="position" value="2, 1.5, 2"/>
        <rgb name="intensity" value="0.6, 0.7, 0.9"/>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.3" y="0.3"/><rotate x="1" angle="90"/><translate x="1.6" y="2.2" z="-0.5"/></transform>
        <emitter type="area">
            <rgb name="radiance" value="6, 5, 4"/>
            <float name="sampling_weight" value="4"/>
        </emitter>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="0.8, 0, -0.3"/><point name="p1" value="0.8, 1.1, -0.3"/>
        <float name="radius" value="0.25"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.45, 0.2"/></bsdf>
    </shape>
    <shape type="serialized">
        <string name="filename" value="wedge.serialized"/>
        <integer name="shape_index" value="1"/>
        <transform name="to_world"><rotate y="1" angle="30"/><translate x="-0.6" z="0.3"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.6, 0.8"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.7, 0.65"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><translate z="-1.5"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.55, 0.6"/></bsdf>
    </shape>
</scene>
