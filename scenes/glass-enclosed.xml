<?xml version="1.0" encoding="utf-8"?>
<scene version="3.0.0">
    <!-- Seen and lit only through glass: the Cornell box closed by a glass window the camera looks
         through, lit by a lamp cast in a glass ball. Every light path is L S D ... D S S E
         (specular-diffuse-specular): next-event estimation never reaches the lamp, light tracing never
         reaches the lens. The depth counts segments; 10 leaves room for three diffuse bounces between
         the window's two interfaces and the ball's one. -->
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
    <bsdf type="diffuse" id="orange">
        <rgb name="reflectance" value="0.8, 0.45, 0.1"/>
    </bsdf>
    <bsdf type="dielectric" id="glass">
        <float name="int_ior" value="1.5"/>
        <float name="ext_ior" value="1.0"/>
    </bsdf>

    <!-- the lamp: an emitting sphere of radius 0.08 cast in a glass ball of radius 0.2 hanging
         below the ceiling (no ray from the emitter meets the ball's surface beyond the critical angle) -->
    <shape type="sphere" id="light">
        <point name="center" value="0, 0.7, 0"/>
        <float name="radius" value="0.08"/>
        <emitter type="area">
            <rgb name="radiance" value="40.0, 30.4, 14.7"/>
        </emitter>
    </shape>
    <shape type="sphere" id="lamp-glass">
        <point name="center" value="0, 0.7, 0"/>
        <float name="radius" value="0.2"/>
        <ref id="glass"/>
    </shape>

    <!-- the window: a glass pane 2.2 x 2.2 x 0.02 just outside the box's open front, touching nothing -->
    <shape type="cube" id="window">
        <transform name="to_world">
            <scale x="1.1" y="1.1" z="0.01"/>
            <translate x="0" y="0" z="1.012"/>
        </transform>
        <ref id="glass"/>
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

    <!-- a diffuse torus standing on the floor -->
    <shape type="obj" id="torus">
        <string name="filename" value="meshes/torus.obj"/>
        <transform name="to_world">
            <rotate y="1" angle="30"/>
            <translate x="0" y="-0.6" z="0"/>
        </transform>
        <ref id="orange"/>
    </shape>
</scene>
