<?xml version="1.0" encoding="utf-8"?>
<scene version="3.0.0">
    <integrator type="path"><integer name="max_depth" value="6"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/>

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
    <emitter type="constant"><rgb name="radiance" value="0.5, 0.5, 0.5"/></emitter>
    <emitter type="point">
        <point name="position" value="0.5, 3, 3"/>
        <rgb name="intensity" value="10, 10, 10"/>
    </emitter>
    <texture type="checkerboard" id="checks">
        <rgb name="color0" value="0.8, 0.1, 0.1"/>
        <rgb name="color1" value="0.9, 0.9, 0.9"/>
        <transform name="to_uv"><scale x="4" y="2"/></transform>
    </texture>
    <!-- bitmap on the floor -->
    <shape type="rectangle">
        <transform name="to_world"><scale value="2.5"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="tex.png"/>
            </texture>
        </bsdf>
    </shape>
    <!-- checkerboard on an OBJ mesh with uvs -->
    <shape type="obj">
        <string name="filename" value="quad.obj"/>
        <transform name="to_world"><scale value="0.8"/><translate x="-0.6" y="0.8" z="-0.8"/></transform>
        <bsdf type="diffuse"><ref name="reflectance" id="checks"/></bsdf>
    </shape>
    <!-- twosided rectangle seen from the back (its normal faces away from the camera) -->
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.5"/><rotate y="1" angle="160"/><translate x="1.0" y="0.6" z="0.3"/></transform>
        <bsdf type="twosided">
            <bsdf type="diffuse">
                <texture type="bitmap" name="reflectance">
                    <string name="filename" value="tex.png"/>
                    <string name="filter_type" value="nearest"/>
                </texture>
            </bsdf>
        </bsdf>
    </shape>
</scene>
