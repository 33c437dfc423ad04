<?xml version="1.0" encoding="utf-8"?>
<!-- thindielectric: a tinted pane (seen and lit through from both faces) in front of a
     diffuse ball, and a clear bubble (ior 1.5) -->
<scene version="3.0.0">
    <include filename="box.xml"/>
    <bsdf type="thindielectric" id="pane">
        <float name="int_ior" value="1.5"/>
        <rgb name="specular_transmittance" value="0.9, 0.6, 0.3"/>
    </bsdf>
    <bsdf type="thindielectric" id="bubble">
        <string name="int_ior" value="bk7"/>
    </bsdf>
    <bsdf type="diffuse" id="ball">
        <rgb name="reflectance" value="0.2, 0.4, 0.8"/>
    </bsdf>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.45" y="0.6"/>
            <rotate y="1" angle="35"/>
            <translate x="-0.35" y="-0.4" z="0.2"/>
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
        <ref id="bubble"/>
    </shape>
</scene>
