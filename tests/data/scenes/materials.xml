<?xml version="1.0" encoding="utf-8"?>
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="8"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="39.3077"/>
        <string name="fov_axis" value="smaller"/>
        <transform name="to_world">
            <lookat origin="0, 0, 3.9" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="64"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <string name="pixel_format" value="rgb"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <!-- materials (values of mitsuba.cornell_box()) -->
    <bsdf type="diffuse" id="white">
        <rgb name="reflectance" value="0.885809, 0.698859, 0.666422"/>
    </bsdf>
    <bsdf type="diffuse" id="green">
        <rgb name="reflectance" value="0.105421, 0.37798, 0.076425"/>
    </bsdf>
    <bsdf type="diffuse" id="red">
        <rgb name="reflectance" value="0.570068, 0.0430135, 0.0443706"/>
    </bsdf>

    <!-- ceiling light: rectangle 0.46 x 0.38 at y = 0.99, facing down -->
    <shape type="rectangle" id="light">
        <transform name="to_world">
            <scale x="0.23" y="0.19" z="0.19"/>
            <rotate x="1" angle="90"/>
            <translate x="0" y="0.99" z="0.01"/>
        </transform>
        <ref id="white"/>
        <emitter type="area">
            <rgb name="radiance" value="18.387, 13.9873, 6.75357"/>
        </emitter>
    </shape>

    <!-- walls: unit rectangles ([-1,1]^2, normal +z) facing into the box -->
    <shape type="rectangle" id="floor">
        <transform name="to_world">
            <rotate x="1" angle="-90"/>
            <translate x="0" y="-1" z="0"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle" id="ceiling">
        <transform name="to_world">
            <rotate x="1" angle="90"/>
            <translate x="0" y="1" z="0"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle" id="back">
        <transform name="to_world">
            <translate x="0" y="0" z="-1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle" id="green-wall">
        <transform name="to_world">
            <rotate y="1" angle="-90"/>
            <translate x="1" y="0" z="0"/>
        </transform>
        <ref id="green"/>
    </shape>
    <shape type="rectangle" id="red-wall">
        <transform name="to_world">
            <rotate y="1" angle="90"/>
            <translate x="-1" y="0" z="0"/>
        </transform>
        <ref id="red"/>
    </shape>

    <!-- three spheres on the floor: rough gold (GGX), rough copper (Beckmann), red plastic.
         eta/k: mltcl's RGB table for Au and Cu (mltcl/scene/mitsuba_xml.py), written out so
         that both renderers use the same values -->
    <bsdf type="roughconductor" id="gold">
        <string name="distribution" value="ggx"/>
        <float name="alpha" value="0.2"/>
        <rgb name="eta" value="0.1431189557, 0.3749570432, 1.4424785571"/>
        <rgb name="k" value="3.9831604247, 2.3857207478, 1.6032152899"/>
    </bsdf>
    <bsdf type="roughconductor" id="copper">
        <string name="distribution" value="beckmann"/>
        <float name="alpha" value="0.3"/>
        <rgb name="eta" value="0.2004376970, 0.9240334304, 1.1022119527"/>
        <rgb name="k" value="3.9129485033, 2.4528477015, 2.1421879552"/>
    </bsdf>
    <bsdf type="plastic" id="red-plastic">
        <rgb name="diffuse_reflectance" value="0.7, 0.08, 0.05"/>
        <float name="int_ior" value="1.5"/>
        <float name="ext_ior" value="1.0"/>
    </bsdf>
    <shape type="sphere" id="gold-sphere">
        <point name="center" value="-0.55, -0.7, -0.25"/>
        <float name="radius" value="0.3"/>
        <ref id="gold"/>
    </shape>
    <shape type="sphere" id="copper-sphere">
        <point name="center" value="0.0, -0.7, 0.3"/>
        <float name="radius" value="0.3"/>
        <ref id="copper"/>
    </shape>
    <shape type="sphere" id="plastic-sphere">
        <point name="center" value="0.55, -0.7, -0.25"/>
        <float name="radius" value="0.3"/>
        <ref id="red-plastic"/>
    </shape>
</scene>
