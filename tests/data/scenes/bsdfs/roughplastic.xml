<?xml version="1.0" encoding="utf-8"?>
<!-- roughplastic: a GGX ball (alpha 0.15, textured-free red base), a Beckmann ball (alpha 0.4,
     nonlinear, ior 1.33) and a GGX floor tile (alpha 0.3) -->
<scene version="3.0.0">
    <include filename="box.xml"/>
    <bsdf type="roughplastic" id="red-plastic">
        <string name="distribution" value="ggx"/>
        <float name="alpha" value="0.15"/>
        <rgb name="diffuse_reflectance" value="0.7, 0.1, 0.05"/>
    </bsdf>
    <bsdf type="roughplastic" id="blue-plastic">
        <string name="distribution" value="beckmann"/>
        <float name="alpha" value="0.4"/>
        <float name="int_ior" value="1.33"/>
        <boolean name="nonlinear" value="true"/>
        <rgb name="diffuse_reflectance" value="0.1, 0.3, 0.8"/>
    </bsdf>
    <bsdf type="roughplastic" id="tile">
        <string name="distribution" value="ggx"/>
        <float name="alpha" value="0.3"/>
        <rgb name="diffuse_reflectance" value="0.4, 0.4, 0.3"/>
        <rgb name="specular_reflectance" value="0.8, 0.8, 0.8"/>
    </bsdf>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.6" y="0.4"/>
            <rotate x="1" angle="-90"/>
            <translate x="0" y="-0.99" z="0.3"/>
        </transform>
        <ref id="tile"/>
    </shape>
    <shape type="sphere">
        <point name="center" value="-0.45, -0.65, -0.3"/>
        <float name="radius" value="0.33"/>
        <ref id="red-plastic"/>
    </shape>
    <shape type="sphere">
        <point name="center" value="0.45, -0.65, 0.0"/>
        <float name="radius" value="0.33"/>
        <ref id="blue-plastic"/>
    </shape>
</scene>
