<?xml version="1.0" encoding="utf-8"?>
<!-- every BSDF added with the plug-ins together (the other integrators' image-mean test):
     a thin tinted pane, a GGX rough glass ball, a Beckmann rough plastic ball (nonlinear)
     and a checkerboard-masked panel under the light -->
<scene version="3.0.0">
    <include filename="box.xml"/>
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
