<?xml version="1.0" encoding="utf-8"?>
<!-- mask: a checkerboard-opacity (0.1 / 0.9) twosided diffuse panel in front of the light
     and the back wall, a half-opaque red ball, and a null ball (invisible) -->
<scene version="3.0.0">
    <include filename="box.xml"/>
    <bsdf type="mask" id="panel">
        <texture type="checkerboard" name="opacity">
            <rgb name="color0" value="0.1"/>
            <rgb name="color1" value="0.9"/>
            <transform name="to_uv">
                <scale x="4" y="4"/>
            </transform>
        </texture>
        <bsdf type="twosided">
            <bsdf type="diffuse">
                <rgb name="reflectance" value="0.3, 0.6, 0.3"/>
            </bsdf>
        </bsdf>
    </bsdf>
    <bsdf type="mask" id="ghost">
        <float name="opacity" value="0.5"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.2, 0.1"/>
        </bsdf>
    </bsdf>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.5" y="0.45"/>
            <rotate x="1" angle="-20"/>
            <rotate y="1" angle="25"/>
            <translate x="-0.25" y="0.2" z="0.1"/>
        </transform>
        <ref id="panel"/>
    </shape>
    <shape type="sphere">
        <point name="center" value="0.4, -0.65, 0.0"/>
        <float name="radius" value="0.35"/>
        <ref id="ghost"/>
    </shape>
    <shape type="sphere">
        <point name="center" value="-0.45, -0.7, -0.3"/>
        <float name="radius" value="0.3"/>
        <bsdf type="null"/>
    </shape>
</scene>
