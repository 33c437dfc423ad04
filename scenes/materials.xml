<?xml version="1.0" encoding="utf-8"?>
<!-- The Cornell box with the BSDFs of Mitsuba 3 scenes beyond the basic ones: a thin tinted
     glass pane (thindielectric), a rough glass ball (roughdielectric, GGX), a rough plastic
     ball (roughplastic, Beckmann, nonlinear), a brushed gold ball (roughconductor,
     anisotropic alpha_u / alpha_v) and a checkerboard-masked panel under the light (mask over
     twosided diffuse). Renders with every integrator:
       "mltcl render scenes/materials.xml" with any integrator option -->
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="10"/>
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
            <integer name="width" value="256"/>
            <integer name="height" value="256"/>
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

    
    <bsdf type="thindielectric" id="pane">
        <rgb name="specular_transmittance" value="0.9, 0.7, 0.5"/>
    </bsdf>
    <bsdf type="roughdielectric" id="rough-glass">
        <string name="distribution" value="ggx"/>
        <float name="alpha" value="0.15"/>
    </bsdf>
    <bsdf type="roughplastic" id="rough-plastic">
        <string name="distribution" value="beckmann"/>
        <float name="alpha" value="0.3"/>
        <boolean name="nonlinear" value="true"/>
        <rgb name="diffuse_reflectance" value="0.2, 0.5, 0.7"/>
    </bsdf>
    <bsdf type="mask" id="panel">
        <texture type="checkerboard" name="opacity">
            <rgb name="color0" value="0.2"/>
            <rgb name="color1" value="1.0"/>
            <transform name="to_uv">
                <scale x="3" y="3"/>
            </transform>
        </texture>
        <bsdf type="twosided">
            <bsdf type="diffuse">
                <rgb name="reflectance" value="0.7, 0.7, 0.3"/>
            </bsdf>
        </bsdf>
    </bsdf>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.35" y="0.5"/>
            <rotate y="1" angle="30"/>
            <translate x="-0.5" y="-0.5" z="0.35"/>
        </transform>
        <ref id="pane"/>
    </shape>
    <shape type="sphere">
        <point name="center" value="0.45, -0.7, 0.25"/>
        <float name="radius" value="0.3"/>
        <ref id="rough-glass"/>
    </shape>
    <bsdf type="roughconductor" id="brushed-gold">
        <string name="distribution" value="ggx"/>
        <float name="alpha_u" value="0.05"/>
        <float name="alpha_v" value="0.3"/>
        <string name="material" value="Au"/>
    </bsdf>
    <shape type="sphere">
        <point name="center" value="0.05, -0.8, -0.6"/>
        <float name="radius" value="0.2"/>
        <ref id="brushed-gold"/>
    </shape>
    <shape type="sphere">
        <point name="center" value="-0.4, -0.7, -0.35"/>
        <float name="radius" value="0.3"/>
        <ref id="rough-plastic"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.35" y="0.35"/>
            <rotate x="1" angle="80"/>
            <translate x="0.1" y="0.6" z="-0.2"/>
        </transform>
        <ref id="panel"/>
    </shape>
</scene>
