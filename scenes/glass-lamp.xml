<?xml version="1.0" encoding="utf-8"?>
<scene version="3.0.0">
    <!-- A small lamp behind glass: the Cornell box lit only by an emitting sphere of radius 0.011
         (surface 0.0015, under 1% of cbox.xml's 0.46 x 0.38 light, with the same power) cast in the
         middle of a glass ball of radius 0.12. Every lit surface is reached through one or two
         interfaces (D S L): next-event estimation is always blocked by the glass and BSDF sampling
         rarely finds the lamp, so plain path tracing fails here; manifold next-event estimation
         (path manifold_nee) solves the refraction through the ball, and light tracing (bdpt, Mitsuba's
         ptracer) reaches every path the camera sees. -->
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
    <bsdf type="diffuse" id="orange">
        <rgb name="reflectance" value="0.8, 0.45, 0.1"/>
    </bsdf>
    <bsdf type="dielectric" id="glass">
        <float name="int_ior" value="1.5"/>
        <float name="ext_ior" value="1.0"/>
    </bsdf>

    <!-- the lamp: cbox's light power (pi x area x radiance) from a sphere of area 0.00152 -->
    <shape type="sphere" id="lamp">
        <point name="center" value="0, 0.55, 0"/>
        <float name="radius" value="0.011"/>
        <emitter type="area">
            <rgb name="radiance" value="2116, 1610, 777"/>
        </emitter>
    </shape>
    <shape type="sphere" id="lamp-glass">
        <point name="center" value="0, 0.55, 0"/>
        <float name="radius" value="0.12"/>
        <ref id="glass"/>
    </shape>

    <!-- a white shade between the camera and the lamp: the camera sees no glass, so every path
         it sees is E D ... S L (a light tracer reaches all of them) and the tiny, bright lamp does
         not dominate the image mean -->
    <shape type="rectangle" id="shade">
        <transform name="to_world">
            <scale x="0.17" y="0.17"/>
            <translate x="0" y="0.55" z="0.25"/>
        </transform>
        <ref id="white"/>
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

    <!-- a diffuse ball on the floor -->
    <shape type="sphere" id="ball">
        <point name="center" value="0.35, -0.7, -0.2"/>
        <float name="radius" value="0.3"/>
        <ref id="orange"/>
    </shape>
</scene>
