<?xml version="1.0" encoding="utf-8"?>
<!-- bumpmap and normalmap: a bump-mapped diffuse floor tile (height texture, scale 0.02),
     a normal-mapped rough plastic ball and a bump-mapped rough conductor ball -->
<scene version="3.0.0">
    <include filename="box.xml"/>
    <texture type="bitmap" id="height">
        <string name="filename" value="bumps.png"/>
        <boolean name="raw" value="true"/>
    </texture>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.7" y="0.5"/>
            <rotate x="1" angle="-90"/>
            <translate x="0" y="-0.99" z="0.2"/>
        </transform>
        <bsdf type="bumpmap">
            <ref id="height"/>
            <float name="scale" value="0.02"/>
            <bsdf type="diffuse">
                <rgb name="reflectance" value="0.6, 0.6, 0.4"/>
            </bsdf>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" value="-0.45, -0.65, -0.3"/>
        <float name="radius" value="0.33"/>
        <bsdf type="normalmap">
            <texture type="bitmap" name="normalmap">
                <string name="filename" value="normals.png"/>
                <boolean name="raw" value="true"/>
            </texture>
            <bsdf type="roughplastic">
                <string name="distribution" value="ggx"/>
                <float name="alpha" value="0.2"/>
                <rgb name="diffuse_reflectance" value="0.1, 0.3, 0.7"/>
            </bsdf>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" value="0.45, -0.65, 0.0"/>
        <float name="radius" value="0.33"/>
        <bsdf type="bumpmap">
            <ref id="height"/>
            <float name="scale" value="0.005"/>
            <bsdf type="roughconductor">
                <string name="distribution" value="ggx"/>
                <float name="alpha" value="0.25"/>
                <rgb name="eta" value="0.2004376970, 0.9240334304, 1.1022119527"/>
                <rgb name="k" value="3.9129485033, 2.4528477015, 2.1421879552"/>
            </bsdf>
        </bsdf>
    </shape>
</scene>
