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
    <emitter type="constant"><rgb name="radiance" value="0.3, 0.3, 0.35"/></emitter>
    <texture type="checkerboard" id="checks">
        <rgb name="color0" value="0.1, 0.1, 0.1"/>
        <rgb name="color1" value="0.8, 0.8, 0.8"/>
        <transform name="to_uv"><scale x="6" y="6"/></transform>
    </texture>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><ref name="reflectance" id="checks"/></bsdf>
    </shape>
    <!-- disk light overhead: default disk normal +z, rotated to +y, flip_normals -> down -->
    <shape type="disk">
        <boolean name="flip_normals" value="true"/>
        <transform name="to_world"><scale value="0.8"/><rotate x="1" angle="-90"/><translate y="3"/></transform>
        <emitter type="area"><rgb name="radiance" value="8, 8, 7"/></emitter>
    </shape>
    <shape type="sphere">
        <point name="center" value="-1.1, 0.45, 0"/><float name="radius" value="0.45"/>
        <bsdf type="conductor"><string name="material" value="Au"/></bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" value="0, 0.45, -0.3"/><float name="radius" value="0.45"/>
        <bsdf type="conductor"><string name="material" value="Cu"/></bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" value="1.1, 0.45, 0"/><float name="radius" value="0.45"/>
        <bsdf type="dielectric"><string name="int_ior" value="water"/></bsdf>
    </shape>
    <!-- bk7 slab from the OBJ, face_normals -->
    <shape type="obj">
        <string name="filename" value="quad.obj"/>
        <boolean name="face_normals" value="true"/>
        <transform name="to_world"><scale value="0.5"/><rotate x="1" angle="-20"/><translate x="0.2" y="0.6" z="1.3"/></transform>
        <bsdf type="dielectric"><string name="int_ior" value="bk7"/><string name="ext_ior" value="air"/></bsdf>
    </shape>
</scene>
