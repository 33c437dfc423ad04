<?xml version="1.0" encoding="utf-8"?>
<!-- PLY with normals, face_normals=true: flat shading -->
<scene version="3.0.0">
    <include filename="room.xml"/>
    <shape type="ply" id="lumpy">
        <string name="filename" value="lumpy.ply"/>
        <boolean name="face_normals" value="true"/>
        <transform name="to_world"><rotate y="1" angle="30"/><rotate x="1" angle="-15"/></transform>
        <bsdf type="roughconductor"><string name="material" value="Cu"/><float name="alpha" value="0.12"/></bsdf>
    </shape>
</scene>
