<?xml version="1.0" encoding="utf-8"?>
<!-- roughdielectric: a GGX glass ball (alpha 0.2, bk7) and a Beckmann pane (alpha 0.3,
     water) in front of a diffuse ball, seen and lit through from both sides -->
<scene version="3.0.0">
    <include filename="box.xml"/>
    <bsdf type="roughdielectric" id="ball-glass">
        <string name="distribution" value="ggx"/>
        <float name="alpha" value="0.2"/>
        <string name="int_ior" value="bk7"/>
    </bsdf>
    <bsdf type="roughdielectric" id="pane">
        <string name="distribution" value="beckmann"/>
        <float name="alpha" value="0.3"/>
        <float name="int_ior" value="1.33"/>
        <rgb name="specular_transmittance" value="0.8, 0.9, 1.0"/>
    </bsdf>
    <bsdf type="diffuse" id="ball">
        <rgb name="reflectance" value="0.8, 0.5, 0.2"/>
    </bsdf>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.45" y="0.6"/>
            <rotate y="1" angle="-30"/>
            <translate x="-0.3" y="-0.4" z="0.25"/>
        </transform>
        <ref id="pane"/>
    </shape>
    <shape type="sphere">
        <point name="center" value="-0.45, -0.7, -0.4"/>
        <float name="radius" value="0.3"/>
        <ref id="ball"/>
    </shape>
    <shape type="sphere">
        <point name="center" value="0.45, -0.6, 0.0"/>
        <float name="radius" value="0.4"/>
        <ref id="ball-glass"/>
    </shape>
</scene>
