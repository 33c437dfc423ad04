<?xml version="1.0" encoding="utf-8"?>
<!-- blendbsdf: a ball of 0.6 diffuse + 0.4 rough copper, and a ball whose mix follows a
     checkerboard (rough plastic / twosided diffuse) -->
<scene version="3.0.0">
    <include filename="box.xml"/>
    <shape type="sphere">
        <point name="center" value="-0.45, -0.65, -0.3"/>
        <float name="radius" value="0.33"/>
        <bsdf type="blendbsdf">
            <float name="weight" value="0.4"/>
            <bsdf type="diffuse">
                <rgb name="reflectance" value="0.2, 0.5, 0.3"/>
            </bsdf>
            <bsdf type="roughconductor">
                <string name="distribution" value="ggx"/>
                <float name="alpha" value="0.2"/>
                <rgb name="eta" value="0.2004376970, 0.9240334304, 1.1022119527"/>
                <rgb name="k" value="3.9129485033, 2.4528477015, 2.1421879552"/>
            </bsdf>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" value="0.45, -0.65, 0.0"/>
        <float name="radius" value="0.33"/>
        <bsdf type="blendbsdf">
            <texture type="checkerboard" name="weight">
                <rgb name="color0" value="0.1"/>
                <rgb name="color1" value="0.9"/>
                <transform name="to_uv">
                    <scale x="6" y="3"/>
                </transform>
            </texture>
            <bsdf type="roughplastic">
                <string name="distribution" value="ggx"/>
                <float name="alpha" value="0.1"/>
                <rgb name="diffuse_reflectance" value="0.7, 0.2, 0.1"/>
            </bsdf>
            <bsdf type="twosided">
                <bsdf type="diffuse">
                    <rgb name="reflectance" value="0.8, 0.8, 0.8"/>
                </bsdf>
            </bsdf>
        </bsdf>
    </shape>
</scene>
