<?xml version="1.0" encoding="utf-8"?>
<!-- The Cornell box of cbox.xml written for Mitsuba 0.6 (camelCase names, <lookAt>,
     diffuseReflectance): mltcl upgrades it as Mitsuba 3 does and renders the same image. -->
<scene version="0.6.0">
    <integrator type="path">
        <integer name="maxDepth" value="8"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="39.3077"/>
        <string name="fovAxis" value="smaller"/>
        <transform name="toWorld">
            <lookAt origin="0, 0, 3.9" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sampleCount" value="64"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="256"/>
            <integer name="height" value="256"/>
            <string name="pixelFormat" value="rgb"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <!-- materials (values of mitsuba.cornell_box()); Mitsuba 0.6 also names it diffuseReflectance -->
    <bsdf type="diffuse" id="white">
        <rgb name="reflectance" value="0.885809, 0.698859, 0.666422"/>
    </bsdf>
    <bsdf type="diffuse" id="green">
        <rgb name="diffuseReflectance" value="0.105421, 0.37798, 0.076425"/>
    </bsdf>
    <bsdf type="diffuse" id="red">
        <rgb name="reflectance" value="0.570068, 0.0430135, 0.0443706"/>
    </bsdf>

    <!-- ceiling light: rectangle 0.46 x 0.38 at y = 0.99, facing down -->
    <shape type="rectangle" id="light">
        <transform name="toWorld">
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
        <transform name="toWorld">
            <rotate x="1" angle="-90"/>
            <translate x="0" y="-1" z="0"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle" id="ceiling">
        <transform name="toWorld">
            <rotate x="1" angle="90"/>
            <translate x="0" y="1" z="0"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle" id="back">
        <transform name="toWorld">
            <translate x="0" y="0" z="-1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle" id="green-wall">
        <transform name="toWorld">
            <rotate y="1" angle="-90"/>
            <translate x="1" y="0" z="0"/>
        </transform>
        <ref id="green"/>
    </shape>
    <shape type="rectangle" id="red-wall">
        <transform name="toWorld">
            <rotate y="1" angle="90"/>
            <translate x="-1" y="0" z="0"/>
        </transform>
        <ref id="red"/>
    </shape>

    <!-- boxes: unit cubes ([-1,1]^3) scaled, rotated about y, translated -->
    <shape type="cube" id="large-box">
        <transform name="toWorld">
            <scale x="0.3" y="0.61" z="0.3"/>
            <rotate y="1" angle="18.25"/>
            <translate x="-0.33" y="-0.4" z="-0.28"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="cube" id="small-box">
        <transform name="toWorld">
            <scale x="0.3" y="0.3" z="0.3"/>
            <rotate y="1" angle="-17"/>
            <translate x="0.335" y="-0.7" z="0.38"/>
        </transform>
        <ref id="white"/>
    </shape>
</scene>
